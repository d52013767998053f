"""Per-episode columns that only some maps' evaluations add (maps.py, "Experiments").

- `optimal_paths: N` (Table 5): each open-loop plan against N noise-free expert paths of its
  task, cut to the plan's length (`optimal_paths.py`): `task` ("r,c>r,c": start cell > goal
  cell), `plan_length`, `plan_cosine`, `plan_mse` (`plan_metrics.py`), and how the task's paths
  were cut: `ref_radius` (mean stopping radius), `ref_resampled` (paths resampled, of N).
  Closed-loop evaluations plan from every state, so there is no one plan per episode: NaN.
- `data_via` (Figure 4): `route`, the via cell the executed trajectory passes first before it
  first reaches the goal (`routes.first_via`; `none`: no via cell).

The columns are computed here, in the evaluation, so they land in the episode rows like every
score: tables, paired claims and budget curves read them without any saved plan.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hdbench.families.common.maze_maps import Cell, MazeSpec
from hdbench.families.maze.optimal_paths import ReferencePaths, reference_paths
from hdbench.families.maze.plan_metrics import score_plans
from hdbench.families.maze.routes import NO_ROUTE, first_via, route_names

PLAN_COLUMNS = ("plan_cosine", "plan_mse")


class FirstPlan:
    """Wraps a policy and keeps the plans (N, L, obs_dim) of its first `plan` call: in open loop
    the one call that plans every episode."""

    def __init__(self, policy: Any) -> None:
        self.policy = policy
        self.plans: np.ndarray | None = None

    def plan(self, starts: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        plans = self.policy.plan(starts, goals)
        if self.plans is None:
            self.plans = np.asarray(plans, dtype=np.float64)
        return plans

    def act(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        return self.policy.act(obs, goals)

    def plan_actions(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        return self.policy.plan_actions(obs, goals)


def task_of(spec: MazeSpec, row: dict[str, Any]) -> tuple[Cell, Cell]:
    """An episode row -> its (start cell, goal cell) (the reset noise stays inside the cell)."""
    start = spec.xy_to_cell(np.array([row["start_x"], row["start_y"]]))
    goal = spec.xy_to_cell(np.array([row["goal_x"], row["goal_y"]]))
    return (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))


def task_name(task: tuple[Cell, Cell]) -> str:
    """((1, 1), (1, 13)) -> '1,1>1,13'."""
    (sr, sc), (gr, gc) = task
    return f"{sr},{sc}>{gr},{gc}"


def add_plan_scores(
    spec: MazeSpec,
    rows: list[dict[str, Any]],
    plans: np.ndarray | None,
    cache: dict[tuple, ReferencePaths],
) -> None:
    """Adds Table 5's columns to `rows` in place. plans: (N, L, obs_dim) the episodes' plans in
    row order, or None (no single plan per episode: NaN). `cache` keeps reference paths per
    (maze, task, L) between evaluations (a checkpoint's episodes reuse the last one's)."""
    tasks = [task_of(spec, row) for row in rows]
    for row, task in zip(rows, tasks, strict=True):
        row["task"] = task_name(task)
    if plans is None or len(plans) != len(rows):
        for row in rows:
            row.update(plan_length=0, ref_radius=math.nan, ref_resampled=0)
            row.update(dict.fromkeys(PLAN_COLUMNS, math.nan))
        return
    length = plans.shape[1]
    for task in dict.fromkeys(tasks):
        key = (spec.name, task, length)
        if key not in cache:
            cache[key] = reference_paths(spec, task[0], task[1], length, spec.optimal_paths)
        ref = cache[key]
        idx = [i for i, t in enumerate(tasks) if t == task]
        cos, mse = score_plans(spec, plans[idx, :, :2], ref.xy)
        for i, c, m in zip(idx, cos, mse, strict=True):
            rows[i].update(
                plan_length=length,
                plan_cosine=float(c),
                plan_mse=float(m),
                ref_radius=float(ref.radius.mean()),
                ref_resampled=int(ref.resampled.sum()),
            )


def add_routes(spec: MazeSpec, rows: list[dict[str, Any]], trace: list[np.ndarray]) -> None:
    """Adds Figure 4's `route` to `rows` in place. trace: `rollout`'s executed positions per
    chunk, (chunk, T + 1, 2) each, in row order."""
    xy = np.concatenate(trace) if trace else np.zeros((0, 1, 2))
    names = route_names(spec)
    for row, path in zip(rows, xy, strict=True):
        # first_goal_step t is the step whose result earns the reward: position t + 1.
        end = row["first_goal_step"] + 2 if row["first_goal_step"] >= 0 else len(path)
        route = first_via(spec, path[:end])
        row["route"] = names[route] if route != NO_ROUTE else "none"
