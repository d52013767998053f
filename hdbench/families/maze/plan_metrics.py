"""How far a plan is from the optimal paths of its task (Table 5): cosine similarity and the
squared deviation, each averaged over the task's reference paths (`optimal_paths.py`).

Both compare positions (x, y) only, step by step, in D4RL maze2d's frame: positions in cell
units as (row, col), cell (r, c)'s centre at (r, c). That is the frame the paper's models and
metrics lived in (D4RL's raw coordinates, all positive), and cosine similarity depends on the
origin: in hdbench's centred frame a plan and its mirror image would score -1. Assumptions,
since the paper gives only the metric names:

- cosine similarity: between the flattened (L * 2) position vectors of the plan and the path;
- MSE ("Deviation (MSE)"): the squared differences summed over the L steps and both
  coordinates. The paper's values (198 to 1311 for ~250-step plans in a maze ~10 cells wide)
  are sums: a mean over steps of a squared distance inside a maze ~10 cells across could
  not exceed ~200.
"""

from __future__ import annotations

import numpy as np

from hdbench.families.common.maze_maps import MazeSpec


def d4rl_frame(spec: MazeSpec, xy: np.ndarray) -> np.ndarray:
    """xy: (..., 2) env positions -> (..., 2) (row, col) in cell units, cell centres at
    integers (D4RL maze2d's coordinates)."""
    xy = np.asarray(xy, dtype=np.float64)
    row = spec.rows / 2 - xy[..., 1] - 0.5
    col = xy[..., 0] + spec.cols / 2 - 0.5
    return np.stack([row, col], axis=-1)


def cosine(plans: np.ndarray, paths: np.ndarray) -> np.ndarray:
    """plans: (N, L, 2), paths: (M, L, 2) -> (N, M) cosine similarity of the flattened
    trajectories (1: the same direction from the origin at every step)."""
    a = np.asarray(plans, dtype=np.float64).reshape(len(plans), -1)
    b = np.asarray(paths, dtype=np.float64).reshape(len(paths), -1)
    norms = np.linalg.norm(a, axis=1)[:, None] * np.linalg.norm(b, axis=1)[None, :]
    return (a @ b.T) / np.maximum(norms, 1e-12)


def squared_deviation(plans: np.ndarray, paths: np.ndarray) -> np.ndarray:
    """plans: (N, L, 2), paths: (M, L, 2) -> (N, M) squared differences summed over the L steps
    and both coordinates (0: the same trajectory)."""
    a = np.asarray(plans, dtype=np.float64)[:, None]
    b = np.asarray(paths, dtype=np.float64)[None]
    return ((a - b) ** 2).sum(axis=(-2, -1))


def score_plans(
    spec: MazeSpec, plans_xy: np.ndarray, paths_xy: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """plans_xy: (N, L, 2), paths_xy: (M, L, 2) env positions of one task -> per plan (N,) its
    cosine similarity and squared deviation, each the mean over the M paths."""
    if plans_xy.shape[1:] != paths_xy.shape[1:]:
        raise ValueError(
            f"plans {plans_xy.shape} and reference paths {paths_xy.shape} differ in length"
        )
    a, b = d4rl_frame(spec, plans_xy), d4rl_frame(spec, paths_xy)
    return cosine(a, b).mean(axis=1), squared_deviation(a, b).mean(axis=1)
