# Tier defaults: the one place where budgets and per-family, per-env-group hyperparameters live.
# A suite names a tier and states only its overrides. Resolution order, later wins:
#   PlannerConfig defaults < planner < <flat|hierarchical> < families.<family>.planner
#   < families.<family>.<flat|hierarchical> < families.<family>.groups.<group>.<flat|hierarchical>
#   < suite baseline overrides < the cell's seed.
# Planner structure: `flat` is Diffuser; `hierarchical` is SD, SD-DA, HD, HD-DA (horizon = the
# training window span in dense steps, divisible by K; the high level sees horizon // K points).
# `families.<family>.eval` sets the evaluation protocol (mode: open | closed, replan_every,
# max_steps); a suite's `eval:` (or a baseline's) overrides it.

paper:
  # The official recipe (jannerm/diffuser maze2d branch; changchencc/Simple-Hierarchical-Planning-
  # with-Diffusion config/maze2d_{hl,ll}.py). 2M updates is ~12 days per Diffuser model here.
  description: "official hyperparameters (2M updates, batch 32, lr 2e-4, grad accumulation 2)"
  dataset_tier: paper
  episodes: 100
  eval_checkpoints: [0.125, 0.25, 0.5, 1.0]
  save_plans: 16
  planner:
    dim: 32
    dim_mults: [1, 4, 8]
    kernel_size: 5
    predict_epsilon: false
    batch_size: 32
    lr: 2.0e-4
    grad_accumulate: 2
    ema_decay: 0.995
    ema_start: 2000
    ema_every: 10
    train_steps: 2000000
    checkpoint_every: 250000
    bf16: false
  families:
    maze2d:
      eval: {mode: open}
      hierarchical:
        K: 15
        low_n_diffusion_steps: 128
        low_dim_mults: [1, 4, 8]
      groups:
        umaze:
          flat: {horizon: 128, n_diffusion_steps: 64}
          hierarchical: {horizon: 120, n_diffusion_steps: 64}
        medium:
          flat: {horizon: 256, n_diffusion_steps: 256}
          hierarchical: {horizon: 255, n_diffusion_steps: 256}
        large:
          flat: {horizon: 384, n_diffusion_steps: 256}
          hierarchical: {horizon: 390, n_diffusion_steps: 256}
    locomotion:
      # Diffuser's official locomotion config (jannerm/diffuser config/locomotion.py) and the
      # paper's K 4 for MuJoCo. HD's low level sees K + 1 = 5 steps.
      description: "official locomotion hyperparameters (H 32, T 20, 1M updates, J 200k, 64 guided samples per plan, re-planning every step)"
      eval: {mode: closed, replan_every: 1}
      episodes: 15
      eval_checkpoints: [1.0]
      save_plans: 0
      planner:
        horizon: 32
        n_diffusion_steps: 20
        dim_mults: [1, 2, 4, 8]
        action_weight: 10.0
        normalizer: gaussian
        clip_denoised: false
        goal_conditioned: false
        train_steps: 1000000
        checkpoint_every: 100000
        value_train_steps: 200000
        discount: 0.997
        termination_penalty: -100.0
        terminal_padding: true
        value_val_fraction: 0.1
        guide_scale: 0.1
        n_guide_steps: 2
        t_stopgrad: 2
        scale_grad_by_std: true
        # jannerm/diffuser's n_step_guided_p_sample moves x_t, then denoises it.
        guide_target: x_t
        n_samples: 64
      hierarchical:
        K: 4
        low_n_diffusion_steps: 20
        low_dim_mults: [1, 2]
      groups: &paper_loco_groups
        # The official per-dataset overrides.
        hopper-medium-expert:
          flat: {guide_scale: 0.0001, t_stopgrad: 4}
          hierarchical: {guide_scale: 0.0001, t_stopgrad: 4}
        halfcheetah-medium: &cheetah
          # H 4 is one jump of K 4, too short for a hierarchy: HD keeps H 32 there.
          flat: {horizon: 4, dim_mults: [1, 4, 8], guide_scale: 0.001, t_stopgrad: 4}
          hierarchical: {guide_scale: 0.001, t_stopgrad: 4}
        halfcheetah-medium-replay: *cheetah
        halfcheetah-medium-expert: *cheetah
        halfcheetah-expert: *cheetah
        halfcheetah-random: *cheetah
    kitchen:
      # Official: closed-loop HD-DA (Table 2; the appendix on planning with HD), K 4 (the
      # wall-clock appendix: "our default setting for RL tasks"). The rest is a guess: neither
      # the paper, nor its official code, nor Diffuser's states a kitchen config, so this is
      # Diffuser's official locomotion recipe (H 32, T 20, 1M updates, J 200k, 64 guided
      # samples, re-planning every step) without its termination penalty (a kitchen episode
      # terminates only when all four tasks are done, which is no failure; Minari's kitchen data
      # never terminate), at the guide scale the official grid starts with. Episodes per cell:
      # locomotion's 15.
      description: "paper's K 4 and closed loop; the rest Diffuser's locomotion recipe (H 32, T 20, 1M updates, J 200k, 64 guided samples, re-planning every step), a guess: no kitchen config is published"
      eval: {mode: closed, replan_every: 1}
      episodes: 15
      eval_checkpoints: [1.0]
      save_plans: 0
      planner:
        horizon: 32
        n_diffusion_steps: 20
        dim_mults: [1, 2, 4, 8]
        action_weight: 10.0
        normalizer: gaussian
        clip_denoised: false
        goal_conditioned: false
        train_steps: 1000000
        checkpoint_every: 100000
        value_train_steps: 200000
        discount: 0.997
        value_val_fraction: 0.1
        guide_scale: 0.1
        n_guide_steps: 2
        t_stopgrad: 2
        scale_grad_by_std: true
        guide_target: x_t
        n_samples: 64
      hierarchical:
        K: 4
        low_n_diffusion_steps: 20
        low_dim_mults: [1, 2]

    antmaze:
      # Official (the paper's appendix): H 225 / 255 / 450 for U-Maze / Medium / Large, K 15, and
      # closed-loop planning for AntMaze (re-planning every step, its Algorithm "Hierarchical
      # Planning"). The rest is a guess: neither the paper nor its official code states an
      # AntMaze config, so it is the maze2d recipe (T 64 on U-Maze, 256 on Medium and Large, HD's
      # low level T 128, 2M updates, goal conditioned, no value guidance: Table 1's HD), and
      # Diffuser plans the same horizons as HD (the paper does not give Diffuser's). Episodes per
      # cell: the maze2d tier's 100.
      description: "paper's H 225 / 255 / 450, K 15, closed loop re-planning every step; the rest the maze2d recipe (a guess: no AntMaze config is published)"
      eval: {mode: closed, replan_every: 1}
      episodes: 100
      eval_checkpoints: [1.0]
      save_plans: 0
      hierarchical:
        K: 15
        low_n_diffusion_steps: 128
        low_dim_mults: [1, 4, 8]
      groups:
        antmaze-umaze:
          flat: {horizon: 225, n_diffusion_steps: 64}
          hierarchical: {horizon: 225, n_diffusion_steps: 64}
        antmaze-medium:
          flat: {horizon: 255, n_diffusion_steps: 256}
          hierarchical: {horizon: 255, n_diffusion_steps: 256}
        antmaze-large:
          flat: {horizon: 450, n_diffusion_steps: 256}
          hierarchical: {horizon: 450, n_diffusion_steps: 256}

