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
  - "Run so far (hand-written, 2026-12-24/25): two groups, on table2_gym's trained models (nothing trains here), beside two or three other one-thread jobs on the 2 cores. Diffuser's four candidates on hopper-medium and hopper-medium-replay (`hdbench run gym_guide_select --only 'Diffuser g0.1' 'Diffuser g0.01' 'Diffuser g0.001' 'Diffuser g0.0001' --envs hopper-medium hopper-medium-replay --threads 1`): 83 min of evaluation for the eight cells (1-19 min each). HD-DA's on hopper-medium and hopper-medium-replay (the same with the HD-DA labels): 36 and 17 min for their four cells. On hopper-medium-replay Diffuser's tier scale (0.1) is far below the other three (1.8 against 24.8-25.9; every episode falls, at 12-35 steps at 0.1 and 197-347 at the others), so Diffuser there is chosen at 0.01 and table2_gym's cell was re-evaluated at it (gym_guide_effect sets the two side by side on Table 2's episodes). HD-DA's four on hopper-medium are a near-tie (30.6-34.9, s.e. 4-8), so its choice is the tier's 0.1, the cell table2_gym already holds; on hopper-medium-replay they read 11.1 / 19.1 / 14.5 / 19.5 (s.e. 3-8), so 0.0001 is chosen, by less than their noise, and table2_gym's HD-DA cell there was re-evaluated at it. Diffuser's four on hopper-medium (2026-12-24/25, a new machine: its model trained again from the same config and data, 18 min, `hdbench run gym_guide_select --only 'Diffuser g0.1' --envs hopper-medium --train-only`, then the four candidates as above, 23 min for the four cells beside table2_gym's re-evaluation): 32.6 / 43.6 / 46.5 / 48.0 at 0.1 / 0.01 / 0.001 / 0.0001 (s.e. 1-3; 296-370 steps at 0.1, 395-527 at the others), so 0.0001 is chosen and table2_gym's Diffuser there was re-evaluated at it. The previous session's run of the same four on the model trained on another machine read 28.1 / 39.6 / 45.4 / 48.2 (not committed: that machine's files were lost): the same order and the same choice, though the retrained model is not bit-identical (its J's held-out loss agrees to 7 digits, 6842.105 against 6842.103, its last diffusion loss does not) and 5 episodes of a chaotic rollout amplify any difference. SD-DA's and HD's four on walker2d-medium-replay (2026-12-25, on table2_gym's models trained that day: `hdbench run gym_guide_select --only 'SD-DA g0.1' ... 'HD g0.0001' --envs walker2d-medium-replay --threads 1`, 22 min for the eight cells beside a fresh-clone test): SD-DA 4.7 / 8.7 / 11.7 / 10.6 and HD 2.1 / 12.4 / 23.3 / 8.9 at 0.1 / 0.01 / 0.001 / 0.0001 (s.e. 1-7), so 0.001 for both, by more than their noise over the tier's 0.1 and less than it over their neighbours; table2_gym's two cells there were re-evaluated at it. Diffuser's and HD-DA's four on walker2d-medium-replay and all sixteen on walker2d-medium (2026-12-25, a machine that kept the previous day's files but not the Diffuser model there, nor any walker2d-medium model: each trained again from the same config and data by its first candidate; `hdbench run gym_guide_select --only <a planner's four labels> --envs <dataset> --threads 1`, two one-thread processes side by side, nothing else running): walker2d-medium-replay Diffuser 3.4 / 7.2 / 14.5 / 10.0 (its model 20 min, the four cells 8.5 min), HD-DA 4.6 / 15.6 / 21.4 / 20.5 (18 min), so 0.001 for both; walker2d-medium Diffuser 4.7 / 5.3 / 5.6 / 5.7 (its model 16 min, 6 min; a near-tie, so 0.0001 by less than its noise), SD-DA 9.0 / 8.9 / 13.2 / 15.5 (6 min), HD 17.6 / 26.7 / 17.0 / 19.9 (its high level 14 min, 16 min), HD-DA 16.3 / 17.0 / 17.7 / 23.3 (SD-DA's and HD's low models 21 min, 12 min; s.e. 4-12), so 0.0001, 0.0001, 0.01 and 0.0001. table2_gym's cells there were re-evaluated at these choices. Not run: SD-DA and HD on the hopper rows, and every planner on halfcheetah and the datasets table2_gym has not run. Each candidate costs 5 validation episodes on its planner's trained models (about a quarter of a Table 2 cell's evaluation), so a dataset's sixteen cost about four Table 2 cells' evaluation, and each choice other than the tier's costs that planner's Table 2 cell (and its copies) a re-evaluation."
