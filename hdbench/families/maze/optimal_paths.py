"""Optimal reference paths for scoring plans (Table 5): the noise-free waypoint expert from a
task's start cell to its goal cell, stopped where its path is as long as the plan it is compared
with.

The paper (appendix F): "we crafted 10 optimal paths using the same controller [...] To ensure
that the optimal path length aligned with the planning horizon of each model, we modified the
threshold distance used to terminate the controller once the agent reached the goal state."

Here path j of a task starts from `env.reset(seed=REF_PATH_SEED + j)` in the task's cells (the
env's +-0.25 start and goal noise, so the paths differ) and runs the noise-free expert
(`controllers.WaypointExpert`, the data's controller without its noise). The controller stops
at the first step within a radius r of its goal; r is chosen so the path holds exactly L
states, L the plan's length (`stop_at_length`). Where no radius can stop it there (the ball has
already arrived and hovers, so its distance to the goal no longer falls), the path is cut at its
last new minimum of that distance before step L - 1 and resampled to L states by linear
interpolation in time; `resampled` says which paths were.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hdbench.families.common.maze_maps import Cell, MazeSpec
from hdbench.families.common.waypoints import WaypointExpert
from hdbench.families.maze.env import make_env

# Reference paths use env seeds REF_PATH_SEED + j: apart from evaluation (0...) and reference
# scores (1,000,000...).
REF_PATH_SEED = 2_000_000


@dataclass(frozen=True)
class ReferencePaths:
    """One task's reference paths: xy (n, L, 2) positions, radius (n,) the stopping radius each
    was cut at, resampled (n,) bool (True: interpolated to L states, see the module)."""

    xy: np.ndarray
    radius: np.ndarray
    resampled: np.ndarray


def stop_at_length(xy: np.ndarray, goal: np.ndarray, length: int) -> tuple[np.ndarray, float, bool]:
    """xy: (T, 2) one run of the controller (T >= length), goal: (2,) -> (path (length, 2), the
    stopping radius r, resampled).

    The controller stopped by radius r ends at the first step t with |xy[t] - goal| <= r, so
    its path is xy[:t + 1]. t = length - 1 is reachable exactly when that step's distance is a
    new minimum (below every earlier one); then r is that distance. Otherwise the path ends at
    the last new minimum before it and is resampled to `length` states.
    """
    xy = np.asarray(xy, dtype=np.float64)
    if length < 1 or len(xy) < length:
        raise ValueError(f"need a run of at least {length} states, got {len(xy)}")
    dist = np.linalg.norm(xy - np.asarray(goal, dtype=np.float64), axis=-1)
    before = np.concatenate([[np.inf], np.minimum.accumulate(dist)[:-1]])
    new_min = dist < before
    end = length - 1
    if new_min[end]:
        return xy[:length].copy(), float(dist[end]), False
    last = int(np.flatnonzero(new_min[:length])[-1])
    return resample(xy[: last + 1], length), float(dist[last]), True


def resample(path: np.ndarray, length: int) -> np.ndarray:
    """path: (T, 2) -> (length, 2), linearly interpolated at `length` evenly spaced times over
    [0, T - 1] (both ends kept)."""
    path = np.asarray(path, dtype=np.float64)
    if len(path) == length:
        return path.copy()
    times = np.linspace(0.0, len(path) - 1.0, length)
    steps = np.arange(len(path), dtype=np.float64)
    return np.stack([np.interp(times, steps, path[:, d]) for d in range(path.shape[1])], axis=-1)


def reference_paths(
    spec: MazeSpec,
    start_cell: Cell,
    goal_cell: Cell,
    length: int,
    n: int,
    seed: int = REF_PATH_SEED,
) -> ReferencePaths:
    """`n` noise-free expert paths of `length` states from `start_cell` to `goal_cell` (see the
    module docstring); each run lasts max(length, the maze's episode length) steps."""
    env = make_env(spec)
    expert = WaypointExpert(spec)
    steps = max(length, spec.max_steps)
    paths, radii, flags = [], [], []
    options = {"reset_cell": np.asarray(start_cell), "goal_cell": np.asarray(goal_cell)}
    for j in range(n):
        o, _ = env.reset(seed=seed + j, options=options)
        goal = np.asarray(o["desired_goal"], dtype=np.float64)
        obs = np.asarray(o["observation"], dtype=np.float64)
        run = np.empty((steps + 1, 2))
        run[0] = obs[:2]
        for t in range(steps):
            o, *_ = env.step(expert(obs[None], goal[None])[0])
            obs = np.asarray(o["observation"], dtype=np.float64)
            run[t + 1] = obs[:2]
        path, radius, flag = stop_at_length(run, goal, length)
        paths.append(path)
        radii.append(radius)
        flags.append(flag)
    env.close()
    return ReferencePaths(np.stack(paths), np.asarray(radii), np.asarray(flags))
