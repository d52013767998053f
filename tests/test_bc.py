"""Behaviour cloning, the offline-RL tables' reference row: it learns the data's actions, runs
through the trainer's checkpoints like any planner, and a longer budget continues a shorter one."""

from __future__ import annotations

import numpy as np
import pytest

from hdbench import planners
from hdbench.data.minari_io import Episode
from hdbench.planners.config import PlannerConfig

OBS, ACT = 5, 2
W = np.random.default_rng(0).normal(size=(OBS, ACT))


def _episodes(n: int = 20, length: int = 50) -> list[Episode]:
    """Actions a fixed smooth function of the observation: what BC should recover."""
    rng = np.random.default_rng(1)
    out = []
    for _ in range(n):
        obs = rng.normal(size=(length + 1, OBS)).astype(np.float32)
        act = np.tanh(obs[:-1] @ W).astype(np.float32)
        out.append(Episode(obs, act, np.zeros(length, np.float32)))
    return out


def _config(steps: int) -> PlannerConfig:
    return PlannerConfig(
        planner="bc",
        horizon=8,
        dim_mults=(1, 2),
        train_steps=steps,
        batch_size=64,
        lr=1e-3,
        ema_start=0,
        ema_decay=0.9,
        ema_every=1,
        checkpoint_every=100,
        normalizer="gaussian",
    )


@pytest.mark.slow
def test_bc_learns_the_datas_actions_and_resumes(tmp_path) -> None:
    episodes = _episodes()
    short = planners.build(_config(200), OBS, ACT)
    report = short.fit(episodes, tmp_path, data_key="d")
    assert report.components["policy"]["updates"] == 200
    obs = np.random.default_rng(2).normal(size=(100, OBS)).astype(np.float32)
    err_short = np.abs(short.act(obs, None) - np.tanh(obs @ W)).mean()
    # A longer budget shares the model (its key leaves out train_steps) and continues it.
    long = planners.build(_config(600), OBS, ACT)
    assert long.component_keys("d") == short.component_keys("d")
    again = long.fit(episodes, tmp_path, data_key="d")
    assert again.components["policy"]["resumed_from"] == 200
    err_long = np.abs(long.act(obs, None) - np.tanh(obs @ W)).mean()
    untrained = np.abs(np.tanh(obs @ W)).mean()  # an all-zero policy's error
    assert err_long < err_short < untrained
    assert err_long < 0.25 * untrained
    # Closed-loop interface: one action per call, the first of its (one-step) sequence.
    seq = long.plan_actions(obs[:3], None)
    assert seq.shape == (3, 1, ACT)
    np.testing.assert_array_equal(seq[:, 0], long.act(obs[:3], None))
    # The budget's snapshots reload exactly the weights evaluated along the way.
    assert long.load(tmp_path, "d", 200) == 200
    np.testing.assert_allclose(long.act(obs, None), short.act(obs, None), rtol=0, atol=0)
    with pytest.raises(ValueError, match="closed loop"):
        long.plan(obs[:1], None)
