# Table 3 (Gym-MuJoCo row): Diffuser < SD < HD averaged over the nine Gym datasets. Every cell is
# table2_gym's (same config, env, seed and evaluation, so the same key): `hdbench run
# table3_gym --reuse-only` copies them. On Gym, SD must emit actions to act, so Table 3's SD is
# taken to be SD-DA (sparse states with dense actions, acting on its plan's first actions).
name: table3_gym
description: "Ablation on model variants: Diffuser, SD, HD (paper Table 3, Gym-MuJoCo row)"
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
references: [random]
rows:
  - {id: hopper-medium, label: Medium Hopper, envs: [hopper-medium]}
  - {id: walker2d-medium, label: Medium Walker2d, envs: [walker2d-medium]}
  - {id: halfcheetah-medium, label: Medium HalfCheetah, envs: [halfcheetah-medium]}
  - {id: hopper-medium-replay, label: Med-Replay Hopper, envs: [hopper-medium-replay]}
  - {id: walker2d-medium-replay, label: Med-Replay Walker2d, envs: [walker2d-medium-replay]}
  - {id: halfcheetah-medium-replay, label: Med-Replay HalfCheetah, envs: [halfcheetah-medium-replay]}
  - {id: hopper-medium-expert, label: Med-Expert Hopper, envs: [hopper-medium-expert]}
  - {id: walker2d-medium-expert, label: Med-Expert Walker2d, envs: [walker2d-medium-expert]}
  - {id: halfcheetah-medium-expert, label: Med-Expert HalfCheetah, envs: [halfcheetah-medium-expert]}
  - id: gym
    label: Gym-MuJoCo
    envs: [hopper-medium, walker2d-medium, halfcheetah-medium,
           hopper-medium-replay, walker2d-medium-replay, halfcheetah-medium-replay,
           hopper-medium-expert, walker2d-medium-expert, halfcheetah-medium-expert]
  - id: gym-5
    label: "Average (5: Medium, Med-Replay Hopper / Walker2d)"
    envs: [halfcheetah-medium, hopper-medium, walker2d-medium, hopper-medium-replay, walker2d-medium-replay]
    paper_mean_of_envs: true
paper_source: "Table 3 (Gym-MuJoCo average over the nine datasets; no s.e. reported; its SD column under SD-DA)"
paper:
  gym: {Diffuser: 77.5, SD-DA: 80.7, HD: 81.7}
claims:
  - {better: HD, worse: Diffuser}
  - {better: SD-DA, worse: Diffuser}
  - {better: HD, worse: SD-DA}
# A claim's interval needs 20 episodes per dataset and side (the report states the rule),
# which is what each cell evaluates.
min_episodes: 20
# The field's aggregates across datasets (rliable, issue 44): each planner's IQM and the
# probability of improvement of each claim's pair, over the five datasets run and the nine.
aggregates:
  rows: [gym-5, gym]
  pairs: [[HD, Diffuser], [SD-DA, Diffuser], [HD, SD-DA]]
  runs: seed
  reps: 2000
  seed: 0
