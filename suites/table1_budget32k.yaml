# Issue 11's longer budgets: Diffuser, SD and HD on the three Maze2D mazes to 32k updates,
# continuing table1_maze2d's 8k models (component keys leave the budget out, so these cells
# resume the same folders), evaluated at 8k / 16k / 32k on table1_maze2d's episodes. The question
# is whether Diffuser catches up with HD given more updates, which is what the paper's ordering at
# 2M updates is about.
name: table1_budget32k
description: "Maze2D at 8k / 16k / 32k updates: does Diffuser catch up with HD? (paper Table 1 rows, longer cpu budgets)"
tier: cpu
envs: [maze2d-umaze, maze2d-medium, maze2d-large]
seeds: [0, 1]
eval_checkpoints: [0.25, 0.5, 1.0]
baselines:
  - {label: Diffuser, planner: diffuser, overrides: {train_steps: 32000}}
  - {label: SD, planner: sd, overrides: {train_steps: 32000}}
  - {label: HD, planner: hd, overrides: {train_steps: 32000}}
references: [straight]
rows:
  - {id: maze2d-umaze, label: Maze2D U-Maze, envs: [maze2d-umaze]}
  - {id: maze2d-medium, label: Maze2D Medium, envs: [maze2d-medium]}
  - {id: maze2d-large, label: Maze2D Large, envs: [maze2d-large]}
paper_source: "Table 1 (mean ± s.e. over 100 planning seeds, 2M updates)"
paper:
  maze2d-umaze: {Diffuser: "113.9 ± 3.1", HD: "128.4 ± 3.6"}
  maze2d-medium: {Diffuser: "121.5 ± 2.7", HD: "135.6 ± 3.0"}
  maze2d-large: {Diffuser: "123.0 ± 6.4", HD: "155.8 ± 2.5"}
claims:
  - {better: HD, worse: Diffuser}
  - {better: SD, worse: Diffuser}
  - {better: HD, worse: SD}
figures:
  - {kind: budget, claims: true}
  # Time to score (D4RL's scale), the same thresholds as table1_maze2d: 100 is D4RL's reference
  # expert return, 120 about the paper's Diffuser level (single-task average 119.5).
  - {kind: time_to_score, score: [100, 120]}
notes:
  - "Caveat: 32k updates is still 1.6% of the paper's 2M; the budget table and curve show the trend, not convergence."
  - "Finding (seed 0): Diffuser catches up only on U-Maze. There it is level with HD from 8k on (121.2 vs 125.5 at 32k; HD > Diffuser +4.3 [-3.8, +11.0], inconclusive). On Medium it climbs from 21.2 to 104.5 but stays behind (HD +32.2 [+22.3, +42.6]); on Large it climbs from 28.9 to 57.9 and stays far behind (HD +77.6 [+61.8, +92.4]). At 32k both gaps are wider than the paper's at 2M (+14.1, +32.8), so on these mazes HD's lead here is mostly Diffuser learning slower per update; whether it closes by 2M is beyond this budget. HD > SD stays unreproduced at 32k (Medium -1.6 [-3.0, -0.9], Large -4.6 [-12.2, +2.3])."
  - "Run resumably, two processes side by side: `hdbench run table1_budget32k --seeds 0 --threads 1` beside `--seeds 1` (or split by `--only`); every model resumes from its last 1k checkpoint."
  - "Which SD: the SD column is the waypoint SD (as in table1_maze2d: states only, its subgoals handed to the maze controller as waypoints), not the paper's closed-loop SD of section 3.1; reports/sd_variants compares the two."
