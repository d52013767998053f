# Issue 11's EMA measurement: which weight average should plan at the cpu tier's 8k updates?
# The official decay 0.995 every 10 updates averages over ~2,000 updates, a quarter of an 8k
# budget. One training run per planner keeps all four averages (tiers.yaml: `ema_tracked`), so
# the eight columns below share two trainings (Diffuser's, HD's) and differ only in the weights
# they load; the models are table1_maze2d's U-Maze seed-0 models.
name: ema_umaze
description: "Weight averages at the cpu tier: raw weights vs EMA windows of ~200, ~1000 and ~2000 updates (Maze2D U-Maze)"
tier: cpu
envs: [maze2d-umaze]
seeds: [0]
eval_checkpoints: [0.25, 0.5, 1.0]
baselines:
  - {label: Diffuser raw, planner: diffuser, overrides: {ema_decay: 0.0, ema_every: 1}}
  - {label: Diffuser EMA 200, planner: diffuser, overrides: {ema_decay: 0.995, ema_every: 1}}
  - {label: Diffuser EMA 1k, planner: diffuser, overrides: {ema_decay: 0.999, ema_every: 1}}
  - {label: Diffuser EMA 2k, planner: diffuser, overrides: {ema_decay: 0.995, ema_every: 10}}
  - {label: HD raw, planner: hd, overrides: {ema_decay: 0.0, ema_every: 1}}
  - {label: HD EMA 200, planner: hd, overrides: {ema_decay: 0.995, ema_every: 1}}
  - {label: HD EMA 1k, planner: hd, overrides: {ema_decay: 0.999, ema_every: 1}}
  - {label: HD EMA 2k, planner: hd, overrides: {ema_decay: 0.995, ema_every: 10}}
rows:
  - {id: maze2d-umaze, label: Maze2D U-Maze, envs: [maze2d-umaze]}
# Not the paper's claims: the comparisons that chose the cpu tier's average (tiers.yaml).
claims:
  - {better: Diffuser EMA 200, worse: Diffuser EMA 2k}
  - {better: HD EMA 200, worse: HD EMA 2k}
  - {better: Diffuser EMA 200, worse: Diffuser raw}
  - {better: HD EMA 200, worse: HD raw}
figures:
  - {kind: budget}
notes:
  - "Caveat: one training seed and one maze; the averages are compared on the same 100 episodes with the same sampling noise (paired), so differences between columns of one planner are the averages' alone."
  - "EMA windows: an average with decay d applied every e updates weighs the last ~e / (1 - d) updates: 0.995 / 10 (the official setting) ~2,000, 0.999 / 1 ~1,000, 0.995 / 1 ~200; raw is the trained weights themselves. All start averaging at update 1,000 (the cpu tier's ema_start)."
  - "Decision (suites/tiers.yaml): the cpu tier plans with the ~200-update window (decay 0.995 every update). It is never worse than the official ~2,000-update window at any checkpoint above, clearly better for Diffuser at 8k and for HD at 2k, where the long window still averages in weights from before the model planned well; raw weights are noisier than either (paired claims above). The paper tier keeps the official 0.995 every 10 updates."
  - "Selection: the window was chosen on the same U-Maze episodes (env seeds) that table1_maze2d reports, not on separate validation seeds, so the chosen window is an in-sample pick and its edge in Table 1 is not an out-of-sample result."
