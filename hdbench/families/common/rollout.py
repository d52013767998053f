"""Closed-loop evaluation of any policy on a reward task (Gym-MuJoCo locomotion, FrankaKitchen)
or a goal-reaching one (AntMaze: the policy gets each episode's goal observation), all episodes
in lockstep.

Every step the policy is asked once for all episodes that still run (one batched call, never one
call per episode); with `replan_every = n > 1` it is asked every n steps for an action sequence
(`plan_actions`, L actions) and each episode executes the next action of its latest sequence
(sooner than n steps when L < n: a sequence is never extended). An episode
that terminates (a robot falls; a kitchen episode has completed all its tasks; an ant reached
its goal) stops there: no later step is taken, asked for or rewarded.

Given an `EvalCheckpoint`, the rollout saves where it is every `every_s` seconds (each env's
state, the observations, returns and action queues, and the policy's `get_state()`), and a
rerun resumes from the last save with the same result as an unbroken one. A policy without
`get_state` / `set_state` (its random state) is rolled out without saves.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from hdbench.families.base import EvalCheckpoint, EvalSpec, normalized_score
from hdbench.families.env_state import env_state, restore_env_state

# In every saved progress; a save of another format is not resumed (the rollout starts over).
_SAVE_FORMAT = 1


def _actions(policy: Any, obs: np.ndarray, goals: np.ndarray | None, sequences: bool) -> np.ndarray:
    """obs: (M, obs_dim), goals: (M, obs_dim) or None -> (M, L, act_dim) action sequences
    (L = 1 for `act`)."""
    if sequences:
        out = np.asarray(policy.plan_actions(obs, goals), dtype=np.float64)
        if out.ndim != 3 or out.shape[0] != len(obs):
            raise ValueError(
                f"plan_actions() must return (M={len(obs)}, L, act_dim), got {out.shape}"
            )
        return out
    out = np.asarray(policy.act(obs, goals), dtype=np.float64)
    if out.ndim != 2 or out.shape[0] != len(obs):
        raise ValueError(f"act() must return (M={len(obs)}, act_dim), got {out.shape}")
    return out[:, None]


def rollout(
    policy: Any,
    make_env: Callable[[], Any],
    n_episodes: int,
    *,
    seed: int = 0,
    protocol: EvalSpec | None = None,
    ref: tuple[float, float],
    own_ref: tuple[float, float] | None = None,
    max_steps: int = 1000,
    observe: Callable[[Any], np.ndarray] = np.asarray,
    goal_of: Callable[[Any], np.ndarray] | None = None,
    checkpoint: EvalCheckpoint | None = None,
) -> list[dict[str, Any]]:
    """Run `n_episodes` episodes (env seeds `seed + i`) and return one row per episode:
    `episode`, `eval_episode_seed`, `return`, `score` (D4RL-normalised by `ref` = (min, max)),
    `score_own` (normalised by `own_ref`, NaN without it), `terminated` (fell before the time
    limit), `length`, and `plan_calls` (how often the policy was asked for this episode).

    `make_env()` builds one env; `protocol.max_steps` overrides `max_steps` (the time limit).
    `observe(env observation) -> (obs_dim,)` is what the policy sees (the identity for Box
    observations; FrankaKitchen's dict observation is flattened by its family).
    `goal_of(env observation at reset) -> (obs_dim,)`: the episode's goal observation, handed
    to the policy with every call (None: no goals, as for reward tasks).
    `checkpoint`: where progress is saved and resumed from (see the module docstring).
    """
    protocol = protocol or EvalSpec(mode="closed")
    if protocol.mode != "closed":
        raise ValueError(
            "reward tasks (locomotion, kitchen) are evaluated in closed loop (mode: closed)"
        )
    horizon = protocol.max_steps or max_steps
    every = protocol.replan_every
    envs = [make_env() for _ in range(n_episodes)]
    seeds = seed + np.arange(n_episodes)
    try:
        first = [e.reset(seed=int(s))[0] for e, s in zip(envs, seeds, strict=True)]
        obs = np.stack([observe(o) for o in first])
        goals = None if goal_of is None else np.stack([goal_of(o) for o in first])
        loop: dict[str, Any] = {
            "returns": np.zeros(n_episodes),
            "length": np.zeros(n_episodes, dtype=np.int64),
            "calls": np.zeros(n_episodes, dtype=np.int64),
            "alive": np.ones(n_episodes, dtype=bool),
            "fell": np.zeros(n_episodes, dtype=bool),
            "queue": None,  # (N, L, act_dim) latest sequence per episode
            "t0": 0,
            "t": 0,
        }
        if not hasattr(policy, "get_state"):
            checkpoint = None
        saved = checkpoint.load() if checkpoint is not None else None
        if saved is not None and saved.get("format") != _SAVE_FORMAT:
            # Progress of another format is started over: none of it, nor its seconds, counts.
            saved = None
            checkpoint.start_over()
        if saved is not None:
            for env, state in zip(envs, saved["envs"], strict=True):
                restore_env_state(env, state)
            policy.set_state(saved["policy"])
            obs = saved["obs"]
            loop.update(saved["loop"])
        returns, length, calls = loop["returns"], loop["length"], loop["calls"]
        alive, fell = loop["alive"], loop["fell"]
        for t in range(loop["t"], horizon):
            rows = np.flatnonzero(alive)
            # A new sequence every `every` steps, or sooner when the last one is used up.
            queue = loop["queue"]
            if queue is None or t - loop["t0"] >= min(every, queue.shape[1]):
                fresh = _actions(
                    policy,
                    obs[rows].astype(np.float32),
                    None if goals is None else goals[rows].astype(np.float32),
                    every > 1,
                )
                if queue is None:
                    queue = loop["queue"] = np.zeros((n_episodes, *fresh.shape[1:]))
                queue[rows] = fresh
                calls[rows] += 1
                loop["t0"] = t
            k = t - loop["t0"]
            for i in rows:
                env = envs[i]
                action = np.clip(queue[i, k], env.action_space.low, env.action_space.high)
                o, r, terminated, truncated, _ = env.step(action)
                obs[i] = observe(o)
                returns[i] += r
                length[i] += 1
                if terminated:
                    fell[i] = True
                if terminated or truncated:
                    alive[i] = False
            if not alive.any():
                break
            if checkpoint is not None and checkpoint.due():
                loop["t"] = t + 1
                checkpoint.save(
                    {
                        "format": _SAVE_FORMAT,
                        "t": t + 1,
                        "loop": loop,
                        "obs": obs,
                        "envs": [env_state(e) for e in envs],
                        "policy": policy.get_state(),
                    },
                    note=f"env step {t + 1} of {horizon}, {int(alive.sum())} of {n_episodes} "
                    "episodes still running",
                )
    finally:
        for env in envs:
            env.close()
    scores = normalized_score(returns, *ref)
    own = (
        normalized_score(returns, *own_ref) if own_ref is not None else np.full(n_episodes, np.nan)
    )
    return [
        {
            "episode": j,
            "eval_episode_seed": int(seeds[j]),
            "return": float(returns[j]),
            "score": float(scores[j]),
            "score_own": float(own[j]),
            "terminated": bool(fell[j]),
            "length": int(length[j]),
            "plan_calls": int(calls[j]),
        }
        for j in range(n_episodes)
    ]
