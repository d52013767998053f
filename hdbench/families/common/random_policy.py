"""Uniform random actions: the `random` reference of every reward and goal-reaching family."""

from __future__ import annotations

from typing import Any

import numpy as np


class UniformRandomPolicy:
    """Uniform random actions in [-1, 1] (D4RL's random reference)."""

    def __init__(self, act_dim: int, seed: int = 0) -> None:
        self.act_dim = act_dim
        self._rng = np.random.default_rng(seed)

    def act(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """obs: (N, obs_dim) -> (N, act_dim)."""
        return self._rng.uniform(-1.0, 1.0, size=(len(obs), self.act_dim))

    def plan_actions(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """obs: (N, obs_dim) -> (N, 1, act_dim)."""
        return self.act(obs, goals)[:, None]

    def get_state(self) -> dict[str, Any]:
        """The random state (a rollout saves it to resume from)."""
        return self._rng.bit_generator.state

    def set_state(self, state: dict[str, Any]) -> None:
        self._rng.bit_generator.state = state
