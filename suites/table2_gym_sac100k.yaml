# Table 2 (Gym rows): Diffuser vs HD-DA on the nine Gym-MuJoCo datasets, with SD-DA and HD (Table
# 3's Gym row, suite table3_gym_sac100k, copies these cells). Data: hdbench's D4RL-style datasets made
# here by SAC (hdbench/families/locomotion), or D4RL's through `dataset:` once downloaded.
# gym_hopper_medium's cells are on an earlier hopper-medium and evaluated at 8k updates only:
# this suite evaluates its own.
name: table2_gym_sac100k
description: "Old SAC-100k data: Offline RL on Gym-MuJoCo: Diffuser vs HD-DA (paper Table 2, Gym rows)"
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
  - {label: SD-DA, planner: sd_da, overrides: {guide_scale: {hopper-medium: 0.001, walker2d-medium: 0.0001, halfcheetah-medium: 0.1, hopper-medium-replay: 0.1, walker2d-medium-replay: 0.1}}}
  - {label: HD, planner: hd, overrides: {guide_scale: {hopper-medium: 0.001, walker2d-medium: 0.0001, halfcheetah-medium: 0.1, hopper-medium-replay: 0.1, walker2d-medium-replay: 0.001}}}
  - {label: HD-DA, planner: hd_da, overrides: {guide_scale: {hopper-medium: 0.1, walker2d-medium: 0.0001, halfcheetah-medium: 0.1, hopper-medium-replay: 0.1, walker2d-medium-replay: 0.001}}}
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
    label: "Average (5 run: Medium, Med-Replay Hopper / Walker2d)"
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
# A claim's interval needs 20 episodes per dataset and side (the report states the rule): the
# committed cells' 10 give no verdict.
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
figures:
  - {kind: budget, claims: true}
