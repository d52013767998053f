# The demo (`make demo`): HD vs Diffuser on Maze2D U-Maze in a few minutes on a 2-core CPU, end
# to end (data, training, evaluation, report, MLflow). Its recipe is the cpu tier's with the
# demo's cuts, all stated here: a 200k-step dataset (the tier's is 1M), dim 32 with dim_mults
# [1, 2, 4] for every network (the tier's Diffuser and HD high level use [1, 4, 8]), plans drawn
# by deterministic DDIM over 16 of the 64 diffusion steps (HD's low level 8 of its 32), one
# evaluation checkpoint, and the EMA from update 200. The planners get equal training time,
# not equal updates: one Diffuser update (H 128) costs about as much as two of HD's (its two
# levels see 8 and 16 steps; measured 2026-12-23 on a 2-core AMD EPYC, one thread, nothing else
# running: 193 ms against 47 + 57 ms, `bench/unet.py --demo --threads 1`), so Diffuser trains
# 500 updates and HD 1,000, each in about 100 s of one core, side by side. Its models are its
# own (other data and networks than any committed suite's).
name: demo
description: "HD vs Diffuser on Maze2D U-Maze at equal training time (demo recipe, one seed)"
tier: cpu
envs: [maze2d-umaze]
seeds: [0]
eval_checkpoints: [1.0]
dataset_steps: 200000
save_plans: 8
baselines:
  - label: Diffuser
    planner: diffuser
    overrides: {train_steps: 500, bf16: false, dim: 32, dim_mults: [1, 2, 4], ema_start: 200, sample_steps: 16}
  - label: HD
    planner: hd
    overrides: {train_steps: 1000, dim: 32, dim_mults: [1, 2, 4], ema_start: 200, sample_steps: 16, low_sample_steps: 8}
references: [straight]
paper_source: "Table 1 (after 2M updates each)"
paper:
  maze2d-umaze: {Diffuser: "113.9 ± 3.1", HD: "128.4 ± 3.6"}
claims:
  - {better: HD, worse: Diffuser}
floors:
  - {rows: [maze2d-umaze], labels: [HD], above: Straight-to-goal}
figures:
  - {kind: plans}
notes:
  - "Caveat: a demo, not a reproduction. Equal training time (about 100 s of one core each on a 2-core AMD EPYC), not Table 1's equal updates: Diffuser 500 updates, HD 1,000 (0.025% and 0.05% of the paper's 2M), smaller networks and data than the cpu tier, DDIM sampling, one training seed. It shows how much sooner HD plans well per second of training, not where either planner ends up; the paper's values beside it are after 2M updates. Equal updates: reports/table1_maze2d (8k updates each, all three mazes)."
