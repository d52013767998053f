# Issue 11, item 5: SD as the paper defines it (section 3.1) next to hdbench's SD. The paper's SD
# also diffuses the action at each sparse step and, as a standalone planner, replans every step
# and executes the first action of its plan. hdbench's SD (the `SD` column of Tables 1 and 3)
# diffuses states only and hands its subgoals to the maze controller as waypoints, one plan per
# episode, as HD's high level does.
name: sd_variants
description: "SD as a closed-loop planner over states and actions (paper section 3.1) vs SD subgoals as waypoints (Maze2D)"
tier: cpu
envs: [maze2d-umaze, maze2d-medium]
seeds: [0]
eval_checkpoints: [1.0]
baselines:
  - {label: SD waypoints, planner: sd}
  - {label: SD closed loop, planner: sd, overrides: {sparse_actions: true},
     eval: {mode: closed, replan_every: 1}}
  - {label: HD, planner: hd}
references: [straight]
rows:
  - {id: maze2d-umaze, label: Maze2D U-Maze, envs: [maze2d-umaze]}
  - {id: maze2d-medium, label: Maze2D Medium, envs: [maze2d-medium]}
claims:
  - {better: HD, worse: SD closed loop}
  - {better: HD, worse: SD waypoints}
figures:
  - {kind: budget}
notes:
  - "Caveat: one training seed, 8k updates; the closed-loop SD is a separately trained model (its points carry actions), while SD waypoints shares HD's high level."
