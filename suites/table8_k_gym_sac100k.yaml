# Table 8 (appendix C): HD-DA's jump K on the Gym datasets; K 1 is Diffuser. H 32 holds 8 jumps
# of K 4 and 4 of K 8; HD-DA's low level spans K + 1 steps. The K1 and K4 cells are
# table2_gym_sac100k's (same keys): `hdbench run table8_k_gym_sac100k --reuse-only` copies them.
name: table8_k_gym_sac100k
description: "Old SAC-100k data: Ablation on K for Gym-MuJoCo (paper appendix C, Table 8)"
tier: cpu
envs: [hopper-medium, walker2d-medium, halfcheetah-medium,
       hopper-medium-replay, walker2d-medium-replay, halfcheetah-medium-replay,
       hopper-medium-expert, walker2d-medium-expert, halfcheetah-medium-expert]
seeds: [0]
# Evaluated at half and at the full budget (the models keep a snapshot every 1,000 updates, so
# the half costs evaluations only): whether a lead at 8k updates is one of learning speed shows
# in how it moves between the two. Every Gym suite that copies table2_gym_sac100k's cells says the same.
eval_checkpoints: [0.5, 1.0]
baselines:
  - {label: Diffuser, planner: diffuser, overrides: {guide_scale: {hopper-medium: 0.01, walker2d-medium: 0.001, halfcheetah-medium: 0.1, hopper-medium-replay: 0.1, walker2d-medium-replay: 0.1}}}
  - {label: HD-DA, planner: hd_da, overrides: {guide_scale: {hopper-medium: 0.1, walker2d-medium: 0.0001, halfcheetah-medium: 0.1, hopper-medium-replay: 0.1, walker2d-medium-replay: 0.001}}}
  - {label: HD-DA-K8, planner: hd_da, overrides: {K: 8, guide_scale: {hopper-medium: 0.1, walker2d-medium: 0.0001, halfcheetah-medium: 0.1, hopper-medium-replay: 0.1, walker2d-medium-replay: 0.001}}}
rows:
  - {id: halfcheetah-medium-expert, label: Med-Expert HalfCheetah, envs: [halfcheetah-medium-expert]}
  - {id: hopper-medium-expert, label: Med-Expert Hopper, envs: [hopper-medium-expert]}
  - {id: walker2d-medium-expert, label: Med-Expert Walker2d, envs: [walker2d-medium-expert]}
  - {id: halfcheetah-medium, label: Medium HalfCheetah, envs: [halfcheetah-medium]}
  - {id: hopper-medium, label: Medium Hopper, envs: [hopper-medium]}
  - {id: walker2d-medium, label: Medium Walker2d, envs: [walker2d-medium]}
  - {id: halfcheetah-medium-replay, label: Med-Replay HalfCheetah, envs: [halfcheetah-medium-replay]}
  - {id: hopper-medium-replay, label: Med-Replay Hopper, envs: [hopper-medium-replay]}
  - {id: walker2d-medium-replay, label: Med-Replay Walker2d, envs: [walker2d-medium-replay]}
  - id: gym-avg
    label: Average
    envs: [halfcheetah-medium-expert, hopper-medium-expert, walker2d-medium-expert,
           halfcheetah-medium, hopper-medium, walker2d-medium,
           halfcheetah-medium-replay, hopper-medium-replay, walker2d-medium-replay]
  - id: gym-avg-5
    label: "Average (5 run: Medium, Med-Replay Hopper / Walker2d)"
    envs: [halfcheetah-medium, hopper-medium, walker2d-medium, hopper-medium-replay, walker2d-medium-replay]
    paper_mean_of_envs: true
paper_source: "Table 8 (mean ± s.e. over 5 seeds; K1 is Diffuser, K4 HD-DA's default)"
paper:
  halfcheetah-medium-expert: {Diffuser: "88.9 ± 0.3", HD-DA: "92.5 ± 0.3", HD-DA-K8: "91.5 ± 0.3"}
  hopper-medium-expert: {Diffuser: "103.3 ± 1.3", HD-DA: "115.3 ± 1.1", HD-DA-K8: "113.0 ± 0.5"}
  walker2d-medium-expert: {Diffuser: "106.9 ± 0.2", HD-DA: "107.1 ± 0.1", HD-DA-K8: "107.6 ± 0.3"}
  halfcheetah-medium: {Diffuser: "42.8 ± 0.3", HD-DA: "46.7 ± 0.2", HD-DA-K8: "45.9 ± 0.7"}
  hopper-medium: {Diffuser: "74.3 ± 1.4", HD-DA: "99.3 ± 0.3", HD-DA-K8: "86.7 ± 7.4"}
  walker2d-medium: {Diffuser: "79.6 ± 0.6", HD-DA: "84.0 ± 0.6", HD-DA-K8: "84.2 ± 0.5"}
  halfcheetah-medium-replay: {Diffuser: "37.7 ± 0.5", HD-DA: "38.1 ± 0.7", HD-DA-K8: "39.5 ± 0.4"}
  hopper-medium-replay: {Diffuser: "93.6 ± 0.4", HD-DA: "94.7 ± 0.7", HD-DA-K8: "91.3 ± 1.3"}
  walker2d-medium-replay: {Diffuser: "70.6 ± 1.6", HD-DA: "84.1 ± 2.2", HD-DA-K8: "76.4 ± 2.7"}
  gym-avg: {Diffuser: 77.5, HD-DA: 84.6, HD-DA-K8: 81.8}
