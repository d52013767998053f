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
  # Not on Maze2D Large, where the paper's K 21 scores above its K 15 (158.9 vs 155.8).
  - better: HD-K15
    worse: HD-K21
    rows: [maze2d-umaze, maze2d-medium, multi2d-umaze, multi2d-medium, multi2d-large]
figures:
  - {kind: param, field: K, labels: [HD-K7, HD-K15, HD-K21]}
  - {kind: budget, claims: true}
sweep:
  baseline: HD-K15
  env: maze2d-umaze
  space: {K: [5, 8, 10, 15, 20, 24], kernel_size: [3, 5, 7]}
  trials: 8
notes:
  - "Horizons: a hierarchical horizon must be a multiple of K, so K 7 and K 21 take the multiple nearest K 15's horizons (120 / 255 / 390 on U-Maze / Medium / Large): K 7 uses 119 / 252 / 392 and K 21 uses 126 / 252 / 399 (the paper does not state its own). K1 is Diffuser at its Table 1 horizons (128 / 256 / 384)."
  - "Caveat: one training seed, 8k updates (the paper: 2M), 100 episodes per cell on env seeds 0-99 (all columns of a row share them, so the claims are paired). K1 and HD-K15 are Table 1's Diffuser and HD cells, copied from results/table1_maze2d (same cell keys: the label is not part of a key); Multi2D evaluates the Maze2D models."
  - "Finding (K's ordering): the paper's 'K 15 best on most rows' is not reproduced at 8k updates. K 7 is never behind K 15: HD-K15 > HD-K7 is not reproduced on Maze2D Large, Multi2D Medium and Multi2D Large and inconclusive on the other three rows; K 21 is within noise of K 15 except on Maze2D Large, where it trails by 23.4 [+3.2, +44.1] (the episodes' paired difference; no claim there, since the paper's own K 21 leads K 15 on Large, 158.9 vs 155.8). Every HD variant is still climbing on Medium and Large at 8k, and on Maze2D Large K 7 leads at every checkpoint (budget curves), so this ordering may be learning speed (a high level with more, closer subgoals learns sooner) rather than K's value at convergence. Not tested here: suite table7_budget32k continues the Large models to 32k (HD-K15 there is table1_budget32k's HD, which climbs from 96.9 at 8k to 135.4 at 32k)."
  - "Finding (HD vs Diffuser): HD with K 15 beats K1 (Diffuser) on every row with paired intervals above 0; on Medium and Large the margin is mostly Diffuser not having learned those mazes by 8k (its budget curve is flat from 1k to 8k there; table1_budget32k shows it climbing by 32k)."
  - "Sweep: the `sweep:` study (HD on U-Maze over K x kernel size, on validation episodes, see Sweep) is still running: 7 of the space's 18 choices are scored or pruned. Each new trial takes ~35-60 min of one core on a machine like the first one here, ~90 min on the 2026-12-17 one (AVX2, no native bf16; HD trains in fp32 either way), run as two local workers, `hdbench sweep table7_k_maze --threads 1 --worker 0` beside `--worker 1`; the command resumes the study, from results/table7_k_maze-sweep/trials.csv when its optuna.db is gone (a fresh clone), and retries a killed trial with its choices, from its checkpoints where they were kept. So far K 8 and K 10 (kernels 7 and 5) lead at ~130.6 on the validation episodes, then K 5 / kernel 7 (129.2), K 15 / kernel 7 (127.0) and K 20 / kernel 7 (124.4); K 5 with kernel 5 was pruned at 4k. Trials 18 and 20 were stopped minutes after they began, for the session's end (listed as running). Unexplained: K 15 / kernel 7's killed run (#11) and its retry (#13, the same cell trained again from 0 on another machine) scored 123.5 and 87.1 at 1k updates, 132.1 and 131.0 at 2k, while K 5 / kernel 7's two runs (#12, #14) agree to every digit at 1k (135.8); not investigated."
