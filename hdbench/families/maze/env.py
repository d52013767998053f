"""PointMaze (gymnasium-robotics) as Maze2D / Multi2D: maze specs, cell <-> xy, a batched env.

This module and the rest of `hdbench.families.maze` are the only places that know mazes.

Evaluation is a continuing task with a fixed goal (the env's default `continuing_task=True,
reset_target=False`), so a sparse return counts the steps spent near the goal: within 0.5 for
D4RL's reward (the primary score), within the env's own 0.45 for hdbench's own scale. Maze2D
fixes the goal cell to the map's evaluation cell (D4RL's, for its mazes) and draws the start
cell; Multi2D draws both (`reset_options`). Coordinates are the env's (centred, y up), not
D4RL's raw (row, col) ones. The maps themselves are data: `common/maze_maps.py` and `maps.yaml`.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from hdbench.errors import ConfigError
from hdbench.families.common.maze_maps import ENV_VAR, MazeSpec, mazes, shipped_mazes

__all__ = ["MAZES", "MazeBatch", "MazeSpec", "get_maze", "make_env", "mazes", "reset_options"]

# The env's success radius, which its reward uses.
GOAL_RADIUS = 0.45
# D4RL maze2d's reward radius (`maze_model.py`: reward 1 when |qpos - target| <= 0.5), which its
# published reference scores assume.
D4RL_GOAL_RADIUS = 0.5
# Seeds the start / goal cell draws of maps with several goals or explicit starts; a stream of
# its own, so the env's generator (reset noise) draws what it draws for the D4RL mazes.
_CELL_DRAW_STREAM = 0x6D617A65

# The shipped mazes (D4RL's U-Maze, Medium, Large from maps.yaml); `mazes()` adds user maps.
MAZES: dict[str, MazeSpec] = shipped_mazes()


def get_maze(name: str) -> MazeSpec:
    """`umaze`, `maze2d-umaze`, `multi2d-umaze` (and medium / large, or any maze of a user maps
    file) -> its MazeSpec."""
    key = name.split("-", 1)[1] if "-" in name else name
    known = mazes()
    if key not in known:
        raise ConfigError(
            f"unknown maze {name!r}; expected one of {sorted(known)} (user mazes: a maps file "
            f"named by {ENV_VAR})"
        )
    return known[key]


def reset_options(spec: MazeSpec, seed: int, multi_goal: bool) -> dict | None:
    """The env's reset options for an episode seeded `seed`: None lets the env draw a cell.

    One goal cell and no start cells (the D4RL mazes): Maze2D pins the goal cell, Multi2D
    leaves both draws to the env, as before maps were data. Otherwise the cells are drawn here,
    from `seed`: the goal among `goal_cells` (Multi2D: among every free cell but the start),
    the start among `start_cells` (none given: the env's draw).
    """
    if not spec.start_cells and len(spec.goal_cells) == 1:
        return None if multi_goal else {"goal_cell": np.asarray(spec.goal_cell)}
    rng = np.random.default_rng([int(seed), _CELL_DRAW_STREAM])
    start = None
    if spec.start_cells:
        start = spec.start_cells[rng.integers(len(spec.start_cells))]
    if multi_goal:
        if start is None:
            return None
        free = [tuple(c) for c in spec.free_cells.tolist() if tuple(c) != start]
        goal = free[rng.integers(len(free))]
    else:
        goal = spec.goal_cells[rng.integers(len(spec.goal_cells))]
    return {
        "goal_cell": np.asarray(goal),
        "reset_cell": None if start is None else np.asarray(start),
    }


def make_env(
    spec: MazeSpec,
    *,
    reset_target: bool = False,
    render_mode: str | None = None,
    goal_cells: tuple[tuple[int, int], ...] = (),
):
    """The unwrapped PointMaze env: continuing task, sparse reward, no time limit wrapper.

    `reset_target=True` re-draws the goal on arrival (data collection); False keeps it fixed
    (evaluation). `goal_cells` marks the only cells the env draws goals among (PointMaze's `g`
    cells: a data stream bound to a map's goal set); none: every free cell. The caller counts
    steps, so no TimeLimit / order-enforcing wrappers (they cost ~40% of a step).
    """
    # lazy: gymnasium_robotics imports mujoco and registers every env (+2.1 s measured); the
    # catalogue needs neither
    import gymnasium_robotics

    gym.register_envs(gymnasium_robotics)
    maze_map = [list(row) for row in spec.maze_map]
    for r, c in goal_cells:
        maze_map[r][c] = "g"
    env = gym.make(
        spec.env_id,
        # The D4RL mazes' maps equal their env ids' defaults; a user map replaces the default.
        maze_map=maze_map,
        continuing_task=True,
        reset_target=reset_target,
        max_episode_steps=None,
        render_mode=render_mode,
    )
    return env.unwrapped


class MazeBatch:
    """N maze episodes stepped in lockstep (one env per episode, envs reused across resets).

    `multi_goal=False` (Maze2D): goal cell fixed to `spec.goal_cell` (or drawn among the map's
    goal cells), start cell drawn. `multi_goal=True` (Multi2D): goal and start cells both drawn
    (see `reset_options`). Episode i is reset with `seeds[i]`, so the same seed always gives the
    same start and goal.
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
        obs = np.empty((self.n, 4))
        goals = np.empty((self.n, 2))
        for i, (env, seed) in enumerate(zip(self._envs, seeds, strict=True)):
            options = reset_options(self.spec, int(seed), self.multi_goal)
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
