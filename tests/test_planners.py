"""Planners: registry, plan shapes, HD's segment endpoints, SD's stride, training and resume."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from hdbench import planners
from hdbench.errors import ConfigError
from hdbench.planners.config import PlannerConfig
from hdbench.planners.sparse import expand_subgoals

TINY = dict(
    dim=8,
    dim_mults=(1, 2),
    low_dim_mults=(1, 2),
    n_diffusion_steps=4,
    low_n_diffusion_steps=4,
    train_steps=4,
    batch_size=4,
    checkpoint_every=2,
    ema_start=0,
    ema_every=1,
)


@pytest.fixture(scope="module")
def umaze_episodes(tmp_path_factory) -> list:
    import os

    root = tmp_path_factory.mktemp("minari")
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(root)
    try:
        from hdbench.data.minari_io import load_episodes
        from hdbench.families.maze.datasets import generate_dataset

        dataset_id = generate_dataset(
            "maze2d-umaze", tier="smoke", steps=3000, progress=False, ref_episodes=2
        )
        return load_episodes(dataset_id)
    finally:
        if old is None:
            os.environ.pop("MINARI_DATASETS_PATH")
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def _starts_goals(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Start and goal observations (n, 4) at rest: [x, y, 0, 0]."""
    rng = np.random.default_rng(0)
    at_rest = np.zeros((n, 2))
    starts = np.concatenate([rng.uniform(-1, 1, (n, 2)), at_rest], axis=1)
    goals = np.concatenate([rng.uniform(-1, 1, (n, 2)), at_rest], axis=1)
    return starts.astype(np.float32), goals.astype(np.float32)


def _record_chains(monkeypatch, component) -> list[np.ndarray]:
    """Make `component`'s diffusion model record every chain it samples, unnormalised:
    (n_timesteps + 1, batch, length, feature_dim) each. These are the raw samples, read before
    `Component.sample` overwrites the pinned entries with the caller's values."""
    chains: list[np.ndarray] = []
    sample = component.diffusion.sample

    def recording(cond, batch, **kwargs):
        chain = sample(cond, batch, **{**kwargs, "return_chain": True})
        chains.append(component.normalizer.unnormalize(chain.float().cpu().numpy()))
        return chain[-1]

    monkeypatch.setattr(component.diffusion, "sample", recording)
    return chains


def _assert_held(chain: np.ndarray, point: int, values: np.ndarray) -> None:
    """chain: (T + 1, batch, length, feature); values: (batch, obs_dim) held at `point` at every
    step of the chain, to float32 round-trip tolerance (pins are held in normalised space)."""
    held = chain[:, :, point, : values.shape[-1]]
    np.testing.assert_allclose(held, np.broadcast_to(values, held.shape), rtol=1e-6, atol=1e-5)


def test_registry_lists_planners_and_rejects_unknown() -> None:
    assert {"diffuser", "sd", "sd_da", "hd", "hd_da"} <= set(planners.available())
    with pytest.raises(ConfigError) as err:
        planners.planner_class("transformer")
    for name in planners.available():
        assert name in str(err.value)


def test_expand_subgoals_advances_every_k_steps() -> None:
    sub = np.arange(3)[None, :, None].astype(float)  # g_0, g_1, g_2
    plan = expand_subgoals(sub, K=4)
    assert plan.shape == (1, 9, 1)
    # The controller follows plan[t + 1]: g_1 for t = 0..3, g_2 for t = 4..7.
    assert [plan[0, t + 1, 0] for t in range(8)] == [1, 1, 1, 1, 2, 2, 2, 2]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["diffuser", "sd", "sd_da", "hd", "hd_da"])
