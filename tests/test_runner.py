"""The runner with a fake planner and backend: results, skipping, --force (retrain) and --reeval
(evaluate again), failures, resume. Kills and concurrent runs: tests/test_reliability.py."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import pandas as pd
import pytest
from filelock import ReadWriteLock, Timeout

from hdbench.families.base import EvalCheckpoint
from hdbench.models.trainer import snapshot_path
from hdbench.results import ResultStore, load_cell_records, load_cells, load_episodes
from hdbench.runner import eval_progress_path, running_progress
from hdbench.suites import expand, load_suite
from tests.fixtures.fakes import FakeBackend, fake_factory, quiet_runner
from tests.fixtures.mlflow_store import store_uri

FIXTURES = Path(__file__).parent / "fixtures"
ROOT = Path(__file__).parent.parent


def make_runner(
    tmp_path, suite=FIXTURES / "fake_suite.yaml", backend=None, results="results", **kw
):
    return quiet_runner(
        load_suite(suite),
        tmp_path,
        fake=True,
        results_dir=tmp_path / results,
        families={"maze2d": backend or FakeBackend()},
        echo=kw.pop("echo", lambda msg: None),
        **kw,
    )


@pytest.mark.slow
def test_run_writes_tidy_results_and_reuses_models(tmp_path):
    backend = FakeBackend()
    summary = make_runner(tmp_path, backend=backend).run()
    assert len(summary.finished) == 12 and not summary.failed
    # One dataset per (maze, tier): Maze2D and Multi2D share it; generated once per run.
    assert backend.generated == ["maze2d-umaze"]
    cells = load_cells(tmp_path / "results")
    assert set(cells["status"]) == {"finished"}
    eps = load_episodes(tmp_path / "results")
    # planners: 2 baselines x 2 envs x 2 seeds x 2 checkpoints x 6 episodes; refs 4 x 6
    assert len(eps) == 2 * 2 * 2 * 2 * 6 + 4 * 6
    assert set(eps.loc[eps.kind == "planner", "updates"]) == {20, 40}
    assert (tmp_path / "results" / "episodes.csv").is_file()
    assert (tmp_path / "results" / "cells.csv").is_file()
    # Multi2D reused the Maze2D model: its fit resumed from the finished checkpoint.
    multi = cells[(cells.env == "multi2d-umaze") & (cells.kind == "planner")]
    assert (multi["train.model.resumed_from"] == 40).all()
    # Saved plans: a small batch per evaluation checkpoint.
    key = cells.loc[cells.label == "HD", "key"].iloc[0]
    plans = list((tmp_path / "results" / "plans" / key).glob("*.npz"))
    assert sorted(p.stem for p in plans) == ["20", "40"]


def _logs(tmp_path) -> dict[str, list[str]]:
    """Per model folder: the fake planner's (resumed from, trained to) lines, one per fit."""
    return {
        p.parent.name: p.read_text().splitlines()
        for p in (tmp_path / "models").glob("*/updates_log.txt")
    }


@pytest.mark.slow
def test_rerun_skips_finished_and_force_redoes(tmp_path):
    make_runner(tmp_path).run()
    before = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "results" / "cells").iterdir()}
    again = make_runner(tmp_path).run()
    assert len(again.skipped) == 12 and not again.finished
    after = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "results" / "cells").iterdir()}
    assert before == after, "a rerun must not touch finished cells"
    logs = _logs(tmp_path)
    said = []
    forced = make_runner(tmp_path, force=True, only=["HD"], echo=said.append).run()
    assert len(forced.finished) == 4 and not forced.skipped
    assert sum("re-running finished cell" in s for s in said) == 4
    # --force retrains: HD's two model folders (one per seed, shared by Maze2D and Multi2D) are
    # removed once each, trained from update 0, and the Multi2D cells resume the new ones.
    hd_keys = {rec["train_keys"]["model"] for rec in _records(tmp_path, "HD")}
    assert sorted(forced.removed_models) == sorted(str(tmp_path / "models" / k) for k in hd_keys)
    assert sum("--force: removed" in s for s in said) == 2
    new_logs = _logs(tmp_path)
    for key in hd_keys:
        assert new_logs[key] == ["0 40", "40 40"]
    for key in set(logs) - hd_keys:
        assert new_logs[key] == logs[key], "Diffuser's models are not touched"
    for rec in _records(tmp_path, "HD"):
        assert rec["status"] == "finished" and rec["train_report"]["model"]["updates"] == 40


