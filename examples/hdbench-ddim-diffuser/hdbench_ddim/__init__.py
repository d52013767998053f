"""Diffuser sampled by deterministic DDIM over a few of its diffusion steps, by default.

A fair, simple baseline the paper does not report: the same model as Diffuser (same config, so
the same component keys: it reuses Diffuser's trained weights when a suite runs both), but each
plan costs `FEW_STEPS` denoising passes instead of `n_diffusion_steps`. It asks whether HD's gain
over Diffuser survives a cheaper sampler rather than comes from it.

The factory is a function so that this module imports nothing heavy: hdbench reads `structure`
and `tasks` from it when a suite names the plugin, and torch is imported only when a planner is
built. Value guidance needs DDPM sampling in hdbench, so it serves goal tasks (mazes) only.
"""

from __future__ import annotations

from typing import Any

# Denoising passes per plan when the suite does not set `sample_steps` itself.
FEW_STEPS = 4


def ddim_diffuser(config: Any, obs_dim: int, act_dim: int, device: str = "cpu") -> Any:
    """A `DiffuserPlanner` for `config` whose plans use DDIM over `FEW_STEPS` steps unless the
    suite set `sample_steps`. Plans: (N, horizon, obs_dim); actions: (N, horizon, act_dim)."""
    from hdbench.planners.diffuser import DiffuserPlanner

    if config.sample_steps is None:
        # Not a validation bypass: `sample_steps` is a sampling knob the config already allows.
        config = config.model_copy(update={"sample_steps": FEW_STEPS})
    return DiffuserPlanner(config, obs_dim=obs_dim, act_dim=act_dim, device=device)


# What hdbench reads before building (hdbench.planners.plugins): Diffuser's tier defaults.
ddim_diffuser.structure = "flat"  # type: ignore[attr-defined]
ddim_diffuser.tasks = ("goal",)  # type: ignore[attr-defined]
