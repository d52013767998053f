"""Sparse Diffuser (SD, every K-th state) and SD with dense actions (SD-DA), used standalone.

SD over states is exactly HD's high level (same component spec, so the same trained weights).
As a standalone maze planner, SD's subgoals become the controller's waypoints: the plan holds
subgoal g_{i+1} as the waypoint for steps iK .. (i+1)K - 1, so the controller targets the next
subgoal and advances every K steps. Advancing by time rather than on arrival keeps SD's plan the
same length and timing as HD's and keeps evaluation open loop (one batched plan call), so SD and
HD differ only in the low level that fills in each jump.
"""

from __future__ import annotations

import numpy as np

from hdbench.errors import ConfigError
from hdbench.planners.base import DiffusionPlanner, component_spec
from hdbench.planners.components import SPARSE, SPARSE_DA, ComponentSpec


def n_points(horizon: int, K: int) -> int:
    """High-level points for a window of `horizon` dense steps (the official code's H // K)."""
    return horizon // K


def high_level_spec(config, obs_dim: int, act_dim: int, dense_actions: bool) -> ComponentSpec:
    """The sparse component shared by SD/HD (states, optionally actions) and SD-DA/HD-DA."""
    # `planners.check` has made sure the horizon holds at least 2 jumps of K.
    n = n_points(config.horizon, config.K)
    kind = SPARSE_DA if dense_actions else SPARSE
    return component_spec(
        config,
        kind,
        n,
        config.K,
        obs_dim,
        act_dim,
        with_actions=config.sparse_actions and not dense_actions,
        condition_goal=config.goal_conditioned,
    )


def expand_subgoals(subgoals: np.ndarray, K: int) -> np.ndarray:
    """subgoals: (N, n, obs_dim) -> per-step waypoints (N, (n-1)K + 1, obs_dim).

    Entry t holds subgoal ceil(t / K), so the controller (waypoint = plan[t + 1]) aims at
    g_{i+1} during steps iK .. (i+1)K - 1.
    """
    n = subgoals.shape[1]
    t = np.arange((n - 1) * K + 1)
    return subgoals[:, -(-t // K)]


class SparsePlanner(DiffusionPlanner):
    """SD: a Diffuser over s_0, s_K, ..., conditioned on start and goal."""

    name = "sd"
    dense_actions = False

    def specs(self) -> dict[str, ComponentSpec]:
        return {
            "high": high_level_spec(self.config, self.obs_dim, self.act_dim, self.dense_actions)
        }

    @property
    def n_points(self) -> int:
        return n_points(self.config.horizon, self.config.K)

    def sample_high(self, starts: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """-> the kept high-level plan per start (`sample_best`, ranked by the high level's J):
        x (N, n_points, feature_dim), observations first."""
        pins = self._pins(starts, goals, self.n_points - 1)
        return self.sample_best(self.components["high"], pins)

    def subgoals(self, starts: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """(N, n_points, obs_dim): g_0 = start, ..., g_{n-1} = goal (when goal-conditioned)."""
        return self.sample_high(starts, goals)[..., : self.obs_dim]

    def plan(self, starts: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """Per-step waypoints (N, (n-1)K + 1, obs_dim) built from the subgoals."""
        return expand_subgoals(self.subgoals(starts, goals), self.config.K)

    def plan_actions(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """SD: the kept plan's first action a_0, (N, 1, act_dim); the next sparse action is K
        steps away, so nothing else of the plan is executable. SD-DA overrides it."""
        if not self.config.sparse_actions:
            raise ConfigError(
                "SD over states carries no actions for closed-loop control; "
                "set `sparse_actions: true` or use sd_da"
            )
        x = self.sample_high(obs, goals)
        return x[:, :1, self.obs_dim : self.obs_dim + self.act_dim]


class SparseDenseActionPlanner(SparsePlanner):
    """SD-DA: sparse states with the K dense actions of each jump on the feature axis."""

    name = "sd_da"
    dense_actions = True

    def plan_actions(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """The K dense actions of the kept plan's first jump, s_0 -> s_K: (N, K, act_dim)."""
        x = self.sample_high(obs, goals)
        return x[:, 0, self.obs_dim :].reshape(len(x), self.config.K, self.act_dim)
