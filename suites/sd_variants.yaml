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
  - "Finding, tested (hand-written from results/sd_variants/closed_loop_causes.csv, made by bench/sd_closed_loop.py on the U-Maze model retrained 2026-12-24 with the same key, 30 episodes per variant; its command is in each row): the closed-loop SD fails because every re-plan pins the goal a full plan length ahead (a receding goal), and, when it executes its own first action, because that action is too rough to steer by. The same model's planned states, made once per episode and followed by Diffuser's maze controller, reach the goal in 28 of 30 episodes; re-planned at every step and followed the same way, 0 of 30 (re-planned every K = 15 steps, 0 of 30); re-planned at every step with the goal pinned at a fixed episode time instead (point max(1, 8 - t // 15) onward), 30 of 30. Executing the planned first action as the cell does: 0 of 30, and 1 of 20 with the goal pinned the same way (bench run of 2026-12-13, on the model before the retrain); its median cosine with the dataset's action on dataset states is 0.68. Each run could have come out otherwise: had the action channel alone been at fault, the re-planned own states would have reached the goal; had the plans been poor, the once-per-episode ones would not. Read this column as the per-step protocol's failure at 8k updates (closed-loop evaluation costs one plan per env step: about 10 minutes per 100-episode U-Maze evaluation here, 45 on Medium), not as the quality of SD's plans."
  - "Which SD Table 3 reports: the waypoint SD (states only, one plan per episode, HD's own high level), because it isolates what the paper's ablation is about, HD's low level, and because the closed-loop SD's per-step protocol fails here for the reasons above."
