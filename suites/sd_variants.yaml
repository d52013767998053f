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
  - "Finding, not yet explained: at 8k updates the closed-loop SD reaches the goal in no U-Maze episode and in 3% of Medium ones, while SD's subgoals as waypoints score close to HD on both. Two candidate causes were switched off on the U-Maze model (bench/sd_closed_loop.py, 20 episodes) and neither is it: the same noise for every step's plan (0 of 20 reach the goal, as with fresh noise) and a goal pinned at a fixed episode time instead of one plan length ahead at every step (1 of 20). The action channel is not broken: the first planned action's median cosine with the dataset's action on dataset states is 0.68. Read this column as unexplained, not as the paper's SD; closed-loop evaluation costs one plan per env step (about 10 minutes per 100-episode U-Maze evaluation here, 45 on Medium)."
  - "Which SD Table 3 reports: the waypoint SD (states only, one plan per episode, HD's own high level), because it isolates what the paper's ablation is about, HD's low level, and because the closed-loop SD does not yet plan well here (above)."