# Each claim on the rows where the paper's own difference has its sign (HD-DA-K8 trails Diffuser
# on hopper-medium-replay; HD-DA trails HD-DA-K8 on walker2d's medium and medium-expert and on
# halfcheetah-medium-replay).
claims:
  - {better: HD-DA, worse: Diffuser}
  - better: HD-DA-K8
    worse: Diffuser
    rows: [halfcheetah-medium-expert, hopper-medium-expert, walker2d-medium-expert,
           halfcheetah-medium, hopper-medium, walker2d-medium,
           halfcheetah-medium-replay, walker2d-medium-replay, gym-avg, gym-avg-5]
  - better: HD-DA
    worse: HD-DA-K8
    rows: [halfcheetah-medium-expert, hopper-medium-expert, halfcheetah-medium, hopper-medium,
           hopper-medium-replay, walker2d-medium-replay, gym-avg, gym-avg-5]
# A claim's interval needs 20 episodes per dataset and side (the report states the rule): the
# committed cells' 10 give no verdict.
min_episodes: 20
# The field's aggregates across datasets (rliable, issue 44): each planner's IQM and the
# probability of improvement of each claim's pair, over the five datasets run and the nine
# (over every dataset, where the claims skip rows the paper reverses: an aggregate's own).
aggregates:
  rows: [gym-avg-5, gym-avg]
  pairs: [[HD-DA, Diffuser], [HD-DA-K8, Diffuser], [HD-DA, HD-DA-K8]]
  runs: seed
  reps: 2000
  seed: 0
figures:
  - {kind: param, field: K, labels: [HD-DA, HD-DA-K8]}
  - {kind: budget, claims: true}
notes:
  - "Old data (hand-written, 2026-12-24): until 2026-12-24 this suite was table8_k_gym; it holds the cells on the old SAC-100k data (one 100k-step SAC run per robot; datasets `hdbench/<robot>-<level>-cpu-s0-v0`, results/datasets/locomotion-cpu-s0.csv rows with learner sac), kept as a record of that data. table8_k_gym now runs the same baselines on the CrossQ data made at D4RL's levels. Every suite name in these notes is given as it is now (the `_sac100k` ones were run under the old names), so their commands run as written."
  - "Rows: `Average (5 run: ...)` is the mean over the five datasets on which table2_gym_sac100k's four planners have all run (the issue orders medium and medium-replay first; halfcheetah-medium-replay and the three medium-expert datasets are not run at this budget). The paper prints no such row: its paper values there are the mean of the paper's own values on the same five datasets, computed by the report (`paper_mean_of_envs`). A claim on it is a paired bootstrap of the mean of the five datasets' differences, each dataset's episodes resampled alone. The nine-dataset Average stays missing until all nine have run."
  - "Caveat: the committed cells are on the old SAC-100k data (one 100k-step SAC run per robot at the cpu tier), whose datasets score 0.07-0.50 of D4RL's own data on D4RL's scale (results/datasets/locomotion-cpu-s0.csv against D4RL's approximate data scores; hopper-medium 9.4 against ~44), so every planner sits at its data's level and the claims test the pipeline, not the paper. With 10 evaluation episodes per cell, under the 20 a verdict needs (the rule under Claims), no claim here gets a verdict: the findings in the notes below read the intervals before that rule, so their orderings are ones the Claims no longer decide. One training seed, 8k updates (the paper: 1M); env seeds shared by every column (the claims are paired). Each claim is tested on the rows where the paper's own difference has its sign only (`rows:`): not HD-DA-K8 > Diffuser on hopper-medium-replay (paper -2.3), nor HD-DA > HD-DA-K8 on walker2d-medium (-0.2), walker2d-medium-expert (-0.5) and halfcheetah-medium-replay (-1.4)."
  - "Finding (hopper-medium-replay, K): HD-DA-K8 scores 10.5 at 8k updates (10.0 at 4k), between HD-DA's K 4 (9.9) and Diffuser (11.5). HD-DA > HD-DA-K8 is not reproduced (-0.5 [-1.1, -0.1]; paper +3.4); HD-DA-K8 trails Diffuser (-1.1 [-1.7, -0.3], from the episodes; not a claim on this row), as in the paper on this dataset (-2.3). Every episode falls at 120-140 steps, so the three differ by about one point of D4RL's scale."
  - "Finding (hopper-medium, K): HD-DA-K8 scores 9.6 at 8k updates (9.8 at 4k), beside HD-DA's K 4 (9.5) and above Diffuser (8.9). HD-DA-K8 > Diffuser is reproduced (+0.7 [+0.3, +1.1]; paper +12.4); HD-DA > HD-DA-K8 is not (-0.2 [-0.3, -0.1]; paper +12.6). Every episode falls at 126-134 steps, so the three differ by under one point of D4RL's scale, as on hopper-medium-replay."
  - "Run 2026-12-18 (AMD EPYC with AVX2, one thread per process, two to four processes on two cores): hopper-medium-replay's HD-DA-K8 (`hdbench run table8_k_gym_sac100k --envs hopper-medium-replay --only HD-DA-K8 --threads 1`): its high level 44.2 s per 100 updates (J 19.3), its low level (9-step segments) 6.6 (J 4.1), 5,022 s of training in all; evaluation 553 s for 10 episodes at 4k and at 8k updates. The other cells are table2_gym_sac100k's, copied (`--reuse-only`). hopper-medium's HD-DA-K8 (the same command with `--envs hopper-medium`, on a new machine from update 0): its high level 30.2 s per 100 updates (J 10.6), its low level 4.4 (J 2.5), 3,315 s of training in all; evaluation 356 s."
