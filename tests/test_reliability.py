"""Reliability: real processes killed (SIGKILL) at each point of a run; runs racing on one suite.

Each kill test runs tests/fixtures/run_fake.py (fake planner and family, MLflow on a sqlite store
in tmp_path) until it reaches a named point (FAKE_PAUSE_AT, see tests/fixtures/fakes.py), kills
it, runs it again and checks: the rerun completes, no cell finished before the kill is computed
again, training resumes instead of restarting, and MLflow has no run left RUNNING and exactly one
FINISHED run per cell. The race tests start two processes on one new suite at once.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

from hdbench.data.minari_io import local_dataset_path, read_local_metadata
from hdbench.results import load_cell_records
from hdbench.suites import expand, load_suite
from hdbench.tracking import Tracker
from tests.fixtures.mlflow_store import store_uri

# Every test here kills and reruns real `hdbench` processes (minutes, not the edit loop's
# seconds): `make test-fast` leaves them out.
pytestmark = pytest.mark.slow

ROOT = Path(__file__).parent.parent

SUITE = """name: {name}
tier: smoke
envs: {envs}
seeds: [0, 1]
episodes: 3
eval_checkpoints: [0.5, 1.0]
save_plans: 1
{extra}baselines:
{baselines}
"""
HD = "  - {label: HD, planner: hd, overrides: {train_steps: 40, checkpoint_every: 10}}\n"
DIFFUSER = (
    "  - {label: Diffuser, planner: diffuser, overrides: {train_steps: 40, checkpoint_every: 10}}\n"
)


def write_suite(
    tmp_path: Path,
    name: str = "rel",
    envs: str = "[maze2d-umaze]",
    baselines: str = HD,
    references: str = "[expert]",
    extra: str = "",
) -> Path:
    path = tmp_path / f"{name}.yaml"
    text = SUITE.format(name=name, envs=envs, extra=extra, baselines=baselines)
    path.write_text(text + (f"references: {references}\n" if references else ""))
    return path


class Setup:
    """One suite's paths, the command that runs it, and what the tests read back."""

    def __init__(self, tmp_path: Path, suite: Path, *extra: str, new_store: bool = False) -> None:
        self.tmp = tmp_path
        self.suite = suite
        self.results = tmp_path / "results"
        self.models = tmp_path / "models"
        # `new_store`: the processes find no MLflow store and make its tables (a race test);
        # else one with its tables is there, as after a suite's first run (tests.fixtures).
        self.uri = f"sqlite:///{tmp_path / 'mlflow.db'}" if new_store else store_uri(tmp_path)
        self.args = [
            sys.executable,
            "-m",
            "tests.fixtures.run_fake",
            str(suite),
            str(self.results),
            str(self.models),
            "--mlflow",
            self.uri,
            *extra,
        ]
        self.env = {
            **os.environ,
            "PYTHONPATH": str(ROOT),
            "MINARI_DATASETS_PATH": str(tmp_path / "minari"),
        }
        for var in ("FAKE_PAUSE_AT", "FAKE_PAUSE_UNTIL", "FAKE_STEP_SLEEP", "MLFLOW_TRACKING_URI"):
            self.env.pop(var, None)
        self.cells = expand(load_suite(suite))

    def start(self, log: str, *extra: str, **env: str) -> subprocess.Popen:
        with open(self.tmp / log, "w") as out:  # the child keeps its own copy
            return subprocess.Popen(
                self.args + list(extra),
                cwd=ROOT,
                env={**self.env, **env},
                stdout=out,
                stderr=subprocess.STDOUT,
            )

    def output(self, log: str) -> str:
        return (self.tmp / log).read_text()

    def kill_at(self, point: str, *extra: str) -> None:
        """Run until the process pauses at `point` (`name[:n]`), then SIGKILL it."""
        mark = self.tmp / "paused"
        proc = self.start("killed.log", *extra, FAKE_PAUSE_AT=point, FAKE_PAUSE_MARK=str(mark))
        deadline = time.time() + 300  # a hang guard; a loaded machine starts processes slowly
        while not mark.exists():
            assert proc.poll() is None, f"exited before {point}:\n{self.output('killed.log')}"
            assert time.time() < deadline, f"never reached {point}"
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()

    def rerun(self, *extra: str) -> str:
        proc = self.start("rerun.log", *extra)
        assert proc.wait(timeout=120) == 0, self.output("rerun.log")
        return self.output("rerun.log")

    def records(self) -> dict[str, dict]:
        return {rec["key"]: rec for rec in load_cell_records(self.results)}

    def finished(self) -> dict[str, dict]:
        return {k: r for k, r in self.records().items() if r["status"] == "finished"}

    def logs(self) -> dict[str, list[str]]:
        """Per model folder: the fake planner's `resumed_from trained_to` line of each fit."""
        return {
            p.parent.name: p.read_text().splitlines() for p in self.models.glob("*/updates_log.txt")
        }

    def model_of(self, seed: int, label: str = "HD") -> str:
        rec = next(r for r in self.records().values() if r["label"] == label and r["seed"] == seed)
        return rec["train_keys"]["model"]

    def runs(self):
        import mlflow

        client = mlflow.MlflowClient(self.uri)
        exp = client.get_experiment_by_name(load_suite(self.suite).name)
        return client.search_runs([exp.experiment_id], max_results=1000)

    def check_all_done(self) -> None:
        """Every cell finished, with exactly one FINISHED MLflow run; nothing left RUNNING."""
        assert set(self.finished()) == {c.key for c in self.cells}
        runs = self.runs()
        running = [r.data.tags.get("mlflow.runName") for r in runs if r.info.status == "RUNNING"]
        assert not running, f"left RUNNING: {running}"
        for cell in self.cells:
            mine = [r for r in runs if r.data.tags.get("hdbench.cell_key") == cell.key]
            assert [r.info.status for r in mine].count("FINISHED") == 1, (cell.label, cell.seed)
            assert mine and all(r.info.status in ("FINISHED", "KILLED") for r in mine)
        assert not list(self.results.glob("**/*.tmp*")), "no temporaries left behind"


