# Table 2's FrankaKitchen rows: Diffuser and HD-DA (value guided, closed loop) on D4RL's
# kitchen-partial and kitchen-mixed, trained on Minari's ports of D4RL's human demonstrations.
# Those cannot be generated here: `minari download D4RL/kitchen/partial-v2` and
# `minari download D4RL/kitchen/mixed-v2` (network, minari[hf]) first; until then `hdbench run`
# stops at validation naming the missing id, and `hdbench report` shows the rows as "needs the
# Minari dataset". With the data present, `make reproduce-table2_kitchen` runs and reports them.
name: table2_kitchen
description: "Kitchen Partial / Mixed at the cpu tier: Diffuser and HD-DA (value guided, closed loop) on Minari's D4RL data"
tier: cpu
envs: [kitchen-partial, kitchen-mixed]
seeds: [0]
dataset:
  kitchen-partial: D4RL/kitchen/partial-v2
  kitchen-mixed: D4RL/kitchen/mixed-v2
baselines:
  - {label: Diffuser, planner: diffuser}
  - {label: HD-DA, planner: hd_da}
rows:
  - {id: kitchen-partial, label: Kitchen Partial, envs: [kitchen-partial]}
  - {id: kitchen-mixed, label: Kitchen Mixed, envs: [kitchen-mixed]}
  - {id: kitchen-average, label: Average, envs: [kitchen-partial, kitchen-mixed]}
paper_source: "Table 2 (Kitchen rows: 5 planning seeds; Average is the mean of the two)"
paper:
  kitchen-partial: {Diffuser: "56.2 ± 5.4", HD-DA: "73.3 ± 1.4"}
  kitchen-mixed: {Diffuser: "50.0 ± 8.8", HD-DA: "71.7 ± 2.7"}
  kitchen-average: {Diffuser: 53.1, HD-DA: 72.5}
claims:
  - {better: HD-DA, worse: Diffuser}
notes:
  - "Score: D4RL's kitchen scale, 25 per task completed of the env's four (partial: microwave, kettle, light switch, slide cabinet; mixed: microwave, kettle, bottom burner, light switch), in FrankaKitchen-v1 with 280-step episodes; planners see Minari's 59-d observation (robot and object positions and velocities), not D4RL's 60-d one (positions and the constant goal)."
  - "cpu tier, one training seed (as the Gym suites here): 8k updates (J 4k), 8 guided samples per plan, 4 actions executed per plan, 10 episodes. Neither the paper nor the official code publishes a kitchen config: the tiers' kitchen settings are Diffuser's locomotion recipe with the paper's K 4 (suites/tiers.yaml says which values are official)."
  - "Caveat: not run: its datasets are Minari's D4RL kitchen demonstrations, which must be downloaded (`minari download`, ids under the Table) and cannot be generated offline; until then the report holds the paper's values and no result of ours."
