"""PointMaze (gymnasium-robotics) as Maze2D / Multi2D: maze specs, cell <-> xy, a batched env.

This module and the rest of `hdbench.families.maze` are the only places that know mazes.

Evaluation is a continuing task with a fixed goal (the env's default `continuing_task=True,
reset_target=False`), so a sparse return counts the steps spent near the goal: within 0.5 for
D4RL's reward (the primary score), within the env's own 0.45 for hdbench's own scale. Maze2D
fixes the goal cell to D4RL's evaluation cell and draws the start cell; Multi2D draws both.
Coordinates are the env's (centred, y up), not D4RL's raw (row, col) ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# The env's success radius, which its reward uses.
GOAL_RADIUS = 0.45
# D4RL maze2d's reward radius (`maze_model.py`: reward 1 when |qpos - target| <= 0.5), which its
# published reference scores assume.
D4RL_GOAL_RADIUS = 0.5

_U_MAZE = (
    (1, 1, 1, 1, 1),
    (1, 0, 0, 0, 1),
    (1, 1, 1, 0, 1),
    (1, 0, 0, 0, 1),
    (1, 1, 1, 1, 1),
)
_MEDIUM_MAZE = (
    (1, 1, 1, 1, 1, 1, 1, 1),
    (1, 0, 0, 1, 1, 0, 0, 1),
    (1, 0, 0, 1, 0, 0, 0, 1),
    (1, 1, 0, 0, 0, 1, 1, 1),
    (1, 0, 0, 1, 0, 0, 0, 1),
    (1, 0, 1, 0, 0, 1, 0, 1),
    (1, 0, 0, 0, 1, 0, 0, 1),
    (1, 1, 1, 1, 1, 1, 1, 1),
)
_LARGE_MAZE = (
    (1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1),
    (1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1),
    (1, 0, 1, 1, 0, 1, 0, 1, 0, 1, 0, 1),
    (1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1),
    (1, 0, 1, 1, 1, 1, 0, 1, 1, 1, 0, 1),
    (1, 0, 0, 1, 0, 1, 0, 0, 0, 0, 0, 1),
    (1, 1, 0, 1, 0, 1, 0, 1, 0, 1, 1, 1),
    (1, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1),
    (1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1),
)


@dataclass(frozen=True)
class MazeSpec:
    """One maze: its gymnasium id, episode length, D4RL's evaluation goal cell (row, col), map."""

    name: str
    env_id: str
    max_steps: int
    goal_cell: tuple[int, int]
    maze_map: tuple[tuple[int, ...], ...]
    # D4RL maze2d-v1's published reference returns (min, max), for returns counted with
    # D4RL's 0.5 radius: the primary score's normalisers (Multi2D uses the same, as Diffuser).
    d4rl_ref: tuple[float, float]

    @property
    def rows(self) -> int:
        return len(self.maze_map)

    @property
    def cols(self) -> int:
        return len(self.maze_map[0])

    @property
    def free_cells(self) -> np.ndarray:
        """(F, 2) int (row, col) of every free cell, row-major."""
        grid = np.asarray(self.maze_map)
        return np.argwhere(grid == 0)

    def cell_to_xy(self, rowcol: np.ndarray) -> np.ndarray:
        """rowcol: (..., 2) -> cell centres (..., 2) in env coordinates (scaling 1)."""
        rowcol = np.asarray(rowcol, dtype=np.float64)
        x = rowcol[..., 1] + 0.5 - self.cols / 2
        y = self.rows / 2 - (rowcol[..., 0] + 0.5)
        return np.stack([x, y], axis=-1)

    def xy_to_cell(self, xy: np.ndarray) -> np.ndarray:
        """xy: (..., 2) -> (..., 2) int (row, col), clipped to the grid."""
        xy = np.asarray(xy, dtype=np.float64)
        r = np.floor(self.rows / 2 - xy[..., 1]).astype(np.int64)
        c = np.floor(xy[..., 0] + self.cols / 2).astype(np.int64)
        return np.stack([np.clip(r, 0, self.rows - 1), np.clip(c, 0, self.cols - 1)], axis=-1)