notes:
  - "Rows: `Average (5: ...)` is the mean over the five datasets the issue orders first (hopper's and walker2d's medium and medium-replay, halfcheetah-medium). The paper prints no such row: its paper values there are the mean of the paper's own values on the same five datasets, computed by the report (`paper_mean_of_envs`). A claim on it is a paired bootstrap of the mean of the five datasets' differences, each dataset's episodes resampled alone. The nine-dataset Average stays missing until all nine have run."
  - "Caveat: the data are hdbench's CrossQ datasets (`hdbench/<robot>-<level>-cpu-crossq-s0-v0`: one sb3-contrib CrossQ run of 300k env steps per robot, seed 0), made at D4RL's levels on D4RL's scale; results/datasets/locomotion-cpu-s0.csv has each level's data score beside D4RL's own and how its medium snapshot was picked (hopper: expert 104.1 against D4RL's ~108, medium 35.2 against ~44, medium-replay 14.1 against ~15, medium-expert 52.8 against ~65; halfcheetah's expert is short of D4RL's, 59.7 against ~88, as its run ended at 60.0 (the same run continued to 440k steps ends at 64.6, still short: docs/data.md), so its medium-expert is 49.7 against ~64, while its medium is 39.7 against ~41). They are not D4RL's data: one learner run and seed, gymnasium's v5 envs, 100k transitions per level (D4RL's 1M; medium-expert 2M). The planners train 8k updates (the paper 1M) and plan with 8 guided samples, executing 4 actions of each (the cpu tier), at the tier's guide scale except where gym_guide_select has chosen one on this data (so far all four planners' on both walker2d rows and Diffuser's and HD-DA's on both hopper rows: the Guide scales note; SD-DA and HD on the hopper rows and every halfcheetah cell are at the tier's), with one training seed so far. So the cells can show how the planners order on data at D4RL's levels at this budget; they cannot show whether the paper's absolute scores reproduce. A claim gets a verdict from 20 episodes per dataset and side (the rule under Claims), the episodes each cell evaluates."
  - "Guide scales: chosen per dataset and planner by gym_guide_select on validation episodes (5 per candidate, env seeds no reporting suite evaluates); `hdbench results apply-selection gym_guide_select` writes its choices into this suite's baselines (tests/test_committed.py keeps them equal). So far (hand-written, 2026-12-24/25) it has chosen, at 0.1 / 0.01 / 0.001 / 0.0001 (s.e. of the five-episode means 1-12; a choice by less than that is noise's): hopper-medium: Diffuser 0.0001 (32.6 / 43.6 / 46.5 / 48.0), HD-DA the tier's 0.1 (a near-tie, 30.6-34.9); hopper-medium-replay: Diffuser 0.01 (the tier's 0.1 far below the other three), HD-DA 0.0001 (11.1 / 19.1 / 14.5 / 19.5); walker2d-medium: Diffuser 0.0001 (4.7 / 5.3 / 5.6 / 5.7: a near-tie, the scale does not explain its low score), SD-DA 0.0001 (9.0 / 8.9 / 13.2 / 15.5), HD 0.01 (17.6 / 26.7 / 17.0 / 19.9), HD-DA 0.0001 (16.3 / 17.0 / 17.7 / 23.3, s.e. 4-12); walker2d-medium-replay: Diffuser 0.001 (3.4 / 7.2 / 14.5 / 10.0), SD-DA 0.001 (4.7 / 8.7 / 11.7 / 10.6), HD 0.001 (2.1 / 12.4 / 23.3 / 8.9), HD-DA 0.001 (4.6 / 15.6 / 21.4 / 20.5). Those cells are evaluated at the chosen scales. The tier's 0.1 was the lowest candidate in 9 of these 12 choices (and within noise of the lowest in two of the other three). Not tuned yet: SD-DA and HD on the hopper rows and every planner on halfcheetah (the tier's 0.1; halfcheetah's 0.001) until their candidates have run (gym_guide_select's notes list what ran). gym_guide_effect compares the two scales on Table 2's own episodes. The old data's choices (gym_guide_select_sac100k) are not carried over: they were near-ties on data a fifth of D4RL's level. On the walker2d rows all four planners are tuned; on the hopper rows Diffuser and HD-DA are and SD-DA and HD are not, so there SD-DA > Diffuser and HD > Diffuser compare untuned planners with a tuned one (a bias against them: the choice alone moved each planner by -0.6 to +4.5 points on walker2d-medium and +3 to +19 on the medium-replay rows and hopper-medium, gym_guide_effect), while HD > SD-DA compares two untuned ones."
  - "Old data: the cells of this suite on the SAC-100k data (datasets a fifth of D4RL's level or less) are in table3_gym_sac100k (suite, results and report), labelled as such; none of them is pooled with this suite's cells, whose keys name the CrossQ data."
  - "Run so far (hand-written, 2026-12-24): only cells copied from table2_gym (the same keys, `hdbench run table3_gym --reuse-only`, rerun as table2_gym's cells finish; the tables and the Cells section show which have), each with 20 episodes; their seconds are table2_gym's (its run note). Every cell of this suite is one of table2_gym's, so the rest wait for it. All three robots' CrossQ runs finished 2026-12-24 (300k steps each, 2.6-3.1 hours at each run's median rate here, 2.2-2.5 at its fastest: docs/data.md; resumable: `make data-<robot> LEARNER=crossq`) and each robot's five datasets took 2-7 minutes from its run. Neither runs nor datasets are committed, so a fresh machine makes them again first (the medium and medium-replay levels in minutes, from the start of the run: `hdbench data rebuild`, docs/data.md). Cost of one dataset's four planners here (`hdbench estimate table2_gym --envs hopper-medium --threads 1`, 2026-12-24, load 3.1 on 2 cores: inflated): 1.9 core-hours of training and up to 5.0 of evaluation (20 episodes at full length; episodes that fall sooner cost less)."