# ---- kills -----------------------------------------------------------------------------------


def test_kill_during_dataset_write_is_cleaned_up_by_the_rerun(tmp_path, monkeypatch):
    # The real maze generator (1000 steps); killed with the dataset complete under its temporary
    # name, just before the rename that puts it in place.
    setup = Setup(tmp_path, write_suite(tmp_path, extra="dataset_steps: 1000\n"), "--real-data")
    monkeypatch.setenv("MINARI_DATASETS_PATH", setup.env["MINARI_DATASETS_PATH"])
    setup.kill_at("data")
    dataset_id = "hdbench/maze2d-umaze-smoke-n1000-s0-v1"
    final = local_dataset_path(dataset_id)
    assert not final.exists(), "an unfinished dataset never has its final name"
    assert list(final.parent.glob(f".{final.name}.partial-*"))
    out = setup.rerun()
    assert "left by an interrupted generation" in out
    assert read_local_metadata(dataset_id)["hdbench"]["complete"]
    assert not list(final.parent.glob(f".{final.name}.partial-*")), "left-over removed"
    setup.check_all_done()
    assert all(log == ["0 40"] for log in setup.logs().values())
    killed = [r for r in setup.runs() if r.info.status == "KILLED"]
    assert len(killed) == 1 and "is gone" in killed[0].data.tags["hdbench.closed_by"]


@pytest.mark.parametrize(
    ("point", "seed1_log"),
    [
        # After seed 1's first checkpoint (update 10): the rerun trains 10 -> 40.
        ("fit:2", ["10 40"]),
        # Seed 0 trained, nothing evaluated: the rerun trains nothing and evaluates.
        ("after_fit:1", ["0 40", "40 40"]),
        # In seed 1's first evaluation (seed 0 finished, 2 evaluations): retrains nothing.
        ("evaluate:3", ["0 40", "40 40"]),
    ],
)
def test_kill_while_training_or_evaluating_resumes(tmp_path, point, seed1_log):
    setup = Setup(tmp_path, write_suite(tmp_path))
    setup.kill_at(point)
    done_before = setup.finished()
    out = setup.rerun()
    assert "killed processes: 1 KILLED" in out
    setup.check_all_done()
    after = setup.records()
    for key, rec in done_before.items():
        assert after[key] == rec, f"finished cell {rec['label']} seed {rec['seed']} was redone"
    logs = setup.logs()
    if point == "after_fit:1":
        assert logs[setup.model_of(0)] == ["0 40", "40 40"] and logs[setup.model_of(1)] == ["0 40"]
    else:
        assert len(done_before) == 1, "seed 0 finished before the kill"
        assert logs[setup.model_of(0)] == ["0 40"] and logs[setup.model_of(1)] == seed1_log


