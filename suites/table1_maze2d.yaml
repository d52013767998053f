# Table 1 (Maze2D and Multi2D rows): Diffuser vs Hierarchical Diffuser, with SD (HD's high level
# planning alone) and the reference rows. Multi2D evaluates the Maze2D models with a random goal
# per episode; SD reuses HD's trained high level (same component key), so nothing trains twice.
name: table1_maze2d
description: "Long-horizon planning on Maze2D / Multi2D (paper Table 1)"
tier: cpu
envs: [maze2d-umaze, maze2d-medium, maze2d-large, multi2d-umaze, multi2d-medium, multi2d-large]
seeds: [0, 1]
baselines:
  - {label: Diffuser, planner: diffuser}
  - {label: SD, planner: sd}
  - {label: HD, planner: hd}
references: [expert, random, straight]
paper_source: "Table 1 (mean ± s.e. over 100 planning seeds)"
paper:
  maze2d-umaze: {Diffuser: "113.9 ± 3.1", HD: "128.4 ± 3.6"}
  maze2d-medium: {Diffuser: "121.5 ± 2.7", HD: "135.6 ± 3.0"}
  maze2d-large: {Diffuser: "123.0 ± 6.4", HD: "155.8 ± 2.5"}
  multi2d-umaze: {Diffuser: "128.9 ± 1.8", HD: "144.1 ± 1.2"}
  multi2d-medium: {Diffuser: "127.2 ± 3.4", HD: "140.2 ± 1.6"}
  multi2d-large: {Diffuser: "132.1 ± 5.8", HD: "165.5 ± 0.6"}
claims:
  - {better: HD, worse: Diffuser}
  - {better: SD, worse: Diffuser}
  - {better: HD, worse: SD}
figures:
  - {kind: budget}
  - {kind: plans}
