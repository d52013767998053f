# Figure 3: Diffuser's score against its kernel size, with SD and HD as horizontal lines.
# Paper values are read off the figure's plotted coordinates (averages over the three mazes).
# The cpu tier runs U-Maze only (both panels: Multi2D evaluates the Maze2D models): a Diffuser's
# training cost grows with its kernel (kernel 31 ~5x kernel 5), and the four new kernels on
# U-Maze alone cost ~6 core-hours at 8k updates (23 s per 100 updates for kernel 5 here); Medium
# and Large would add ~2x and ~3x that. Add them to `envs` and `rows` to run them.
name: fig3_kernel
description: "Impact of kernel size on Diffuser (paper Figure 3, Maze2D and Multi2D panels)"
tier: cpu
envs: [maze2d-umaze, multi2d-umaze]
seeds: [0]
baselines:
  - {label: Diffuser-KS5, planner: diffuser, overrides: {kernel_size: 5}}
  - {label: Diffuser-KS13, planner: diffuser, overrides: {kernel_size: 13}}
  - {label: Diffuser-KS19, planner: diffuser, overrides: {kernel_size: 19}}
  - {label: Diffuser-KS25, planner: diffuser, overrides: {kernel_size: 25}}
  - {label: Diffuser-KS31, planner: diffuser, overrides: {kernel_size: 31}}
  - {label: SD, planner: sd}
  - {label: HD, planner: hd}
rows:
  # Labels say what each value is: ours run U-Maze only, the paper's are its three-maze averages.
  - {id: maze2d, label: "Maze2D (ours: U-Maze; paper: 3-maze average)", envs: [maze2d-umaze]}
  - {id: multi2d, label: "Multi2D (ours: U-Maze; paper: 3-maze average)", envs: [multi2d-umaze]}
paper_source: "Figure 3 (plotted coordinates: averages over U-Maze, Medium and Large; ours are U-Maze only)"
paper:
  maze2d:
    {Diffuser-KS5: 119.5, Diffuser-KS13: 130.4, Diffuser-KS19: 133.3, Diffuser-KS25: 136.3,
     Diffuser-KS31: 131.4, SD: 132.5, HD: 139.9}
  multi2d:
    {Diffuser-KS5: 129.4, Diffuser-KS13: 139.6, Diffuser-KS19: 141.2, Diffuser-KS25: 142.9,
     Diffuser-KS31: 141.6, SD: 145.4, HD: 149.9}
# "Diffuser's performance generally improves as the kernel size increases up to a certain
# threshold [...] Its best performance is comparable to SD, but remains inferior to HD": the
# paper's best kernel is 25 on both panels, and 31 falls below it.
claims:
  - {better: Diffuser-KS25, worse: Diffuser-KS5}
  - {better: Diffuser-KS13, worse: Diffuser-KS5}
  - {better: Diffuser-KS25, worse: Diffuser-KS31}
  - {better: HD, worse: Diffuser-KS25}
figures:
  - {kind: param, field: kernel_size,
     labels: [Diffuser-KS5, Diffuser-KS13, Diffuser-KS19, Diffuser-KS25, Diffuser-KS31]}
  - {kind: budget}
notes:
  - "Caveat: one training seed, U-Maze only, 8k updates (the paper: 2M), 100 episodes per cell on env seeds 0-99 shared by every column (the claims are paired). Diffuser-KS5, SD and HD are Table 1's cells, copied from results/table1_maze2d (same cell keys); Multi2D evaluates the Maze2D models, so each kernel trains one model."
  - "Finding (kernel 13): at 8k updates kernel 13 scores below kernel 5 on both panels (claims table), not above it as in the paper. Both kernels' budget curves stay near 0-10 up to 4k updates and jump by 8k (kernel 5 to 119.4, kernel 13 to 105.9), so at 8k the larger, slower-to-train kernel may only be behind in learning; not tested (a longer budget for both kernels would test it)."
  - "Compute on a CPU without native bf16 (2026-12-17: AMD EPYC, AVX2 only): torch emulates this tier's bf16 autocast there, and the harness stops such cells before training (README, 'bf16 and your CPU'). Measured per training step (batch 32, H 128, one thread beside another job, with bench/unet.py's timing functions; `bench/unet.py --kernels 5 19 25 --threads 1` times the same): kernel 5 1.0 s fp32 / 12.5 s bf16, kernel 19 2.9 s / 42.2 s, kernel 25 3.9 s / 60.2 s. At 8k updates kernels 19 and 25 would take ~6.5 and ~8.6 hours in fp32 (kernel 31 ~11, extrapolated), each more than a session, and in fp32 they would differ from kernels 5 and 13 (bf16) in precision too; so they wait for a machine with native bf16, or a GPU."
  - "Compute (one thread per cell): kernel 13 trained in 4,211 s (52.5 s per 100 updates, beside a sweep on the other core) and took 212 s + 215 s to evaluate (Maze2D, Multi2D); table1_maze2d's kernel-5 model records 23.1 s per 100 updates, measured on an earlier machine. The copied cells cost nothing here."
  - "Which SD: the SD line is the waypoint SD (as in table1_maze2d: states only, its subgoals handed to the maze controller as waypoints), not the paper's closed-loop SD of section 3.1; reports/sd_variants compares the two."
