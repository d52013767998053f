"""Maze2D's controllers: Diffuser's plan-following controller and the reference policies (the
waypoint expert of `hdbench.families.common.waypoints`, uniform random, steer straight at the
goal).
"""

from __future__ import annotations

import numpy as np

from hdbench.families.common.maze_maps import MazeSpec
from hdbench.families.common.waypoints import WaypointExpert


def goal_observation(goals: np.ndarray) -> np.ndarray:
    """goals: (N, 2) positions -> (N, 4) goal observations at rest (what planners pin)."""
    goals = np.asarray(goals)
    return np.concatenate([goals, np.zeros_like(goals)], axis=-1).astype(np.float32)


def follow_plan(obs: np.ndarray, waypoints: np.ndarray) -> np.ndarray:
    """Diffuser's maze controller. obs: (N, 4), waypoints: (N, 4) -> actions (N, 2) in [-1, 1]."""
    action = (waypoints[:, :2] - obs[:, :2]) + (waypoints[:, 2:4] - obs[:, 2:4])
    return np.clip(action, -1.0, 1.0)


class _ClosedLoopOnly:
    def plan(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        raise NotImplementedError(
            f"{type(self).__name__} is closed loop: evaluate it in closed loop"
        )


class ExpertPolicy(_ClosedLoopOnly):
    """The waypoint expert (noise-free by default: D4RL's reference controller had no noise)."""

    def __init__(self, spec: MazeSpec, noise_std: float = 0.0, seed: int = 0) -> None:
        self._expert = WaypointExpert(spec, noise_std=noise_std)
        self._rng = np.random.default_rng(seed)

    def act(self, obs: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """obs: (N, 4), goals: (N, 4) goal observations -> (N, 2)."""
        return self._expert(obs, np.asarray(goals)[:, :2], self._rng)


class RandomPolicy(_ClosedLoopOnly):
    """Uniform random actions in [-1, 1] (D4RL's ref_min)."""

    def __init__(self, act_dim: int = 2, seed: int = 0) -> None:
        self.act_dim = act_dim
        self._rng = np.random.default_rng(seed)

    def act(self, obs: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """obs: (N, obs_dim) -> (N, act_dim)."""
        return self._rng.uniform(-1.0, 1.0, size=(len(obs), self.act_dim))


class StraightToGoalPolicy(_ClosedLoopOnly):
    """No planning: steer straight at the goal, a = (goal - pos) - vel. A planner scoring below
    this is worse than not planning."""

    def act(self, obs: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """obs: (N, 4), goals: (N, 4) goal observations -> (N, 2)."""
        return np.clip((np.asarray(goals)[:, :2] - obs[:, :2]) - obs[:, 2:4], -1.0, 1.0)
