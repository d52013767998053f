# Table 2 (Gym rows): Diffuser vs HD-DA on the nine Gym-MuJoCo datasets, with SD-DA and HD (Table
# 3's Gym row, suite table3_gym, copies these cells). Data: hdbench's D4RL-style datasets made
# here by CrossQ at D4RL's levels (hdbench/families/locomotion), or D4RL's own with
# `--real-data` once downloaded. The cells on the older SAC-100k data are table2_gym_sac100k's.
name: table2_gym
description: "Offline RL on Gym-MuJoCo: Diffuser vs HD-DA (paper Table 2, Gym rows)"
tier: cpu
# The data: CrossQ's, at D4RL's levels (results/datasets/locomotion-cpu-s0.csv).
dataset_learner: crossq
envs: [hopper-medium, walker2d-medium, halfcheetah-medium,
       hopper-medium-replay, walker2d-medium-replay, halfcheetah-medium-replay,
       hopper-medium-expert, walker2d-medium-expert, halfcheetah-medium-expert]
seeds: [0]
episodes: 20
# Evaluated at the full budget only: 20 episodes of up to 1,000 steps are most of the cost here
# (`hdbench estimate table2_gym --envs hopper-medium`, 2026-12-24: 10.0 of 12.0 core-hours with
# the half budget evaluated too, at full-length episodes). The _sac100k suites evaluate both.
# Every Gym suite that copies table2_gym's cells says the same.
eval_checkpoints: [1.0]
baselines:
  - {label: Diffuser, planner: diffuser, overrides: {guide_scale: {hopper-medium: 0.0001, walker2d-medium: 0.0001, hopper-medium-replay: 0.01, walker2d-medium-replay: 0.001}}}
  - {label: SD-DA, planner: sd_da, overrides: {guide_scale: {walker2d-medium: 0.0001, walker2d-medium-replay: 0.001}}}
  - {label: HD, planner: hd, overrides: {guide_scale: {walker2d-medium: 0.01, walker2d-medium-replay: 0.001}}}
  - {label: HD-DA, planner: hd_da, overrides: {guide_scale: {hopper-medium: 0.1, walker2d-medium: 0.0001, hopper-medium-replay: 0.0001, walker2d-medium-replay: 0.001}}}
  # The paper's BC column, as a reference row: an MLP trained by regression on the data's
  # actions (hdbench/planners/bc.py), at a budget of its own (~7 s per 1,000 updates here).
  - {label: BC, planner: bc, overrides: {train_steps: 50000, batch_size: 256, lr: 0.0003, checkpoint_every: 5000}}
references: [random]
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
    label: "Average (5: Medium, Med-Replay Hopper / Walker2d)"
    envs: [halfcheetah-medium, hopper-medium, walker2d-medium, hopper-medium-replay, walker2d-medium-replay]
    paper_mean_of_envs: true
paper_source: "Table 2 (Gym tasks; averaged over 5 planning seeds, 1M updates; BC is D4RL's, no s.e.)"
paper:
  halfcheetah-medium-expert: {Diffuser: "88.9 ± 0.3", HD-DA: "92.5 ± 0.3", BC: 55.2}
  hopper-medium-expert: {Diffuser: "103.3 ± 1.3", HD-DA: "115.3 ± 1.1", BC: 52.5}
  walker2d-medium-expert: {Diffuser: "106.9 ± 0.2", HD-DA: "107.1 ± 0.1", BC: 107.5}
  halfcheetah-medium: {Diffuser: "42.8 ± 0.3", HD-DA: "46.7 ± 0.2", BC: 42.6}
  hopper-medium: {Diffuser: "74.3 ± 1.4", HD-DA: "99.3 ± 0.3", BC: 52.9}
  walker2d-medium: {Diffuser: "79.6 ± 0.6", HD-DA: "84.0 ± 0.6", BC: 75.3}
  halfcheetah-medium-replay: {Diffuser: "37.7 ± 0.5", HD-DA: "38.1 ± 0.7", BC: 36.6}
  hopper-medium-replay: {Diffuser: "93.6 ± 0.4", HD-DA: "94.7 ± 0.7", BC: 18.1}
  walker2d-medium-replay: {Diffuser: "70.6 ± 1.6", HD-DA: "84.1 ± 2.2", BC: 26.0}
  gym-avg: {Diffuser: 77.5, HD-DA: 84.6, BC: 51.9}
