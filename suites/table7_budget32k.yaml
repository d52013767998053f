# Table 7's Large row to 32k updates. At 8k every HD variant is still climbing on Maze2D Large
# and K 7 leads at every checkpoint (table7_k_maze's budget curves), the reverse of the paper's
# K 15 > K 7. Is K's ordering at 8k a learning-speed effect? These cells continue table7_k_maze's
# 8k models (component keys leave the budget out) and are evaluated at 8k / 16k / 32k on the same
# episodes; HD-K15 is table1_budget32k's HD cell (same key: copied, not recomputed).
name: table7_budget32k
description: "HD's jump K on Maze2D Large at 8k / 16k / 32k updates (paper Table 7's Large row, longer cpu budgets)"
tier: cpu
envs: [maze2d-large]
seeds: [0]
eval_checkpoints: [0.25, 0.5, 1.0]
baselines:
  - {label: HD-K7, planner: hd, overrides: {K: 7, horizon: 392, train_steps: 32000}}
  - {label: HD-K15, planner: hd, overrides: {K: 15, train_steps: 32000}}
  - {label: HD-K21, planner: hd, overrides: {K: 21, horizon: 399, train_steps: 32000}}
paper_source: "Table 7 (mean ± s.e. over 100 seeds)"
paper:
  maze2d-large: {HD-K7: "153.2 ± 3.0", HD-K15: "155.8 ± 2.5", HD-K21: "158.9 ± 2.0"}
claims:
  - {better: HD-K15, worse: HD-K7}
  - {better: HD-K21, worse: HD-K15}
figures:
  - {kind: budget, claims: true}
  - {kind: param, field: K, labels: [HD-K7, HD-K15, HD-K21]}
