# Figure 3 (Gym-MuJoCo panel): Diffuser's score against its kernel size (5, 13, 21), averaged
# over the nine Gym datasets, with SD-DA and HD-DA as horizontal lines. Kernel 5 is Diffuser's
# default, so the `Diffuser`, `SD-DA` and `HD-DA` cells are table2_gym's (same keys; `hdbench run
# fig3_kernel_gym --reuse-only` copies them); only the kernel 13 and 21 models are new.
name: fig3_kernel_gym
description: "Impact of kernel size on Diffuser (paper Figure 3, Gym-MuJoCo panel)"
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
  - {label: Diffuser-KS13, planner: diffuser, overrides: {kernel_size: 13, guide_scale: {hopper-medium: 0.0001, walker2d-medium: 0.0001, hopper-medium-replay: 0.01, walker2d-medium-replay: 0.001}}}
  - {label: Diffuser-KS21, planner: diffuser, overrides: {kernel_size: 21, guide_scale: {hopper-medium: 0.0001, walker2d-medium: 0.0001, hopper-medium-replay: 0.01, walker2d-medium-replay: 0.001}}}
  - {label: SD-DA, planner: sd_da, overrides: {guide_scale: {walker2d-medium: 0.0001, walker2d-medium-replay: 0.001}}}
  - {label: HD-DA, planner: hd_da, overrides: {guide_scale: {hopper-medium: 0.1, walker2d-medium: 0.0001, hopper-medium-replay: 0.0001, walker2d-medium-replay: 0.001}}}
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
    label: Gym-MuJoCo (nine-dataset average)
    envs: [hopper-medium, walker2d-medium, halfcheetah-medium,
           hopper-medium-replay, walker2d-medium-replay, halfcheetah-medium-replay,
           hopper-medium-expert, walker2d-medium-expert, halfcheetah-medium-expert]
paper_source: "Figure 3 (Gym-MuJoCo panel, plotted coordinates: averages over the nine datasets; Diffuser is kernel 5)"
paper:
  # HD-DA and SD-DA are the panel's two dashed horizontal lines, drawn in its legend's order
  # (HD-DA, SD-DA, Diffuser) as `{84.6}` then `{80.8}`, as HD and SD are in the maze panels.
  gym: {Diffuser: 77.5, Diffuser-KS13: 81.5, Diffuser-KS21: 81.2, SD-DA: 80.8, HD-DA: 84.6}
claims:
  - {better: Diffuser-KS13, worse: Diffuser}
  - {better: HD-DA, worse: Diffuser-KS13}
# A claim's interval needs 20 episodes per dataset and side (the report states the rule),
# which is what each cell evaluates.
min_episodes: 20
figures:
  - {kind: param, field: kernel_size, labels: [Diffuser, Diffuser-KS13, Diffuser-KS21]}
