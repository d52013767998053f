"""The locomotion family: closed-loop episodes in lockstep (one batched policy call per step),
terminations honoured, D4RL-scale scores, and the smoke suite end to end through the runner."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from hdbench.families.base import EvalSpec
from hdbench.families.common.rollout import rollout
from tests.fixtures.fakes import quiet_runner


class _FallingEnv:
    """A 1-d toy: obs = [position]; the reward is the action; the episode terminates once the
    position passes `fall_at` (seeded start offsets make episodes differ)."""

    class _Space:
        low = np.array([-1.0])
        high = np.array([1.0])

    action_space = _Space()

    def __init__(self, fall_at: float) -> None:
        self.fall_at = fall_at
        self.x = 0.0
        self.steps_after_end = 0
        self.done = False

    def reset(self, seed: int | None = None):
        self.x = 0.1 * (seed or 0)
        self.done = False
        return np.array([self.x]), {}

    def step(self, action):
        if self.done:
            self.steps_after_end += 1
        self.x += float(action[0])
        terminated = self.x > self.fall_at
        self.done = self.done or terminated
        return np.array([self.x]), float(action[0]), terminated, False, {}

    def close(self) -> None:
        pass


class _CountingPolicy:
    def __init__(self, action: float = 1.0, length: int = 4) -> None:
        self.calls: list[int] = []
        self.seq_calls: list[int] = []
        self.action = action
        self.length = length

    def act(self, obs, goals):
        assert goals is None
        self.calls.append(len(obs))
        return np.full((len(obs), 1), self.action)

    def plan_actions(self, obs, goals):
        self.seq_calls.append(len(obs))
        return np.full((len(obs), self.length, 1), self.action)


def _run(policy, spec, envs, n=3, max_steps=10):
    it = iter(envs)
    return rollout(
        policy, lambda: next(it), n, seed=0, protocol=spec, ref=(0.0, 10.0), max_steps=max_steps
    )


def test_one_batched_call_per_step_for_every_running_episode() -> None:
    envs = [_FallingEnv(fall_at=100.0) for _ in range(3)]
    policy = _CountingPolicy(action=0.5)
    rows = _run(policy, EvalSpec(mode="closed"), envs)
    assert policy.calls == [3] * 10 and policy.seq_calls == []
    assert [r["length"] for r in rows] == [10, 10, 10]
    assert rows[0]["return"] == pytest.approx(5.0) and rows[0]["score"] == pytest.approx(50.0)
    assert not any(r["terminated"] for r in rows)


def test_a_terminated_episode_stops_and_is_no_longer_asked() -> None:
    # Starts 0.0, 0.1, 0.2 with +1 per step: each falls once x > 2.05 (steps 3, 2, 2).
    envs = [_FallingEnv(fall_at=2.05) for _ in range(3)]
    policy = _CountingPolicy(action=1.0)
    rows = _run(policy, EvalSpec(mode="closed"), envs)
    assert [r["length"] for r in rows] == [3, 2, 2]
    assert all(r["terminated"] for r in rows)
    assert [r["return"] for r in rows] == [3.0, 2.0, 2.0]
    # After both later episodes fell, only the first one is asked.
    assert policy.calls == [3, 3, 1]
    assert all(e.steps_after_end == 0 for e in envs)


def test_replanning_every_n_steps_executes_the_sequence() -> None:
    envs = [_FallingEnv(fall_at=100.0) for _ in range(2)]
    policy = _CountingPolicy(action=0.25, length=4)
    rows = _run(policy, EvalSpec(mode="closed", replan_every=4), envs, n=2, max_steps=10)
    assert policy.seq_calls == [2, 2, 2] and policy.calls == []  # steps 0, 4, 8
    assert [r["plan_calls"] for r in rows] == [3, 3]
    # A sequence shorter than the interval is never stretched: re-plan when it runs out.
    envs = [_FallingEnv(fall_at=100.0) for _ in range(2)]
    short = _CountingPolicy(action=0.25, length=1)
    _run(short, EvalSpec(mode="closed", replan_every=4), envs, n=2, max_steps=5)
    assert short.seq_calls == [2] * 5


def test_the_family_catalogue_and_scales() -> None:
    from hdbench import families

    spec = families.env_spec("hopper-medium-replay")
    assert spec.family == "locomotion" and spec.title == "Hopper Medium Replay"
    family = families.create("locomotion")
    assert family.default_eval().mode == "closed"
    assert [s.column for s in family.scales] == ["score", "score_own"]


@pytest.fixture(scope="module")
def hopper_data(tmp_path_factory):
    """SAC's smoke run and the hopper-medium data made from it (~16 s here), once for the two
    smoke-suite tests below; each trains and evaluates its own planners on them."""
    from hdbench.families.locomotion import datasets

    root = tmp_path_factory.mktemp("hopper")
    with pytest.MonkeyPatch.context() as mp:
        _use_data(mp, root)
        datasets.generate_dataset("hopper-medium", "smoke", progress=False)
    return root


def _use_data(mp: pytest.MonkeyPatch, root) -> None:
    from hdbench.families.locomotion import sac

    mp.setenv("MINARI_DATASETS_PATH", str(root / "minari"))
    mp.setattr(sac, "runs_dir", lambda: root / "sac")


@pytest.mark.slow
def test_the_smoke_suite_runs_end_to_end(tmp_path, monkeypatch, hopper_data) -> None:
    """SAC -> hopper-medium data -> every planner with its J, value guided, in closed loop."""
    from hdbench.report.render import render_report
    from hdbench.results import load_episodes
    from hdbench.suites import expand, load_suite

    _use_data(monkeypatch, hopper_data)
    loaded = load_suite("smoke_locomotion")
    cells = expand(loaded)
    assert {c.planner for c in cells} == {"diffuser", "sd", "sd_da", "hd", "hd_da", "bc", "random"}
    runner = quiet_runner(loaded, tmp_path)
    summary = runner.run()
    assert len(summary.finished) == len(cells) and not summary.failed
    eps = load_episodes(tmp_path / "results")
    spec = cells[0].evaluation
    assert set(eps["family"]) == {"locomotion"} and len(eps) == len(cells) * cells[0].episodes
    assert (eps["length"] <= spec.max_steps).all() and (eps["length"] >= 1).all()
    # Every planner was asked once per `replan_every` steps (or sooner), never per episode.
    planners = eps[eps["kind"] == "planner"]
    assert (planners["plan_calls"] >= np.ceil(planners["length"] / spec.replan_every)).all()
    assert np.isfinite(eps["score"]).all() and np.isfinite(eps["score_own"]).all()
    records = [runner.store.record(c.key) for c in cells if c.kind == "planner"]
    records = [r for r in records if r["planner"] != "bc"]  # BC has no J
    # J's held-out loss (Table 4's metric) is in every diffusion planner's training report.
    for record in records:
        losses = [v.get("value_val_loss") for v in record["train_report"].values()]
        assert any(loss is not None and np.isfinite(loss) for loss in losses), record["label"]
        # ... and each held-out window's error beside the record, whose mean it is.
        errors = runner.store.value_errors(record["key"])
        assert errors is not None, record["label"]
        for comp, part in errors.groupby("component"):
            loss = record["train_report"][comp]["value_val_loss"]
            assert part["squared_error"].mean() == pytest.approx(loss, rel=1e-4)
    _check_value_errors_backfill(runner, loaded, cells, tmp_path)
    readme = render_report(
        "smoke_locomotion", results_dir=tmp_path / "results", out_dir=tmp_path / "report"
    )
    text = readme.read_text()
    assert "Hopper Medium" in text and "D4RL's scale" in text and "HD-DA > Diffuser" in text
    # The data section: the dataset's size and behaviour policy, from the cells' records.
    assert "## Data" in text and "hopper-medium-smoke" in text and "SAC snapshot" in text


def _check_value_errors_backfill(runner, loaded, cells, tmp_path) -> None:
    """`hdbench results value-errors` for cells from before the errors were kept: scored again
    from the trained models, the same; never twice; refused for models that do not give the
    record's loss. Copying a cell carries its errors, removing it removes them."""

    from hdbench.results import ResultStore

    hd = next(c for c in cells if c.planner == "hd")
    path = runner.store.root / "value_errors" / f"{hd.key}.csv"
    kept = runner.store.value_errors(hd.key)
    path.unlink()
    assert "stored J's errors" in runner.store_value_errors(hd)
    again = runner.store.value_errors(hd.key)
    pd.testing.assert_frame_equal(again, kept, rtol=1e-6)
    assert runner.store_value_errors(hd).endswith("already stored")
    path.unlink()
    record_path = runner.store.root / "cells" / f"{hd.key}.json"
    record = json.loads(record_path.read_text())
    record["train_report"]["high"]["value_val_loss"] *= 2
    record_path.write_text(json.dumps(record))
    assert "not the models it ran with, skipped" in runner.store_value_errors(hd)
    assert not path.exists()

    other = ResultStore(tmp_path / "other")
    sd = next(c for c in cells if c.planner == "sd")
    assert other.copy_cell(runner.store, sd.key, "copy", "SD")
    pd.testing.assert_frame_equal(other.value_errors(sd.key), runner.store.value_errors(sd.key))
    other.remove_cell(sd.key)
    assert other.value_errors(sd.key) is None
    _check_only_guidance_suites_keep_value_errors(runner, loaded, tmp_path, hd, kept)