def test_each_planner_trains_and_plans_on_umaze(
    name: str, umaze_episodes, tmp_path: Path, monkeypatch
) -> None:
    horizon, K = (32 if name == "diffuser" else 30), 5
    config = PlannerConfig(planner=name, horizon=horizon, K=K, **TINY)
    planner = planners.build(config, obs_dim=4, act_dim=2)
    report = planner.fit(umaze_episodes, tmp_path, data_key="umaze-test")
    assert all(c["updates"] == 4 for c in report.components.values())
    chains = {n: _record_chains(monkeypatch, c) for n, c in planner.components.items()}
    starts, goals = _starts_goals(3)
    plans = planner.plan(starts, goals)
    expected = 32 if name == "diffuser" else (30 // 5 - 1) * 5 + 1
    assert plans.shape == (3, expected, 4)
    assert np.isfinite(plans).all()
    # The returned plan carries the caller's start and goal bit for bit...
    np.testing.assert_array_equal(plans[:, 0], starts)
    np.testing.assert_array_equal(plans[:, -1], goals)
    # ...but that is Component.sample's final overwrite. The diffusion chain itself must hold
    # them: at every reverse step, before the overwrite.
    (chain,) = chains["dense" if name == "diffuser" else "high"]
    _assert_held(chain, 0, starts)
    _assert_held(chain, -1, goals)
    # The plan's free points are the chain's final sample (the one recorded is the one used).
    points = plans if name == "diffuser" else plans[:, ::K]
    np.testing.assert_allclose(points[:, 1:-1], chain[-1, :, 1:-1, :4], rtol=1e-6, atol=1e-6)
    if "low" in chains:
        # Row i * n_seg + j of the low-level batch is plan i's segment j.
        (low,) = chains["low"]
        n_seg = 30 // 5 - 1
        _assert_held(low[:, ::n_seg], 0, starts)
        _assert_held(low[:, n_seg - 1 :: n_seg], K, goals)
        by_plan = low.reshape(len(low), 3, n_seg, K + 1, -1)[..., :4]
        # Consecutive segments meet at their shared subgoal at every step of the chain.
        np.testing.assert_allclose(
            by_plan[:, :, :-1, K], by_plan[:, :, 1:, 0], rtol=1e-6, atol=1e-5
        )


@pytest.mark.slow
def test_hd_segments_end_exactly_at_subgoals(umaze_episodes, tmp_path: Path, monkeypatch) -> None:
    config = PlannerConfig(planner="hd", horizon=120, K=15, **TINY)
    planner = planners.build(config, obs_dim=4, act_dim=2)
    planner.fit(umaze_episodes, tmp_path, data_key="umaze-test")
    starts, goals = _starts_goals(2)
    subgoals, full = planner.plan_full(starts, goals)
    assert subgoals.shape == (2, 8, 4)  # 120 // 15 points
    assert full.shape == (2, 7 * 15 + 1, 6)
    # Every K-th state of the dense plan is a subgoal, exactly: SD subgoals are K steps apart.
    np.testing.assert_array_equal(full[:, ::15, :4], subgoals)
    chains = _record_chains(monkeypatch, planner.components["low"])
    seg = planner.segments(subgoals)
    assert seg.shape == (2, 7, 16, 6)
    np.testing.assert_array_equal(seg[:, :, 0, :4], subgoals[:, :-1])
    np.testing.assert_array_equal(seg[:, :, -1, :4], subgoals[:, 1:])
    # The raw low-level chain (before Component.sample restores the pins) starts and ends each
    # segment at its subgoals at every reverse step, not only in the returned plan.
    (chain,) = chains
    _assert_held(chain, 0, subgoals[:, :-1].reshape(-1, 4))
    _assert_held(chain, 15, subgoals[:, 1:].reshape(-1, 4))
    np.testing.assert_allclose(
        seg[:, :, 1:-1], chain[-1].reshape(seg.shape)[:, :, 1:-1], rtol=1e-6, atol=1e-6
    )
    assert planner.act(starts, goals).shape == (2, 2)


def test_hd_high_level_is_sd_and_shared_by_key() -> None:
    sd = planners.build(PlannerConfig(planner="sd", horizon=120, **TINY), 4, 2)
    hd = planners.build(PlannerConfig(planner="hd", horizon=120, **TINY), 4, 2)
    hd_da = planners.build(PlannerConfig(planner="hd_da", horizon=120, **TINY), 4, 2)
    assert sd.component_keys("d")["high"] == hd.component_keys("d")["high"]
    assert hd.component_keys("d")["high"] != hd_da.component_keys("d")["high"]
    assert hd.component_keys("d")["high"] != hd.component_keys("other")["high"]


@pytest.mark.slow
def test_resumed_training_continues_from_checkpoint(umaze_episodes, tmp_path: Path) -> None:
    # A run stopped at update 2 (as if killed) leaves its checkpoint; the same config with a
    # budget of 4 finds it by key and continues from update 2, not from zero.
    short = PlannerConfig(planner="diffuser", horizon=16, **{**TINY, "train_steps": 2})
    first = planners.build(short, 4, 2).fit(umaze_episodes, tmp_path, data_key="k")
    assert first.components["dense"]["resumed_from"] == 0
    full = PlannerConfig(planner="diffuser", horizon=16, **TINY)
    planner = planners.build(full, 4, 2)
    assert planner.component_keys("k") == planners.build(short, 4, 2).component_keys("k")
    report = planner.fit(umaze_episodes, tmp_path, data_key="k")
    assert report.components["dense"]["resumed_from"] == 2
    assert report.components["dense"]["updates"] == 4
    again = planner.fit(umaze_episodes, tmp_path, data_key="k")
    assert again.components["dense"]["resumed_from"] == 4
    # Both budgets' EMA snapshots stay readable for the budget curve.
    assert planner.load(tmp_path, "k", step=2) == 2
    assert planner.load(tmp_path, "k") == 4


@pytest.mark.slow
def test_value_guidance_trains_a_return_model(umaze_episodes, tmp_path: Path) -> None:
    config = PlannerConfig(
        planner="hd",
        horizon=20,
        K=5,
        goal_conditioned=False,
        guide_scale=0.1,
        value_train_steps=3,
        **TINY,
    )
    planner = planners.build(config, 4, 2)
    report = planner.fit(umaze_episodes, tmp_path, data_key="k")
    assert report.components["high"]["value_updates"] == 3
    assert planner.components["low"].value_net is not None
    starts, _ = _starts_goals(2)
    actions = planner.act(starts, None)
    assert actions.shape == (2, 2) and np.isfinite(actions).all()


@pytest.mark.slow
def test_a_model_killed_before_its_j_reports_the_training_it_had(
    umaze_episodes, tmp_path: Path
) -> None:
    # Killed after the diffusion model's last update but before J trained (so before the
    # planner kept its report): the rerun trains only J, and the model's loss and rate are the
    # ones its training ended with, not NaN (which the runner would take for a failure).
    import shutil

    budget = {**TINY, "train_steps": 8, "checkpoint_every": 4}  # 8: the last 3 updates timed
    config = PlannerConfig(
        planner="diffuser", horizon=16, goal_conditioned=False, value_train_steps=3, **budget
    )
    planner = planners.build(config, 4, 2)
    first = planner.fit(umaze_episodes, tmp_path, data_key="k").components["dense"]
    ckpt = tmp_path / planner.component_keys("k")["dense"]
    shutil.rmtree(ckpt / "value")
    (ckpt / "timing.json").unlink()
    rerun = planners.build(config, 4, 2).fit(umaze_episodes, tmp_path, data_key="k")
    again = rerun.components["dense"]
    assert again["resumed_from"] == 8 and again["value_resumed_from"] == 0
    assert np.isfinite(again["final_loss"]) and again["final_loss"] == first["final_loss"]
    assert np.isfinite(first["sec_per_100_updates"])
    assert again["sec_per_100_updates"] == pytest.approx(first["sec_per_100_updates"])
    # Kept beside the model: a later fit that trains nothing reads both back, J's numbers too.
    later = planners.build(config, 4, 2).fit(umaze_episodes, tmp_path, data_key="k")
    assert later.components["dense"]["final_loss"] == first["final_loss"]
    assert later.components["dense"]["value_updates"] == 3
    # Found first by a fit at half the budget (a staged evaluation's first stage, with no loss
    # of its own): the full budget's fit after it still reports the checkpoint's loss.
    shutil.rmtree(ckpt / "value")
    (ckpt / "timing.json").unlink()
    half = config.model_copy(update={"train_steps": 4})
    staged = planners.build(half, 4, 2).fit(umaze_episodes, tmp_path, data_key="k")
    assert staged.components["dense"]["final_loss"] is None
    full = planners.build(config, 4, 2).fit(umaze_episodes, tmp_path, data_key="k")
    assert full.components["dense"]["final_loss"] == first["final_loss"]
    assert full.components["dense"]["value_updates"] == 3


@pytest.mark.slow
def test_a_planner_can_train_again_in_the_same_process(umaze_episodes, tmp_path: Path) -> None:
    import shutil

    planner = planners.build(PlannerConfig(planner="diffuser", horizon=16, **TINY), 4, 2)
    planner.fit(umaze_episodes, tmp_path, data_key="k")
    shutil.rmtree(tmp_path)
    report = planner.fit(umaze_episodes, tmp_path, data_key="k")
    assert report.components["dense"]["resumed_from"] == 0
    assert report.components["dense"]["updates"] == 4


@pytest.mark.slow
def test_ddim_planning_shares_the_models_and_holds_the_pins(umaze_episodes, tmp_path: Path) -> None:
    ddpm = planners.build(PlannerConfig(planner="hd", horizon=120, K=15, **TINY), 4, 2)
    ddpm.fit(umaze_episodes, tmp_path, data_key="k")
    fast = planners.build(
        PlannerConfig(planner="hd", horizon=120, K=15, sample_steps=2, low_sample_steps=3, **TINY),
        4,
        2,
    )
    # Sampling only: the same trained models, loaded from the same folders.
    assert fast.component_keys("k") == ddpm.component_keys("k")
    fast.load(tmp_path, "k")
    starts, goals = _starts_goals(2)
    calls = []
    for component in fast.components.values():
        run = component.diffusion.sample_ddim

        def counted(*args, _run=run, **kw):
            calls.append(args[2])
            return _run(*args, **kw)

        component.diffusion.sample_ddim = counted
    subgoals, full = fast.plan_full(starts, goals)
    # The high level with its 2 steps, then all low-level segments in one batch with 3.
    assert calls == [2, 3]
    np.testing.assert_array_equal(full[:, ::15, :4], subgoals)
    np.testing.assert_array_equal(subgoals[:, -1], goals)
    with pytest.raises(ConfigError, match="sample_steps"):
        planners.build(
            PlannerConfig(planner="hd", horizon=120, sample_steps=2, guide_scale=0.1, **TINY), 4, 2
        )
    with pytest.raises(ConfigError, match="low_sample_steps: 3 without sample_steps"):
        planners.build(PlannerConfig(planner="hd", horizon=120, low_sample_steps=3, **TINY), 4, 2)


@pytest.mark.slow
def test_tracked_averages_share_one_run_and_the_pick_loads_its_own(
    umaze_episodes, tmp_path: Path
) -> None:
    # One run keeps several weight averages; configs that differ only in which one plans share
    # the run's folder (no retraining) and each loads its own average.
    tracked = ((0.0, 1), (0.9, 1))
    official = PlannerConfig(
        planner="diffuser", horizon=16, **{**TINY, "ema_decay": 0.9}, ema_tracked=tracked
    )
    raw = official.model_copy(update={"ema_decay": 0.0})
    a, b = planners.build(official, 4, 2), planners.build(raw, 4, 2)
    assert a.component_keys("k") == b.component_keys("k")
    untracked = PlannerConfig(planner="diffuser", horizon=16, **{**TINY, "ema_decay": 0.9})
    assert planners.build(untracked, 4, 2).component_keys("k") != a.component_keys("k")
    a.fit(umaze_episodes, tmp_path, data_key="k")
    report = b.fit(umaze_episodes, tmp_path, data_key="k")
    assert report.components["dense"]["resumed_from"] == 4, "the second pick trains nothing"
    b.load(tmp_path, "k")
    wa = a.components["dense"].diffusion.state_dict()
    wb = b.components["dense"].diffusion.state_dict()
    assert any(not torch.equal(wa[k], wb[k]) for k in wa), "the two averages differ"
    folder = tmp_path / a.component_keys("k")["dense"]
    assert {p.name for p in folder.glob("ema-*_00000004.pt")} == {
        "ema-0x1_00000004.pt",
        "ema-0.9x1_00000004.pt",
    }


def test_ema_pick_must_be_tracked() -> None:
    with pytest.raises(ConfigError, match="ema_decay / ema_every"):
        planners.check(
            PlannerConfig(planner="diffuser", ema_decay=0.99, ema_tracked=((0.995, 10),))
        )
    with pytest.raises(ConfigError, match="key ema_tracked"):
        planners.check(PlannerConfig(planner="diffuser", ema_tracked=((0.995, 10), (0.995, 10))))


@pytest.mark.slow
def test_reseeded_sd_and_hd_draw_the_same_subgoals(umaze_episodes, tmp_path: Path) -> None:
    # Paired evaluation: after a reseed, SD's subgoals are HD's (the shared high level is
    # sampled first with the same noise), whatever either sampled before.
    hd = planners.build(PlannerConfig(planner="hd", horizon=60, K=15, **TINY), 4, 2)
    hd.fit(umaze_episodes, tmp_path, data_key="k")
    sd = planners.build(PlannerConfig(planner="sd", horizon=60, K=15, **TINY), 4, 2)
    sd.load(tmp_path, "k")
    starts, goals = _starts_goals(3)
    hd.plan(starts, goals)  # drift HD's generator first
    hd.reseed()
    sd.reseed()
    subgoals, _ = hd.plan_full(starts, goals)
    np.testing.assert_array_equal(sd.subgoals(starts, goals), subgoals)
    # Without the reseed the noise has moved on.
    assert not np.array_equal(sd.subgoals(starts, goals), subgoals)


@pytest.mark.slow
def test_parallel_levels_train_the_same_weights_as_one_after_another(
    umaze_episodes, tmp_path: Path
) -> None:
    # HD's levels (each with a J) trained in two spawned processes at once must end where
    # training them in turn ends, and their metrics must still reach the caller's logger.
    config = PlannerConfig(
        planner="hd",
        horizon=20,
        K=5,
        value_train_steps=3,
        value_val_fraction=0.2,
        **{**TINY, "train_steps": 8, "checkpoint_every": 4},
    )
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # the workers' share below, so both runs reduce alike
    try:
        serial = planners.build(config, 4, 2).fit(umaze_episodes, tmp_path / "a", data_key="k")
        torch.set_num_threads(2)
        logged: list[tuple[str, float, int]] = []
        planner = planners.build(config, 4, 2)
        par = planner.fit(
            umaze_episodes,
            tmp_path / "b",
            log=lambda k, v, s: logged.append((k, v, s)),
            data_key="k",
            parallel=True,
        )
    finally:
        torch.set_num_threads(threads)
    keys = planner.component_keys("k")
    for name in ("high", "low"):
        for path in ("latest.pt", "ema_00000008.pt", "value/latest.pt"):
            a = torch.load(tmp_path / "a" / keys[name] / path, weights_only=True)
            b = torch.load(tmp_path / "b" / keys[name] / path, weights_only=True)
            a, b = (x.get("model", x) for x in (a, b))
            assert a.keys() == b.keys()
            assert all(torch.equal(a[k], b[k]) for k in a), (name, path)
        report = par.components[name]
        assert report["updates"] == 8 and report["resumed_from"] == 0
        assert np.isfinite(report["sec_per_100_updates"])
        assert report["value_val_loss"] == pytest.approx(serial.components[name]["value_val_loss"])
        assert {k for k, _, _ in logged} >= {f"{name}/loss", f"{name}/value_loss"}
    # The planner holds the trained weights: it plans at once.
    starts, goals = _starts_goals(2)
    assert planner.plan(starts, goals).shape[0] == 2
    # Nothing left to train: no worker starts, the stored rates are read back.
    again = planners.build(config, 4, 2).fit(
        umaze_episodes, tmp_path / "b", data_key="k", parallel=True
    )
    assert again.components["low"]["resumed_from"] == 8
    assert again.components["low"]["sec_per_100_updates"] == report["sec_per_100_updates"]
