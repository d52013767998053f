# The demo: Diffuser and HD on Maze2D U-Maze at the smoke tier, end to end in minutes.
# Smoke-tier scores only show that the pipeline works; see table1_maze2d.yaml for a reproduction.
name: demo
description: "Diffuser vs Hierarchical Diffuser on Maze2D U-Maze (smoke tier: a pipeline check)"
tier: smoke
envs: [maze2d-umaze]
seeds: [0]
baselines:
  - {label: Diffuser, planner: diffuser}
  - {label: HD, planner: hd}
references: [expert, random, straight]
paper_source: "Table 1"
paper:
  maze2d-umaze: {Diffuser: "113.9 ± 3.1", HD: "128.4 ± 3.6"}
claims:
  - {better: HD, worse: Diffuser}
figures:
  - {kind: budget}
  - {kind: plans}