def _records(tmp_path, label):
    return [r for r in load_cell_records(tmp_path / "results") if r["label"] == label]


@pytest.mark.slow
def test_reeval_evaluates_finished_cells_from_checkpoints_without_training(tmp_path):
    make_runner(tmp_path).run()
    logs = _logs(tmp_path)
    old = {r["key"]: r for r in _records(tmp_path, "Diffuser")}
    said = []
    summary = make_runner(tmp_path, reeval=True, only=["Diffuser"], echo=said.append).run()
    assert sorted(summary.reevaluated) == sorted(old) and not summary.finished
    assert _logs(tmp_path) == logs, "nothing trained"
    assert sum("--reeval: evaluating finished cell" in s for s in said) == 4
    for rec in _records(tmp_path, "Diffuser"):
        assert rec["status"] == "finished" and "reevaluated" in rec
        assert rec["train_report"] == old[rec["key"]]["train_report"]
    eps = load_episodes(tmp_path / "results")
    assert len(eps[eps.label == "Diffuser"]) == 4 * 2 * 6

    # Missing checkpoints: reported failed, the stored result kept, nothing trained.
    key = next(iter(old))
    shutil.rmtree(tmp_path / "models" / old[key]["train_keys"]["model"])
    said.clear()
    summary = make_runner(tmp_path, reeval=True, only=["Diffuser"], echo=said.append).run()
    lost = {k for k, r in old.items() if r["train_keys"] == old[key]["train_keys"]}
    assert set(summary.failed) == lost and len(summary.reevaluated) == 4 - len(lost)
    assert all(ResultStore(tmp_path / "results").status(k) == "finished" for k in lost)
    assert any("stored result is kept" in s for s in said)
    assert not (tmp_path / "models" / old[key]["train_keys"]["model"]).exists()


def test_force_and_reeval_exclude_each_other(tmp_path):
    from hdbench.errors import ConfigError

    with pytest.raises(ConfigError, match="exclude each other"):
        make_runner(tmp_path, force=True, reeval=True)


def test_only_rejects_unknown_labels(tmp_path):
    from hdbench.errors import ConfigError

    with pytest.raises(ConfigError, match="allowed"):
        make_runner(tmp_path, only=["Nope"]).run()


@pytest.mark.slow
def test_seeds_split_a_suite_into_disjoint_processes(tmp_path):
    from hdbench.errors import ConfigError

    seed_of = {c.key: c.seed for c in make_runner(tmp_path).cells()}
    first = make_runner(tmp_path, seeds=[0]).run()
    # References are evaluated once, with seed 0, so they belong to the seed-0 share.
    assert {seed_of[k] for k in first.finished} == {0}
    second = make_runner(tmp_path, seeds=[1]).run()
    assert {seed_of[k] for k in second.finished} == {1} and not second.skipped
    assert set(first.finished) | set(second.finished) == set(seed_of)
    with pytest.raises(ConfigError, match=r"--seeds \[7\].*allowed: \[0, 1\]"):
        make_runner(tmp_path, seeds=[7]).cells()


def _with_diffuser_overrides(path: Path, extra: str) -> Path:
    """The fake suite at `path`, its Diffuser baseline given the overrides `extra` too."""
    text = (FIXTURES / "fake_suite.yaml").read_text()
    anchor = "checkpoint_every: 10}}\n  - {label: HD"
    assert anchor in text
    path.write_text(text.replace(anchor, f"checkpoint_every: 10, {extra}}}}}\n  - {{label: HD"))
    return path


@pytest.mark.slow
def test_failing_cell_is_recorded_and_suite_goes_on(tmp_path):
    # lr >= 1 makes the fake planner's loss NaN.
    suite = _with_diffuser_overrides(tmp_path / "nan.yaml", "lr: 1.0")
    summary = make_runner(tmp_path, suite=suite).run()
    assert len(summary.failed) == 4 and len(summary.finished) == 8
    cells = load_cells(tmp_path / "results")
    failed = cells[cells.status == "failed"]
    assert set(failed.label) == {"Diffuser"}
    assert failed.error.str.contains("loss nan").all()
    # A failed cell is retried on the next run (it is not finished).
    again = make_runner(tmp_path, suite=suite).run()
    assert len(again.failed) == 4 and len(again.skipped) == 8