notes:
  - "Caveat: the data are hdbench's CrossQ datasets (`hdbench/<robot>-<level>-cpu-crossq-s0-v0`: one sb3-contrib CrossQ run of 300k env steps per robot, seed 0), made at D4RL's levels on D4RL's scale; results/datasets/locomotion-cpu-s0.csv has each level's data score beside D4RL's own and how its medium snapshot was picked (hopper: expert 104.1 against D4RL's ~108, medium 35.2 against ~44, medium-replay 14.1 against ~15, medium-expert 52.8 against ~65; halfcheetah's expert is short of D4RL's, 59.7 against ~88, as its run ended at 60.0 (the same run continued to 440k steps ends at 64.6, still short: docs/data.md), so its medium-expert is 49.7 against ~64, while its medium is 39.7 against ~41). They are not D4RL's data: one learner run and seed, gymnasium's v5 envs, 100k transitions per level (D4RL's 1M; medium-expert 2M). The planners train 8k updates (the paper 1M) and plan with 8 guided samples, executing 4 actions of each (the cpu tier), at the tier's guide scale except where gym_guide_select has chosen one on this data (so far all four planners' on both walker2d rows and Diffuser's and HD-DA's on both hopper rows: the Guide scales note; SD-DA and HD on the hopper rows and every halfcheetah cell are at the tier's), with one training seed so far. So the cells can show how the planners order on data at D4RL's levels at this budget; they cannot show whether the paper's absolute scores reproduce. A claim gets a verdict from 20 episodes per dataset and side (the rule under Claims), the episodes each cell evaluates."
  - "Guide scales: chosen per dataset and planner by gym_guide_select on validation episodes (5 per candidate, env seeds no reporting suite evaluates); `hdbench results apply-selection gym_guide_select` writes its choices into this suite's baselines (tests/test_committed.py keeps them equal). So far (hand-written, 2026-12-24/25) it has chosen, at 0.1 / 0.01 / 0.001 / 0.0001 (s.e. of the five-episode means 1-12; a choice by less than that is noise's): hopper-medium: Diffuser 0.0001 (32.6 / 43.6 / 46.5 / 48.0), HD-DA the tier's 0.1 (a near-tie, 30.6-34.9); hopper-medium-replay: Diffuser 0.01 (the tier's 0.1 far below the other three), HD-DA 0.0001 (11.1 / 19.1 / 14.5 / 19.5); walker2d-medium: Diffuser 0.0001 (4.7 / 5.3 / 5.6 / 5.7: a near-tie, the scale does not explain its low score), SD-DA 0.0001 (9.0 / 8.9 / 13.2 / 15.5), HD 0.01 (17.6 / 26.7 / 17.0 / 19.9), HD-DA 0.0001 (16.3 / 17.0 / 17.7 / 23.3, s.e. 4-12); walker2d-medium-replay: Diffuser 0.001 (3.4 / 7.2 / 14.5 / 10.0), SD-DA 0.001 (4.7 / 8.7 / 11.7 / 10.6), HD 0.001 (2.1 / 12.4 / 23.3 / 8.9), HD-DA 0.001 (4.6 / 15.6 / 21.4 / 20.5). Those cells are evaluated at the chosen scales. The tier's 0.1 was the lowest candidate in 9 of these 12 choices (and within noise of the lowest in two of the other three). Not tuned yet: SD-DA and HD on the hopper rows and every planner on halfcheetah (the tier's 0.1; halfcheetah's 0.001) until their candidates have run (gym_guide_select's notes list what ran). gym_guide_effect compares the two scales on Table 2's own episodes. The old data's choices (gym_guide_select_sac100k) are not carried over: they were near-ties on data a fifth of D4RL's level."
  - "Old data: the cells of this suite on the SAC-100k data (datasets a fifth of D4RL's level or less) are in fig3_kernel_gym_sac100k (suite, results and report), labelled as such; none of them is pooled with this suite's cells, whose keys name the CrossQ data."
  - "Run so far (hand-written, 2026-12-24): only cells copied from table2_gym (the same keys, `hdbench run fig3_kernel_gym --reuse-only`, rerun as table2_gym's cells finish; the tables and the Cells section show which have), each with 20 episodes; their seconds are table2_gym's (its run note). This suite's own kernel-13 and kernel-21 Diffusers have not run on any dataset. All three robots' CrossQ runs finished 2026-12-24 (300k steps each, 2.6-3.1 hours at each run's median rate here, 2.2-2.5 at its fastest: docs/data.md; resumable: `make data-<robot> LEARNER=crossq`) and each robot's five datasets took 2-7 minutes from its run. Neither runs nor datasets are committed, so a fresh machine makes them again first (the medium and medium-replay levels in minutes, from the start of the run: `hdbench data rebuild`, docs/data.md). Cost of one dataset's four planners here (`hdbench estimate table2_gym --envs hopper-medium --threads 1`, 2026-12-24, load 3.1 on 2 cores: inflated): 1.9 core-hours of training and up to 5.0 of evaluation (20 episodes at full length; episodes that fall sooner cost less)."
