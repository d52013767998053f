# Table 4: dense actions help learn the guidance function. HD's high level diffuses sparse states
# only, HD-DA's sparse states with the dense actions between them; each learns a return model J
# on its own high-level windows. Medium-replay, where J is hard to learn (mixed policies). Every
# cell is table2_gym's (same keys): `hdbench run table4_guidance --reuse-only` copies them.
name: table4_guidance
description: "Guidance function learning: J's held-out loss and the score, HD vs HD-DA (paper Table 4)"
tier: cpu
# The data: CrossQ's, at D4RL's levels (results/datasets/locomotion-cpu-s0.csv).
dataset_learner: crossq
envs: [hopper-medium-replay, walker2d-medium-replay, halfcheetah-medium-replay]
seeds: [0]
episodes: 20
# Evaluated at the full budget only: 20 episodes of up to 1,000 steps are most of the cost here
# (`hdbench estimate table2_gym --envs hopper-medium`, 2026-12-24: 10.0 of 12.0 core-hours with
# the half budget evaluated too, at full-length episodes). The _sac100k suites evaluate both.
# Every Gym suite that copies table2_gym's cells says the same.
eval_checkpoints: [1.0]
baselines:
  - {label: HD, planner: hd, overrides: {guide_scale: {walker2d-medium: 0.01, walker2d-medium-replay: 0.001}}}
  - {label: HD-DA, planner: hd_da, overrides: {guide_scale: {hopper-medium: 0.1, walker2d-medium: 0.0001, hopper-medium-replay: 0.0001, walker2d-medium-replay: 0.001}}}
rows:
  - {id: hopper-medium-replay, label: Hopper, envs: [hopper-medium-replay]}
  - {id: walker2d-medium-replay, label: Walker2d, envs: [walker2d-medium-replay]}
  - {id: halfcheetah-medium-replay, label: HalfCheetah, envs: [halfcheetah-medium-replay]}
paper_source: "Table 4 (Medium-Replay; J's validation loss, and the score, mean ± s.e.)"
paper:
  hopper-medium-replay: {HD: "93.4 ± 3.1", HD-DA: "94.7 ± 0.7"}
  walker2d-medium-replay: {HD: "77.2 ± 3.3", HD-DA: "84.1 ± 2.2"}
  halfcheetah-medium-replay: {HD: "37.5 ± 1.7", HD-DA: "38.1 ± 0.7"}
  j_loss.hopper-medium-replay: {HD: 101.7, HD-DA: 88.8}
  j_loss.walker2d-medium-replay: {HD: 166.1, HD-DA: 133.0}
  j_loss.halfcheetah-medium-replay: {HD: 228.5, HD-DA: 208.2}
claims:
  - {better: HD-DA, worse: HD}
# A claim's interval needs 20 episodes per dataset and side (the report states the rule),
# which is what each cell evaluates.
min_episodes: 20
figures:
  - {kind: guidance, labels: [HD, HD-DA], lower: [[HD-DA, HD]]}
