# Table 4: dense actions help learn the guidance function. HD's high level diffuses sparse states
# only, HD-DA's sparse states with the dense actions between them; each learns a return model J
# on its own high-level windows. Medium-replay, where J is hard to learn (mixed policies). Every
# cell is table2_gym_sac100k's (same keys): `hdbench run table4_guidance_sac100k --reuse-only` copies them.
name: table4_guidance_sac100k
description: "Old SAC-100k data: Guidance function learning: J's held-out loss and the score, HD vs HD-DA (paper Table 4)"
tier: cpu
envs: [hopper-medium-replay, walker2d-medium-replay, halfcheetah-medium-replay]
seeds: [0]
# Evaluated at half and at the full budget (the models keep a snapshot every 1,000 updates, so
# the half costs evaluations only): whether a lead at 8k updates is one of learning speed shows
# in how it moves between the two. Every Gym suite that copies table2_gym_sac100k's cells says the same.
eval_checkpoints: [0.5, 1.0]
baselines:
  - {label: HD, planner: hd, overrides: {guide_scale: {hopper-medium: 0.001, walker2d-medium: 0.0001, halfcheetah-medium: 0.1, hopper-medium-replay: 0.1, walker2d-medium-replay: 0.001}}}
  - {label: HD-DA, planner: hd_da, overrides: {guide_scale: {hopper-medium: 0.1, walker2d-medium: 0.0001, halfcheetah-medium: 0.1, hopper-medium-replay: 0.1, walker2d-medium-replay: 0.001}}}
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
# A claim's interval needs 20 episodes per dataset and side (the report states the rule): the
# committed cells' 10 give no verdict.
min_episodes: 20
figures:
  - {kind: guidance, labels: [HD, HD-DA], lower: [[HD-DA, HD]]}
  - {kind: budget, claims: true}
notes:
  - "Old data (hand-written, 2026-12-24): until 2026-12-24 this suite was table4_guidance; it holds the cells on the old SAC-100k data (one 100k-step SAC run per robot; datasets `hdbench/<robot>-<level>-cpu-s0-v0`, results/datasets/locomotion-cpu-s0.csv rows with learner sac), kept as a record of that data. table4_guidance now runs the same baselines on the CrossQ data made at D4RL's levels. Every suite name in these notes is given as it is now (the `_sac100k` ones were run under the old names), so their commands run as written."
  - "Caveat: the committed cells are on the old SAC-100k data (one 100k-step SAC run per robot at the cpu tier), whose datasets score 0.07-0.50 of D4RL's own data on D4RL's scale (results/datasets/locomotion-cpu-s0.csv against D4RL's approximate data scores; hopper-medium 9.4 against ~44), so every planner sits at its data's level and the claims test the pipeline, not the paper. Here the medium-replay data: SAC's early replay buffer (hopper's 10,000 transitions and walker2d's 50,000, data returns 7.0 and 7.4 on D4RL's scale). With 10 evaluation episodes per cell, under the 20 a verdict needs (the rule under Claims), the score claim gets no verdict; the J-loss claims rest on held-out windows, not episodes. Two datasets (hopper- and walker2d-medium-replay) of three and one training seed: the J-loss interval is a paired bootstrap over the held-out windows both J's scored (997 on hopper, 4,997 on walker2d; `hdbench results value-errors table4_guidance_sac100k` and the copy from table2_gym_sac100k scored them from the trained models, which gave the recorded losses again), so it covers which windows are held out, not the training seed."
  - "Run 2026-12-18 (AMD EPYC with AVX2, one thread per process, two or three processes on two cores): hopper-medium-replay's HD and HD-DA, copied from table2_gym_sac100k (`hdbench run table4_guidance_sac100k --reuse-only`). Training: HD's high level 28.8 s per 100 updates and its J 26.9; HD-DA's high level 29.3 and its J 26.5; their shared low level 9.7 and 4.9 (~1.9 core-hours for the three models); evaluation 1,224 s (HD) and 945 s (HD-DA) for 10 episodes at 4k and at 8k updates. Walker2d's and HalfCheetah's rows wait for their data and models (~3.5 core-hours per dataset, table2_gym_sac100k's compute plan)."
  - "Finding (walker2d-medium-replay): neither claim is decided. J's held-out loss is 8,110.7 for HD's and 8,413.2 for HD-DA's (+302.5 [-30.4, +629.5], inconclusive; paper -33.1), and the score HD-DA > HD is -0.5 [-3.4, +2.2] (inconclusive; paper +6.9): HD 11.0, HD-DA 10.5. On hopper-medium-replay too the loss difference held 0 (+6.1) and HD-DA scored below HD, so on this data dense actions have not lowered J's loss at 4k J updates on either dataset."
  - "Run 2026-12-18 (AMD EPYC with AVX2, one thread per process, two processes on two cores): walker2d-medium-replay's HD and HD-DA, copied from table2_gym_sac100k (`hdbench run table4_guidance_sac100k --envs walker2d-medium-replay --reuse-only`), which scored their J's held-out windows from the trained models on copying (the suite keeps value errors). Training (gym_guide_select_sac100k's run note): HD's high level 13.3 s per 100 updates and its J 7.8; HD-DA's high level 13.3 and its J 8.1; the shared low level 3.1 and 2.0; evaluation 727 s (HD) and 888 s (HD-DA) for 10 episodes at 4k and at 8k updates. HalfCheetah's row waits for its models (~3.6 core-hours per dataset measured on walker2d-medium-replay, table2_gym_sac100k's run note, with evaluations ~3-4x longer: its episodes never fall before 1,000 steps)."
