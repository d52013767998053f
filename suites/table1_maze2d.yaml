# Table 1 (Maze2D and Multi2D rows): Diffuser vs Hierarchical Diffuser, with SD (HD's high level
# planning alone) and the reference rows. Multi2D evaluates the Maze2D models with a random goal
# per episode; SD reuses HD's trained high level (same component key), so nothing trains twice.
name: table1_maze2d
description: "Long-horizon planning on Maze2D / Multi2D (paper Table 1)"
tier: cpu
# Ordered maze by maze so a partial run finishes whole mazes (Multi2D reuses the Maze2D models).
envs: [maze2d-umaze, multi2d-umaze, maze2d-medium, multi2d-medium, maze2d-large, multi2d-large]
seeds: [0, 1]
baselines:
  - {label: Diffuser, planner: diffuser}
  - {label: SD, planner: sd}
  - {label: HD, planner: hd}
references: [expert, random, straight]
rows:
  - {id: maze2d-umaze, label: Maze2D U-Maze, envs: [maze2d-umaze]}
  - {id: maze2d-medium, label: Maze2D Medium, envs: [maze2d-medium]}
  - {id: maze2d-large, label: Maze2D Large, envs: [maze2d-large]}
  - {id: maze2d-avg, label: Single-task average, envs: [maze2d-umaze, maze2d-medium, maze2d-large]}
  - {id: multi2d-umaze, label: Multi2D U-Maze, envs: [multi2d-umaze]}
  - {id: multi2d-medium, label: Multi2D Medium, envs: [multi2d-medium]}
  - {id: multi2d-large, label: Multi2D Large, envs: [multi2d-large]}
  - {id: multi2d-avg, label: Multi-task average, envs: [multi2d-umaze, multi2d-medium, multi2d-large]}
paper_source: "Table 1 (mean ± s.e. over 100 planning seeds)"
paper:
  maze2d-umaze: {Diffuser: "113.9 ± 3.1", HD: "128.4 ± 3.6"}
  maze2d-medium: {Diffuser: "121.5 ± 2.7", HD: "135.6 ± 3.0"}
  maze2d-large: {Diffuser: "123.0 ± 6.4", HD: "155.8 ± 2.5"}
  maze2d-avg: {Diffuser: 119.5, HD: 139.9}
  multi2d-umaze: {Diffuser: "128.9 ± 1.8", HD: "144.1 ± 1.2"}
  multi2d-medium: {Diffuser: "127.2 ± 3.4", HD: "140.2 ± 1.6"}
  multi2d-large: {Diffuser: "132.1 ± 5.8", HD: "165.5 ± 0.6"}
  multi2d-avg: {Diffuser: 129.4, HD: 149.9}
claims:
  - {better: HD, worse: Diffuser}
  - {better: SD, worse: Diffuser}
  - {better: HD, worse: SD}
# Not claims of the paper: the issue's floor (a trained Diffuser and HD reach 60 on U-Maze), and
# whether planning beats steering straight at the goal without a plan.
floors:
  - {rows: [maze2d-umaze], labels: [Diffuser, HD], min: 60}
  - rows: [maze2d-umaze, maze2d-medium, maze2d-large, multi2d-umaze, multi2d-medium, multi2d-large]
    labels: [Diffuser, SD, HD]
    above: Straight-to-goal
figures:
  - {kind: budget}
  - {kind: plans}
notes:
  - "Caveat: scores are on hdbench's own reference scale (noise-free expert = 100, uniform random = 0), not D4RL's, so the paper's column is not directly comparable; and every planner has 8k updates against the paper's 2M, at which Diffuser has converged on no maze (see the findings below)."
  - "Budget: every planner gets the same 8k updates (the paper: 2M). Chosen so that two seeds of Diffuser, SD and HD on the three mazes fit in the issue's 8-hour compute budget on this 2-core machine (each cell's training seconds are in the training-cost table below), run as resumable single-thread processes side by side, split by baseline (`hdbench run table1_maze2d --only Diffuser --threads 1` beside `--only SD HD --threads 1`) or by seed (`--seeds 0` beside `--seeds 1`). Cells listed under 'Not finished' had not run when this report was rendered; a rerun continues from the finished cells."
  - "Finding (budget, not method): at 8k updates Diffuser is converged on none of the mazes. On U-Maze it scored far below Straight-to-goal until 4k and climbed only between 4k and 8k (budget curve). On Medium (H 256) it is still where U-Maze was at 4k: its plans jump through walls just after the pinned start (plan figure) and it scores below Straight-to-goal (Sanity floors). HD and SD reach above Straight-to-goal on Medium at the same budget. So a verdict of HD > Diffuser here says that HD learns faster per update at this budget; the paper compares both after 2M updates, so our verdicts test its ordering only at a budget where Diffuser is still climbing."
  - "Finding: on Large, HD and SD are still climbing at 8k and do not beat Straight-to-goal on Maze2D Large. HD's low-level plans there are jagged (plan figure); the plan step table shows the step size falls at every checkpoint on every maze and is about the same in normalised units on all three, so it is the low-level model's residual noise at this budget, which grows in maze units with the maze's size; it is not a conditioning defect (segment ends are pinned to SD's subgoals, which stay in the corridors). This noise is the likely reason HD is not above SD on Medium and Large (HD > SD is inconclusive there): SD's held subgoals carry none of it. We did not test that further."
  - "SD alone (no low level) uses its subgoals as the controller's waypoints, advancing to the next subgoal every K steps; it shares HD's trained high level by component key, so SD and HD differ only in the low level."
  - "HD's open-loop plan covers (H // K - 1) K + 1 steps (106 / 241 / 376 for H 120 / 255 / 390 with K 15, the official code's convention), shorter than Diffuser's 128 / 256 / 384; past its end the controller heads straight for the goal."
  - "EMA uses the official decay 0.995 every 10 updates, which averages over roughly the last 2000 updates: early budget-curve points (1k, 2k) read nearly unaveraged or lagging weights."
  - "Defect hunt before the runs: an HD prototype at 1k updates scored well below the earlier calibration; a review of conditioning, normalisation, loss weights, sampling, windows and the controller found no defect in those paths, and the same model at 3k updates matched the calibration. Side-path bugs found in the review (re-fitting a component in one process, resuming the return model, autocast on GPU, CUDA RNG state) were fixed while these runs went on; none is on the path these cells take (CPU, no return model, one fit per component per process)."
