# `make sweep`'s default: an Optuna study over K and kernel size for HD on U-Maze at the smoke
# tier, so a first sweep finishes in about a minute and shows every part (trials, pruning,
# MLflow runs, the study store, the sweep report). Its scores mean nothing (200 updates, T 8);
# the maze sweep the paper's knobs deserve is table7_k_maze's (`make sweep SUITE=table7_k_maze`).
name: sweep_smoke
description: "Optuna over HD's K and kernel size on U-Maze at the smoke tier (pipeline check: scores are not meaningful)"
tier: smoke
envs: [maze2d-umaze]
seeds: [0]
baselines:
  - {label: HD, planner: hd}
sweep:
  baseline: HD
  env: maze2d-umaze
  space: {K: [8, 15], kernel_size: [3, 5]}
  trials: 4
  prune_startup_trials: 2
notes:
  - "Caveat: smoke tier (200 updates, T 8, 10 validation episodes per trial): the study shows the sweep machinery, not which K is best."