claims:
  - {better: HD-DA, worse: Diffuser}
# A claim's interval needs 20 episodes per dataset and side (the report states the rule),
# which is what each cell evaluates.
min_episodes: 20
# The field's aggregates across datasets (rliable, issue 44): the IQM of each planner and the
# probability of improvement of HD-DA over Diffuser and of HD over SD-DA, over the five datasets
# all planners have run and over the nine, one run per training seed and dataset.
aggregates:
  rows: [gym-avg-5, gym-avg]
  pairs: [[HD-DA, Diffuser], [HD, SD-DA]]
  runs: seed
  reps: 2000
  seed: 0
notes:
  - "Rows: `Average (5: ...)` is the mean over the five datasets the issue orders first (hopper's and walker2d's medium and medium-replay, halfcheetah-medium). The paper prints no such row: its paper values there are the mean of the paper's own values on the same five datasets, computed by the report (`paper_mean_of_envs`). A claim on it is a paired bootstrap of the mean of the five datasets' differences, each dataset's episodes resampled alone. The nine-dataset Average stays missing until all nine have run."
  - "Caveat: the data are hdbench's CrossQ datasets (`hdbench/<robot>-<level>-cpu-crossq-s0-v0`: one sb3-contrib CrossQ run of 300k env steps per robot, seed 0), made at D4RL's levels on D4RL's scale; results/datasets/locomotion-cpu-s0.csv has each level's data score beside D4RL's own and how its medium snapshot was picked (hopper: expert 104.1 against D4RL's ~108, medium 35.2 against ~44, medium-replay 14.1 against ~15, medium-expert 52.8 against ~65; halfcheetah's expert is short of D4RL's, 59.7 against ~88, as its run ended at 60.0 (the same run continued to 440k steps ends at 64.6, still short: docs/data.md), so its medium-expert is 49.7 against ~64, while its medium is 39.7 against ~41). They are not D4RL's data: one learner run and seed, gymnasium's v5 envs, 100k transitions per level (D4RL's 1M; medium-expert 2M). The planners train 8k updates (the paper 1M) and plan with 8 guided samples, executing 4 actions of each (the cpu tier), at the tier's guide scale except where gym_guide_select has chosen one on this data (so far all four planners' on both walker2d rows and Diffuser's and HD-DA's on both hopper rows: the Guide scales note; SD-DA and HD on the hopper rows and every halfcheetah cell are at the tier's), with one training seed so far. So the cells can show how the planners order on data at D4RL's levels at this budget; they cannot show whether the paper's absolute scores reproduce. A claim gets a verdict from 20 episodes per dataset and side (the rule under Claims), the episodes each cell evaluates."
  - "Guide scales: chosen per dataset and planner by gym_guide_select on validation episodes (5 per candidate, env seeds no reporting suite evaluates); `hdbench results apply-selection gym_guide_select` writes its choices into this suite's baselines (tests/test_committed.py keeps them equal). So far (hand-written, 2026-12-24/25) it has chosen, at 0.1 / 0.01 / 0.001 / 0.0001 (s.e. of the five-episode means 1-12; a choice by less than that is noise's): hopper-medium: Diffuser 0.0001 (32.6 / 43.6 / 46.5 / 48.0), HD-DA the tier's 0.1 (a near-tie, 30.6-34.9); hopper-medium-replay: Diffuser 0.01 (the tier's 0.1 far below the other three), HD-DA 0.0001 (11.1 / 19.1 / 14.5 / 19.5); walker2d-medium: Diffuser 0.0001 (4.7 / 5.3 / 5.6 / 5.7: a near-tie, the scale does not explain its low score), SD-DA 0.0001 (9.0 / 8.9 / 13.2 / 15.5), HD 0.01 (17.6 / 26.7 / 17.0 / 19.9), HD-DA 0.0001 (16.3 / 17.0 / 17.7 / 23.3, s.e. 4-12); walker2d-medium-replay: Diffuser 0.001 (3.4 / 7.2 / 14.5 / 10.0), SD-DA 0.001 (4.7 / 8.7 / 11.7 / 10.6), HD 0.001 (2.1 / 12.4 / 23.3 / 8.9), HD-DA 0.001 (4.6 / 15.6 / 21.4 / 20.5). Those cells are evaluated at the chosen scales. The tier's 0.1 was the lowest candidate in 9 of these 12 choices (and within noise of the lowest in two of the other three). Not tuned yet: SD-DA and HD on the hopper rows and every planner on halfcheetah (the tier's 0.1; halfcheetah's 0.001) until their candidates have run (gym_guide_select's notes list what ran). gym_guide_effect compares the two scales on Table 2's own episodes. The old data's choices (gym_guide_select_sac100k) are not carried over: they were near-ties on data a fifth of D4RL's level."
  - "Old data: the cells of this suite on the SAC-100k data (datasets a fifth of D4RL's level or less) are in table2_gym_sac100k (suite, results and report), labelled as such; none of them is pooled with this suite's cells, whose keys name the CrossQ data."
  - "Run so far (hand-written, 2026-12-24): one dataset at a time, each with `hdbench run table2_gym --envs <dataset> --threads 1` on one core of the 2-core AMD EPYC (AVX2; fp32 by the precision policy), beside a second one-thread job; the Cells section lists what has finished and each cell's training and evaluation seconds. hopper-medium, beside halfcheetah's CrossQ run: Diffuser 31 min training, 19 min for its 20 episodes (they fall at 153-475 steps); SD-DA 27 min training, 28 min evaluating (257-1,000 steps); HD 46 min training, 18 min evaluating (260-473 steps). HD-DA: its high level is SD-DA's model and its low level HD's (the same training keys, so 1 s of its own training), 18 min evaluating (249-568 steps). BC: 58 s training (50k updates), 2 s evaluating (281-363 steps). hopper-medium is the first dataset with all five cells. Its Diffuser re-evaluated at gym_guide_select's choice 0.0001 (2026-12-24/25, on a new machine: the model trained again from the same config and data, 14 min the model and 4 its J, beside the candidates' evaluations): 14 min evaluating (every episode falls, at 289-853 steps): 46.5 against 30.4 at 0.1, which is now gym_guide_effect's cell. halfcheetah-medium's Diffuser, beside hopper-medium's HD and the fresh-clone tests: 24 min training, 40 min evaluating (every episode runs the full 1,000 steps). Its SD-DA, over two sessions (killed by a restart after training its diffusion model, resumed from that checkpoint): 23 min training the model and 7 min its J (the report's rates), 42 min evaluating (full-length episodes). Its HD: 35 min training (its two models 22 and 4 min, their Js 7 and 1), 33 min evaluating (full length). Its HD-DA (SD-DA's high level, HD's low level), over two sessions (stopped at env step ~700 to free the cores for checks, resumed from its saved evaluation progress): 50 min evaluating (full length). Its BC: 3 min training (50k updates), 3 s evaluating; Random. halfcheetah-medium is the third dataset with all five cells. hopper-medium-replay's Diffuser, beside a learner run: 28 min training (its J 8 min more), 5 min evaluating at the tier's guide scale 0.1 (every episode falls, at 12-174 steps; 5.9, now gym_guide_effect's cell); re-evaluated at gym_guide_select's choice 0.01 (the Guide scales note), beside two other jobs: 20 min (every episode falls, at 157-302 steps). Its SD-DA: 23 min training the model and 6 min its J, 27 min evaluating (every episode falls, at 261-936 steps). Its HD, over two sessions (stopped during its low-level model's training, resumed from the checkpoints): 45 min training (its two models 31 and 5 min, their Js 8 and 1, the report's rates), 23 min evaluating (every episode falls, at 220-812 steps), beside walker2d-medium-replay's cells and gym_guide_select's Diffuser cells. Its HD-DA (SD-DA's high level, HD's low level): 9 min evaluating at the tier's 0.1 (every episode falls, at 15-195 steps; 10.6, now gym_guide_effect's cell); re-evaluated at gym_guide_select's choice 0.0001, beside one other job: 8 min (every episode falls, at 16-400 steps). Its BC: 8 min training (50k updates, beside two other jobs), 1 s evaluating (61-257 steps); Random. hopper-medium-replay is the fourth dataset with all five cells. walker2d-medium-replay's Diffuser, over two sessions (stopped at its 3,000-update checkpoint, resumed from it), beside hopper-medium-replay's cells and gym_guide_select's: 37 min training (its J 16 min more, the report's rates), 21 min evaluating (every episode falls, at 78-287 steps). The rest of walker2d-medium-replay (2026-12-24, a new machine: its data remade by `hdbench data rebuild walker2d-medium-replay`, 45k CrossQ steps in 19 min, to the committed content hash), as two one-thread processes (`--only SD-DA HD-DA BC` beside `--only HD Random`): SD-DA 16 min training (the model 12, its J 4, the report's rates), 4 min evaluating (every episode falls, at 120-441 steps); HD 21 min training (its two models 13 and 3 min, their Js 4 and 1), 7 min evaluating (all fall, at 100-815 steps); HD-DA (SD-DA's high level, HD's low level) 5 min evaluating (all fall, at 115-495 steps); BC 2.5 min training, 1 s evaluating (135-862 steps); Random. walker2d-medium-replay is the fifth dataset with all five cells. Its SD-DA and HD were then re-evaluated at gym_guide_select's choices (0.001 each; the Guide scales note), on the same models and env seeds: SD-DA 16.7 against 6.0 at 0.1, HD 17.8 against 3.1 at 0.1 (both 0.1 cells are now gym_guide_effect's); Diffuser and HD-DA stay at the tier's 0.1 until their candidates run there (Diffuser's model must be trained again first). walker2d-medium's Diffuser, beside halfcheetah-medium's SD-DA and HD, a learner benchmark and tests: 42 min training, 12 min evaluating (every episode falls, at 84-274 steps). Its SD-DA: 30 min training (24 min the model, 5 min its J), 7 min evaluating (all fall, at 101-512 steps). Its HD: 27 min training (its two models 17 and 4 min, their Js 5 and 1), 11 min evaluating (all fall, at 152-472 steps). Its HD-DA (SD-DA's high level, HD's low level): 20 min evaluating (123-1,000 steps; beside a fresh-clone test run as well). Its BC: 6 min training (50k updates, beside three other jobs), 9 s evaluating (434-1,000 steps); walker2d-medium is the second dataset with all five cells. Both walker2d rows re-evaluated at gym_guide_select's choices (2026-12-25, on models trained again that day from the same configs and data by gym_guide_select's candidates, two one-thread processes side by side, nothing else running): walker2d-medium-replay Diffuser 22.0 at 0.001 (10 min; every episode falls, at 160-689 steps) against 3.8 at 0.1, HD-DA 23.3 at 0.001 (19 min; 7 of 20 episodes fall, at 200-1,000 steps) against 8.3; walker2d-medium Diffuser 5.3 at 0.0001 (6 min; all fall, at 51-385 steps) against 5.9, SD-DA 14.4 at 0.0001 (6 min) against 12.7, HD 15.1 at 0.01 (7 min) against 14.2, HD-DA 19.6 at 0.0001 (8 min) against 15.1 (the 0.1 cells are now gym_guide_effect's). Halfcheetah's CrossQ run finished at 10:35 UTC (300k steps, 2.6 hours at its median rate here, 2.2 at its fastest: docs/data.md; resumable: `make data-halfcheetah LEARNER=crossq`); each robot's five datasets took 2-7 minutes from its run. Neither runs nor datasets are committed, so a fresh machine makes them again first: the medium and medium-replay levels from the start of the run alone (`hdbench data rebuild`, docs/data.md: 40k steps for hopper and 45k for walker2d in 17 and 19 minutes of wall time (15.5 and 17.6 of them training), side by side on the 2 cores, each level at its committed content hash), the rest with the whole run. The estimate before any cell ran (`hdbench estimate table2_gym --envs hopper-medium --threads 1`, load 3.1 on 2 cores: inflated) was 1.9 core-hours of training and up to 5.0 of evaluation per dataset (20 episodes at full length; episodes that fall sooner cost less)."