notes:
  - "Caveat: the data are hdbench's CrossQ datasets (`hdbench/<robot>-<level>-cpu-crossq-s0-v0`: one sb3-contrib CrossQ run of 300k env steps per robot, seed 0), made at D4RL's levels on D4RL's scale; results/datasets/locomotion-cpu-s0.csv has each level's data score beside D4RL's own and how its medium snapshot was picked (hopper: expert 104.1 against D4RL's ~108, medium 35.2 against ~44, medium-replay 14.1 against ~15, medium-expert 52.8 against ~65; halfcheetah's expert is short of D4RL's, 59.7 against ~88, as its run ended at 60.0 (the same run continued to 440k steps ends at 64.6, still short: docs/data.md), so its medium-expert is 49.7 against ~64, while its medium is 39.7 against ~41). They are not D4RL's data: one learner run and seed, gymnasium's v5 envs, 100k transitions per level (D4RL's 1M; medium-expert 2M). The planners train 8k updates (the paper 1M) and plan with 8 guided samples, executing 4 actions of each (the cpu tier), at the tier's guide scale except where gym_guide_select has chosen one on this data (so far HD-DA's on hopper-medium-replay and both planners' on walker2d-medium-replay: the Guide scales note), with one training seed so far. So the cells can show how the planners order on data at D4RL's levels at this budget; they cannot show whether the paper's absolute scores reproduce. A claim gets a verdict from 20 episodes per dataset and side (the rule under Claims), the episodes each cell evaluates."
  - "Guide scales: chosen per dataset and planner by gym_guide_select on validation episodes (5 per candidate, env seeds no reporting suite evaluates); `hdbench results apply-selection gym_guide_select` writes its choices into this suite's baselines (tests/test_committed.py keeps them equal). So far (hand-written, 2026-12-24/25) it has chosen, at 0.1 / 0.01 / 0.001 / 0.0001 (s.e. of the five-episode means 1-12; a choice by less than that is noise's): hopper-medium: Diffuser 0.0001 (32.6 / 43.6 / 46.5 / 48.0), HD-DA the tier's 0.1 (a near-tie, 30.6-34.9); hopper-medium-replay: Diffuser 0.01 (the tier's 0.1 far below the other three), HD-DA 0.0001 (11.1 / 19.1 / 14.5 / 19.5); walker2d-medium: Diffuser 0.0001 (4.7 / 5.3 / 5.6 / 5.7: a near-tie, the scale does not explain its low score), SD-DA 0.0001 (9.0 / 8.9 / 13.2 / 15.5), HD 0.01 (17.6 / 26.7 / 17.0 / 19.9), HD-DA 0.0001 (16.3 / 17.0 / 17.7 / 23.3, s.e. 4-12); walker2d-medium-replay: Diffuser 0.001 (3.4 / 7.2 / 14.5 / 10.0), SD-DA 0.001 (4.7 / 8.7 / 11.7 / 10.6), HD 0.001 (2.1 / 12.4 / 23.3 / 8.9), HD-DA 0.001 (4.6 / 15.6 / 21.4 / 20.5). Those cells are evaluated at the chosen scales. The tier's 0.1 was the lowest candidate in 9 of these 12 choices (and within noise of the lowest in two of the other three). Not tuned yet: SD-DA and HD on the hopper rows and every planner on halfcheetah (the tier's 0.1; halfcheetah's 0.001) until their candidates have run (gym_guide_select's notes list what ran). gym_guide_effect compares the two scales on Table 2's own episodes. The old data's choices (gym_guide_select_sac100k) are not carried over: they were near-ties on data a fifth of D4RL's level. On this suite's rows: HD and HD-DA are tuned on walker2d-medium-replay and HD-DA on hopper-medium-replay; HD on hopper-medium-replay is still at the tier's 0.1, so that row's HD-DA > HD compares a tuned planner with an untuned one."
  - "Old data: the cells of this suite on the SAC-100k data (datasets a fifth of D4RL's level or less) are in table4_guidance_sac100k (suite, results and report), labelled as such; none of them is pooled with this suite's cells, whose keys name the CrossQ data."
  - "Run so far (hand-written, 2026-12-24): Hopper's HD and HD-DA are table2_gym's cells (copied by key; 20 episodes each): HD at the tier's guide scale 0.1, HD-DA at gym_guide_select's choice 0.0001 (at 0.1 it scored 10.6, gym_guide_effect's cell). HD-DA's high level is SD-DA's model (sparse states with dense actions) and HD's the sparse model without them, each with its own J; the low level is one model shared by both. Walker2d's two cells are table2_gym's (copied, 2026-12-24/25; both at their chosen 0.001, HD-DA's re-evaluated on 2026-12-25: the Guide scales note) and HalfCheetah's medium-replay has not run. All three robots' CrossQ runs finished 2026-12-24 (300k steps each, 2.6-3.1 hours at each run's median rate here, 2.2-2.5 at its fastest: docs/data.md; resumable: `make data-<robot> LEARNER=crossq`) and each robot's five datasets took 2-7 minutes from its run. Neither runs nor datasets are committed, so a fresh machine makes them again first (the medium and medium-replay levels in minutes, from the start of the run: `hdbench data rebuild`, which a cell needing them now does by itself, docs/data.md). Cost of one dataset's four planners here (`hdbench estimate table2_gym --envs hopper-medium --threads 1`, 2026-12-24, load 3.1 on 2 cores: inflated): 1.9 core-hours of training and up to 5.0 of evaluation (20 episodes at full length; episodes that fall sooner cost less)."
