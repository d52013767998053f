# Why HD fails table5_ood's test tasks at the cpu tier (0 of 400 episodes reach the goal, the
# paper: all): its open-loop plans do join the two diagonals through the centre (cosine
# similarity to the optimal paths 0.973, the paper 0.98) but are jagged and cross walls (MSE
# 1454, the paper 198; Figure 6 there), so the controller that follows them gets stuck. Does
# re-planning from where the agent is recover the goal? The same HD models as table5_ood's
# (evaluation settings are not part of a model's key: nothing trains here), its first 100
# episodes (env seeds 0-99: the same starts, goals and tasks), open loop against closed loop
# re-planning every 50 steps. Not a paper claim: a test of one cause of the difference.
name: table5_ood_replan
description: "Compositional OOD maze: HD open loop against re-planning every 50 steps (diagnostic for Table 5)"
tier: cpu
envs: [maze2d-ood]
seeds: [0]
episodes: 100
eval_checkpoints: [1.0]
save_plans: 32
baselines:
  - {label: HD, planner: hd, overrides: {horizon: 255, K: 15, val_fraction: 0.1}}
  - {label: HD R50, planner: hd, overrides: {horizon: 255, K: 15, val_fraction: 0.1}, eval: {mode: closed, replan_every: 50}}
claims:
  # Reproduced = re-planning reaches the goal more often than the open-loop plan.
  - {better: HD R50, worse: HD, metric: reached}
notes:
  - "Run (2026-12-18, `hdbench run table5_ood_replan --threads 1`, on table5_ood's HD models; 100 episodes, the first 100 of table5_ood's): open loop 0 of 100 episodes reach the goal (as in table5_ood, 0 of 400); re-planning every 50 steps 1 of 100 (+0.010 [+0.000, +0.030], inconclusive). Re-planning from where the agent is does not recover the goal at this budget. Evaluation: 58 s open loop, 302 s re-planning (6 plans per episode)."
  - "Caveat: one training seed at the cpu tier's updates, on hdbench's own OOD map (table5_ood's caveat says how it was designed from the paper's text). A diagnostic of why HD fails table5_ood's test tasks here, not a paper result: it can show whether re-planning changes that, not what the paper's models would do."