cpu:
  # Provisional (issue 6 tunes it): the paper's horizons and K, cut updates and diffusion steps.
  # Issue 6's budget: every planner gets 8k updates (as the paper gives all the same count);
  # 2 training seeds of Diffuser, SD and HD on the three mazes are estimated at 6-7 core-hours
  # from the update rates measured here (1 torch thread per process, two processes side by side). bf16 autocast only for Diffuser: it halves
  # the cost of H128-H384 windows, while on HD's 8-26-point and 16-step models it is slower
  # (measured: 95 vs 68 ms per update on 8 points, 44 vs 36 on 16 steps, 126 vs 274 on H128).
  description: "2-core CPU budget: paper horizons and K, T 64 (HD low level 32), 8k updates, bf16 for Diffuser only"
  dataset_tier: cpu
  episodes: 100
  eval_checkpoints: [0.125, 0.25, 0.5, 1.0]
  save_plans: 16
  planner:
    dim: 32
    dim_mults: [1, 4, 8]
    kernel_size: 5
    predict_epsilon: false
    n_diffusion_steps: 64
    batch_size: 32
    lr: 2.0e-4
    grad_accumulate: 1
    # One run keeps four weight averages (raw weights, and windows of ~200, ~1000 and ~2000
    # updates); ema_decay / ema_every pick the one that plans, without retraining. The pick,
    # measured (suites/ema_umaze.yaml, reports/ema_umaze): the ~200-update window. The official
    # ~2000-update one lags at this budget (U-Maze, D4RL scale, 8k updates: Diffuser 108.7 vs
    # 119.4; at 2k updates HD 103.8 vs 127.8), raw weights are noisier (HD 115.1 at 8k).
    ema_decay: 0.995
    ema_start: 1000
    ema_every: 1
    ema_tracked: [[0.995, 10], [0.999, 1], [0.995, 1], [0.0, 1]]
    train_steps: 8000
    checkpoint_every: 1000
    bf16: true
  families:
    maze2d:
      eval: {mode: open}
      hierarchical:
        K: 15
        low_n_diffusion_steps: 32
        bf16: false
      groups:
        umaze:
          flat: {horizon: 128}
          hierarchical: {horizon: 120}
        medium:
          flat: {horizon: 256}
          hierarchical: {horizon: 255}
        large:
          flat: {horizon: 384}
          hierarchical: {horizon: 390}
    locomotion:
      # The official architecture at a CPU budget. Planning is the expensive part (a guided
      # 64-sample plan at H 32 costs ~3.4 s on one core, one per env step): 8 samples, and each
      # plan's first 4 actions executed before re-planning (HD-DA's low-level segment holds K = 4
      # actions), for every planner alike. Issue 13 measures these cuts against the official
      # setting.
      description: "2-core CPU budget: official architecture (H 32, T 20, K 4), 8k updates (J 4k), 8 guided samples per plan ranked by J, 4 actions executed per plan"
      eval: {mode: closed, replan_every: 4}
      episodes: 10
      eval_checkpoints: [1.0]
      save_plans: 0
      planner:
        horizon: 32
        n_diffusion_steps: 20
        dim_mults: [1, 2, 4, 8]
        action_weight: 10.0
        normalizer: gaussian
        clip_denoised: false
        goal_conditioned: false
        bf16: false
        train_steps: 8000
        value_train_steps: 4000
        discount: 0.997
        termination_penalty: -100.0
        terminal_padding: true
        value_val_fraction: 0.1
        guide_scale: 0.1
        n_guide_steps: 2
        t_stopgrad: 2
        scale_grad_by_std: true
        n_samples: 8
      hierarchical:
        K: 4
        low_n_diffusion_steps: 20
        low_dim_mults: [1, 2]
        bf16: false
      groups: *paper_loco_groups
    kitchen:
      # A guess, like the paper tier's kitchen section it cuts: locomotion's cpu budget (8k
      # updates, J 4k, 8 guided samples, 4 actions executed per plan), for every planner alike.
      # Needs the Minari data (suite `dataset:`): kitchen has no generated data at this tier.
      description: "2-core CPU budget: H 32, T 20, K 4, 8k updates (J 4k), 8 guided samples per plan ranked by J, 4 actions executed per plan (a guess: no kitchen config is published)"
      eval: {mode: closed, replan_every: 4}
      episodes: 10
      eval_checkpoints: [1.0]
      save_plans: 0
      planner:
        horizon: 32
        n_diffusion_steps: 20
        dim_mults: [1, 2, 4, 8]
        action_weight: 10.0
        normalizer: gaussian
        clip_denoised: false
        goal_conditioned: false
        bf16: false
        train_steps: 8000
        value_train_steps: 4000
        discount: 0.997
        value_val_fraction: 0.1
        guide_scale: 0.1
        n_guide_steps: 2
        t_stopgrad: 2
        scale_grad_by_std: true
        n_samples: 8
      hierarchical:
        K: 4
        low_n_diffusion_steps: 20
        low_dim_mults: [1, 2]
        bf16: false

    antmaze:
      # The maze2d cpu recipe (8k updates, T 64, HD's low level T 32, bf16 for Diffuser only) at
      # the paper's horizons and K. Closed loop like the paper, but re-planning every 15 steps
      # rather than every step, for every planner alike: HD executes its first low-level segment
      # (K = 15 actions), Diffuser its plan's first 15 actions (the measured plan costs are in
      # the table1_antmaze suite's notes). 50 episodes per cell, one checkpoint evaluated: a
      # closed-loop AntMaze evaluation is 50 x 700-1000 env steps and ~50-70 plan calls.
      description: "2-core CPU budget: paper H 225 / 255 / 450 and K 15, T 64 (HD low level 32), 8k updates, closed loop re-planning every 15 steps (paper: every step), 50 episodes"
      eval: {mode: closed, replan_every: 15}
      episodes: 50
      eval_checkpoints: [1.0]
      save_plans: 0
      hierarchical:
        K: 15
        low_n_diffusion_steps: 32
        bf16: false
      groups:
        antmaze-umaze:
          flat: {horizon: 225}
          hierarchical: {horizon: 225}
        antmaze-medium:
          flat: {horizon: 255}
          hierarchical: {horizon: 255}
        antmaze-large:
          flat: {horizon: 450}
          hierarchical: {horizon: 450}