def _check_only_guidance_suites_keep_value_errors(runner, loaded, tmp_path, hd, kept) -> None:
    """A suite with no guidance figure keeps no J errors, neither when its cell trains nor when
    it copies one; a guidance suite copying from it scores them from the models, the same."""
    from hdbench.suites import load_suite

    text = loaded.path.read_text()
    assert "{kind: guidance," in text
    plain = tmp_path / "smoke_plain.yaml"
    lines = [line for line in text.splitlines() if "{kind: guidance," not in line]
    plain.write_text("\n".join(lines).replace("name: smoke_locomotion", "name: smoke_plain"))
    plain_loaded = load_suite(plain)
    assert loaded.suite.keeps_value_errors() and not plain_loaded.suite.keeps_value_errors()
    # HD's models are trained: it only loads them, evaluates, and keeps no errors.
    alone = quiet_runner(plain_loaded, tmp_path, results_dir=tmp_path / "a" / "plain", only=["HD"])
    assert alone.run().finished == [hd.key]
    assert alone.store.value_errors(hd.key) is None
    # A copy into it from the suite that keeps them leaves them behind.
    copier = quiet_runner(plain_loaded, tmp_path, results_dir=tmp_path / "plain", only=["SD"])
    summary = copier.run()
    assert len(summary.reused) == 1 and runner.store.value_errors(summary.reused[0]) is not None
    assert copier.store.value_errors(summary.reused[0]) is None
    # Copied back into a guidance suite, HD's errors are scored from its models: the same.
    guided = quiet_runner(loaded, tmp_path, results_dir=tmp_path / "a" / "guided", only=["HD"])
    assert guided.run().reused == [hd.key]
    pd.testing.assert_frame_equal(guided.store.value_errors(hd.key), kept, rtol=1e-6)


