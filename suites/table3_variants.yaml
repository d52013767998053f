# Table 3: Diffuser < SD < HD, averaged over the three mazes of Maze2D and of Multi2D.
# The configs equal table1_maze2d's, so its trained models are reused (shared model store).
name: table3_variants
description: "Ablation on model variants: Diffuser, SD, HD (paper Table 3, maze rows)"
tier: cpu
envs: [maze2d-umaze, maze2d-medium, maze2d-large, multi2d-umaze, multi2d-medium, multi2d-large]
seeds: [0, 1]
baselines:
  - {label: Diffuser, planner: diffuser}
  - {label: SD, planner: sd}
  - {label: HD, planner: hd}
references: [expert, random, straight]
# The paper reports only the averages; the per-maze rows show what each average is made of
# (and what a partial run has so far).
rows:
  - {id: maze2d-umaze, label: Maze2D U-Maze, envs: [maze2d-umaze]}
  - {id: maze2d-medium, label: Maze2D Medium, envs: [maze2d-medium]}
  - {id: maze2d-large, label: Maze2D Large, envs: [maze2d-large]}
  - {id: maze2d, label: Maze2D, envs: [maze2d-umaze, maze2d-medium, maze2d-large]}
  - {id: multi2d-umaze, label: Multi2D U-Maze, envs: [multi2d-umaze]}
  - {id: multi2d-medium, label: Multi2D Medium, envs: [multi2d-medium]}
  - {id: multi2d-large, label: Multi2D Large, envs: [multi2d-large]}
  - {id: multi2d, label: Multi2D, envs: [multi2d-umaze, multi2d-medium, multi2d-large]}
paper_source: "Table 3 (averages over U-Maze, Medium, Large; no s.e. reported)"
paper:
  maze2d: {Diffuser: 119.5, SD: 133.4, HD: 139.9}
  multi2d: {Diffuser: 129.4, SD: 145.8, HD: 149.9}
claims:
  - {better: HD, worse: Diffuser}
  - {better: SD, worse: Diffuser}
  - {better: HD, worse: SD}
floors:
  - {rows: [maze2d, multi2d], labels: [Diffuser, SD, HD], above: Straight-to-goal}
figures:
  - {kind: budget}
notes:
  - "Caveat: scores are on D4RL's scale (as the paper's) but every planner has 8k updates against the paper's 2M; SD and HD pool training seeds 0 and 1 on every env, Diffuser on U-Maze only (its seed 1 on Medium and Large has not run: rows marked '1 of 2 seeds'); see reports/table1_maze2d for the scales, the pairing and the budget."
  - "Every cell here is table1_maze2d's (same config, env, seed and evaluation, so the same key), copied with `hdbench run table3_variants --reuse-only`: nothing is trained twice. The budget, the plan figures and the findings on convergence are in reports/table1_maze2d."
  - "The paper's Table 3 reports only the Maze2D and Multi2D averages; the per-maze rows show what each average is made of. An average is missing until all three mazes have a result for that column."
  - "Which SD: the SD column is the waypoint SD (states only, one plan per episode, its subgoals handed to the maze controller as waypoints, sharing HD's high level), not the paper's closed-loop SD of section 3.1 (actions at the sparse steps, replanning every step); reports/sd_variants compares the two."