notes:
  - "Old data (hand-written, 2026-12-24): until 2026-12-24 this suite was table2_gym; it holds the cells on the old SAC-100k data (one 100k-step SAC run per robot; datasets `hdbench/<robot>-<level>-cpu-s0-v0`, results/datasets/locomotion-cpu-s0.csv rows with learner sac), kept as a record of that data. table2_gym now runs the same baselines on the CrossQ data made at D4RL's levels. Every suite name in these notes is given as it is now (the `_sac100k` ones were run under the old names), so their commands run as written."
  - "Rows: `Average (5 run: ...)` is the mean over the five datasets on which table2_gym_sac100k's four planners have all run (the issue orders medium and medium-replay first; halfcheetah-medium-replay and the three medium-expert datasets are not run at this budget). The paper prints no such row: its paper values there are the mean of the paper's own values on the same five datasets, computed by the report (`paper_mean_of_envs`). A claim on it is a paired bootstrap of the mean of the five datasets' differences, each dataset's episodes resampled alone. The nine-dataset Average stays missing until all nine have run."
  - "Finding (the five datasets run): HD-DA > Diffuser is inconclusive on their average (+0.0 [-1.2, +1.2], Claims; the paper's values on the same five give +9.6) and was at 4k (+0.7 [-0.4, +1.8], Claims along the budget): per dataset it is reproduced once (hopper-medium), not reproduced twice (hopper-medium-replay, halfcheetah-medium) and inconclusive twice (walker2d's), so at this budget dense actions give HD-DA no edge over Diffuser on this data. HD is the highest planner on the average (9.9 against Diffuser's 8.8; table3_gym_sac100k tests it)."
  - "Caveat: the committed cells are on the old SAC-100k data (one 100k-step SAC run per robot at the cpu tier), whose datasets score 0.07-0.50 of D4RL's own data on D4RL's scale (results/datasets/locomotion-cpu-s0.csv against D4RL's approximate data scores; hopper-medium 9.4 against ~44), so every planner sits at its data's level and the claims test the pipeline, not the paper. With 10 evaluation episodes per cell, under the 20 a verdict needs (the rule under Claims), no claim here gets a verdict: the findings in the notes below read the intervals before that rule, so their orderings are ones the Claims no longer decide. One training seed, so the Aggregates have one run per dataset and no interval. The paper's BC column is the reference a learned planner should beat, and the Data table's data return is this data's own."
  - "Guide scales: chosen per dataset and planner on validation episodes by suite gym_guide_select_sac100k (its report's Selection section); its choices become these baselines' per-env `guide_scale` overrides (and those of table3_gym_sac100k, table4_guidance_sac100k, table8_k_gym_sac100k, fig3_kernel_gym_sac100k), which tests/test_committed.py keeps equal to them. Until it has run, the tier's values stand (the official config's per-dataset ones)."
  - "Finding (hopper-medium): HD-DA > Diffuser is reproduced at 8k updates (+0.5, Claims), but the lead shrinks from +2.2 at 4k (Claims along the budget, under Score along the budget): Diffuser climbs from 7.1 to 8.9 while HD-DA, SD-DA and HD sit at 9.4-9.7 at both checkpoints, at the data's own 9.4 and BC's 9.5, every episode falling before the time limit. So on this data HD-DA's lead at this budget is one of learning speed (it reaches the data's level sooner); whether Diffuser meets it later is beyond 8k updates and not tested."
  - "Finding (hopper-medium-replay): HD-DA > Diffuser is not reproduced at 8k updates (-1.6 [-2.1, -0.9], Claims): Diffuser 11.5, HD 11.1, SD-DA 10.0, HD-DA 9.9 (BC 9.7, the data's own 7.0). At 4k the two were level (+0.1 [-0.6, +0.7], inconclusive: Diffuser 9.9, HD-DA 10.0); from 4k to 8k Diffuser gained 1.6 while HD-DA stayed put. Every episode falls (at 120-140 steps), so the planners differ by about one point of D4RL's scale. As on hopper-medium, HD-DA's standing at this budget moves with the budget: there it led early and Diffuser caught up, here Diffuser passes it."
  - "Finding (walker2d-medium): HD-DA > Diffuser is inconclusive at 8k updates (+1.9 [-2.8, +6.2], Claims; paper +4.4) and was at 4k (+2.1 [-0.4, +5.0]): Diffuser 10.0, SD-DA 11.3, HD 14.4, HD-DA 11.9 (BC 10.2, the data's own 11.2). Unlike hopper's rows, HD, not HD-DA, leads here, and its lead over Diffuser grows with the budget (table3_gym_sac100k: +2.0 at 4k, +4.4 [+0.2, +8.7] at 8k), so on this dataset the hierarchy's edge is not one Diffuser is catching up on by 8k. Most episodes fall at 250-400 steps."
  - "Run 2026-12-18 (AMD EPYC with AVX2, one thread per process, two to four processes on two cores): walker2d-medium's row (`hdbench run table2_gym_sac100k --envs walker2d-medium --only <label> --threads 1`), at gym_guide_select_sac100k's choices (Diffuser 0.001, SD-DA / HD / HD-DA 0.0001). Training per 100 updates: Diffuser 36.1 s (J 28.4), SD-DA's and HD-DA's high level 31.1 (J 14.9), HD's 36.8 (J 24.2), the shared low level 6.2 (J 3.7); evaluation 2,305-2,942 s per cell for HD-DA, HD and Diffuser (10 episodes at 4k and at 8k updates; walker2d's episodes run 250-400 steps, hopper's 120-140)."
  - "Run 2026-12-18 (AMD EPYC with AVX2, one thread per process, two or three processes on two cores): hopper-medium-replay's row (`hdbench run table2_gym_sac100k --envs hopper-medium-replay --threads 1`), at gym_guide_select_sac100k's choice (0.1 for every planner). Training per 100 updates: SD-DA's and HD-DA's high level 29.3 s (J 26.5), HD's 28.8 (J 26.9), the shared low level 9.7 (J 4.9), Diffuser 55.5 (J 39.6; three processes then); ~3.4 core-hours for the four models. Evaluation 915-1,224 s per cell (10 episodes at 4k and at 8k updates), Random's 10 episodes seconds."
  - "Run so far (2026-12-17): hopper-medium's row, its four planners on gym_guide_select_sac100k's models at its chosen guide scales (evaluation 401-819 s per cell: 10 episodes at 4k and at 8k updates); BC on the hopper and walker2d datasets (350-450 s of training per dataset with one thread beside two other processes; its 10 episodes take 1-3 s), and on 2026-12-18 on halfcheetah's three (395-484 s each beside three processes, on the data regenerated that day with the committed hashes), so BC and Random cover all nine datasets. Compute plan (measured on hopper-medium, AMD EPYC, one thread per process with two processes side by side; suites gym_plan_cuts and gym_hopper_medium): a dataset's four planners train four models, since SD-DA's is HD-DA's high level and HD and HD-DA share the low level (Diffuser 3,991 s and HD-DA 3,837 s with their J; SD's high level about as long as SD-DA's, not yet timed here): ~2.6 core-hours of training per dataset. Evaluation: 10 episodes take 180-250 s per cell at the cpu tier's S8 R4, twice per cell (4k and 8k updates), ~0.5 core-hours per dataset; gym_guide_select_sac100k first adds 16 cells of 5 episodes per dataset, ~0.45 core-hours. So ~3.5 core-hours per dataset, ~21 for the six medium and medium-replay datasets (the issue's first priority), ~32 with medium-expert. The data: SAC 100k steps ~55-64 min per robot, then 1-3 min per level (halfcheetah's five made 2026-12-17, its SAC 54 min from 5k to 100k steps). The paper tier (1M updates, 64 samples, re-planning every step) is a GPU's: no device has been lent to time it (bench/device_check.sh is the prepared run); reports/table6_wallclock's section 'The paper tier at the paper's rates' prices its budget at the paper's own Table 6 rates (Hopper, on the paper's GPU): GPU-hours per model and per cell's evaluation."
  - "Finding (walker2d-medium-replay): HD-DA > Diffuser is inconclusive at 8k updates (-0.4 [-4.8, +3.5], Claims; paper +13.5) and was at 4k (-0.9 [-5.4, +3.6]): Diffuser 10.9, SD-DA 9.2, HD 11.0, HD-DA 10.5 (BC 6.4, the data's own 7.4). From 4k to 8k Diffuser rose 1.5 and HD-DA 2.1 (HD 4.0; SD-DA fell 3.1, three of its 4k episodes having run the full 1,000 steps and one of its 8k ones), so neither leads by a margin the budget moves. Most episodes fall at 200-400 steps, with standard errors of 1.0-2.3 per cell: 10 episodes cannot resolve differences of a point or two here."
  - "Run 2026-12-18 (AMD EPYC with AVX2, one thread per process, two processes on two cores): walker2d-medium-replay's row (`hdbench run table2_gym_sac100k --envs walker2d-medium-replay --only Diffuser SD-DA --threads 1` beside `--only HD HD-DA`), on gym_guide_select_sac100k's models at its choices (Diffuser and SD-DA 0.1, HD and HD-DA 0.001). The four models trained for gym_guide_select_sac100k (its run note: ~1.4 core-hours with two processes on two cores); evaluation here 727 s (HD), 888 (HD-DA), 997 (SD-DA) and 1,044 (Diffuser) for 10 episodes at 4k and at 8k updates. The dataset in all: ~1.4 core-hours of training, 1.15 of validation episodes (gym_guide_select_sac100k), 1.0 of these evaluations, ~3.6 core-hours, as the compute plan below estimates per dataset."
  - "Finding (halfcheetah-medium): HD-DA > Diffuser is not reproduced at 8k updates (-0.3 [-0.5, -0.1], Claims; paper +3.9) and was inconclusive at 4k (-0.0 [-0.1, +0.1]): Diffuser 2.7 +/- 0.0, HD-DA 2.4 +/- 0.1, both below BC's 6.0 and the data's own 5.4 (Data table). SD-DA 2.4 +/- 0.0 and HD 3.6 +/- 0.4 (run 2026-12-22) complete the row: every planner scores below BC and the data, HD highest. No episode ends early on halfcheetah: every one runs its 1,000 steps."
  - "Run 2026-12-18 (AMD EPYC with AVX2, one thread per process, two processes on two cores): halfcheetah-medium's Diffuser and HD-DA (`hdbench run table2_gym_sac100k --envs halfcheetah-medium --only Diffuser --threads 1` beside `--only HD-DA`), on gym_guide_select_sac100k's models at its choice (0.1 for every planner; that suite's run note has their training cost). Evaluation 1,898 s (Diffuser) and 2,499 s (HD-DA) for 10 episodes of 1,000 steps at 4k and at 8k updates; for about 12 of those minutes a test run shared the two cores."
  - "Run 2026-12-22 (AMD EPYC with AVX2, one thread per process, two processes on two cores, a third at autogroup nice 19 from 02:16): halfcheetah-medium's SD-DA and HD (`hdbench run table2_gym_sac100k --envs halfcheetah-medium --only SD-DA --threads 1` beside `--only HD`). This machine held none of the last session's models, so both were trained again from scratch on the regenerated data (`make data-halfcheetah`, whose five datasets match their committed content hashes) at the same seed and config: SD-DA's high level 15.6 s per 100 updates (J 8.6), 1,606 s in all; HD's high level 15.3 (J 8.9) and its low level 3.3 (J 2.3), 1,955 s. Evaluation 2,095 s (SD-DA) and 2,550 s (HD) for 10 episodes of 1,000 steps at 4k and at 8k updates. For its first five minutes of training a third process (fig3_kernel_gym_sac100k's kernel 21) shared the cores at equal weight."