@pytest.mark.slow
def test_the_guide_scale_sweep_reuses_the_trained_models(
    tmp_path, monkeypatch, hopper_data
) -> None:
    """Two trials over the guide scale: one set of trained models, two evaluations."""
    from hdbench.suites import load_suite
    from hdbench.sweep import run_sweep
    from hdbench.tracking import Tracker

    _use_data(monkeypatch, hopper_data)
    loaded = load_suite("smoke_locomotion")
    assert loaded.suite.sweep.space == {"guide_scale": [0.1, 0.01, 0.001, 0.0001]}
    study = run_sweep(
        loaded,
        trials=2,
        storage=f"sqlite:///{tmp_path / 'optuna.db'}",
        tracker=Tracker(enabled=False),
        results_dir=tmp_path / "results",
        model_root=tmp_path / "models",
        progress=False,
        sampler_seed=3,
    )
    done = [t for t in study.trials if t.state.name == "COMPLETE"]
    assert len(done) >= 1 and all(np.isfinite(t.value) for t in done)
    # HD-DA's two levels: the same model folders whatever the guide scale.
    folders = [p for p in (tmp_path / "models").iterdir() if not p.name.startswith(".")]
    assert len(folders) == 2


def test_the_committed_cpu_tier_data_has_d4rls_level_ordering() -> None:
    """The cpu-tier datasets made here (`hdbench data refs --family locomotion --tier cpu --csv
    results/datasets/locomotion-cpu-s0.csv`): per env and learner, mean episode return random <
    medium < medium-expert < expert, medium-replay below expert, medium-expert twice medium's
    size."""
    from pathlib import Path

    import pandas as pd

    path = Path(__file__).resolve().parent.parent / "results/datasets/locomotion-cpu-s0.csv"
    if not path.exists():
        pytest.skip("no committed cpu-tier locomotion dataset table")
    table = pd.read_csv(path)
    assert not table.empty
    if "learner" not in table:
        table["learner"] = "sac"
    for env, rows in table.fillna({"learner": "sac"}).groupby(["env", "learner"]):
        r = rows.set_index("level")["data_score_d4rl"]
        n = rows.set_index("level")["transitions"]
        assert r["random"] < r["medium"] < r["medium-expert"] < r["expert"], env
        if "medium-replay" in r:
            assert r["medium-replay"] < r["expert"], env
        assert n["medium-expert"] == 2 * n["medium"], env


