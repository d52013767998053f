# Table 3 (Gym-MuJoCo row): Diffuser < SD < HD averaged over the nine Gym datasets. Every cell is
# table2_gym_sac100k's (same config, env, seed and evaluation, so the same key): `hdbench run
# table3_gym_sac100k --reuse-only` copies them. On Gym, SD must emit actions to act, so Table 3's SD is
# taken to be SD-DA (sparse states with dense actions, acting on its plan's first actions).
name: table3_gym_sac100k
description: "Old SAC-100k data: Ablation on model variants: Diffuser, SD, HD (paper Table 3, Gym-MuJoCo row)"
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
    label: "Average (5 run: Medium, Med-Replay Hopper / Walker2d)"
    envs: [halfcheetah-medium, hopper-medium, walker2d-medium, hopper-medium-replay, walker2d-medium-replay]
    paper_mean_of_envs: true
paper_source: "Table 3 (Gym-MuJoCo average over the nine datasets; no s.e. reported; its SD column under SD-DA)"
paper:
  gym: {Diffuser: 77.5, SD-DA: 80.7, HD: 81.7}
claims:
  - {better: HD, worse: Diffuser}
  - {better: SD-DA, worse: Diffuser}
  - {better: HD, worse: SD-DA}
# A claim's interval needs 20 episodes per dataset and side (the report states the rule): the
# committed cells' 10 give no verdict.
min_episodes: 20
# The field's aggregates across datasets (rliable, issue 44): each planner's IQM and the
# probability of improvement of each claim's pair, over the five datasets run and the nine.
aggregates:
  rows: [gym-5, gym]
  pairs: [[HD, Diffuser], [SD-DA, Diffuser], [HD, SD-DA]]
  runs: seed
  reps: 2000
  seed: 0
figures:
  - {kind: budget, claims: true}
notes:
  - "Old data (hand-written, 2026-12-24): until 2026-12-24 this suite was table3_gym; it holds the cells on the old SAC-100k data (one 100k-step SAC run per robot; datasets `hdbench/<robot>-<level>-cpu-s0-v0`, results/datasets/locomotion-cpu-s0.csv rows with learner sac), kept as a record of that data. table3_gym now runs the same baselines on the CrossQ data made at D4RL's levels. Every suite name in these notes is given as it is now (the `_sac100k` ones were run under the old names), so their commands run as written."
  - "Rows: `Average (5 run: ...)` is the mean over the five datasets on which table2_gym_sac100k's four planners have all run (the issue orders medium and medium-replay first; halfcheetah-medium-replay and the three medium-expert datasets are not run at this budget). The paper prints no such row: its paper values there are the mean of the paper's own values on the same five datasets, computed by the report (`paper_mean_of_envs`). A claim on it is a paired bootstrap of the mean of the five datasets' differences, each dataset's episodes resampled alone. The nine-dataset Average stays missing until all nine have run."
  - "The paper's Table 3 reports only the average; the per-dataset rows show what it is made of. An average is missing until all nine datasets have a result for that column."
  - "Finding (walker2d-medium): HD > Diffuser reproduced (+4.4 [+0.2, +8.7]) and HD > SD-DA reproduced (+3.1 [+0.8, +5.7]) at 8k updates; SD-DA > Diffuser inconclusive (+1.3 [-1.8, +4.5]). HD's lead over Diffuser grew from +2.0 at 4k (Claims along the budget), while SD-DA's shrank from +3.4."
  - "Finding (walker2d-medium-replay): all three claims inconclusive at 8k updates: HD > Diffuser +0.1 [-2.6, +2.6], SD-DA > Diffuser -1.7 [-7.0, +3.3], HD > SD-DA +1.8 [-2.4, +6.2] (Diffuser 10.9, SD-DA 9.2, HD 11.0; standard errors 1.2-2.1 over 10 episodes), and at 4k (-2.4, +2.9, -5.3, each interval holding 0); SD-DA's 4k mean (12.3) rests on three episodes that ran the full 1,000 steps (19.7-24.4 each; the other seven 2.5-20.8, median 6.6)."
  - "Finding (halfcheetah-medium): HD > Diffuser reproduced (+0.8 [+0.1, +1.6]) and HD > SD-DA reproduced (+1.2 [+0.5, +1.9]) at 8k updates; SD-DA > Diffuser not reproduced (-0.3 [-0.5, -0.2]): Diffuser 2.7, SD-DA 2.4, HD 3.6, all below BC's 6.0 (table2_gym_sac100k). At 4k HD and Diffuser were level (+0.0 [-0.1, +0.2]): HD's lead appears with training, as on walker2d-medium."
  - "Finding (the five datasets run, the `Average (5 run: ...)` row): HD > Diffuser reproduced (+1.1 [+0.1, +2.1]; the paper's nine-dataset row +4.2) and HD > SD-DA reproduced (+1.5 [+0.5, +2.5]; paper +1.0) at 8k updates; SD-DA > Diffuser inconclusive (-0.4 [-1.6, +0.9]; paper +3.2). Along the budget the order turned: at 4k SD-DA led Diffuser (+1.7 [+0.5, +2.8], reproduced) and HD (by 1.2 [-0.3, +2.6], inconclusive), and HD's lead over Diffuser was +0.5 [-0.4, +1.4]; from 4k to 8k HD gained 1.7 (8.2 to 9.9) and Diffuser 1.1 (7.7 to 8.8) while SD-DA fell 0.9 (9.3 to 8.4), Score along the budget. So the hierarchy's edge here is not a lead Diffuser is catching up on by 8k: it grows with training on this data, unlike HD-DA's over Diffuser on hopper-medium (table2_gym_sac100k)."
  - "Caveat: the committed cells are on the old SAC-100k data (one 100k-step SAC run per robot at the cpu tier), whose datasets score 0.07-0.50 of D4RL's own data on D4RL's scale (results/datasets/locomotion-cpu-s0.csv against D4RL's approximate data scores; hopper-medium 9.4 against ~44), so every planner sits at its data's level and the claims test the pipeline, not the paper. With 10 evaluation episodes per cell, under the 20 a verdict needs (the rule under Claims), no claim here gets a verdict: the findings in the notes below read the intervals before that rule, so their orderings are ones the Claims no longer decide. Every cell has one training seed. The cells can show how Diffuser, SD-DA and HD order on this data; they cannot show whether the paper's Table 3 Gym row reproduces."
