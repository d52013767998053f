# Figure 4 (data coverage): a start and a goal joined by three corridors of equal length, each
# taken by a third of the data's legs (maze `coverage` of hdbench/families/maze/maps.yaml). Do
# the planners' executed trajectories spread over the three routes as the data does? Diffuser
# with kernel 5, Diffuser with a large kernel (25, Figure 3's best) and HD; each episode's route
# is the corridor its executed trajectory takes, and the report sets each route's share of
# episodes beside the data's, with intervals, and draws the trajectories.
name: fig4_coverage
description: "Coverage of the data's three routes between a start and a goal (paper Figure 4)"
tier: cpu
envs: [maze2d-coverage]
seeds: [0]
episodes: 100
eval_checkpoints: [0.5, 1.0]
# Every episode's plan, so the figure retraces every executed trajectory.
save_plans: 100
# Diffuser in fp32 (the cpu tier's maze recipe autocasts it to bf16), as HD already is: the
# machines this suite runs on have no native bf16, where torch emulates it ~10x slower, and fp32
# is the paper's precision; one precision for all three models keeps them comparable.
baselines:
  - {label: Diffuser-KS5, planner: diffuser, overrides: {horizon: 256, kernel_size: 5, bf16: false}}
  - {label: Diffuser-KS25, planner: diffuser, overrides: {horizon: 256, kernel_size: 25, bf16: false}}
  - {label: HD, planner: hd, overrides: {horizon: 255, K: 15}}
references: [expert]
figures:
  # "HD is able to generate plans that cover all distinct paths [...] Diffuser has a much worse
  # coverage of the data distribution, but can be improved with a large kernel size."
  - kind: coverage
    labels: [HD, Diffuser-KS5, Diffuser-KS25]
    closer: [[HD, Diffuser-KS5], [Diffuser-KS25, Diffuser-KS5]]
  - {kind: budget}
notes:
  - "Caveat: the map is ours (the paper's figure is missing from its source and names no map): three 1-cell corridors of 12 cells each between the start (1, 1) and the goal (5, 9), ~235 noise-free expert steps each, so no route is favoured by the horizon (H 256; HD's plan covers 241 steps). The data shuttles between start and goal (`data_goals`) and sends each leg through the middle cell of a corridor drawn uniformly (`data_via`); its shares are counted from the data's states (the Data table and the data row of Figure 4's table). A route is the corridor whose middle cell an executed trajectory enters first before reaching the goal; `none`: it entered none (it failed to reach a corridor's middle)."
  - "Scales: the map has no D4RL reference returns, so the primary (D4RL-scale) table is empty; the own-scale table and the success rate are the ones to read. The figure's claims are the coverage verdicts (total variation distance to the data's route shares), not score claims; every number is at 8k updates (the cpu tier)."
  - "Run so far (2026-12-18): HD and the Expert only (`hdbench run fig4_coverage --only HD --threads 1`, then `--only Expert`). HD trained its high level at 32.9 and its low level at 12.2 s per 100 updates (1.0 core-hours with its evaluation; Cells) on a CPU without native bf16 (AMD EPYC, AVX2; one thread beside another job). HD's executed trajectories take all three routes, but not in the data's shares: 34 / 49 / 17% against the data's 33 / 33 / 34% (TV 0.17 [0.11, 0.26], Figure 4's table), favouring the middle corridor. The two Diffusers are not run: on that machine one fp32 training step at H 256 takes 3.3 s with kernel 5 and 13.6 s with kernel 25 (`python bench/unet.py --kernels 5 25 --horizon 256 --threads 1 --repeats 3 --precisions fp32`, beside two 1-thread jobs), ~5-7 and ~30 hours for 8k updates; the kernel-5 cell was started and stopped after 51 updates (2.1 s each). So both coverage verdicts stay missing until a GPU or a faster CPU trains them (in fp32, like HD)."
