"""Batched evaluation of any `Policy` in a maze: open loop, closed loop (`act`), or re-planning.

Open loop (Diffuser's maze2d protocol): one batched `plan` call for all N episodes, then Diffuser's
controller a = (wp_xy - s_xy) + (wp_v - s_v) with wp = plan[t + 1]; once the plan is used up the
waypoint is the goal with zero velocity. Closed loop calls `act` every step. Re-planning calls
`plan` every `replan_every` steps and follows each plan from the step it was made.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np

from hdbench.data.mazes import WaypointExpert
from hdbench.envs.maze2d import MazeBatch, MazeSpec
from hdbench.planners.base import Policy

Mode = Literal["open", "closed", "replan"]


@dataclass
class EpisodeRecord:
    """One evaluation episode. `first_at_goal` is the first step rewarded, or -1."""

    episode: int
    seed: int
    start_x: float
    start_y: float
    goal_x: float
    goal_y: float
    ret: float
    score: float
    reached_goal: bool
    first_at_goal: int

    def to_dict(self) -> dict:
        return asdict(self)


def follow_plan(obs: np.ndarray, waypoints: np.ndarray) -> np.ndarray:
    """Diffuser's maze controller. obs: (N, 4), waypoints: (N, 4) -> actions (N, 2) in [-1, 1]."""
    action = (waypoints[:, :2] - obs[:, :2]) + (waypoints[:, 2:4] - obs[:, 2:4])
    return np.clip(action, -1.0, 1.0)


def _waypoints(plans: np.ndarray, k: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """plans: (N, L, obs_dim), k: (N,) step index into each plan -> (N, 4) waypoint plan[k + 1],
    or the goal with zero velocity past the plan's end."""
    n, length = plans.shape[:2]
    nxt = k + 1
    inside = nxt < length
    wp = np.zeros((n, 4))
    wp[:, :2] = goals
    rows = np.flatnonzero(inside)
    wp[rows] = plans[rows, nxt[rows], :4]
    return wp


def _check_plans(plans: np.ndarray, n: int) -> np.ndarray:
    plans = np.asarray(plans, dtype=np.float64)
    if plans.ndim != 3 or plans.shape[0] != n or plans.shape[2] < 4:
        raise ValueError(f"plan() must return (N={n}, L, obs_dim>=4), got {plans.shape}")
    return plans


def rollout(
    policy: Policy,
    spec: MazeSpec,
    n_episodes: int,
    *,
    seed: int = 0,
    multi_goal: bool = False,
    mode: Mode = "open",
    replan_every: int = 1,
    ref: tuple[float, float] | None = None,
    max_envs: int = 50,
    batch: MazeBatch | None = None,
) -> list[EpisodeRecord]:
    """Run `n_episodes` episodes (seeds `seed + i`) and return one record per episode.

    `ref` = (ref_min, ref_max) fills `score`; without it `score` is NaN. Episodes run in lockstep
    chunks of at most `max_envs` envs (building a MuJoCo env costs ~0.1 s); in open loop all
    starts are planned in one call first. Pass `batch` to reuse envs across calls.
    """
    from hdbench.eval.scores import normalized_score

    if mode not in ("open", "closed", "replan"):
        raise ValueError(f"mode must be open, closed or replan, got {mode!r}")
    if replan_every < 1:
        raise ValueError(f"replan_every must be >= 1, got {replan_every}")
    seeds = seed + np.arange(n_episodes)
    if batch is None:
        batch = MazeBatch(spec, min(n_episodes, max_envs), multi_goal=multi_goal)
    elif batch.multi_goal != multi_goal or batch.spec != spec:
        raise ValueError("the given batch is for another maze or goal mode")
    chunks = [seeds[i : i + batch.n] for i in range(0, n_episodes, batch.n)]

    open_plans = None
    if mode == "open":
        # Resets are deterministic in the seed, so the starts can be read first and the whole
        # evaluation planned in one batched call.
        starts, goals = [], []
        for chunk in chunks:
            o, g = _reset(batch, chunk)
            starts.append(o)
            goals.append(g)
        starts_all, goals_all = np.concatenate(starts), np.concatenate(goals)
        open_plans = _check_plans(policy.plan(starts_all, goals_all), n_episodes)

    records: list[EpisodeRecord] = []
    offset = 0
    for chunk in chunks:
        plans = None if open_plans is None else open_plans[offset : offset + len(chunk)]
        records.extend(
            _run_chunk(
                policy, batch, chunk, offset, mode, replan_every, plans, ref, normalized_score
            )
        )
        offset += len(chunk)
    return records


def _reset(batch: MazeBatch, chunk: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    # The last chunk may be short: pad with repeats and drop them.
    padded = np.resize(chunk, batch.n)
    obs, goals = batch.reset(padded)
    return obs[: len(chunk)], goals[: len(chunk)]


def _run_chunk(policy, batch, chunk, offset, mode, replan_every, plans, ref, normalized_score):
    m = len(chunk)
    obs, goals = _reset(batch, chunk)
    starts = obs.copy()
    returns = np.zeros(m)
    first = np.full(m, -1)
    plan_t0 = np.zeros(m, dtype=np.int64)
    for t in range(batch.max_steps):
        if mode == "closed":
            actions = np.asarray(policy.act(obs, goals), dtype=np.float64)
        else:
            if mode == "replan" and t % replan_every == 0:
                plans = _check_plans(policy.plan(obs, goals), m)
                plan_t0[:] = t
            actions = follow_plan(obs, _waypoints(plans, t - plan_t0, goals))
        full = np.zeros((batch.n, batch.act_dim))
        full[:m] = np.clip(actions, batch.action_low, batch.action_high)
        obs_full, rewards = batch.step(full)
        obs = obs_full[:m]
        returns += rewards[:m]
        first[(first < 0) & (rewards[:m] > 0)] = t
    out = []
    for j in range(m):
        score = normalized_score(returns[j], *ref) if ref is not None else float("nan")
        out.append(
            EpisodeRecord(
                episode=offset + j,
                seed=int(chunk[j]),
                start_x=float(starts[j, 0]),
                start_y=float(starts[j, 1]),
                goal_x=float(goals[j, 0]),
                goal_y=float(goals[j, 1]),
                ret=float(returns[j]),
                score=float(score),
                reached_goal=bool(first[j] >= 0),
                first_at_goal=int(first[j]),
            )
        )
    return out


class _ClosedLoopOnly:
    def plan(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        raise NotImplementedError(
            f"{type(self).__name__} is closed loop: evaluate with mode='closed'"
        )


class ExpertPolicy(_ClosedLoopOnly):
    """The waypoint expert (noise-free by default: D4RL's reference controller had no noise)."""

    def __init__(self, spec: MazeSpec, noise_std: float = 0.0, seed: int = 0) -> None:
        self._expert = WaypointExpert(spec, noise_std=noise_std)
        self._rng = np.random.default_rng(seed)

    def act(self, obs: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """obs: (N, 4), goals: (N, 2) -> (N, 2)."""
        return self._expert(obs, goals, self._rng)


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
        """obs: (N, 4), goals: (N, 2) -> (N, 2)."""
        return np.clip((goals - obs[:, :2]) - obs[:, 2:4], -1.0, 1.0)