def test_kill_after_the_result_is_stored_closes_the_run_as_finished(tmp_path):
    setup = Setup(tmp_path, write_suite(tmp_path))
    setup.kill_at("end_run:1")  # seed 0's record says finished; its MLflow run is open
    done_before = setup.finished()
    assert len(done_before) == 1
    out = setup.rerun()
    assert "killed processes: 1 FINISHED" in out
    setup.check_all_done()
    assert {k: setup.records()[k] for k in done_before} == done_before
    assert not [r for r in setup.runs() if r.info.status == "KILLED"]
    assert setup.logs()[setup.model_of(0)] == ["0 40"]


def test_kill_while_logging_the_report(tmp_path):
    setup = Setup(tmp_path, write_suite(tmp_path), "--report", str(tmp_path / "report"))
    setup.kill_at("report")
    done_before = setup.finished()
    assert len(done_before) == len(setup.cells)
    out = setup.rerun()
    assert "0 finished, 3 skipped" in out and "killed processes: 1 KILLED" in out
    setup.check_all_done()
    assert setup.records() == done_before
    # The killed report's run was closed, then replaced: one report run per suite.
    reports = [r for r in setup.runs() if r.data.tags.get("hdbench.role") == "report"]
    assert [r.info.status for r in reports] == ["FINISHED"]
    assert (tmp_path / "report" / "README.md").is_file()


# ---- races -----------------------------------------------------------------------------------


def _both(setup: Setup, a: list[str], b: list[str], **env: str) -> tuple[str, str]:
    procs = [setup.start("a.log", *a, **env), setup.start("b.log", *b, **env)]
    return _wait_both(setup, procs)


def _wait_both(setup: Setup, procs: list[subprocess.Popen]) -> tuple[str, str]:
    codes = [p.wait(timeout=120) for p in procs]
    outs = setup.output("a.log"), setup.output("b.log")
    assert codes == [0, 0], outs
    return outs


def _finished(out: str) -> int:
    """N of the summary line `N finished, ...` that run_fake prints."""
    line = next(x for x in out.splitlines() if "skipped (already finished)" in x)
    return int(line.split()[0])


def test_two_runs_of_one_new_suite_compute_each_cell_once(tmp_path):
    suite = write_suite(tmp_path, name="race", baselines=DIFFUSER + HD, references="")
    setup = Setup(tmp_path, suite, new_store=True)
    outs = _both(setup, [], [], FAKE_STEP_SLEEP="0.01")
    assert sum(_finished(out) for out in outs) == len(setup.cells) == 4
    setup.check_all_done()
    # Each model folder trained once, by one process, from update 0.
    assert sorted(setup.logs().values()) == [["0 40"]] * 4
    groups = [r for r in setup.runs() if r.data.tags.get("hdbench.role") == "group"]
    assert sorted(r.data.tags["hdbench.label"] for r in groups) == ["Diffuser", "HD"]


def test_seed_split_on_a_new_suite_and_new_dataset(tmp_path):
    # The documented split: `--seeds 0` and `--seeds 1` side by side, both needing one new
    # dataset (the real generator), one new MLflow store and experiment.
    suite = write_suite(
        tmp_path, name="split", envs="[maze2d-umaze, multi2d-umaze]", extra="dataset_steps: 1000\n"
    )
    setup = Setup(tmp_path, suite, "--real-data", new_store=True)
    # Started together. The first to take the dataset's lock holds it (its data at most written,
    # not yet in place) until the other has run into the lock and said it waits.
    release = tmp_path / "release"
    pause = {
        "FAKE_PAUSE_AT": "data",
        "FAKE_PAUSE_MARK": str(tmp_path / "paused"),
        "FAKE_PAUSE_UNTIL": str(release),
    }
    a = setup.start("a.log", "--seeds", "0", **pause)
    b = setup.start("b.log", "--seeds", "1", **pause)
    deadline = time.time() + 300  # a hang guard; a loaded machine starts processes slowly
    while not any(
        "another process is generating it; waiting" in setup.output(log)
        for log in ("a.log", "b.log")
    ):
        assert a.poll() is None and b.poll() is None and time.time() < deadline
        time.sleep(0.02)
    release.touch()
    outs = _wait_both(setup, [a, b])
    assert [_finished(out) for out in outs] == [4, 2]  # references go with seed 0
    setup.check_all_done()
    # Multi2D resumes Maze2D's finished models: nothing is trained twice.
    assert sorted(setup.logs().values()) == [["0 40", "40 40"]] * 2
    groups = [r for r in setup.runs() if r.data.tags.get("hdbench.role") == "group"]
    assert len(groups) == 4  # (HD, Expert) x (maze2d, multi2d), none duplicated
    root = tmp_path / "minari" / "hdbench"
    assert sorted(p.name for p in root.iterdir() if not p.name.startswith(".")) == [
        "maze2d-umaze-smoke-n1000-s0-v1",
        "namespace_metadata.json",
    ]
    assert not list(root.glob(".*.partial-*"))
    assert not any("interrupted" in out for out in outs)


