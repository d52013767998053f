"""An env's state taken mid-episode and put into a fresh env of its kind: the next steps are
the old env's, bit for bit (what a killed SAC run or closed-loop evaluation resumes from)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from hdbench.families.env_state import env_state, restore_env_state


def _flat(obs) -> np.ndarray:
    if isinstance(obs, dict):
        return np.concatenate([_flat(obs[k]) for k in sorted(obs)])
    return np.asarray(obs, dtype=np.float64).ravel()


def _make(name: str):
    if name == "hopper":
        from hdbench.families.locomotion.envs import make_env

        return make_env("hopper")
    if name == "antmaze-umaze":
        from hdbench.families.antmaze.envs import make_eval_env

        return make_eval_env("antmaze-umaze")
    from hdbench.families.kitchen.envs import make_env

    return make_env("kitchen-partial")


@pytest.mark.slow
@pytest.mark.parametrize("name", ["hopper", "antmaze-umaze", "kitchen-partial"])
def test_a_restored_env_steps_as_the_saved_one(name: str) -> None:
    env = _make(name)
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    low, high = env.action_space.low, env.action_space.high
    actions = rng.uniform(low, high, size=(40, *low.shape))
    for a in actions[:15]:
        env.step(0.3 * a)  # small actions: hopper must not fall before the state is taken
    saved = pickle.loads(pickle.dumps(env_state(env)))  # as stored on disk
    expected = [env.step(a)[:4] for a in actions[15:]]
    fresh = _make(name)
    fresh.reset(seed=99)  # another start: everything must come from the saved state
    restore_env_state(fresh, saved)
    for (obs, rew, term, trunc), a in zip(expected, actions[15:], strict=True):
        o, r, t, tr, _ = fresh.step(a)
        assert np.array_equal(_flat(o), _flat(obs)) and r == rew and (t, tr) == (term, trunc)
        if term or trunc:
            break
    env.close()
    fresh.close()
