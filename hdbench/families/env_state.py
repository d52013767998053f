"""A gymnasium env's state in the middle of an episode, to save and put back.

A killed SAC run (`hdbench.families.locomotion.sac`) and a killed closed-loop evaluation
(`hdbench.families.common.rollout`) resume from it bit for bit: a fresh env of the same
kind, reset once, then `restore_env_state` makes it the env that was saved, so the next step
returns what the old env would have. Envs need not cooperate: every layer's plain attributes are
taken (a TimeLimit's step count, a Monitor's rewards, an env's goal and random generator),
MuJoCo's MjData whole, and inner or composed envs recursively.
"""

from __future__ import annotations

import copy
from typing import Any

import gymnasium as gym
import numpy as np

EnvState = dict[str, tuple[str, Any]]


def _plain(value: Any) -> bool:
    """Whether `value` is data an env layer keeps (numbers, text, arrays and containers of
    them), as opposed to its spaces, simulator model, renderer or spec."""
    if value is None or isinstance(value, (bool, int, float, str, np.ndarray, np.generic)):
        return True
    if isinstance(value, (list, tuple)):
        return all(_plain(v) for v in value)
    if isinstance(value, dict):
        return all(isinstance(k, str) and _plain(v) for k, v in value.items())
    return False


def env_state(env: Any) -> EnvState:
    """What a gymnasium env is in the middle of an episode: per attribute of each layer, the
    plain values (`_plain`: a TimeLimit's step count, a Monitor's rewards, a goal), random
    generators, MuJoCo's MjData (whole: positions, velocities, warm start and the derived
    quantities a step reads before it integrates) and, recursively, the envs it holds (a
    wrapper's inner env, or an env composed of another). -> {attribute: (kind, value)}, copies
    that later steps do not change, and picklable."""
    try:
        # lazy: mujoco (+1.4 s measured) is optional here (an env without MuJoCo)
        from mujoco import MjData

        mujoco_data: tuple[type, ...] = (MjData,)
    except ImportError:  # an env without MuJoCo
        mujoco_data = ()
    out: EnvState = {}
    for name, value in vars(env).items():
        if isinstance(value, gym.Env):
            out[name] = ("env", env_state(value))
        elif isinstance(value, mujoco_data):
            out[name] = ("mjdata", copy.copy(value))  # MjData's copy is a deep one
        elif isinstance(value, np.random.Generator) or _plain(value):
            out[name] = ("value", copy.deepcopy(value))
    return out


def restore_env_state(env: Any, state: EnvState) -> None:
    """Put `env` (built as the one `state` was taken from, and reset once) back into `state`."""
    for name, (kind, value) in state.items():
        if kind == "env":
            restore_env_state(getattr(env, name), value)
        elif kind == "mjdata" and getattr(env, "model", None) is not None:
            import mujoco  # lazy: only where a MuJoCo env was saved, as in env_state

            # Into the env's own MjData: its renderer and sensors keep pointing at it.
            mujoco.mj_copyData(getattr(env, name), env.model, value)
        else:
            setattr(env, name, copy.deepcopy(value))
