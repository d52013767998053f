# What the guide scale does to Table 2's cells on the CrossQ data. Table 2's first cells there
# ran at the cpu tier's guide scale (0.1; halfcheetah's 0.001) before gym_guide_select had chosen
# any, and every planner that acts through a dense diffusion model sat at or under its data's
# level. gym_guide_select's validation episodes then picked a smaller scale for Diffuser on
# hopper (the tier's 0.1 scored lowest of its four candidates). This suite tests that cause on Table 2's
# own episodes (env seeds 0-19, the same starts): the tier's scale against the chosen one, the
# same trained models (guidance changes sampling only: nothing trains here; on hopper-medium
# the model was trained again from the same config and data on a new machine: the Run note). The chosen cells are
# table2_gym's own (copied by key); the tier's are the cells table2_gym held before the choice.
# Not a paper claim: a test of one cause of the difference from the paper.
name: gym_guide_effect
description: "Gym guide scale: the cpu tier's against the one chosen on validation episodes, on Table 2's episodes (diagnostic)"
tier: cpu
dataset_learner: crossq
envs: [hopper-medium, walker2d-medium, hopper-medium-replay, walker2d-medium-replay]
seeds: [0]
episodes: 20
eval_checkpoints: [1.0]
baselines:
  # The `(chosen)` ones hold table2_gym's scales on these envs (gym_guide_select's choices; a
  # test checks it), so their cells are Table 2's own.
  - {label: Diffuser g0.1 (tier), planner: diffuser, overrides: {guide_scale: 0.1}, envs: [hopper-medium, walker2d-medium, hopper-medium-replay, walker2d-medium-replay]}
  - {label: Diffuser (chosen), planner: diffuser, overrides: {guide_scale: {hopper-medium: 0.0001, walker2d-medium: 0.0001, hopper-medium-replay: 0.01, walker2d-medium-replay: 0.001}}, envs: [hopper-medium, walker2d-medium, hopper-medium-replay, walker2d-medium-replay]}
  - {label: HD-DA g0.1 (tier), planner: hd_da, overrides: {guide_scale: 0.1}, envs: [walker2d-medium, hopper-medium-replay, walker2d-medium-replay]}
  - {label: HD-DA (chosen), planner: hd_da, overrides: {guide_scale: {walker2d-medium: 0.0001, hopper-medium-replay: 0.0001, walker2d-medium-replay: 0.001}}, envs: [walker2d-medium, hopper-medium-replay, walker2d-medium-replay]}
  - {label: SD-DA g0.1 (tier), planner: sd_da, overrides: {guide_scale: 0.1}, envs: [walker2d-medium, walker2d-medium-replay]}
  - {label: SD-DA (chosen), planner: sd_da, overrides: {guide_scale: {walker2d-medium: 0.0001, walker2d-medium-replay: 0.001}}, envs: [walker2d-medium, walker2d-medium-replay]}
  - {label: HD g0.1 (tier), planner: hd, overrides: {guide_scale: 0.1}, envs: [walker2d-medium, walker2d-medium-replay]}
  - {label: HD (chosen), planner: hd, overrides: {guide_scale: {walker2d-medium: 0.01, walker2d-medium-replay: 0.001}}, envs: [walker2d-medium, walker2d-medium-replay]}
claims:
  # Reproduced = the chosen scale scores higher than the tier's on the same episodes.
  - {better: Diffuser (chosen), worse: Diffuser g0.1 (tier)}
  - {better: HD-DA (chosen), worse: HD-DA g0.1 (tier)}
  - {better: SD-DA (chosen), worse: SD-DA g0.1 (tier)}
  - {better: HD (chosen), worse: HD g0.1 (tier)}
min_episodes: 20
notes:
  - "Caveat: the cells are on hdbench's CrossQ datasets (results/datasets/locomotion-cpu-s0.csv, each level beside D4RL's own score), not on D4RL's data; one training seed at the cpu tier's 8k updates. A diagnostic of why Table 2's dense planners sit at or under their data here, not a paper result: it can show what the tier's guide scale costs these models, not what it costs the paper's."
  - "Run (hand-written, 2026-12-24/25): nothing trains or evaluates here; `hdbench run gym_guide_effect --reuse-only` copies both sides by key. The tier's cells are the ones table2_gym evaluated at 0.1 before gym_guide_select had chosen; the chosen ones are table2_gym's re-evaluations of the same models on the same 20 env seeds (its run note gives both costs). hopper-medium-replay: Diffuser 5.9 at 0.1 against 25.1 at 0.01, every episode falling either way but at 157-302 steps instead of 12-174; HD-DA 10.6 at 0.1 against 13.5 at 0.0001. So on this dataset the tier's guide scale, not the dense model alone, holds Diffuser under its data's 14.1: at the scale chosen on validation episodes it is above it. HD-DA's three smaller scales were within their noise of one another on validation episodes (14.5-19.5, s.e. 4-8; 0.1 read 11.1), and the chosen one moves it less (the interval under Claims). hopper-medium (2026-12-24/25): Diffuser 30.4 at 0.1 against 46.5 at 0.0001 on the same 20 env seeds (every episode falls either way, at 153-475 steps against 289-853), now above its data's 35.2; the 0.0001 cell is table2_gym's re-evaluation on a model trained again on a new machine from the same config and data (gym_guide_select's notes), the 0.1 cell the first machine's. HD-DA has no pair there (its choice is the tier's own 0.1, so the two columns would be one cell; `envs:` limits its two columns to hopper-medium-replay). walker2d-medium-replay (2026-12-25): SD-DA 6.0 at 0.1 against 16.7 at 0.001, HD 3.1 at 0.1 against 17.8 at 0.001, on the same models (trained that day) and 20 env seeds. Diffuser and HD-DA there (2026-12-25, once their candidates had run): Diffuser 3.8 at 0.1 against 22.0 at 0.001 (its model trained again that day from the same config and data; the 0.1 cell is the earlier machine's), HD-DA 8.3 against 23.3 at 0.001, so all four planners move by +11 to +18 points there. walker2d-medium (2026-12-25, every model trained again that day; the 0.1 cells are the earlier machine's): Diffuser 5.9 at 0.1 against 5.3 at 0.0001 (a near-tie on validation episodes too: the scale does not explain its low score), SD-DA 12.7 against 14.4 at 0.0001, HD 14.2 against 15.1 at 0.01, HD-DA 15.1 against 19.6 at 0.0001. Not here yet: SD-DA and HD on the hopper rows and every planner on halfcheetah, until gym_guide_select has run there."