MAZES: dict[str, MazeSpec] = {
    "umaze": MazeSpec("umaze", "PointMaze_UMaze-v3", 300, (1, 1), _U_MAZE, (23.85, 161.86)),
    "medium": MazeSpec("medium", "PointMaze_Medium-v3", 600, (6, 6), _MEDIUM_MAZE, (13.13, 277.39)),
    "large": MazeSpec("large", "PointMaze_Large-v3", 800, (7, 9), _LARGE_MAZE, (6.7, 273.99)),
}


def get_maze(name: str) -> MazeSpec:
    """`umaze`, `maze2d-umaze`, `multi2d-umaze` (and medium / large) -> its MazeSpec."""
    key = name.split("-", 1)[1] if "-" in name else name
    if key not in MAZES:
        from hdbench.errors import ConfigError

        raise ConfigError(f"unknown maze {name!r}; expected one of {sorted(MAZES)}")
    return MAZES[key]


def make_env(spec: MazeSpec, *, reset_target: bool = False, render_mode: str | None = None):
    """The unwrapped PointMaze env: continuing task, sparse reward, no time limit wrapper.

    `reset_target=True` re-draws the goal on arrival (data collection); False keeps it fixed
    (evaluation). The caller counts steps, so no TimeLimit / order-enforcing wrappers (they
    cost ~40% of a step).
    """
    import gymnasium as gym
    import gymnasium_robotics

    gym.register_envs(gymnasium_robotics)
    env = gym.make(
        spec.env_id,
        continuing_task=True,
        reset_target=reset_target,
        max_episode_steps=None,
        render_mode=render_mode,
    )
    return env.unwrapped


class MazeBatch:
    """N maze episodes stepped in lockstep (one env per episode, envs reused across resets).

    `multi_goal=False` (Maze2D): goal cell fixed to `spec.goal_cell`, start cell drawn by the env.
    `multi_goal=True` (Multi2D): goal and start cells both drawn. Episode i is reset with
    `seeds[i]`, so the same seed always gives the same start and goal.
    """

    obs_dim = 4
    act_dim = 2
    action_low = -1.0
    action_high = 1.0

    def __init__(self, spec: MazeSpec, n: int, *, multi_goal: bool = False) -> None:
        self.spec = spec
        self.multi_goal = multi_goal
        self._envs = [make_env(spec) for _ in range(n)]

    @property
    def n(self) -> int:
        return len(self._envs)

    def reset(self, seeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """seeds: (N,) -> obs (N, 4) [x, y, vx, vy], goals (N, 2)."""
        if len(seeds) != self.n:
            raise ValueError(f"expected {self.n} seeds, got {len(seeds)}")
        options = None if self.multi_goal else {"goal_cell": np.asarray(self.spec.goal_cell)}
        obs = np.empty((self.n, 4))
        goals = np.empty((self.n, 2))
        for i, (env, seed) in enumerate(zip(self._envs, seeds, strict=True)):
            o, _ = env.reset(seed=int(seed), options=options)
            obs[i] = o["observation"]
            goals[i] = o["desired_goal"]
        self._goals = goals
        return obs, goals.copy()

    def d4rl_rewards(self, obs: np.ndarray) -> np.ndarray:
        """obs: (N, 4) after a step -> (N,) D4RL's reward: 1.0 within D4RL_GOAL_RADIUS of the
        goal of the last reset."""
        dist = np.linalg.norm(obs[:, :2] - self._goals, axis=1)
        return (dist <= D4RL_GOAL_RADIUS).astype(np.float64)

    def step(
        self, actions: np.ndarray, active: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """actions: (N, 2) -> obs (N, 4), rewards (N,) (1.0 within GOAL_RADIUS of the goal),
        terminated (N,) bool. Envs with `active[i]` False are not stepped (their episode ended);
        their rows are zeros and terminated."""
        obs = np.zeros((self.n, 4))
        rewards = np.zeros(self.n)
        terminated = np.ones(self.n, dtype=bool)
        for i, env in enumerate(self._envs):
            if active is not None and not active[i]:
                continue
            o, r, term, _, _ = env.step(actions[i])
            obs[i] = o["observation"]
            rewards[i] = r
            terminated[i] = term
        return obs, rewards, terminated

    def close(self) -> None:
        for env in self._envs:
            env.close()
