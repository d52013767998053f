"""Where the data-collection expert heads, leg by leg (a leg: from one goal to the next).

D4RL's recipe (every map without `data_goals` / `data_via`): the expert heads for the env's
goal, which the env re-draws among every free cell on arrival. A map may restrict that
(`common/maze_maps.py`, "Experiments"):

- `data_goals`: stream i is bound to goal set i mod (number of sets): its env draws goals among
  that set's cells only (PointMaze's `g` cells) and it starts in one of them, so no stream
  travels between cells of different sets. The compositional OOD maze binds each stream to one
  diagonal of its X, so every trajectory of the data runs along a single diagonal.
- `data_via`: each leg first heads for a via cell drawn uniformly for that leg, then, within
  `VIA_RADIUS` of it, for the goal: the coverage maze's three corridors each get a third of
  the legs. A leg whose goal lies in the cell the ball is in (the env re-drew the cell just
  reached) heads straight for it.

Draws come from their own generator, so D4RL's mazes draw exactly what they drew before.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hdbench.families.common.maze_maps import Cell, MazeSpec
from hdbench.families.maze.routes import NO_ROUTE, first_via, route_names

# Seeds the start-cell and via draws of data collection, apart from the expert's noise.
_LEG_STREAM = 0x6C656773
# A via cell counts as passed within this distance of its centre (the env's goal radius).
VIA_RADIUS = 0.45


def stream_goal_cells(spec: MazeSpec, stream: int) -> tuple[Cell, ...]:
    """The goal set data stream `stream` is bound to (round robin); () for D4RL's draw."""
    if not spec.data_goals:
        return ()
    return spec.data_goals[stream % len(spec.data_goals)]


class LegTargets:
    """The expert's target per stream: the env's goal, or first the current leg's via cell.

    `reset_options(i)` gives stream i's first reset (None: the env's own draw); `targets(goals,
    pos)` is called once per step with the envs' goals (N, 2) and positions (N, 2).
    """

    def __init__(self, spec: MazeSpec, n_streams: int, seed: int) -> None:
        self.spec = spec
        self.n = n_streams
        self._rng = np.random.default_rng([int(seed), _LEG_STREAM])
        self._via_xy = spec.cell_to_xy(np.asarray(spec.data_via)) if spec.data_via else None
        self._leg_goal = np.full((n_streams, 2), np.nan)
        self._via = np.full((n_streams, 2), np.nan)

    def reset_options(self, stream: int) -> dict[str, Any] | None:
        """The first reset of stream `stream`: a start cell of its goal set (the env then draws
        the goal among the set), or None (the env's draw over every free cell)."""
        cells = stream_goal_cells(self.spec, stream)
        if not cells:
            return None
        start = cells[int(self._rng.integers(len(cells)))]
        return {"reset_cell": np.asarray(start), "goal_cell": None}

    def targets(self, goals: np.ndarray, pos: np.ndarray) -> np.ndarray:
        """goals: (N, 2) the envs' current goals, pos: (N, 2) -> the expert's targets (N, 2)."""
        if self._via_xy is None:
            return goals
        new_leg = ~(goals == self._leg_goal).all(axis=1)
        # The env may re-draw the cell just reached (a new noisy point in it): no detour then.
        here = (self.spec.xy_to_cell(pos) == self.spec.xy_to_cell(goals)).all(axis=1)
        self._via[new_leg & here] = np.nan
        for i in np.flatnonzero(new_leg & ~here):
            self._via[i] = self._via_xy[int(self._rng.integers(len(self._via_xy)))]
        self._leg_goal = goals.copy()
        passed = np.linalg.norm(pos - self._via, axis=1) <= VIA_RADIUS
        self._via[passed] = np.nan
        heading_via = ~np.isnan(self._via[:, 0])
        return np.where(heading_via[:, None], self._via, goals)


def leg_bounds(desired_goal: np.ndarray) -> list[tuple[int, int]]:
    """desired_goal: (T+1, 2) one stream's goals -> [(first, last)] observation indices of each
    complete leg: the goal is constant over [first, last) and reached at `last` (the step whose
    observation is the arrival, when the env re-draws). The unfinished last leg is left out."""
    change = np.flatnonzero((np.diff(desired_goal, axis=0) != 0).any(axis=1)) + 1
    starts = np.concatenate([[0], change])
    return [(int(a), int(b)) for a, b in zip(starts[:-1], starts[1:], strict=True)]


def route_legs(spec: MazeSpec, streams: list[dict[str, np.ndarray]]) -> dict[str, Any]:
    """What the data says about the map's test tasks: how many complete legs it has, how many
    of them run from a start cell of the map to one of its goal cells (the test direction; 0
    for the compositional OOD maze, whose test pairs the data never joins), and with via cells
    how those test legs split over the routes (`routes.first_via`; `none`: passed no via cell).

    streams: `datasets.collect`'s output. A leg's origin is the cell of the goal before it (the
    stream's reset cell for its first leg).
    """
    starts = set(spec.start_cells)
    goals = set(spec.goal_cells)
    names = route_names(spec) + ["none"]
    counts = dict.fromkeys(names, 0)
    n_legs = n_test = 0
    for s in streams:
        obs, goal = s["observation"][:, :2], s["desired_goal"]
        goal_cells = spec.xy_to_cell(goal)
        for first, last in leg_bounds(goal):
            n_legs += 1
            origin = spec.xy_to_cell(obs[0]) if first == 0 else goal_cells[first - 1]
            if tuple(origin) not in starts or tuple(goal_cells[first]) not in goals:
                continue
            n_test += 1
            route = first_via(spec, obs[first : last + 1])
            counts[names[route] if route != NO_ROUTE else "none"] += 1
    out: dict[str, Any] = {"legs": n_legs, "test_legs": n_test}
    if spec.data_via:
        out["test_leg_routes"] = counts
    return out
