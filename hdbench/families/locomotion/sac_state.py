"""What an SB3 SAC run keeps beyond `model.zip`, read and written: the state that makes a resumed
run continue bit for bit (`resume_state`, `restore`) and the replay buffer cut into episodes
(`replay_episodes`). The half of `sac` that touches torch and SB3's internals.
"""

from __future__ import annotations

import copy
import random
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.save_util import load_from_pkl

from hdbench.errors import HdbenchError
from hdbench.families.env_state import env_state, restore_env_state
from hdbench.families.locomotion.envs import Trajectory


def resume_state(model) -> dict[str, Any]:
    """Everything beyond model.zip and the replay buffer that SAC's next steps depend on: the
    random states (torch: the actor's samples; numpy: the buffer's batches; python; the action
    space: actions before `learning_starts`), the last observation and the training env."""
    vec = model.get_env()
    return {
        "torch": torch.get_rng_state(),
        "numpy": np.random.get_state(),
        "python": random.getstate(),
        "action_space": copy.deepcopy(model.action_space.np_random),
        "last_obs": copy.deepcopy(model._last_obs),
        "last_original_obs": copy.deepcopy(model._last_original_obs),
        "vec_seeds": list(vec._seeds),
        "vec_options": copy.deepcopy(vec._options),
        "envs": [env_state(e) for e in vec.envs],
    }


def restore(model, saved: dict[str, Any]) -> None:
    vec = model.get_env()
    vec.reset()  # the wrappers refuse a step before a reset; the state below overwrites it
    for env, state in zip(vec.envs, saved["envs"], strict=True):
        restore_env_state(env, state)
    vec._seeds, vec._options = list(saved["vec_seeds"]), saved["vec_options"]
    model._last_obs, model._last_original_obs = saved["last_obs"], saved["last_original_obs"]
    model.action_space._np_random = saved["action_space"]
    torch.set_rng_state(saved["torch"])
    np.random.set_state(saved["numpy"])
    random.setstate(saved["python"])


def replay_episodes(ckpt: Path, step: int) -> list[Trajectory]:
    """The first `step` transitions of the replay buffer saved in checkpoint folder `ckpt`, cut
    into episodes. An episode ends at SB3's `done`: terminated unless SB3 marked it a timeout;
    or where the next transition does not continue it (the env was reset by an old resume), or at
    `step`: both truncated. Actions are mapped from SAC's [-1, 1] back to the env's bounds."""
    buf = load_from_pkl(ckpt / "replay.pkl")
    held = buf.buffer_size if buf.full else buf.pos
    if step > held:
        raise HdbenchError(f"{ckpt}: the replay buffer holds {held} transitions, not {step}")
    obs = buf.observations[:step, 0]
    nxt = buf.next_observations[:step, 0]
    scaled = buf.actions[:step, 0]
    rew = buf.rewards[:step, 0].astype(np.float64)
    done = buf.dones[:step, 0] > 0
    timeout = buf.timeouts[:step, 0] > 0
    # SB3 stores next_obs as the very array that becomes the next obs, so equality is exact.
    breaks = np.zeros(step, dtype=bool)
    breaks[:-1] = np.any(nxt[:-1] != obs[1:], axis=1)
    ends = done | breaks
    ends[-1] = True
    low, high = buf.action_space.low, buf.action_space.high
    actions = (low + 0.5 * (scaled + 1.0) * (high - low)).astype(np.float32)
    out, start = [], 0
    for t in np.flatnonzero(ends):
        terminated = bool(done[t] and not timeout[t])
        out.append(
            Trajectory(
                observations=np.concatenate([obs[start : t + 1], nxt[t : t + 1]]).astype(
                    np.float64
                ),
                actions=actions[start : t + 1],
                rewards=rew[start : t + 1],
                terminated=terminated,
                truncated=not terminated,
            )
        )
        start = t + 1
    return out
