"""Hierarchical Diffuser (HD) and HD-DA: SD subgoals refined by a low-level Diffuser.

The low level is a Diffuser on K+1-step segments whose two end states are pinned to consecutive
subgoals. All segments of all plans in a batch are sampled in one call.
"""

from __future__ import annotations

import numpy as np

from hdbench.planners.base import component_spec
from hdbench.planners.components import DENSE, ComponentSpec
from hdbench.planners.sparse import SparsePlanner, high_level_spec


class HierarchicalPlanner(SparsePlanner):
    """HD: high level = SD over states (shared weights with `sd`), low level on K+1 steps."""

    name = "hd"

    def specs(self) -> dict[str, ComponentSpec]:
        c = self.config
        low = component_spec(
            c,
            DENSE,
            c.K + 1,
            1,
            self.obs_dim,
            self.act_dim,
            with_actions=True,
            low_level=True,
            condition_goal=True,
        )
        return {
            "high": high_level_spec(c, self.obs_dim, self.act_dim, self.dense_actions),
            "low": low,
        }

    def segments(self, subgoals: np.ndarray) -> np.ndarray:
        """subgoals: (N, n, obs_dim) -> segments (N, n-1, K+1, obs+act), sampled in one batch.

        Segment i starts exactly at g_i and ends exactly at g_{i+1}; with `n_samples` > 1 each
        is the candidate the low level's J ranks first (`sample_best`).
        """
        n_plans, n, _ = subgoals.shape
        K = self.config.K
        starts = subgoals[:, :-1].reshape(-1, self.obs_dim)
        ends = subgoals[:, 1:].reshape(-1, self.obs_dim)
        low = self.sample_best(self.components["low"], {0: starts, K: ends})
        return low.reshape(n_plans, n - 1, K + 1, -1)

    def plan_full(
        self, starts: np.ndarray, goals: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """-> (subgoals (N, n, obs_dim), dense plan (N, (n-1)K + 1, obs + act))."""
        subgoals = self.subgoals(starts, goals)
        seg = self.segments(subgoals)
        # Consecutive segments share an endpoint: keep it once.
        body = seg[:, :, :-1].reshape(len(starts), -1, seg.shape[-1])
        return subgoals, np.concatenate([body, seg[:, -1, -1:]], axis=1)

    def plan(self, starts: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """Open loop: the concatenated segments' states, (N, (n-1)K + 1, obs_dim)."""
        return self.plan_full(starts, goals)[1][..., : self.obs_dim]

    def plan_actions(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """Closed loop: the kept subgoals, then only the first segment s_0 -> g_1 (ranked and
        guided by the low level's J where it has one); its K actions, (N, K, act_dim)."""
        subgoals = self.subgoals(obs, goals)
        first = self.segments(subgoals[:, :2])
        return first[:, 0, :-1, self.obs_dim :]


class HierarchicalDenseActionPlanner(HierarchicalPlanner):
    """HD-DA: HD with SD-DA as the high level."""

    name = "hd_da"
    dense_actions = True