class _Killed(Exception):
    """Stands in for a kill right after a save."""


def test_a_killed_rollout_resumes_where_it_saved(tmp_path) -> None:
    """Saved every step and killed after the 5th save, a rerun resumes at step 5 with the
    result of an unbroken rollout: the hopper envs mid-episode, the returns so far, the action
    queues (4 actions per plan, so the kill falls inside one) and the policy's random state."""
    from hdbench.families.base import EvalCheckpoint
    from hdbench.families.common.random_policy import UniformRandomPolicy
    from hdbench.families.locomotion.envs import D4RL_REFS, make_env

    spec = EvalSpec(mode="closed", replan_every=4, max_steps=30)

    class Sequences(UniformRandomPolicy):
        def plan_actions(self, obs, goals):
            return self._rng.uniform(-1.0, 1.0, size=(len(obs), 4, self.act_dim))

    class KilledAfter(EvalCheckpoint):
        def save(self, state, note="") -> None:
            super().save(state, note)
            if state["t"] == 5:
                raise _Killed

    def episodes(checkpoint=None):
        return rollout(
            Sequences(3, seed=4),
            lambda: make_env("hopper"),
            3,
            seed=10,
            protocol=spec,
            ref=D4RL_REFS["hopper"],
            checkpoint=checkpoint,
        )

    unbroken = episodes()
    assert all(r["length"] > 5 for r in unbroken)  # the kill falls mid-episode
    path, ident = tmp_path / "evals" / "cell-u40.pkl", {"cell": "abc", "updates": 40}
    with pytest.raises(_Killed):
        episodes(KilledAfter(path, ident, every_s=0.0))
    # Beside the progress, what `hdbench results status` shows of it.
    summary = json.loads(path.with_suffix(".json").read_text())
    assert summary["t"] == 5 and summary["note"].startswith("env step 5 of ")
    assert summary["note"].endswith("3 of 3 episodes still running")
    resumed = EvalCheckpoint(path, ident, every_s=0.0)
    # (DataFrame.equals: score_own is NaN here, equal where both are.)
    assert pd.DataFrame(episodes(resumed)).equals(pd.DataFrame(unbroken))
    assert resumed.resumed_at == 5
    # Another evaluation's progress is never resumed: it starts over.
    other = EvalCheckpoint(path, {**ident, "updates": 20}, every_s=0.0)
    assert pd.DataFrame(episodes(other)).equals(pd.DataFrame(unbroken))
    assert other.resumed_at is None