# ---- in-process pieces -----------------------------------------------------------------------


def test_incomplete_dataset_of_an_older_hdbench_is_regenerated(tmp_path, monkeypatch):
    from hdbench.families.maze.datasets import generate_dataset

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    ds = generate_dataset("maze2d-umaze", "smoke", steps=400, progress=False, ref_episodes=2)
    meta_path = local_dataset_path(ds) / "data" / "metadata.json"
    meta = json.loads(meta_path.read_text())
    meta["hdbench"]["complete"] = False  # what a kill left when datasets were written in place
    meta_path.write_text(json.dumps(meta))
    assert generate_dataset("maze2d-umaze", "smoke", steps=400, ref_episodes=2) == ds
    assert read_local_metadata(ds)["hdbench"]["complete"]


def test_snapshots_are_written_atomically(tmp_path, monkeypatch):
    from hdbench.models import trainer as trainer_mod

    module = torch.nn.Linear(2, 1)
    settings = trainer_mod.TrainSettings(steps=4, batch_size=2, checkpoint_every=2, ema_start=0)
    t = trainer_mod.Trainer(
        module,
        lambda rng, n: torch.as_tensor(rng.normal(size=(n, 2)), dtype=torch.float32),
        lambda m, batch: m(batch).pow(2).mean(),
        settings,
        tmp_path / "ckpt",
    )
    real_save = torch.save

    def dying_save(obj, f, *a, **kw):
        # A kill in the middle of writing step 4's EMA snapshot: some bytes, then nothing.
        if "ema_00000004" in getattr(f, "name", str(f)):
            f.write(b"partial")
            raise KeyboardInterrupt
        real_save(obj, f, *a, **kw)

    monkeypatch.setattr(torch, "save", dying_save)
    with pytest.raises(KeyboardInterrupt):
        t.run()
    names = sorted(p.name for p in (tmp_path / "ckpt").iterdir())
    # Each file with its digest; no truncated snapshot, no temporary.
    assert names == ["ema_00000002.pt", "ema_00000002.pt.sha256", "latest.pt", "latest.pt.sha256"]
    assert trainer_mod.completed_steps(tmp_path / "ckpt") == 2
    monkeypatch.setattr(torch, "save", real_save)
    (tmp_path / "ckpt" / "latest.pt.tmp999").write_bytes(b"left by a kill")
    t.run()
    state, step = trainer_mod.load_snapshot(tmp_path / "ckpt")
    assert step == 4 and set(state) and not list((tmp_path / "ckpt").glob("*.tmp*"))


def test_labels_with_quotes_find_their_parent_run(tmp_path):
    tracker = Tracker(store_uri(tmp_path))
    exp = tracker.experiment("quotes")
    assert tracker.experiment("quotes") == exp
    ids = {
        label: tracker.parent_run(exp, label, "maze2d-umaze", f"{label} / maze2d-umaze")
        for label in ("Diffuser's", 'say "HD"', "back\\slash", "plain")
    }
    assert len(set(ids.values())) == 4
    for label, run_id in ids.items():
        assert tracker.parent_run(exp, label, "maze2d-umaze", "again") == run_id
    # A tracker in a new process (here: a new instance) finds the experiment and the parents.
    other = Tracker(tracker.uri)
    assert other.experiment("quotes") == exp
    assert other.parent_run(exp, "Diffuser's", "maze2d-umaze", "x") == ids["Diffuser's"]
