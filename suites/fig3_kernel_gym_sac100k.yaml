# Figure 3 (Gym-MuJoCo panel): Diffuser's score against its kernel size (5, 13, 21), averaged
# over the nine Gym datasets, with SD-DA and HD-DA as horizontal lines. Kernel 5 is Diffuser's
# default, so the `Diffuser`, `SD-DA` and `HD-DA` cells are table2_gym_sac100k's (same keys; `hdbench run
# fig3_kernel_gym_sac100k --reuse-only` copies them); only the kernel 13 and 21 models are new.
name: fig3_kernel_gym_sac100k
description: "Old SAC-100k data: Impact of kernel size on Diffuser (paper Figure 3, Gym-MuJoCo panel)"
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
  - {label: Diffuser-KS13, planner: diffuser, overrides: {kernel_size: 13, guide_scale: {hopper-medium: 0.01, walker2d-medium: 0.001, halfcheetah-medium: 0.1, hopper-medium-replay: 0.1, walker2d-medium-replay: 0.1}}}
  - {label: Diffuser-KS21, planner: diffuser, overrides: {kernel_size: 21, guide_scale: {hopper-medium: 0.01, walker2d-medium: 0.001, halfcheetah-medium: 0.1, hopper-medium-replay: 0.1, walker2d-medium-replay: 0.1}}}
  - {label: SD-DA, planner: sd_da, overrides: {guide_scale: {hopper-medium: 0.001, walker2d-medium: 0.0001, halfcheetah-medium: 0.1, hopper-medium-replay: 0.1, walker2d-medium-replay: 0.1}}}
  - {label: HD-DA, planner: hd_da, overrides: {guide_scale: {hopper-medium: 0.1, walker2d-medium: 0.0001, halfcheetah-medium: 0.1, hopper-medium-replay: 0.1, walker2d-medium-replay: 0.001}}}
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
# A claim's interval needs 20 episodes per dataset and side (the report states the rule): the
# committed cells' 10 give no verdict.
min_episodes: 20
figures:
  - {kind: param, field: kernel_size, labels: [Diffuser, Diffuser-KS13, Diffuser-KS21]}
  - {kind: budget, claims: true}
notes:
  - "Old data (hand-written, 2026-12-24): until 2026-12-24 this suite was fig3_kernel_gym; it holds the cells on the old SAC-100k data (one 100k-step SAC run per robot; datasets `hdbench/<robot>-<level>-cpu-s0-v0`, results/datasets/locomotion-cpu-s0.csv rows with learner sac), kept as a record of that data. fig3_kernel_gym now runs the same baselines on the CrossQ data made at D4RL's levels. Every suite name in these notes is given as it is now (the `_sac100k` ones were run under the old names), so their commands run as written."
  - "The paper draws only the nine-dataset average (the Gym-MuJoCo row), so its claims there are missing until every dataset has all five columns. The per-dataset rows test the same two claims on each dataset where both columns have run (the paper gives no per-dataset values, so their paper difference is blank): kernel 13 has run on hopper-medium only and kernel 21 on none, which is what the budget afforded (table2_gym_sac100k's compute plan)."
  - "Run 2026-12-18 (AMD EPYC with AVX2, one thread per process, two or three processes on two cores): hopper-medium's Diffuser-KS13 (`hdbench run fig3_kernel_gym_sac100k --envs hopper-medium --only Diffuser-KS13 --threads 1`, resumed from update 3,000): 9.1 +/- 0.2 on D4RL's scale at 8k updates (6.7 +/- 0.8 at 4k), beside kernel 5's 8.9 (Diffuser, table2_gym_sac100k's cell); every 8k episode falls at 111-131 steps. Its recorded training seconds (8,750; 177.7 s per 100 updates, J 24.9) are wall-clock and include about 98 minutes the process was paused (`kill -STOP`, 14:48-15:41 and 15:49-16:34) while other cells ran, so they overstate its cost; the 1.6-2.5 updates per second it showed running beside one or two processes (40-62 s per 100) are the rate to plan with. Evaluation 1,144 s for 10 episodes at 4k and at 8k updates."
  - "Caveat: the committed cells are on the old SAC-100k data (one 100k-step SAC run per robot at the cpu tier), whose datasets score 0.07-0.50 of D4RL's own data on D4RL's scale (results/datasets/locomotion-cpu-s0.csv against D4RL's approximate data scores; hopper-medium 9.4 against ~44), so every planner sits at its data's level and the claims test the pipeline, not the paper. With 10 evaluation episodes per cell, under the 20 a verdict needs (the rule under Claims), no claim here gets a verdict: the findings in the notes below read the intervals before that rule, so their orderings are ones the Claims no longer decide. Every cell has one training seed. These cells can show how kernel sizes and planners order on this data; they cannot show whether the paper's Gym averages (over D4RL's data) reproduce."
