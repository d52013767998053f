# Issue 18's fast recipes given table1_budget32k's longer budgets: does the cheap high level
# (1-2-4 U-Net widths) catch up with HD's given 32k updates, and do the few-step samplers keep
# their scores on the longer-trained models? The Diffuser and HD cells are table1_budget32k's
# (same keys, copied); the others train a 1-2-4 high level to 32k (the same low level as HD) or
# only re-sample HD's and Diffuser's models. Every column is evaluated on the same episodes.
name: table6_latency32k
description: "Plan latency levers at 8k / 16k / 32k updates: the fast HD recipes against Diffuser and HD as trained (Maze2D)"
tier: cpu
envs: [maze2d-umaze, maze2d-medium, maze2d-large]
seeds: [0]
eval_checkpoints: [0.25, 0.5, 1.0]
baselines:
  - {label: Diffuser, planner: diffuser, overrides: {train_steps: 32000}}
  - {label: Diffuser DDIM 16, planner: diffuser, overrides: {train_steps: 32000, sample_steps: 16}}
  - {label: HD, planner: hd, overrides: {train_steps: 32000}}
  - label: HD DDIM 16 low 4
    planner: hd
    overrides: {train_steps: 32000, sample_steps: 16, low_sample_steps: 4}
  - {label: HD small-high, planner: hd, overrides: {train_steps: 32000, dim_mults: [1, 2, 4]}}
  - label: HD small-high DDIM 16 low 4
    planner: hd
    overrides: {train_steps: 32000, dim_mults: [1, 2, 4], sample_steps: 16, low_sample_steps: 4}
references: [straight]
rows:
  - {id: maze2d-umaze, label: Maze2D U-Maze, envs: [maze2d-umaze]}
  - {id: maze2d-medium, label: Maze2D Medium, envs: [maze2d-medium]}
  - {id: maze2d-large, label: Maze2D Large, envs: [maze2d-large]}
# Not the paper's claims: is each fast HD recipe at least as good as Diffuser as trained (DDPM),
# and what does each lever cost HD (paired, same episodes)?
claims:
  - {better: HD DDIM 16 low 4, worse: Diffuser}
  - {better: HD small-high DDIM 16 low 4, worse: Diffuser}
  - {better: HD DDIM 16 low 4, worse: HD}
  - {better: HD small-high, worse: HD}
  - {better: HD small-high DDIM 16 low 4, worse: HD small-high}
  - {better: Diffuser DDIM 16, worse: Diffuser}
figures:
  - {kind: budget}
notes:
  - "Caveat: one training seed; 32k updates is 1.6% of the paper's 2M. Seconds per plan and per 100 updates for each recipe are in reports/table6_wallclock (bench/wallclock.py)."
  - "Run: `hdbench run table6_latency32k --seeds 0 --threads 1` (the Diffuser and HD cells are copied from table1_budget32k once it has them)."
