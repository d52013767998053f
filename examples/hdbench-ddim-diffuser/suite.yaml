# The plugin example (`make example-plugin`): a planner from an installed distribution beside
# the built-in Diffuser and HD, on Maze2D U-Maze at the smoke tier (a pipeline check: 200
# updates, tiny networks; its scores mean nothing). DDIM Diffuser shares Diffuser's trained
# model (same config), so it adds evaluation only. Results and report are git-ignored.
name: example_plugin
description: "plugin example: DDIM Diffuser (hdbench-ddim-diffuser) beside Diffuser and HD"
tier: smoke
envs: [maze2d-umaze]
seeds: [0]
eval_checkpoints: [1.0]
baselines:
  - {label: Diffuser, planner: diffuser}
  - {label: DDIM Diffuser, planner: ddim_diffuser}
  - {label: HD, planner: hd}
references: [straight]
claims:
  - {better: HD, worse: DDIM Diffuser}
notes:
  - "Smoke tier: proves a plugin planner runs, is recorded with its distribution and version, and is reported beside the built-ins; the numbers are not results."
