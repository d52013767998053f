"""The waypoint expert over a grid maze, batched over (N, 4) observations: what made D4RL's
maze2d data, Maze2D's expert reference and (on the grid scaled up) AntMaze's data-collection
commands.

Shortest path over the grid (BFS; D4RL used Q-iteration, same paths up to ties), waypoint = the
centre of the next cell on that path, or the goal itself once in the goal cell; action =
P_GAIN * (waypoint - pos) + D_GAIN * vel, plus optional N(0, noise^2) noise, clipped to [-1, 1].

A map with `diagonal_moves` (the compositional OOD maze) lets the path step diagonally, at cost
sqrt 2, where both orthogonal neighbours of the step are free (Dijkstra instead of BFS), so its
expert travels straight along diagonal corridors; every other map keeps D4RL's 4-neighbour BFS.

Unlike D4RL's controller this one is stateless (the waypoint follows from the current cell), so
N episodes run batched with a few table look-ups and no per-episode bookkeeping.
"""

from __future__ import annotations

import heapq
import math
from collections import deque

import numpy as np

from hdbench.families.common.maze_maps import MazeSpec

P_GAIN = 10.0
D_GAIN = -1.0
DATA_NOISE_STD = 0.5

# Neighbour order fixes the tie-break between equally short paths.
_MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))
_DIAGONALS = ((-1, -1), (-1, 1), (1, -1), (1, 1))


def bfs_distances(spec: MazeSpec, goal_cell: tuple[int, int]) -> np.ndarray:
    """Steps from every cell to `goal_cell` over free cells: (rows, cols) int, -1 for walls."""
    grid = np.asarray(spec.maze_map)
    dist = np.full(grid.shape, -1, dtype=np.int64)
    dist[goal_cell] = 0
    queue = deque([goal_cell])
    while queue:
        r, c = queue.popleft()
        for dr, dc in _MOVES:
            nr, nc = r + dr, c + dc
            if grid[nr, nc] == 0 and dist[nr, nc] < 0:
                dist[nr, nc] = dist[r, c] + 1
                queue.append((nr, nc))
    return dist


def _moves(grid: np.ndarray, r: int, c: int, diagonal: bool) -> list[tuple[int, int, float]]:
    """Free neighbours of (r, c) as (row, col, step cost): the 4 orthogonal ones, then with
    `diagonal` the diagonal ones whose two orthogonal neighbours are both free."""
    out = [(r + dr, c + dc, 1.0) for dr, dc in _MOVES if grid[r + dr, c + dc] == 0]
    if diagonal:
        out += [
            (r + dr, c + dc, math.sqrt(2.0))
            for dr, dc in _DIAGONALS
            if grid[r + dr, c + dc] == 0 and grid[r + dr, c] == 0 and grid[r, c + dc] == 0
        ]
    return out


def diagonal_distances(spec: MazeSpec, goal_cell: tuple[int, int]) -> np.ndarray:
    """Path length from every cell to `goal_cell` with diagonal steps (Dijkstra; orthogonal
    steps cost 1, diagonal ones sqrt 2): (rows, cols) float, -1 for walls."""
    grid = np.asarray(spec.maze_map)
    dist = np.full(grid.shape, np.inf)
    dist[goal_cell] = 0.0
    heap = [(0.0, goal_cell)]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if d > dist[r, c]:
            continue
        for nr, nc, cost in _moves(grid, r, c, diagonal=True):
            if d + cost < dist[nr, nc] - 1e-9:
                dist[nr, nc] = d + cost
                heapq.heappush(heap, (d + cost, (nr, nc)))
    dist[~np.isfinite(dist)] = -1.0
    return dist


