# Issue 18's latency levers, validated by score: the same trained models as table1_maze2d (8k
# updates, training seed 0; `sample_steps` is a sampling option, not part of a model's key), each
# planner sampled with DDPM over all its T (as trained) or with deterministic DDIM over a few of
# those timesteps. bench/wallclock.py times one plan of each recipe; reports/table6_wallclock puts
# those seconds beside the scores below. Diffuser gets the same DDIM settings as HD, so a speed-up
# that comes from the sampler alone shows as such.
name: table6_latency
description: "Plan latency levers at the cpu tier: DDPM vs few-step DDIM for Diffuser and HD, scored on Table 1's episodes (Maze2D, 8k updates)"
tier: cpu
envs: [maze2d-umaze, maze2d-medium, maze2d-large]
seeds: [0]
eval_checkpoints: [1.0]
baselines:
  - {label: Diffuser, planner: diffuser}
  - {label: Diffuser DDIM 16, planner: diffuser, overrides: {sample_steps: 16}}
  - {label: Diffuser DDIM 8, planner: diffuser, overrides: {sample_steps: 8}}
  - {label: HD, planner: hd}
  - {label: HD DDIM 16, planner: hd, overrides: {sample_steps: 16}}
  - {label: HD DDIM 8, planner: hd, overrides: {sample_steps: 8}}
  # Fewer low-level steps only: the high level keeps DDIM 16, the low level takes 4.
  - {label: HD DDIM 16 low 4, planner: hd, overrides: {sample_steps: 16, low_sample_steps: 4}}
  # A smaller high-level network (the low level's U-Net widths, 1-2-4 instead of 1-4-8): a new
  # high-level model (8k updates), the same low level. Cheaper to train and to sample.
  - {label: HD small-high, planner: hd, overrides: {dim_mults: [1, 2, 4]}}
  - {label: HD small-high DDIM 16, planner: hd, overrides: {dim_mults: [1, 2, 4], sample_steps: 16}}
  - label: HD small-high DDIM 16 low 4
    planner: hd
    overrides: {dim_mults: [1, 2, 4], sample_steps: 16, low_sample_steps: 4}
references: [straight]
rows:
  - {id: maze2d-umaze, label: Maze2D U-Maze, envs: [maze2d-umaze]}
  - {id: maze2d-medium, label: Maze2D Medium, envs: [maze2d-medium]}
  - {id: maze2d-large, label: Maze2D Large, envs: [maze2d-large]}
# Not the paper's claims: does a few-step sampler keep each planner's score (paired, same models,
# same episodes), and does the fast HD recipe match or beat Diffuser as trained?
claims:
  - {better: HD DDIM 16, worse: Diffuser}
  - {better: HD DDIM 8, worse: Diffuser}
  - {better: HD DDIM 16, worse: HD}
  - {better: HD DDIM 8, worse: HD}
  - {better: HD DDIM 16 low 4, worse: HD DDIM 16}
  - {better: HD small-high, worse: HD}
  - {better: HD small-high DDIM 16 low 4, worse: Diffuser}
  - {better: Diffuser DDIM 16, worse: Diffuser}
  - {better: HD DDIM 16, worse: Diffuser DDIM 16}
notes:
  - "Caveat: one training seed at the cpu tier's 8k updates, where Diffuser has not yet learned Medium and Large (table1_maze2d, table1_budget32k); DDPM's T is 64 for Diffuser and HD's high level and 32 for HD's low level, so DDIM 16 runs a quarter (a half) of those network calls."
  - "DDIM here is deterministic (eta 0): the only randomness of a plan is its initial noise, drawn from the evaluation's re-seeded generator as for DDPM, so the columns stay paired episode by episode."
  - "Finding (score): few-step DDIM keeps each planner's score within its paired interval on every maze (HD DDIM 16 vs HD: -1.0 / -7.0 / -10.2 on U-Maze / Medium / Large, all intervals containing 0; Diffuser likewise), and cutting HD's low level from 16 to 4 DDIM steps changes nothing measurable (+0.1 / +0.1 / -2.6, paired intervals within a few points). The 1-2-4 high level matches HD on U-Maze, is lower on Medium (-6.5, inconclusive) and clearly lower on Large (-25.2 [-41.3, -8.7]) at 8k updates: there it buys speed with score."
  - "Finding (speed, reports/table6_wallclock): at the same sampler HD plans at 0.8-1.4x Diffuser's speed on Large here (one plan's network calls cost a near-fixed ~5 ms each on this CPU, whatever the sequence length); the cuts that pay are in the sampler (HD with DDIM 16 and a 4-step low level: ~5x faster than Diffuser's DDPM plan) and, with the 1-2-4 high level, 2.4x against Diffuser with the same sampler."
