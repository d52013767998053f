"""FrankaKitchen-v1 (gymnasium-robotics) as D4RL scores it, and the flat vector planners see.

D4RL's kitchen datasets and their Minari ports (`D4RL/kitchen/partial-v2`, `mixed-v2`):

- kitchen-partial: tasks microwave, kettle, light switch, slide cabinet (D4RL's
  `KitchenMicrowaveKettleLightSliderV0`; Minari's partial dataset holds these four goals).
- kitchen-mixed: tasks microwave, kettle, bottom burner, light switch
  (`KitchenMicrowaveKettleBottomBurnerLightV0`).

Evaluation follows D4RL: 280 steps, a task counts once when its joints come within 0.3 of the
goal (the reward of that step is the number of tasks completed in it, and a completed task is
removed), the episode ends early once all four are done. So an episode's return is the number of
tasks completed, and D4RL's normalised score (ref min 0, max 4) is 25 x tasks completed.

The flat observation: D4RL's kitchen observation was 60-d (robot qpos 9, object qpos 21, the
constant 30-d goal); Minari's is a dict whose `observation` is 59-d (robot qpos 9 and qvel 9,
object qpos 21 and qvel 20) beside per-task `achieved_goal` / `desired_goal` dicts. Planners see
the 59-d `observation` alone: `desired_goal` is the same in every step of every episode of an
env (the four tasks' targets), and `achieved_goal` repeats entries of the object qpos.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym
import numpy as np

from hdbench.errors import ConfigError

GYM_ID = "FrankaKitchen-v1"
# D4RL env name -> the four tasks it scores.
TASKS: dict[str, tuple[str, ...]] = {
    "kitchen-partial": ("microwave", "kettle", "light switch", "slide cabinet"),
    "kitchen-mixed": ("microwave", "kettle", "bottom burner", "light switch"),
}
NAMES = tuple(TASKS)
# D4RL env name -> its Minari id (human demonstrations: downloaded, never generated).
MINARI_IDS: dict[str, str] = {
    "kitchen-partial": "D4RL/kitchen/partial-v2",
    "kitchen-mixed": "D4RL/kitchen/mixed-v2",
}
# D4RL's reference returns: no task (0) to all four (4).
D4RL_REFS = (0.0, 4.0)
MAX_STEPS = 280
# Minari's kitchen data were recorded with up to 450 steps per episode, every task kept in the
# reward after completion and no early end (the env spec in partial-v2's metadata).
DATA_MAX_STEPS = 450
OBS_DIM, ACT_DIM = 59, 9


def check_env(env: str) -> str:
    """`env` itself when it is one of NAMES; ConfigError naming them otherwise."""
    if env not in TASKS:
        raise ConfigError(f"unknown kitchen env {env!r}; expected one of {', '.join(NAMES)}")
    return env


def _register() -> None:
    # lazy: gymnasium_robotics imports mujoco and registers every env (+2.1 s measured); the
    # catalogue needs neither
    import gymnasium_robotics

    gym.register_envs(gymnasium_robotics)


def _spec(env: str, max_steps: int, as_d4rl: bool) -> gym.envs.registration.EnvSpec:
    """FrankaKitchen-v1 with `env`'s four tasks; `as_d4rl`: each task rewarded once and the
    episode ended when all are done (D4RL's scoring), else every task kept in the reward."""
    _register()
    return dataclasses.replace(
        gym.spec(GYM_ID),
        max_episode_steps=max_steps,
        kwargs={
            "tasks_to_complete": list(TASKS[check_env(env)]),
            "remove_task_when_completed": as_d4rl,
            "terminate_on_tasks_completed": as_d4rl,
        },
    )


def eval_spec(env: str) -> gym.envs.registration.EnvSpec:
    """The env D4RL scores `env` in: its four tasks, each rewarded once, 280 steps."""
    return _spec(env, MAX_STEPS, as_d4rl=True)


def data_spec(env: str) -> gym.envs.registration.EnvSpec:
    """The env Minari's kitchen data were recorded in (see DATA_MAX_STEPS)."""
    return _spec(env, DATA_MAX_STEPS, as_d4rl=False)


def make_env(env: str) -> gym.Env:
    """The evaluation env of `env` (see `eval_spec`)."""
    return gym.make(eval_spec(env))


def flat_obs(obs: dict[str, Any]) -> np.ndarray:
    """A FrankaKitchen observation dict -> its 59-d `observation` (float64), the planner's view."""
    return np.asarray(obs["observation"], dtype=np.float64)