def next_cell_table(spec: MazeSpec) -> np.ndarray:
    """(rows, cols, rows, cols, 2) int: [goal_r, goal_c, r, c] -> next cell on a shortest path.

    At the goal cell the entry is the goal cell itself. Wall cells (unreachable by the ball's
    centre) point at their nearest free cell so a look-up never fails.
    """
    grid = np.asarray(spec.maze_map)
    rows, cols = grid.shape
    free = spec.free_cells
    table = np.zeros((rows, cols, rows, cols, 2), dtype=np.int64)
    for gr, gc in free:
        if spec.diagonal_moves:
            _fill_diagonal(table[gr, gc], grid, free, diagonal_distances(spec, (int(gr), int(gc))))
            continue
        dist = bfs_distances(spec, (int(gr), int(gc)))
        for r in range(rows):
            for c in range(cols):
                if grid[r, c] != 0:
                    nearest = free[np.argmin(((free - (r, c)) ** 2).sum(1))]
                    table[gr, gc, r, c] = nearest
                    continue
                table[gr, gc, r, c] = (r, c)
                for dr, dc in _MOVES:
                    if dist[r, c] > 0 and dist[r + dr, c + dc] == dist[r, c] - 1:
                        table[gr, gc, r, c] = (r + dr, c + dc)
                        break
    return table


def _fill_diagonal(out: np.ndarray, grid: np.ndarray, free: np.ndarray, dist: np.ndarray) -> None:
    """out: (rows, cols, 2) next cells toward one goal, from `diagonal_distances`: the first
    neighbour (orthogonal before diagonal, as `_moves` lists them) on a shortest path."""
    rows, cols = grid.shape
    for r in range(rows):
        for c in range(cols):
            if grid[r, c] != 0:
                out[r, c] = free[np.argmin(((free - (r, c)) ** 2).sum(1))]
                continue
            out[r, c] = (r, c)
            if dist[r, c] <= 0:
                continue
            for nr, nc, cost in _moves(grid, r, c, diagonal=True):
                if dist[nr, nc] >= 0 and abs(cost + dist[nr, nc] - dist[r, c]) < 1e-9:
                    out[r, c] = (nr, nc)
                    break


class WaypointExpert:
    """Batched D4RL-style waypoint controller for one maze.

    `noise_std=0` gives the evaluation expert (D4RL's reference-score controller was noise-free);
    `DATA_NOISE_STD` gives the data-collection behaviour.
    """

    def __init__(
        self,
        spec: MazeSpec,
        *,
        p_gain: float = P_GAIN,
        d_gain: float = D_GAIN,
        noise_std: float = 0.0,
    ) -> None:
        self.spec = spec
        self.p_gain = p_gain
        self.d_gain = d_gain
        self.noise_std = noise_std
        self._next_xy = spec.cell_to_xy(next_cell_table(spec))

    def waypoints(self, obs: np.ndarray, goals: np.ndarray) -> np.ndarray:
        """obs: (N, 4), goals: (N, 2) -> waypoints (N, 2)."""
        cell = self.spec.xy_to_cell(obs[:, :2])
        goal_cell = self.spec.xy_to_cell(goals)
        wp = self._next_xy[goal_cell[:, 0], goal_cell[:, 1], cell[:, 0], cell[:, 1]]
        at_goal_cell = (cell == goal_cell).all(axis=1)
        return np.where(at_goal_cell[:, None], goals, wp)

    def __call__(
        self, obs: np.ndarray, goals: np.ndarray, rng: np.random.Generator | None = None
    ) -> np.ndarray:
        """obs: (N, 4) [x, y, vx, vy], goals: (N, 2) -> actions (N, 2) in [-1, 1].

        `rng` is required when `noise_std > 0`.
        """
        obs = np.asarray(obs, dtype=np.float64)
        wp = self.waypoints(obs, np.asarray(goals, dtype=np.float64))
        action = self.p_gain * (wp - obs[:, :2]) + self.d_gain * obs[:, 2:4]
        if self.noise_std > 0:
            if rng is None:
                raise ValueError("a noisy expert needs an rng")
            action = action + rng.normal(0.0, self.noise_std, size=action.shape)
        return np.clip(action, -1.0, 1.0)
