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
  - {kind: budget, claims: true}
  - {kind: plans}
  # Time to score (D4RL's scale): 100 is D4RL's reference expert return, 120 about the paper's
  # Diffuser level on these mazes (113.9 / 121.5 / 123.0, single-task average 119.5).
  - {kind: time_to_score, score: [100, 120]}
notes:
  - "Caveat: every planner has 8k updates against the paper's 2M (table1_budget32k continues them to 32k). Training seed 1 has run for SD and HD on all six envs, and for Diffuser on U-Maze (maze2d and multi2d share its model; 2026-12-24, fp32 by the precision policy: its cpu-tier recipe is bf16, which this AVX2-only CPU only emulates); Diffuser's seed 1 on Medium and Large has not, at the CPU-hours the Cells section lists per cell (`hdbench estimate --save`), so on those rows the Diffuser column is seed 0 alone (marked '1 of 2 seeds') while SD and HD pool two seeds. The primary table is on D4RL's scale (reward within 0.5 of the goal, D4RL's published maze2d-v1 normalisers), the paper's own, so its column is comparable; the simulator port (gymnasium-robotics PointMaze) and the start distribution differ from D4RL's."
  - "Scales: the first table uses D4RL's maze2d-v1 reward and reference returns (Multi2D normalised with Maze2D's, as Diffuser reports it); the second, the same episodes on hdbench's own scale (the env's 0.45 radius; noise-free waypoint expert = 100, uniform random = 0, both measured here). D4RL's reference maximum is far below what a noise-free expert earns on the continuing task, so on D4RL's scale the Expert row scores well above 100, as the paper's planners do."
  - "Pairing: all columns of a row are evaluated on the same 100 episodes (env seeds 0-99: the same starts and goals), and each evaluation restarts the sampling noise, so SD's subgoals are HD's episode by episode; claims and floors bootstrap the per-episode differences (the claims table shows the unpaired interval beside the paired one)."
  - "Budget: every planner gets the same 8k updates (the paper: 2M), run as resumable single-thread processes side by side, split by seed (`hdbench run table1_maze2d --seeds 0 --threads 1` beside `--seeds 1`), by baseline (`--only`) or by env (`--envs`); `--train-only` trains without evaluating. Cells listed under 'Not finished' had not run when this report was rendered; a rerun continues from the finished cells."
  - "SD alone (no low level) uses its subgoals as the controller's waypoints, advancing to the next subgoal every K steps; it shares HD's trained high level by component key, so SD and HD differ only in the low level. SD as the paper defines it (actions at the sparse steps, replanning every step) is compared with this one in reports/sd_variants."
  - "HD's open-loop plan covers (H // K - 1) K + 1 steps (106 / 241 / 376 for H 120 / 255 / 390 with K 15, the official code's convention), shorter than Diffuser's 128 / 256 / 384; past its end the controller heads straight for the goal."
  - "EMA: the cpu tier plans with an EMA window of ~200 updates (decay 0.995 every update), chosen by measurement (reports/ema_umaze): the official ~2,000-update window lags at an 8k budget. The paper tier keeps the official 0.995 every 10 updates."
  - "Finding (U-Maze): at 8k updates both planners sit close to the paper's values on its own scale, and HD's lead over Diffuser and over SD is reproduced with paired intervals (claims). Pairing halves the width of the HD - SD interval there (paired beside unpaired in the claims table): most of an episode's score is set by its start, which both columns share."
  - "Finding (budget, not method): on Medium and Large, Diffuser has not started to solve the maze at 8k updates (its budget rows stay flat from 1k to 8k, below Straight-to-goal), while SD and HD climb between 4k and 8k and are not converged either. So the HD > Diffuser verdicts there say that the hierarchical planners learn faster per update; whether Diffuser catches up is what table1_budget32k (8k / 16k / 32k on the same episodes) measures."
  - "Finding: HD > SD is reproduced on U-Maze but reversed on Medium and Large at 8k (paired intervals below 0, while the unpaired ones contain 0). SD and HD share the high level and, paired, its samples, so the difference is HD's low level: conditioned on SD's subgoals it adds its own residual noise at this budget (the plan step table shows HD's step size falling at every checkpoint). Not tested further here; the 32k budgets show whether the low level closes the gap."
  - "Run 2026-12-24 (AMD EPYC with AVX2, one thread, beside one CrossQ run on the other core and, for its first ~40 minutes, short foreground jobs): Diffuser seed 1 on U-Maze (`hdbench run table1_maze2d --only Diffuser --envs maze2d-umaze multi2d-umaze --seeds 1 --threads 1`), trained at fp32: 8,000 updates in ~1 h 37 min (1.0-1.8 updates per second, ~1.6 with a core to itself), then both cells' evaluations (100 episodes at 1k, 2k, 4k and 8k updates): 1 h 45 min in all. At 8k updates it scores 121.8 +/- 0.8 on maze2d-umaze and 116.3 +/- 2.2 on multi2d-umaze (the Table pools them with seed 0's)."
  - "EMA selection: ema_umaze chose the cpu tier's window on this table's U-Maze episodes (the same env seeds), not on separate validation seeds, so on U-Maze the window is an in-sample pick, not an out-of-sample one."
