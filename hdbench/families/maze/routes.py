"""Routes: which of a map's via cells (`data_via`) a trajectory passes first.

A map whose data legs are sent through via cells (Figure 4's coverage maze: one via cell in the
middle of each corridor between the start and the goal) names its routes by those cells; the
same rule labels the data's legs (`legs.py`) and the executed episodes (`family.py`), so their
shares compare like with like.
"""

from __future__ import annotations

import numpy as np

from hdbench.families.common.maze_maps import MazeSpec

# The label of a trajectory that passes none of the via cells.
NO_ROUTE = -1


def route_names(spec: MazeSpec) -> list[str]:
    """The routes' labels, one per via cell, in the map's order: `via r,c`."""
    return [f"via {r},{c}" for r, c in spec.data_via]


def first_via(spec: MazeSpec, xy: np.ndarray) -> int:
    """xy: (T, 2) positions -> the index into `spec.data_via` of the first via cell whose cell
    the trajectory enters, or NO_ROUTE when it enters none (or the map has none)."""
    if not spec.data_via or len(xy) == 0:
        return NO_ROUTE
    cells = spec.xy_to_cell(np.asarray(xy, dtype=np.float64))
    via = np.asarray(spec.data_via)
    hits = (cells[:, None, :] == via[None, :, :]).all(axis=-1)  # (T, V)
    steps = np.flatnonzero(hits.any(axis=1))
    if len(steps) == 0:
        return NO_ROUTE
    return int(np.argmax(hits[steps[0]]))
