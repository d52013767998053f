# The guide scale of every guided planner, chosen per Gym dataset from the official grid
# {0.1, 0.01, 0.001, 0.0001} on validation episodes: env seeds from 1,000,000, which no reporting
# suite evaluates (they start at 0), 5 episodes per candidate. Guidance changes sampling only, so
# every candidate reuses its planner's trained models (table2_gym's) and costs evaluations
# alone. The report's Selection section lists the choice per planner and dataset and the
# `overrides:` each reporting baseline takes; tests/test_committed.py checks that the suites in
# `used_by` hold exactly those values (and none before a choice exists).
name: gym_guide_select
description: "Guide scale per Gym dataset and guided planner, chosen on validation episodes"
tier: cpu
# The data: CrossQ's, at D4RL's levels (results/datasets/locomotion-cpu-s0.csv).
dataset_learner: crossq
envs: [hopper-medium, walker2d-medium, halfcheetah-medium,
       hopper-medium-replay, walker2d-medium-replay, halfcheetah-medium-replay,
       hopper-medium-expert, walker2d-medium-expert, halfcheetah-medium-expert]
seeds: [0]
episodes: 5
eval_seed: 1000000
baselines:
  - {label: Diffuser g0.1, planner: diffuser, overrides: {guide_scale: 0.1}}
  - {label: Diffuser g0.01, planner: diffuser, overrides: {guide_scale: 0.01}}
  - {label: Diffuser g0.001, planner: diffuser, overrides: {guide_scale: 0.001}}
  - {label: Diffuser g0.0001, planner: diffuser, overrides: {guide_scale: 0.0001}}
  - {label: SD-DA g0.1, planner: sd_da, overrides: {guide_scale: 0.1}}
  - {label: SD-DA g0.01, planner: sd_da, overrides: {guide_scale: 0.01}}
  - {label: SD-DA g0.001, planner: sd_da, overrides: {guide_scale: 0.001}}
  - {label: SD-DA g0.0001, planner: sd_da, overrides: {guide_scale: 0.0001}}
  - {label: HD g0.1, planner: hd, overrides: {guide_scale: 0.1}}
  - {label: HD g0.01, planner: hd, overrides: {guide_scale: 0.01}}
  - {label: HD g0.001, planner: hd, overrides: {guide_scale: 0.001}}
  - {label: HD g0.0001, planner: hd, overrides: {guide_scale: 0.0001}}
  - {label: HD-DA g0.1, planner: hd_da, overrides: {guide_scale: 0.1}}
  - {label: HD-DA g0.01, planner: hd_da, overrides: {guide_scale: 0.01}}
  - {label: HD-DA g0.001, planner: hd_da, overrides: {guide_scale: 0.001}}
  - {label: HD-DA g0.0001, planner: hd_da, overrides: {guide_scale: 0.0001}}
figures:
  - kind: select
    field: guide_scale
    groups:
      Diffuser: [Diffuser g0.1, Diffuser g0.01, Diffuser g0.001, Diffuser g0.0001]
      SD-DA: [SD-DA g0.1, SD-DA g0.01, SD-DA g0.001, SD-DA g0.0001]
      HD: [HD g0.1, HD g0.01, HD g0.001, HD g0.0001]
      HD-DA: [HD-DA g0.1, HD-DA g0.01, HD-DA g0.001, HD-DA g0.0001]
    used_by: [table2_gym, table3_gym, table4_guidance, table8_k_gym, fig3_kernel_gym]
notes:
  - "Caveat: the cells are on hdbench's CrossQ datasets, made at D4RL's levels on D4RL's scale (results/datasets/locomotion-cpu-s0.csv, each level beside D4RL's own score), not on D4RL's data. Every cell has one training seed and 5 validation episodes (env seeds no reporting suite evaluates), so the choices are out of sample for the reporting suites, but a pick between scales whose scores differ by less than their noise can be noise; the report's Selection section gives each candidate's standard error beside its mean."
  - "Old data: the choices made on the SAC-100k data are in gym_guide_select_sac100k (suite, results and report) and apply to the `_sac100k` suites only."
  - "Not run yet (hand-written, 2026-12-24): no cell of this suite has run on the CrossQ data. All three robots' CrossQ runs finished 2026-12-24 (300k steps each, 2.6-3.1 hours at each run's median rate here, 2.2-2.5 at its fastest: docs/data.md; resumable: `make data-<robot> LEARNER=crossq`) and each robot's five datasets took 2-7 minutes from its run. Neither runs nor datasets are committed, so a fresh machine makes them again first. Cost of one dataset's four planners here (`hdbench estimate table2_gym --envs hopper-medium --threads 1`, 2026-12-24, load 3.1 on 2 cores: inflated): 1.9 core-hours of training and up to 5.0 of evaluation (20 episodes at full length; episodes that fall sooner cost less)."
