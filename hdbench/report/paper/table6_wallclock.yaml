# The paper's Table 6 (wall-clock, one NVIDIA RTX 8000 GPU, the released code's default settings):
# training seconds per 100 updates and seconds per complete plan at test time (Appendix
# "Wall Clock Comparison Details"). MuJoCo is Hopper-Medium-Expert (H 32; HD with K 4). Horizons
# (the appendix's "Wall-clock time H value" table): Diffuser 128 / 256 / 384 / 32, HD 120 / 255 /
# 390 / 32, K 15 on the mazes.
source: "Table 6 and Appendix F of Chen et al., Simple Hierarchical Planning with Diffusion (ICLR 2024)"
hardware: "one NVIDIA RTX 8000 GPU"
train_s_per_100_updates:
  HD: {umaze: 8.0, medium: 8.7, large: 8.6, hopper: 9.9}
  Diffuser: {umaze: 26.6, medium: 132.7, large: 119.7, hopper: 12.3}
plan_s:
  HD: {umaze: 0.8, medium: 3.1, large: 3.3, hopper: 1.0}
  Diffuser: {umaze: 1.1, medium: 9.9, large: 9.9, hopper: 1.3}
