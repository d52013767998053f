# Table 7 (appendix C): HD's jump K on Maze2D / Multi2D; K1 is Diffuser.
# The paper does not state the horizons it used for K = 7 and 21. A hierarchical horizon must be
# a multiple of K, so we take the multiple nearest the K = 15 horizons (120 / 255 / 390).
name: table7_k_maze
description: "Ablation on K for Maze2D / Multi2D (paper appendix C, Table 7)"
tier: cpu
envs: [maze2d-umaze, maze2d-medium, maze2d-large, multi2d-umaze, multi2d-medium, multi2d-large]
seeds: [0]
baselines:
  - {label: K1 (Diffuser), planner: diffuser}
  - {label: HD-K7, planner: hd, overrides: {K: 7, horizon: {umaze: 119, medium: 252, large: 392}}}
  - {label: HD-K15, planner: hd, overrides: {K: 15}}
  - {label: HD-K21, planner: hd, overrides: {K: 21, horizon: {umaze: 126, medium: 252, large: 399}}}
paper_source: "Table 7 (mean ± s.e. over 100 seeds)"
paper:
  maze2d-umaze: {K1 (Diffuser): "113.9 ± 3.1", HD-K7: "127.0 ± 1.5", HD-K15: "128.4 ± 3.6", HD-K21: "124.0 ± 2.1"}
  maze2d-medium: {K1 (Diffuser): "121.5 ± 2.7", HD-K7: "132.5 ± 1.3", HD-K15: "135.6 ± 3.0", HD-K21: "130.3 ± 2.4"}
  maze2d-large: {K1 (Diffuser): "123.0 ± 6.4", HD-K7: "153.2 ± 3.0", HD-K15: "155.8 ± 2.5", HD-K21: "158.9 ± 2.0"}
  multi2d-umaze: {K1 (Diffuser): "128.9 ± 1.8", HD-K7: "135.4 ± 1.1", HD-K15: "144.1 ± 1.2", HD-K21: "133.7 ± 1.3"}
  multi2d-medium: {K1 (Diffuser): "127.2 ± 3.4", HD-K7: "135.3 ± 1.6", HD-K15: "140.2 ± 1.6", HD-K21: "134.5 ± 1.4"}
  multi2d-large: {K1 (Diffuser): "132.1 ± 5.8", HD-K7: "160.2 ± 1.9", HD-K15: "165.5 ± 0.6", HD-K21: "159.3 ± 3.0"}
claims:
  - {better: HD-K15, worse: K1 (Diffuser)}
  - {better: HD-K15, worse: HD-K7}
  - {better: HD-K15, worse: HD-K21}
figures:
  - {kind: param, field: K, labels: [HD-K7, HD-K15, HD-K21]}
  - {kind: budget}
sweep:
  baseline: HD-K15
  env: maze2d-umaze
  space: {K: [5, 8, 10, 15, 20, 24], kernel_size: [3, 5, 7]}
  trials: 8
