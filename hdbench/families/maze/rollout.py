"""Batched evaluation of any `Policy` in a maze, open or closed loop.

Open loop (Diffuser's maze2d protocol): one batched `plan` call for all N episodes, then Diffuser's
controller a = (wp_xy - s_xy) + (wp_v - s_v) with wp = plan[t + 1]; once the plan is used up the
waypoint is the goal with zero velocity. Closed loop with `replan_every = 1` calls `act` every
step; with `replan_every = n > 1` it calls `plan` every n steps and follows each plan from the step
it was made. Policies receive goals as goal observations (position at rest).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hdbench.families.base import EvalSpec, normalized_score
from hdbench.families.maze.controllers import follow_plan, goal_observation
from hdbench.families.maze.env import MazeBatch, MazeSpec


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
    policy: Any,
    spec: MazeSpec,
    n_episodes: int,
    *,
    seed: int = 0,
    multi_goal: bool = False,
    protocol: EvalSpec | None = None,
    ref: tuple[float, float] | None = None,
    own_ref: tuple[float, float] | None = None,
    max_envs: int = 50,
    batch: MazeBatch | None = None,
    trace: list[np.ndarray] | None = None,
) -> list[dict[str, Any]]:
    """Run `n_episodes` episodes (seeds `seed + i`) and return one row per episode: `episode`,
    `eval_episode_seed`, start and goal (x, y), `return` (D4RL's reward: steps within 0.5 of the
    goal), `score` (`return` normalised by `ref` = (ref_min, ref_max), NaN without it),
    `return_own` (the env's reward: within 0.45) and `score_own` (normalised by `own_ref`),
    `reached`, `first_goal_step` (first step rewarded by D4RL's reward, or -1) and `length`.

    Episodes run in lockstep chunks of at most `max_envs` envs (building a MuJoCo env costs
    ~0.1 s); in open loop all starts are planned in one call first. Pass `batch` to reuse envs.
    An episode that terminates stops there: no later step is taken or rewarded. A `trace` list
    receives each chunk's executed positions, (chunk, max_steps + 1, 2) from the reset on (a
    terminated episode repeats its last position).
    """
    protocol = protocol or EvalSpec()
    seeds = seed + np.arange(n_episodes)
    if batch is None:
        batch = MazeBatch(spec, min(n_episodes, max_envs), multi_goal=multi_goal)
    elif batch.multi_goal != multi_goal or batch.spec != spec:
        raise ValueError("the given batch is for another maze or goal mode")
    chunks = [seeds[i : i + batch.n] for i in range(0, n_episodes, batch.n)]
    max_steps = protocol.max_steps or spec.max_steps

    open_plans = None
    if protocol.mode == "open":
        # Resets are deterministic in the seed, so the starts can be read first and the whole
        # evaluation planned in one batched call.
        starts, goals = [], []
        for chunk in chunks:
            o, g = _reset(batch, chunk)
            starts.append(o)
            goals.append(g)
        starts_all, goals_all = np.concatenate(starts), np.concatenate(goals)
        plans = policy.plan(starts_all, goal_observation(goals_all))
        open_plans = _check_plans(plans, n_episodes)

    rows: list[dict[str, Any]] = []
    offset = 0
    for chunk in chunks:
        plans = None if open_plans is None else open_plans[offset : offset + len(chunk)]
        rows.extend(
            _run_chunk(
                policy, batch, chunk, offset, protocol, max_steps, plans, ref, own_ref, trace
            )
        )
        offset += len(chunk)
    return rows


def _reset(batch: MazeBatch, chunk: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    # The last chunk may be short: pad with repeats and drop them.
    padded = np.resize(chunk, batch.n)
    obs, goals = batch.reset(padded)
    return obs[: len(chunk)], goals[: len(chunk)]


def _run_chunk(
    policy: Any,
    batch: MazeBatch,
    chunk: np.ndarray,
    offset: int,
    protocol: EvalSpec,
    max_steps: int,
    plans: np.ndarray | None,
    ref: tuple[float, float] | None,
    own_ref: tuple[float, float] | None,
    trace: list[np.ndarray] | None = None,
) -> list[dict[str, Any]]:
    m = len(chunk)
    obs, goals = _reset(batch, chunk)
    xy = None
    if trace is not None:
        xy = np.empty((max_steps + 1, m, 2))  # (T + 1, m, 2)
        xy[0] = obs[:, :2]
    goal_obs = goal_observation(goals)
    starts = obs.copy()
    returns = np.zeros(m)
    returns_own = np.zeros(m)
    first = np.full(m, -1)
    length = np.full(m, max_steps)
    alive = np.ones(m, dtype=bool)
    plan_t0 = np.zeros(m, dtype=np.int64)
    act_each_step = protocol.mode == "closed" and protocol.replan_every == 1
    for t in range(max_steps):
        if act_each_step:
            actions = np.asarray(policy.act(obs, goal_obs), dtype=np.float64)
        else:
            if protocol.mode == "closed" and t % protocol.replan_every == 0:
                plans = _check_plans(policy.plan(obs, goal_obs), m)
                plan_t0[:] = t
            actions = follow_plan(obs, _waypoints(plans, t - plan_t0, goals))
        full = np.zeros((batch.n, batch.act_dim))
        full[:m] = np.clip(actions, batch.action_low, batch.action_high)
        active = np.zeros(batch.n, dtype=bool)
        active[:m] = alive
        obs_full, rewards_own, terminated = batch.step(full, active)
        rewards = batch.d4rl_rewards(obs_full)[:m] * alive
        rewards_own, terminated = rewards_own[:m] * alive, terminated[:m] & alive
        # A terminated episode keeps its last observation; the policy's answer for it is unused.
        obs = np.where(alive[:, None], obs_full[:m], obs)
        if xy is not None:
            # Filled to the end: once every episode has ended the loop stops early.
            xy[t + 1] = obs[:, :2]
            if not (alive & ~terminated).any():
                xy[t + 2 :] = obs[:, :2]
        returns += rewards
        returns_own += rewards_own
        first[(first < 0) & (rewards > 0)] = t
        length[terminated] = t + 1
        alive &= ~terminated
        if not alive.any():
            break
    if trace is not None:
        trace.append(xy.transpose(1, 0, 2).copy())
    scores = normalized_score(returns, *ref) if ref is not None else np.full(m, np.nan)
    own = normalized_score(returns_own, *own_ref) if own_ref is not None else np.full(m, np.nan)
    return [
        {
            "episode": offset + j,
            "eval_episode_seed": int(chunk[j]),
            "start_x": float(starts[j, 0]),
            "start_y": float(starts[j, 1]),
            "goal_x": float(goals[j, 0]),
            "goal_y": float(goals[j, 1]),
            "return": float(returns[j]),
            "score": float(scores[j]),
            "return_own": float(returns_own[j]),
            "score_own": float(own[j]),
            "reached": bool(first[j] >= 0),
            "first_goal_step": int(first[j]),
            "length": int(length[j]),
        }
        for j in range(m)
    ]
