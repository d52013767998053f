# The guide scale of every guided planner, chosen per Gym dataset from the official grid
# {0.1, 0.01, 0.001, 0.0001} on validation episodes: env seeds from 1,000,000, which no reporting
# suite evaluates (they start at 0), 5 episodes per candidate. Guidance changes sampling only, so
# every candidate reuses its planner's trained models (table2_gym_sac100k's) and costs evaluations
# alone. The report's Selection section lists the choice per planner and dataset and the
# `overrides:` each reporting baseline takes; tests/test_committed.py checks that the suites in
# `used_by` hold exactly those values (and none before a choice exists).
name: gym_guide_select_sac100k
description: "Old SAC-100k data: Guide scale per Gym dataset and guided planner, chosen on validation episodes"
tier: cpu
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
    used_by: [table2_gym_sac100k, table3_gym_sac100k, table4_guidance_sac100k, table8_k_gym_sac100k, fig3_kernel_gym_sac100k]
notes:
  - "Old data (hand-written, 2026-12-24): until 2026-12-24 this suite was gym_guide_select; it holds the cells on the old SAC-100k data (one 100k-step SAC run per robot; datasets `hdbench/<robot>-<level>-cpu-s0-v0`, results/datasets/locomotion-cpu-s0.csv rows with learner sac), kept as a record of that data. gym_guide_select now runs the same baselines on the CrossQ data made at D4RL's levels. Every suite name in these notes is given as it is now (the `_sac100k` ones were run under the old names), so their commands run as written."
  - "Run so far (2026-12-17, AMD EPYC, one thread beside another process): hopper-medium (its Diffuser, SD-DA and HD-DA models were trained for gym_plan_cuts, HD's high level here) and walker2d-medium's Diffuser and HD (its models train here; SD-DA's and HD-DA's cells next: their models exist). Measured: 100-250 s per hopper-medium cell of 5 episodes (they fall at ~120 steps), 350-460 s per walker2d-medium Diffuser cell (~280 steps), 550-1,240 s per walker2d-medium HD cell. walker2d-medium's SD-DA high level (HD-DA's too) finished its updates in a process stopped while its J trained, before checkpoints kept their training's rate and loss (2026-12-17): its cells show both as unknown and the compute totals leave its training out (its snapshot files' times put it at ~31 s per 100 updates, ~2,500 s, as hopper's SD-DA). The first estimate, ~2.5 core-hours of evaluation for all 144 cells, assumed hopper's episode lengths; walker2d's longer episodes, and halfcheetah's (it never falls: 1,000 steps each), cost more."
  - "Finding (hopper-medium): the guide scale hardly matters on this data. Each planner's four candidates lie within 0.1 of each other on D4RL's scale (Diffuser's 0.1 aside: 0.55 below its best), against standard errors of 0.02-0.16 per candidate over 5 episodes, so each choice is the best of near-ties; every episode falls at ~120 steps whichever plan J ranks first. walker2d-medium's Diffuser candidates spread more (5.1 to 10.6) with standard errors of 2-3.5: there too the choice is weakly determined."
  - "Run 2026-12-18 (AMD EPYC with AVX2, one thread per process, two or three processes on two cores): hopper-medium-replay's SD-DA, HD and HD-DA, on models trained here (Diffuser's four cells are from 2026-12-17, on a model of a machine since lost). Training: SD-DA's high level (HD-DA's too) 29.3 s per 100 updates and its J 26.5 s per 100 (3,419 s in all); HD's high level 28.8 and its J 26.9, the shared low level 9.7 and 4.9 (4,371 s for both); evaluation 180-354 s per cell of 5 episodes (they fall at 113-141 steps). walker2d-medium's HD-DA g0.01 / g0.001 / g0.0001 cells ran 2026-12-18 on its models trained again here (the high level's J gives the held-out loss of the lost machine's, 7987.524 to 4e-8, so they compare with its g0.1 cell): high level 31.1 s per 100 updates (J 14.9), low level's 8k updates and J ~15 min, evaluation ~6.5 min per cell of 5 episodes. HD-DA chose 0.0001 there (13.6 +/- 0.7), from near-ties again: 12.0-13.6 over the four, standard errors 0.6-2.5."
  - "Finding (hopper-medium-replay): every planner chose 0.1, but again from near-ties: HD's candidates span 10.4-10.9 and HD-DA's 9.6-10.2 (standard errors 0.1-0.5 over 5 episodes), SD-DA's 8.7-10.5 (its two smallest scales with standard errors of 1.2-1.4, one episode falling early), Diffuser's 9.9-11.5. As on hopper-medium, the episodes fall whichever plan J ranks first."
  - "Run 2026-12-18 (AMD EPYC with AVX2, one thread per process, two processes on two cores): walker2d-medium-replay's 16 cells (`hdbench run gym_guide_select_sac100k --envs walker2d-medium-replay --threads 1`, beside a second process given `--only` HD's and HD-DA's eight labels). Diffuser's model resumed from update 4,000 (21.3 s per 100 updates, J 9.9); SD-DA's high level (HD-DA's too) 13.3 s per 100 and its J 8.1; HD's high level 13.3 and its J 7.8; the shared low level 3.1 and its J 2.0: ~1.4 core-hours for the four models from scratch with two processes on two cores, against 29-37 s per 100 updates measured earlier beside three or four. Evaluation 172-469 s per cell of 5 episodes (4,151 s for the 16), episodes falling at 250-400 steps."
  - "Finding (walker2d-medium-replay): Diffuser and SD-DA chose 0.1 (13.5 +/- 2.9 and 13.0 +/- 2.9), HD and HD-DA 0.001 (10.5 +/- 2.1 and 14.6 +/- 1.2); each planner's four candidates span 2.4-3.7 points against standard errors of 0.5-4.3 over 5 episodes, so these too are choices among candidates the validation episodes barely separate."
  - "Run 2026-12-18 (AMD EPYC with AVX2, one thread per process, two processes on two cores): halfcheetah-medium's 16 cells (`hdbench run gym_guide_select_sac100k --envs halfcheetah-medium --threads 1`, beside a second process given `--only` HD's and HD-DA's eight labels). Diffuser's model trained the session before (`--train-only`): 25.0 s per 100 updates, J 7.6; SD-DA's high level (HD-DA's too) resumed here from update 5,000, 13.7 s per 100 and its J 8.1; HD's high level 15.1 and its J 9.1; the shared low level 3.8 and its J 2.4. Evaluation 507-737 s per cell of 5 episodes (Diffuser 507-532, SD-DA 523-547, HD 661-737, HD-DA 665-678; 9,668 s for the 16): halfcheetah never falls, so every episode runs its 1,000 steps."
  - "Finding (halfcheetah-medium): every planner chose 0.1, from near-ties again: Diffuser's candidates span 2.7-2.8 and SD-DA's 2.1-2.3 on D4RL's scale (standard errors 0.0-0.1 over 5 episodes), HD-DA's 2.9-3.4 (0.0-0.7), HD's 2.6-3.7 (0.2-0.7). All lie below BC's 6.0 on this data (table2_gym_sac100k)."
  - "Caveat: the committed cells are on the old SAC-100k data (one 100k-step SAC run per robot at the cpu tier), whose datasets score 0.07-0.50 of D4RL's own data on D4RL's scale (results/datasets/locomotion-cpu-s0.csv against D4RL's approximate data scores; hopper-medium 9.4 against ~44), so every planner sits at its data's level and the choices test the pipeline, not the paper. Every cell has one training seed and 5 validation episodes. The choices are made on validation episodes (env seeds no reporting suite evaluates), so they are out of sample for the reporting suites, but a pick between scales whose scores differ by less than their noise can be noise; they cannot say which scale suits D4RL's data."
