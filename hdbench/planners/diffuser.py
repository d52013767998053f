"""Diffuser (Janner et al., 2022): one diffusion model over dense windows of H steps."""

from __future__ import annotations

import numpy as np

from hdbench.planners.base import DiffusionPlanner, component_spec
from hdbench.planners.components import DENSE, ComponentSpec


class DiffuserPlanner(DiffusionPlanner):
    """Plans x: (H, obs + act) conditioned on {0: start, H-1: goal at rest} (mazes) or {0: start}
    with value guidance (reward tasks). Kernel size is `config.kernel_size` (Figure 3 varies it)."""

    name = "diffuser"

    def specs(self) -> dict[str, ComponentSpec]:
        c = self.config
        spec = component_spec(
            c,
            DENSE,
            c.horizon,
            1,
            self.obs_dim,
            self.act_dim,
            with_actions=True,
            condition_goal=c.goal_conditioned,
        )
        return {"dense": spec}

    def _sample(self, starts: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """-> the kept plan per start (`sample_best`): x (N, H, obs + act)."""
        pins = self._pins(starts, goals, self.config.horizon - 1)
        return self.sample_best(self.components["dense"], pins)

    def plan(self, starts: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """starts: (N, obs_dim), goals: (N, obs_dim) or None -> state plans (N, H, obs_dim)."""
        return self._sample(starts, goals)[..., : self.obs_dim]

    def plan_actions(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """The kept plan's H actions from each observation: (N, H, act_dim)."""
        return self._sample(obs, goals)[..., self.obs_dim :]
