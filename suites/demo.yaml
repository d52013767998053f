# The demo: HD vs Diffuser on Maze2D U-Maze after 1k updates, at the cpu tier's recipe, end to end
# in minutes (data, training, evaluation, report, MLflow). A model's key leaves out its budget, so
# HD's model is the first 1k updates of Table 1's (same data, config and seed): a later
# `hdbench run table1_maze2d` continues it instead of starting again. Diffuser trains in fp32,
# not the tier's bf16, so the demo does not stall on CPUs that emulate bf16 (README, "bf16
# and your CPU"); its model is the demo's own.
name: demo
description: "HD vs Diffuser on Maze2D U-Maze after 1k updates (cpu-tier recipe, one seed)"
tier: cpu
envs: [maze2d-umaze]
seeds: [0]
eval_checkpoints: [0.5, 1.0]
baselines:
  - {label: Diffuser, planner: diffuser, overrides: {train_steps: 1000, bf16: false}}
  - {label: HD, planner: hd, overrides: {train_steps: 1000}}
references: [expert, random, straight]
paper_source: "Table 1 (after 2M updates)"
paper:
  maze2d-umaze: {Diffuser: "113.9 ± 3.1", HD: "128.4 ± 3.6"}
claims:
  - {better: HD, worse: Diffuser}
floors:
  - {rows: [maze2d-umaze], labels: [HD], above: Straight-to-goal}
figures:
  - {kind: budget}
  - {kind: plans}
notes:
  - "Caveat: 1k updates is 0.05% of the paper's 2M; the demo shows how much sooner HD plans well, not where either planner ends up. Table 1's committed run (reports/table1_maze2d) trains both to 8k updates on all three mazes."