@pytest.mark.slow
def test_killed_run_resumes_from_checkpoint(tmp_path):
    suite = tmp_path / "slow.yaml"
    suite.write_text(
        "name: slow\ntier: smoke\nenvs: [maze2d-umaze]\nepisodes: 3\neval_checkpoints: [1.0]\n"
        "baselines:\n  - {label: HD, planner: hd, overrides: {train_steps: 400, "
        "checkpoint_every: 20}}\n"
    )
    args = [
        sys.executable,
        "-m",
        "tests.fixtures.run_fake",
        str(suite),
        str(tmp_path / "results"),
        str(tmp_path / "models"),
    ]
    env = {**os.environ, "FAKE_STEP_SLEEP": "0.01", "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen(args, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    cell = expand(load_suite(suite))[0]
    store = ResultStore(tmp_path / "results")
    ckpt_dirs = lambda: list((tmp_path / "models").glob("*/latest.json"))  # noqa: E731
    deadline = time.time() + 60
    while time.time() < deadline:
        dirs = ckpt_dirs()
        if dirs and json.loads(dirs[0].read_text())["step"] >= 60:
            break
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    assert store.status(cell.key) == "running", "a killed cell is left running, never finished"
    killed_at = json.loads(ckpt_dirs()[0].read_text())["step"]
    assert 60 <= killed_at < 400
    # The rerun trains only the remaining updates and finishes the cell.
    env["FAKE_STEP_SLEEP"] = "0"
    out = subprocess.run(args, cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert store.status(cell.key) == "finished"
    record = store.record(cell.key)
    assert record["train_report"]["model"]["resumed_from"] == killed_at
    log = (ckpt_dirs()[0].parent / "updates_log.txt").read_text().split()
    assert log == [str(killed_at), "400"]
    eps = pd.read_csv(tmp_path / "results" / "episodes.csv")
    assert len(eps) == 3


def _episode_rows(key: str, n: int) -> pd.DataFrame:
    """n episode rows of cell `key`, every other column a placeholder."""
    row = {c: 0 for c in ("seed", "updates", "return", "score")}
    row |= {"suite": "s", "label": key, "kind": "planner", "planner": "p"}
    row |= {"family": "f", "env": "e", "tier": "smoke", "cell_key": key}
    return pd.DataFrame([{**row, "episode": i} for i in range(n)])


def test_consolidated_csvs_hold_settled_cells_only(tmp_path):
    # A commit made while a run goes on takes cells.csv / episodes.csv as they stand: a running
    # cell's record and the episodes it has saved so far must not be among them.
    store = ResultStore(tmp_path / "results")
    for key, status, n in (("done", "finished", 3), ("going", "running", 2), ("bad", "failed", 0)):
        store.write_record({"key": key, "status": status, "error": ""})
        if n:
            store.write_episodes(key, _episode_rows(key, n))
    store.consolidate()
    cells = pd.read_csv(store.root / "cells.csv")
    assert sorted(cells.key) == ["bad", "done"]
    eps = pd.read_csv(store.root / "episodes.csv")
    assert set(eps.cell_key) == {"done"} and len(eps) == 3
    # The per-cell files keep the running cell's progress, and it joins the CSVs once settled.
    store.write_record({"key": "going", "status": "finished", "error": ""})
    store.consolidate()
    assert set(pd.read_csv(store.root / "episodes.csv").cell_key) == {"done", "going"}


def test_keys_that_read_as_numbers_stay_keys(tmp_path):
    # A key is 16 hex digits: "58e6069550587289" parses as a float (inf) and "0123456789012345"
    # as an int without its leading 0, so a cell with such a key lost its episodes from the
    # consolidated CSV and from every report that reads them.
    from hdbench.results import load_cells, load_episodes

    store = ResultStore(tmp_path / "results")
    keys = ["58e6069550587289", "0123456789012345", "a67aeabcac1eceb7"]
    for key in keys:
        store.write_record({"key": key, "status": "finished", "error": ""})
        store.write_episodes(key, _episode_rows(key, 1))
    store.consolidate()
    assert sorted(load_episodes(store.root)["cell_key"]) == sorted(keys)
    assert list(store.episodes(keys[0])["cell_key"]) == [keys[0]]
    # Only the consolidated CSVs (a results folder as committed without per-cell files).
    shutil.rmtree(store.root / "cells")
    shutil.rmtree(store.root / "episodes")
    assert sorted(load_cells(store.root)["key"]) == sorted(keys)
    assert sorted(load_episodes(store.root)["cell_key"]) == sorted(keys)


class _ResumableBackend(FakeBackend):
    """A family whose evaluation takes a checkpoint: its first evaluation saves progress (env
    step 7) and dies; later ones resume what they find."""

    def __init__(self) -> None:
        super().__init__()
        self.checkpoints: list = []

    def evaluate(self, policy, env, info, episodes, seed, spec, checkpoint=None) -> list[dict]:
        self.checkpoints.append(checkpoint)
        if checkpoint.load() is None and len(self.checkpoints) == 1:
            checkpoint.save({"t": 7})
            raise RuntimeError("killed mid-evaluation")
        return super().evaluate(policy, env, info, episodes, seed, spec)


def test_an_evaluation_resumes_from_the_progress_it_saved(tmp_path):
    backend, said = _ResumableBackend(), []
    kw = {"only": ["HD"], "seeds": [0], "envs": ["maze2d-umaze"], "echo": said.append}
    first = make_runner(tmp_path, backend=backend, **kw).run()
    assert len(first.failed) == 1
    saved = backend.checkpoints[0]
    cell = next(
        c for c in expand(load_suite(FIXTURES / "fake_suite.yaml")) if c.key == first.failed[0]
    )
    # Beside the model store, one file per cell and checkpoint, for these models only.
    assert saved.path == tmp_path / "evals" / f"{cell.key}-u{cell.eval_steps[0]}.pkl"
    assert saved.path.exists() and saved.ident["cell"] == cell.key
    assert saved.ident["updates"] == cell.eval_steps[0] and saved.ident["models"]
    # The killed runs' evaluation seconds travel with their progress into the cell's record.
    EvalCheckpoint(saved.path, saved.ident, seconds_before=1234.5).save({"t": 7})
    again = make_runner(tmp_path, backend=backend, **kw).run()
    assert again.finished == first.failed
    assert any("updates resumed at env step 7" in line for line in said)
    assert backend.checkpoints[1].seconds_before >= 1234.5
    record = json.loads((tmp_path / "results" / "cells" / f"{cell.key}.json").read_text())
    # Counted once: the saved seconds plus this run's own, never the saved seconds twice (no
    # bound on how long this run took: the cores are shared).
    assert 1234.5 <= record["eval_seconds"] < 2 * 1234.5
    assert not list((tmp_path / "evals").glob("*.pkl")), "cleared once the episodes are stored"
    # --force retrains the same model keys: saved progress of the old weights is dropped.
    saved.save({"t": 7})
    backend.checkpoints.clear()
    make_runner(tmp_path, backend=backend, force=True, **kw).run()
    assert backend.checkpoints[0].resumed_at is None


def test_a_running_cells_record_names_its_models(tmp_path):
    """Written before training starts, so `results status` can follow a long run's models."""
    seen: list[dict] = []

    def peeking(config, obs_dim, act_dim):
        planner = fake_factory(config, obs_dim, act_dim)
        fit = planner.fit

        def fit_and_peek(*args, **kwargs):
            seen.extend(load_cell_records(tmp_path / "results"))
            return fit(*args, **kwargs)

        planner.fit = fit_and_peek
        return planner

    kw = {"only": ["HD"], "seeds": [0], "envs": ["maze2d-umaze"]}
    make_runner(tmp_path, planner_factory=peeking, **kw).run()
    running = [r for r in seen if r["status"] == "running"]
    assert running and all(r.get("train_keys") for r in running)


def test_status_lines_say_where_a_killed_cell_stands(tmp_path):
    models = tmp_path / "models"
    (models / "k-dense" / "value").mkdir(parents=True)
    for step in (1000, 2000):
        snapshot_path(models / "k-dense", step, "0.995x10").touch()
    snapshot_path(models / "k-dense" / "value", 500).touch()
    progress = EvalCheckpoint(eval_progress_path(models, "c1", 8000), ident={})
    progress.save({"t": 73}, note="env step 73 of 1000, 3 of 10 episodes still running")
    record = {
        "key": "c1",
        "train_keys": {"dense": "k-dense", "low": "k-low"},
        "config": {"train_steps": 8000, "value_train_steps": 4000},
        "eval_steps": [4000, 8000],
    }
    lines = running_progress(record, models)
    assert lines[:2] == ["dense 2000 of 8000 updates (its J 500 of 4000)", "low 0 of 8000 updates"]
    assert len(lines) == 3 and lines[2].startswith("evaluation at 8000 updates saved ")
    assert "env step 73 of 1000, 3 of 10 episodes still running" in lines[2]
    progress.clear()
    assert len(running_progress(record, models)) == 2


def test_saved_progress_that_fails_to_resume_is_dropped(tmp_path):
    """Progress saved by other code that breaks the resume fails that run, not every rerun."""

    class Broken(FakeBackend):
        def evaluate(self, policy, env, info, episodes, seed, spec, checkpoint=None):
            if checkpoint.load() is not None:
                raise KeyError("loop")  # a state of another shape
            return super().evaluate(policy, env, info, episodes, seed, spec)

    kw = {"only": ["HD"], "seeds": [0], "envs": ["maze2d-umaze"]}
    cell = next(c for c in expand(load_suite(FIXTURES / "fake_suite.yaml")) if c.label == "HD")
    stale = tmp_path / "evals" / f"{cell.key}-u{cell.eval_steps[0]}.pkl"
    planner = fake_factory(cell.config, 4, 2)
    # What the runner's checkpoint of this evaluation holds (Runner._eval_checkpoint).
    ident = {
        "cell": cell.key,
        "updates": cell.eval_steps[0],
        "episodes": cell.episodes,
        "eval_seed": cell.eval_seed,
        "data": "fake/maze2d-umaze-smoke@abc123",
        "models": planner.component_keys("fake/maze2d-umaze-smoke@abc123"),
    }
    EvalCheckpoint(stale, ident).save({"t": 3})
    assert len(make_runner(tmp_path, backend=Broken(), **kw).run().failed) == 1
    assert not stale.exists()
    assert len(make_runner(tmp_path, backend=Broken(), **kw).run().finished) == 1


@pytest.mark.slow
def test_identical_cells_are_copied_from_a_sibling_suite(tmp_path):
    make_runner(tmp_path).run()
    other = tmp_path / "other.yaml"
    other.write_text((FIXTURES / "fake_suite.yaml").read_text().replace("name: fake", "name: b"))
    summary = make_runner(tmp_path, suite=other, results="b").run()
    assert len(summary.reused) == 12 and not summary.finished
    eps = load_episodes(tmp_path / "b")
    assert set(eps.suite) == {"b"} and len(eps) == len(load_episodes(tmp_path / "results"))


@pytest.mark.slow
def test_a_relabelled_baseline_is_copied_under_its_own_label(tmp_path):
    # Table 7's "K1 (Diffuser)" is Table 1's "Diffuser": the label is not part of the key.
    make_runner(tmp_path).run()
    other = tmp_path / "other.yaml"
    text = (FIXTURES / "fake_suite.yaml").read_text().replace("name: fake", "name: b")
    other.write_text(text.replace("Diffuser", "K1 (Diffuser)"))
    summary = make_runner(tmp_path, suite=other, results="b", only=["K1 (Diffuser)"]).run()
    assert len(summary.reused) == 4 and not summary.finished
    cells, eps = load_cells(tmp_path / "b"), load_episodes(tmp_path / "b")
    assert set(cells.label) == {"K1 (Diffuser)"} and set(eps.label) == {"K1 (Diffuser)"}
    source = load_episodes(tmp_path / "results")
    ours = eps.drop(columns=["suite", "label"]).sort_values(["cell_key", "updates", "episode"])
    theirs = source[source.label == "Diffuser"].drop(columns=["suite", "label"])
    theirs = theirs.sort_values(["cell_key", "updates", "episode"])
    pd.testing.assert_frame_equal(ours.reset_index(drop=True), theirs.reset_index(drop=True))


def test_two_labels_for_one_cell_are_a_suite_error(tmp_path):
    from hdbench.errors import ConfigError

    suite = tmp_path / "dup.yaml"
    suite.write_text(
        "name: dup\ntier: smoke\nenvs: [maze2d-umaze]\nbaselines:\n"
        "  - {label: HD, planner: hd}\n  - {label: HD-K15, planner: hd, overrides: {K: 15}}\n"
    )
    with pytest.raises(ConfigError, match=r"dup.yaml: baselines 'HD' and 'HD-K15' are the same"):
        expand(load_suite(suite))


def test_reuse_only_copies_finished_cells_and_computes_nothing(tmp_path):
    first = make_runner(tmp_path, only=["HD"]).run()
    other = tmp_path / "other.yaml"
    other.write_text((FIXTURES / "fake_suite.yaml").read_text().replace("name: fake", "name: b"))
    summary = make_runner(tmp_path, suite=other, results="b", reuse_only=True).run()
    assert len(summary.reused) == len(first.finished) > 0
    assert not summary.finished and not summary.failed
    assert len(summary.not_run) == len(expand(load_suite(other))) - len(first.finished)
    assert set(load_cells(tmp_path / "b").label) == {"HD"}


@pytest.mark.slow
def test_train_only_trains_models_and_a_later_run_only_evaluates(tmp_path):
    said = []
    summary = make_runner(tmp_path, train_only=True, echo=said.append).run()
    assert len(summary.trained) == 8 and not summary.finished, "8 planner cells, no result"
    assert not (tmp_path / "results" / "cells").exists() or not list(
        (tmp_path / "results" / "cells").iterdir()
    )
    logs = _logs(tmp_path)
    # 2 baselines x 2 seeds = 4 model folders (Multi2D reuses Maze2D's), each trained once.
    assert len(logs) == 4 and all(lines[0] == "0 40" for lines in logs.values())
    assert sum("--train-only: training" in s for s in said) == 8
    done = make_runner(tmp_path).run()
    assert len(done.finished) == 12
    for lines in _logs(tmp_path).values():
        assert all(line.startswith("40 ") for line in lines[1:]), "the full run trained nothing"


def test_envs_split_a_suite_and_reject_unknown_envs(tmp_path):
    from hdbench.errors import ConfigError

    cells = make_runner(tmp_path, envs=["multi2d-umaze"]).cells()
    assert cells and {c.env for c in cells} == {"multi2d-umaze"}
    with pytest.raises(ConfigError, match=r"--envs \['maze2d-large'\].*allowed"):
        make_runner(tmp_path, envs=["maze2d-large"]).cells()
    with pytest.raises(ConfigError, match="exclude each other"):
        make_runner(tmp_path, train_only=True, reeval=True)


@pytest.mark.slow
def test_parallel_components_reach_the_planners_fit(tmp_path):
    # `hdbench run --parallel-levels`: the runner asks each planner's fit to train its
    # components at once; without the flag it never passes it (a custom fit need not know it).
    built = []

    def factory(config, obs_dim, act_dim):
        built.append(fake_factory(config, obs_dim, act_dim))
        return built[-1]

    runner = make_runner(tmp_path, parallel_components=True)
    runner.planner_factory = factory
    runner.run()
    trained = [p for p in built if hasattr(p, "fit_parallel")]
    assert trained and all(p.fit_parallel for p in trained)
    built.clear()
    plain = make_runner(tmp_path / "plain")
    plain.planner_factory = factory
    plain.run()
    assert all(not p.fit_parallel for p in built if hasattr(p, "fit_parallel"))


def test_model_locks_are_shared_by_readers_and_exclusive_for_training(tmp_path):
    """Cells that only evaluate a finished model hold its lock shared, so they run side by side;
    one that trains (or resumes, or removes) it waits for every reader, and readers for it."""
    said: list[str] = []
    reader, other = make_runner(tmp_path, echo=said.append), make_runner(tmp_path, echo=said.append)
    trained = threading.Event()

    def train() -> None:
        with other._model_locks(["m1"]):
            trained.set()

    with reader._model_locks(["m1", "m0"], shared=True):
        with other._model_locks(["m1"], shared=True):
            assert said == []  # a second reader did not wait
        writer = threading.Thread(target=train)
        writer.start()
        assert not trained.wait(0.5)
        assert said == ["model m1: another process is training or reading it; waiting for it"]
    writer.join(10)
    assert trained.is_set()
    # And a reader waits for a training cell.
    probe = ReadWriteLock(str(tmp_path / "models" / ".locks" / "m1.rwlock"), is_singleton=False)
    with other._model_locks(["m1"]), pytest.raises(Timeout):
        probe.acquire_read(timeout=0)
    probe.close()


@pytest.mark.slow
def test_a_cell_on_finished_models_runs_while_another_cell_reads_them(tmp_path):
    """Cells that only load finished models (another suite trained them) never wait for the
    cells evaluating those models: both hold the model locks shared."""
    make_runner(tmp_path).run()
    models = [p.name for p in (tmp_path / "models").iterdir() if p.name != ".locks"]
    said: list[str] = []
    # Results elsewhere: no sibling suite to copy the finished cells from.
    second = make_runner(tmp_path, results="elsewhere/suite", echo=said.append)
    outcome: list = []
    with make_runner(tmp_path)._model_locks(models, shared=True):
        worker = threading.Thread(target=lambda: outcome.append(second.run()))
        worker.start()
        worker.join(120)
    assert outcome and len(outcome[0].finished) == 12
    assert not [m for m in said if "waiting for it" in m]


@pytest.mark.slow
def test_a_cell_on_finished_models_holds_them_shared_once_through_evaluation(tmp_path):
    """A cell that only loads its models keeps one shared hold from the check through its last
    evaluation: released in between, a --force run elsewhere could retrain them meanwhile."""
    make_runner(tmp_path).run()
    second = make_runner(tmp_path, results="elsewhere/suite")
    holds: list[tuple[tuple[str, ...], bool]] = []
    locks = second._model_locks

    @contextmanager
    def spy(keys, *, shared=False):
        keys = tuple(keys)
        holds.append((keys, shared))
        with locks(keys, shared=shared):
            yield

    second._model_locks = spy
    assert len(second.run().finished) == 12
    records = [r for r in load_cell_records(tmp_path / "elsewhere" / "suite") if "train_keys" in r]
    assert records and all(shared for _, shared in holds)
    # One hold per planner cell, on exactly its models.
    assert sorted(sorted(k) for k, _ in holds) == sorted(
        sorted(r["train_keys"].values()) for r in records
    )


@pytest.mark.slow
def test_a_bf16_recipe_fails_at_once_on_a_cpu_that_emulates_bf16(tmp_path, monkeypatch):
    # On an AVX2-only CPU torch emulates bf16 (~10x slower than fp32): a cell asked to train at
    # bf16 there (--precision bf16; auto trains it at fp32, tests/test_precision.py) fails
    # before it trains, saying how to go on; --slow-bf16 trains it as the recipe says.
    import hdbench.runner.precision
    import hdbench.runner.training

    suite = _with_diffuser_overrides(tmp_path / "bf16.yaml", "bf16: true")
    for module in (hdbench.runner.training, hdbench.runner.precision):
        monkeypatch.setattr(module, "native_bf16", lambda device: False)
    summary = make_runner(tmp_path, suite=suite, precision="bf16").run()
    cells = load_cells(tmp_path / "results")
    failed = cells[cells.status == "failed"]
    # Forced, every planner cell asks bf16 (HD's a cell of its own); the references finish.
    assert set(failed.label) == {"Diffuser", "HD"} and len(summary.finished) == 4
    assert failed.error.str.contains("no native bf16").all()
    assert failed.error.str.contains("--slow-bf16").all()
    assert failed.error.str.contains("--precision bf16").all()
    # It failed before training: nothing was trained for it.
    records = [r for r in load_cell_records(tmp_path / "results") if r["status"] == "failed"]
    assert records and all("train_report" not in r for r in records)
    # --slow-bf16 keeps the recipes: Diffuser at bf16, HD at fp32 (its recipe's own cells).
    again = make_runner(tmp_path, suite=suite, slow_bf16=True).run()
    assert len(again.finished) == 8 and len(again.skipped) == 4
    # Where the CPU has it (or its flags cannot be read), the recipe trains as it is.
    for module in (hdbench.runner.training, hdbench.runner.precision):
        monkeypatch.setattr(module, "native_bf16", lambda device: None)
    assert len(make_runner(tmp_path / "unknown", suite=suite).run().finished) == 12
    unknown = load_cell_records(tmp_path / "unknown" / "results")
    assert {r.get("precision") for r in unknown if r["label"] == "Diffuser"} == {"bf16"}


def test_native_bf16_reads_the_cpu_flags(tmp_path):
    from hdbench.models.precision import native_bf16

    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text("processor\t: 0\nflags\t\t: fpu sse2 avx2 fma\n\nprocessor\t: 1\n")
    assert native_bf16("cpu", cpuinfo) is False
    cpuinfo.write_text("processor\t: 0\nflags\t\t: fpu avx2 avx512f avx512_bf16 amx_tile\n")
    assert native_bf16("cpu", cpuinfo) is True
    cpuinfo.write_text("processor\t: 0\nFeatures\t: fp asimd bf16 i8mm\n")  # Arm
    assert native_bf16("cpu", cpuinfo) is True
    assert native_bf16("cpu", tmp_path / "missing") is None


@pytest.mark.slow
def test_a_regenerated_dataset_with_other_contents_is_not_mixed_with_finished_cells(tmp_path):
    # A dataset regenerated on another machine can hash differently under the same id (a SAC
    # policy's float rounding): new cells must not pair with cells trained on the old one.
    from hdbench.report.render import render_report

    make_runner(tmp_path, only=["HD"]).run()
    backend = FakeBackend()
    backend.data_hash = "def456"
    logs: list[str] = []
    summary = make_runner(tmp_path, backend=backend, echo=logs.append).run()
    assert summary.failed and not summary.finished
    records = load_cell_records(tmp_path / "results")
    failed = [r for r in records if r["status"] == "failed"]
    assert "Diffuser" in {r["label"] for r in failed}
    assert all("content hash def456" in r["error"] and "abc123" in r["error"] for r in failed)
    assert all("--force" in r["error"] for r in failed)
    # The HD cells stand untouched.
    assert {r["dataset_hash"] for r in records if r["status"] == "finished"} == {"abc123"}

    # A sibling suite that computes on the new data does not copy the old cells into its table.
    other = tmp_path / "other.yaml"
    other.write_text((FIXTURES / "fake_suite.yaml").read_text().replace("name: fake", "name: b"))
    summary = make_runner(tmp_path, suite=other, results="b", backend=backend).run()
    assert not summary.failed
    b_records = load_cell_records(tmp_path / "b")
    assert {r["dataset_hash"] for r in b_records} == {"def456"}

    # --force redoes the suite on the new data; until every cell is redone the report warns.
    make_runner(tmp_path, backend=backend, force=True, only=["Diffuser"]).run()
    text = render_report(
        FIXTURES / "fake_suite.yaml", tmp_path / "results", tmp_path / "r"
    ).read_text()
    assert "mixed data" in text and "`abc123`: HD" in text and "`def456`:" in text


def test_a_cell_is_not_copied_in_when_this_machines_dataset_has_other_contents(
    tmp_path, monkeypatch
):
    # Before any cell of the run has located the data, the local copy's provenance decides.
    make_runner(tmp_path, only=["HD"]).run()
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    meta = tmp_path / "minari" / "fake" / "maze2d-umaze-smoke" / "data" / "metadata.json"
    meta.parent.mkdir(parents=True)
    meta.write_text(json.dumps({"hdbench": {"complete": True, "content_sha256": "def456" * 4}}))
    backend = FakeBackend()
    backend.data_hash = "def456def456def4"
    other = tmp_path / "other.yaml"
    other.write_text((FIXTURES / "fake_suite.yaml").read_text().replace("name: fake", "name: b"))
    logs: list[str] = []
    summary = make_runner(
        tmp_path, suite=other, results="b", backend=backend, only=["HD"], echo=logs.append
    ).run()
    assert not summary.reused and summary.finished
    assert any("not copied from results" in line and "this machine's copy" in line for line in logs)
    assert {r["dataset_hash"] for r in load_cell_records(tmp_path / "b")} == {"def456def456def4"}


@pytest.mark.slow
def test_a_copied_cell_gets_its_own_mlflow_run_tagged_with_its_source(tmp_path):
    from mlflow.tracking import MlflowClient

    from hdbench.tracking import Tracker

    uri = store_uri(tmp_path)
    make_runner(tmp_path).run()
    other = tmp_path / "other.yaml"
    other.write_text((FIXTURES / "fake_suite.yaml").read_text().replace("name: fake", "name: b"))
    summary = make_runner(tmp_path, suite=other, results="b", tracker=Tracker(uri=uri)).run()
    client = MlflowClient(tracking_uri=uri)
    exp = client.get_experiment_by_name("b")
    runs = client.search_runs([exp.experiment_id], "tags.`hdbench.role` = 'cell'")
    assert len(runs) == len(summary.reused) == 12
    assert {r.data.tags["hdbench.copied_from"] for r in runs} == {"results"}
    assert all(r.info.status == "FINISHED" and "score_mean" in r.data.metrics for r in runs)
