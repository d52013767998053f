"""The goal-reaching ant that drives AntMaze data collection: SAC on the Ant-v5 body, rewarded for
reaching nearby goals on open ground, as D4RL (and Minari's port) made their antmaze data.

The env (`GoalReachAnt`): gymnasium's Ant-v5 (the body AntMaze uses, 27-d observation without
contact forces) on an open floor. Each goal is drawn GOAL_RANGE m away from the ant in a uniform
direction; on reaching it (within REACH_RADIUS) the ant gets REACH_BONUS and a new goal is drawn,
so one 500-step episode holds several goals. The policy sees [ant observation (27), goal - xy
(2)] = 29 numbers: the goal's offset in world coordinates (the torso's quaternion tells it which
way it faces). Reward per step: Ant-v5's own, with its forward velocity replaced by the velocity
towards the goal: (d_prev - d) / dt + healthy (1) - control cost - contact cost, plus the
bonus. The ant falling over (Ant-v5's unhealthy torso height) terminates the episode.

Training is `hdbench.families.locomotion.sac` (resumable, checkpointed, file-locked; runs under
`runs/sac/antgoal-<tier>[-n<steps>]-s<seed>/`). One run serves all three mazes: the ant's
body and the goal distances do not depend on the maze. `success_rate` measures the final
policy on single goals (GOAL_RANGE away, TRIAL_STEPS steps to reach each), the number every
AntMaze dataset's provenance records.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from hdbench.families.antmaze.envs import ANT_OBS_DIM
from hdbench.families.locomotion import sac

SAC_ENV = "antgoal"
# Goal distance (m) from the ant, uniform; maze waypoints (the next cell's centre, 4 m cells)
# lie up to ~6 m away and are clipped to GOAL_RANGE[1] (`policy_input`).
GOAL_RANGE = (1.0, 5.0)
REACH_RADIUS = 0.5  # D4RL's antmaze success radius
REACH_BONUS = 10.0
EPISODE_STEPS = 500  # 25 s at 20 Hz: several goals per episode
TRIAL_STEPS = 200  # 10 s per single-goal trial of `success_rate` (5 m at ~0.5 m/s)
# SAC env steps per tier (the smoke budget only proves the pipeline: the policy cannot walk).
# A guess from Ant-v5 SAC learning curves: walking by ~300k steps, turning towards a goal after.
SAC_STEPS = {"paper": 1_000_000, "cpu": 500_000, "smoke": 400}
SUCCESS_TRIALS = {"paper": 100, "cpu": 50, "smoke": 4}
_TRIAL_SEED = 2_000_003  # trial i of run seed s resets with _TRIAL_SEED + 1000 * s + i


def policy_input(ant_obs: np.ndarray, xy: np.ndarray, goal: np.ndarray) -> np.ndarray:
    """ant_obs (..., >=27), xy (..., 2), goal (..., 2) -> (..., 29) [ant_obs[:27], goal - xy],
    the offset clipped to GOAL_RANGE[1] in norm (farther goals keep their direction)."""
    rel = np.asarray(goal, dtype=np.float64) - np.asarray(xy, dtype=np.float64)
    norm = np.linalg.norm(rel, axis=-1, keepdims=True)
    rel = rel * np.minimum(1.0, GOAL_RANGE[1] / np.maximum(norm, 1e-9))
    return np.concatenate([np.asarray(ant_obs, dtype=np.float64)[..., :ANT_OBS_DIM], rel], -1)


class GoalReachAnt(gym.Env):
    """Ant-v5 on open ground with a goal to reach (see the module docstring). Observation (29,)
    float64, action (8,) in [-1, 1]; `info["reached"]` counts the goals reached so far."""

    def __init__(self) -> None:
        # lazy: gymnasium's MuJoCo envs import mujoco (+1.5 s measured), only to train or roll out
        from gymnasium.envs.mujoco.ant_v5 import AntEnv

        self.ant = AntEnv(
            include_cfrc_ext_in_observation=False, exclude_current_positions_from_observation=False
        )
        self.action_space = self.ant.action_space
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (ANT_OBS_DIM + 2,), np.float64)
        self._goal = np.zeros(2)
        self._dist = 0.0
        self._reached = 0

    def _new_goal(self, xy: np.ndarray) -> None:
        r = self.np_random.uniform(*GOAL_RANGE)
        angle = self.np_random.uniform(0.0, 2 * np.pi)
        self._goal = xy + r * np.array([np.cos(angle), np.sin(angle)])
        self._dist = float(np.linalg.norm(self._goal - xy))

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        obs, info = self.ant.reset(seed=seed)
        self._reached = 0
        self._new_goal(obs[:2])
        return policy_input(obs[2:], obs[:2], self._goal), info

    def step(self, action):
        obs, _, terminated, truncated, info = self.ant.step(action)
        xy = obs[:2]
        dist = float(np.linalg.norm(self._goal - xy))
        reward = (
            (self._dist - dist) / self.ant.dt
            + info["reward_survive"]
            + info["reward_ctrl"]
            + info["reward_contact"]
        )
        self._dist = dist
        if dist <= REACH_RADIUS:
            reward += REACH_BONUS
            self._reached += 1
            self._new_goal(xy)
        info["reached"] = self._reached
        return policy_input(obs[2:], xy, self._goal), reward, terminated, truncated, info

    def close(self) -> None:
        self.ant.close()


def make_goal_env() -> gym.Env:
    """GoalReachAnt cut at EPISODE_STEPS steps."""
    return gym.wrappers.TimeLimit(GoalReachAnt(), max_episode_steps=EPISODE_STEPS)


sac.register_env(
    SAC_ENV,
    sac.SacEnv(
        gym_id="Ant-v5",
        make=make_goal_env,
        steps=SAC_STEPS,
        settings={
            "task": "goal reaching on open ground",
            "goal_range": list(GOAL_RANGE),
            "reach_radius": REACH_RADIUS,
            "reach_bonus": REACH_BONUS,
            "episode_steps": EPISODE_STEPS,
            "include_cfrc_ext_in_observation": False,
        },
    ),
)


def train(tier: str, seed: int, *, steps: int | None = None, progress: bool = True) -> sac.SacRun:
    """Train (or resume, or load) the goal-reaching SAC run of `tier` and `seed`."""
    return sac.train_sac(SAC_ENV, tier, seed, steps=steps, progress=progress)


def run_path(tier: str, seed: int) -> Any:
    """The folder of the default-budget run of `tier` and `seed`."""
    return sac.runs_dir() / sac.run_name(SAC_ENV, tier, seed)


def success_rate(policy: sac.SacPolicy, trials: int, seed: int) -> float:
    """The fraction of `trials` single-goal trials the deterministic `policy` wins: from a seeded
    reset of GoalReachAnt, reach its first goal (GOAL_RANGE away) within TRIAL_STEPS steps."""
    env = GoalReachAnt()
    wins = 0
    try:
        for i in range(trials):
            obs, _ = env.reset(seed=_TRIAL_SEED + 1000 * seed + i)
            for _ in range(TRIAL_STEPS):
                obs, _, terminated, _, info = env.step(policy.act(obs).astype(np.float32))
                if info["reached"] or terminated:
                    break
            wins += bool(info["reached"])
    finally:
        env.close()
    return wins / trials