smoke:
  # Proves the pipeline end to end in minutes; its scores mean nothing.
  description: "pipeline check only: 200 updates, T 8, dim 16; scores are not meaningful"
  dataset_tier: smoke
  episodes: 10
  eval_checkpoints: [0.5, 1.0]
  save_plans: 8
  planner:
    dim: 16
    dim_mults: [1, 2, 4]
    kernel_size: 5
    n_diffusion_steps: 8
    batch_size: 16
    train_steps: 200
    checkpoint_every: 100
    ema_start: 50
    ema_every: 10
  families:
    maze2d:
      eval: {mode: open}
      hierarchical:
        K: 15
        low_n_diffusion_steps: 8
        low_dim_mults: [1, 2]
      groups:
        umaze:
          flat: {horizon: 128}
          hierarchical: {horizon: 120}
        medium:
          flat: {horizon: 256}
          hierarchical: {horizon: 255}
        large:
          flat: {horizon: 384}
          hierarchical: {horizon: 390}
    locomotion:
      description: "pipeline check only: 60 updates, T 4, H 8, 40-step episodes; scores are not meaningful"
      eval: {mode: closed, replan_every: 4, max_steps: 40}
      episodes: 3
      eval_checkpoints: [1.0]
      save_plans: 0
      planner:
        horizon: 8
        n_diffusion_steps: 4
        dim_mults: [1, 2]
        action_weight: 10.0
        normalizer: gaussian
        clip_denoised: false
        goal_conditioned: false
        train_steps: 60
        checkpoint_every: 30
        ema_start: 10
        value_train_steps: 30
        discount: 0.997
        termination_penalty: -100.0
        terminal_padding: true
        value_val_fraction: 0.1
        guide_scale: 0.1
        n_samples: 2
      hierarchical:
        K: 4
        low_n_diffusion_steps: 4
        low_dim_mults: [1, 2]
    kitchen:
      # The synthetic kitchen data (scripted, 160 steps) through every stage in seconds.
      description: "pipeline check only: synthetic data, 20 updates, T 4, H 8, 8-step episodes; scores are not meaningful"
      eval: {mode: closed, replan_every: 4, max_steps: 8}
      episodes: 2
      eval_checkpoints: [1.0]
      save_plans: 0
      planner:
        horizon: 8
        n_diffusion_steps: 4
        dim_mults: [1, 2]
        action_weight: 10.0
        normalizer: gaussian
        clip_denoised: false
        goal_conditioned: false
        train_steps: 20
        checkpoint_every: 10
        ema_start: 5
        value_train_steps: 10
        discount: 0.997
        value_val_fraction: 0.1
        guide_scale: 0.1
        n_samples: 2
      hierarchical:
        K: 4
        low_n_diffusion_steps: 4
        low_dim_mults: [1, 2]
    antmaze:
      # A 400-step goal-reaching SAC and a 1000-step dataset through every stage in seconds.
      description: "pipeline check only: 400-step goal-reaching SAC, 1000-step data, 20 updates, T 4, H 16 (HD 30, K 15), 10-step episodes; scores are not meaningful"
      eval: {mode: closed, replan_every: 5, max_steps: 10}
      episodes: 2
      eval_checkpoints: [1.0]
      save_plans: 0
      planner:
        dim_mults: [1, 2]
        n_diffusion_steps: 4
        train_steps: 20
        checkpoint_every: 10
        ema_start: 5
      hierarchical:
        K: 15
        low_n_diffusion_steps: 4
        low_dim_mults: [1, 2]
      groups:
        antmaze-umaze:
          flat: {horizon: 16}
          hierarchical: {horizon: 30}
        antmaze-medium:
          flat: {horizon: 16}
          hierarchical: {horizon: 30}
        antmaze-large:
          flat: {horizon: 16}
          hierarchical: {horizon: 30}
