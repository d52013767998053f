"""The runner: suite -> cells -> dataset -> train -> evaluate -> results (cached, resumable).

It knows no benchmark: each cell's env family (`hdbench.families`) provides the dataset, the
reference policies and the evaluation protocol.

`Runner(loaded_suite).run()` goes through every cell of the suite. A cell whose record says
`finished` is skipped (its key hashes the resolved config, env, seed and evaluation settings, so a
changed suite never reuses a stale result); `force=True` redoes it, saying so. Training resumes by
itself: every planner checkpoints under `model_root/<component key>/`, and the same `model_root`
is shared by all cells and suites, so envs that share a dataset share its models and SD reuses
HD's high level. A cell that raises (NaN loss, a bug, a missing dataset) is recorded as failed with its
error and the suite goes on; a killed run leaves the cell `running`, which the next run redoes.

Dependencies are injected (no global state): `families` maps a family name to its `EnvFamily`
(default: the registry's), `planner_factory` builds planners (tests pass fakes for both).
"""

from __future__ import annotations

import math
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from hdbench import families as family_registry
from hdbench.errors import ConfigError
from hdbench.families.base import DatasetInfo, DatasetSpec, EnvFamily
from hdbench.paths import project_root
from hdbench.planners.config import PlannerConfig
from hdbench.planners.interfaces import Policy
from hdbench.results import EPISODE_COLUMNS, ResultStore
from hdbench.stats import mean_se
from hdbench.suites import Cell, LoadedSuite, expand
from hdbench.tracking import CellRun, Tracker, git_commit

PlannerFactory = Callable[[PlannerConfig, int, int], Any]


class RecordingPolicy:
    """Wraps a policy and keeps the first `n` (start, goal, plan) triples it produces."""

    def __init__(self, policy: Policy, n: int) -> None:
        self.policy = policy
        self.n = n
        self.saved: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def plan(self, starts: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        plans = self.policy.plan(starts, goals)
        if self.saved is None and self.n > 0:
            k = min(self.n, len(starts))
            kept_goals = np.zeros((k, 0)) if goals is None else np.asarray(goals[:k])
            self.saved = (np.asarray(starts[:k]), kept_goals, np.asarray(plans[:k]))
        return plans

    def act(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        return self.policy.act(obs, goals)


class CellFailed(RuntimeError):
    """A cell's training or evaluation produced something unusable (e.g. a non-finite loss)."""


@dataclass
class RunSummary:
    """What a run did, by cell key."""

    finished: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    reused: list[str] = field(default_factory=list)
    not_run: list[str] = field(default_factory=list)  # reuse_only: nothing to copy

    def __str__(self) -> str:
        text = (
            f"{len(self.finished)} finished, {len(self.skipped)} skipped (already finished), "
            f"{len(self.reused)} copied from other suites, {len(self.failed)} failed"
        )
        return text + (f", {len(self.not_run)} not run (--reuse-only)" if self.not_run else "")


def default_results_dir(suite_name: str, root: Path | None = None) -> Path:
    return (root or project_root()) / "results" / suite_name


def default_model_root(root: Path | None = None) -> Path:
    # One store for every suite: a model is keyed by what determines its weights, not by suite.
    return (root or project_root()) / "runs" / "models"


class Runner:
    """Runs a loaded suite's cells; see the module docstring."""

    def __init__(
        self,
        loaded: LoadedSuite,
        *,
        results_dir: Path | None = None,
        model_root: Path | None = None,
        tracker: Tracker | None = None,
        families: Mapping[str, EnvFamily] | None = None,
        planner_factory: PlannerFactory | None = None,
        force: bool = False,
        only: list[str] | None = None,
        seeds: list[int] | None = None,
        reuse_only: bool = False,
        progress: bool = True,
        log_checkpoints: bool = True,
        echo: Callable[[str], None] = print,
    ) -> None:
        self.loaded = loaded
        self.store = ResultStore(results_dir or default_results_dir(loaded.name))
        self.model_root = Path(model_root or default_model_root())
        self.tracker = tracker or Tracker()
        self._families: dict[str, EnvFamily] = dict(families or {})
        self.planner_factory = planner_factory or _build_planner
        self.force = force
        self.only = only
        # Splitting a suite by seed lets two processes (or machines) share it without ever
        # training the same model directory at once.
        self.seeds = seeds
        # Only copy finished cells from sibling suites, compute nothing (safe beside a run that
        # is training the same models).
        self.reuse_only = reuse_only
        self.progress = progress
        self.log_checkpoints = log_checkpoints
        self.echo = echo
        self._datasets: dict[tuple[str, DatasetSpec], DatasetInfo] = {}
        self._commit = git_commit()

    def family(self, name: str) -> EnvFamily:
        """The family instance that serves `name` (created from the registry on first use)."""
        if name not in self._families:
            self._families[name] = family_registry.create(name)
        return self._families[name]

    def cells(self) -> list[Cell]:
        """The suite's cells, filtered by `only` (baseline labels) and `seeds`."""
        cells = expand(self.loaded)
        if self.only:
            labels = {c.label for c in cells}
            unknown = [x for x in self.only if x not in labels]
            if unknown:
                raise ConfigError(f"--only {unknown}: no such baseline; allowed: {sorted(labels)}")
            cells = [c for c in cells if c.label in self.only]
        if self.seeds is not None:
            allowed = sorted(set(self.loaded.suite.seeds))
            unknown_seeds = [x for x in self.seeds if x not in allowed]
            if unknown_seeds:
                raise ConfigError(
                    f"--seeds {unknown_seeds}: not among the suite's seeds; allowed: {allowed}"
                )
            cells = [c for c in cells if c.seed in self.seeds]
        return cells

    def run(self) -> RunSummary:
        """Run (or skip) every cell; failures are recorded and do not stop the suite."""
        summary = RunSummary()
        cells = self.cells()
        bar = tqdm(cells, desc=f"{self.loaded.name} cells", unit="cell", disable=not self.progress)
        try:
            for cell in bar:
                bar.set_postfix_str(f"{cell.label} {cell.env} seed {cell.seed}")
                self._run_one(cell, summary)
        finally:
            self.store.consolidate()
            for family in self._families.values():
                family.close()
        return summary

    def _run_one(self, cell: Cell, summary: RunSummary) -> None:
        status = self.store.status(cell.key)
        if status == "finished" and not self.force:
            summary.skipped.append(cell.key)
            return
        if status == "finished":
            self.echo(
                f"--force: re-running finished cell {cell.label} {cell.env} seed "
                f"{cell.seed} ({cell.key}); its old results are replaced"
            )
        if not self.force and self._reuse(cell):
            summary.reused.append(cell.key)
            return
        if self.reuse_only:
            summary.not_run.append(cell.key)
            return
        record = self.run_cell(cell)
        # Keep the tidy CSVs current, so a long run killed later still leaves them whole.
        self.store.consolidate()
        (summary.finished if record["status"] == "finished" else summary.failed).append(cell.key)
        if record["status"] == "failed":
            self.echo(f"cell {cell.label} {cell.env} seed {cell.seed} failed: {record['error']}")

    def _reuse(self, cell: Cell) -> bool:
        """Copy a finished cell with the same key from a sibling suite's results (e.g. Table 3
        shares Table 1's cells): same config, env, seed and evaluation, so the same result."""
        for src in self.store.siblings_with(cell.key):
            if self.store.copy_cell(src, cell.key, suite=cell.suite):
                self.echo(f"{cell.label} {cell.env} seed {cell.seed}: copied from {src.root.name}")
                return True
        return False

    # ------------------------------------------------------------------------------------
    def _dataset(self, cell: Cell) -> DatasetInfo:
        spec_key = (cell.family, cell.dataset)
        if spec_key not in self._datasets:
            family = self.family(cell.family)
            self._datasets[spec_key] = family.dataset(cell.dataset, progress=self.progress)
        return self._datasets[spec_key]

    def run_cell(self, cell: Cell) -> dict[str, Any]:
        """Train (or resume) and evaluate one cell; returns its stored record."""
        record = {
            **cell.identity(),
            **cell.settings(),
            "git_commit": self._commit,
            "status": "running",
            "error": "",
            "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
        }
        self.store.remove_episodes(cell.key)
        self.store.write_record(record)
        run: CellRun | None = None
        try:
            run = self.tracker.start_cell(cell, {"hdbench.git_commit": self._commit})
            record["mlflow_run_id"] = run.run_id
            info = self._dataset(cell)
            record.update(dataset_id=info.dataset_id, dataset_hash=info.data_hash)
            run.set_tags(
                {"hdbench.dataset_id": info.dataset_id, "hdbench.dataset_hash": info.data_hash}
            )
            run.log_params(_params(cell))
            frames = self._train_and_evaluate(cell, info, run, record)
            path = self.store.write_episodes(cell.key, pd.concat(frames, ignore_index=True))
            run.log_artifact(path, "results")
            record.update(status="finished", finished=time.strftime("%Y-%m-%dT%H:%M:%S"))
            self.store.write_record(record)
            run.end("FINISHED")
        except KeyboardInterrupt:
            # Left `running` on disk: the next run redoes the cell (training resumes).
            if run is not None:
                run.end("KILLED")
            raise
        except Exception as err:  # noqa: BLE001 - a failing cell must not stop the suite
            record.update(
                status="failed",
                error=f"{type(err).__name__}: {err}",
                traceback=traceback.format_exc(limit=8),
                finished=time.strftime("%Y-%m-%dT%H:%M:%S"),
            )
            self.store.write_record(record)
            if run is not None:
                run.set_tags({"hdbench.error": record["error"][:5000]})
                run.end("FAILED")
        return record

    def _train_and_evaluate(
        self, cell: Cell, info: DatasetInfo, run: CellRun, record: dict[str, Any]
    ) -> list[pd.DataFrame]:
        family = self.family(cell.family)
        if cell.kind == "reference":
            policy = family.reference_policy(cell.planner, cell.env, cell.eval_seed)
            return [self._evaluate(cell, info, policy, 0, run)]

        assert cell.config is not None
        planner = self.planner_factory(cell.config, info.obs_dim, info.act_dim)
        keys = planner.component_keys(info.data_key)
        record["train_keys"] = keys
        run.set_tags({f"hdbench.train_key.{name}": key for name, key in keys.items()})
        episodes = family.episodes(info)
        t0 = time.perf_counter()
        # Snapshots at every evaluation step, so the budget curve reloads exactly those weights.
        report = planner.fit(
            episodes,
            self.model_root,
            log=run.log_metric,
            data_key=info.data_key,
            snapshot_steps=tuple(cell.eval_steps),
        )
        record["train_seconds"] = round(time.perf_counter() - t0, 3)
        record["train_report"] = {k: _plain(v) for k, v in report.components.items()}
        for comp, numbers in record["train_report"].items():
            loss = numbers.get("final_loss")
            if loss is not None and not math.isfinite(float(loss)):
                raise CellFailed(f"component {comp!r} ended training with loss {loss}")
            for name, value in numbers.items():
                if isinstance(value, int | float):
                    run.log_metric(f"{comp}/{name}", float(value), cell.config.train_steps)
        frames = []
        t0 = time.perf_counter()
        for step in cell.eval_steps:
            planner.load(self.model_root, info.data_key, step)
            frames.append(self._evaluate(cell, info, planner, step, run))
        record["eval_seconds"] = round(time.perf_counter() - t0, 3)
        if self.log_checkpoints:
            files = planner.checkpoint_files(
                self.model_root, info.data_key, cell.config.train_steps
            )
            for name, paths in files.items():
                for path in paths:
                    run.log_artifact(path, f"checkpoints/{name}")
        return frames

    def _evaluate(
        self, cell: Cell, info: DatasetInfo, policy: Policy, updates: int, run: CellRun
    ) -> pd.DataFrame:
        family = self.family(cell.family)
        recorder = RecordingPolicy(policy, cell.save_plans)
        rows = family.evaluate(
            recorder, cell.env, info, cell.episodes, cell.eval_seed, cell.evaluation
        )
        if len(rows) != cell.episodes:
            raise CellFailed(f"evaluation returned {len(rows)} episodes, expected {cell.episodes}")
        df = pd.DataFrame(rows)
        required = ["return", "score"] + [c.name for c in family.extra_columns]
        missing = [c for c in required if c not in df.columns]
        if missing:
            raise CellFailed(f"family {family.name!r} returned episodes without {missing}")
        if "episode" not in df.columns:
            df["episode"] = np.arange(len(df))
        ident = cell.identity()
        ident["cell_key"] = ident.pop("key")
        for k, v in {**ident, "updates": updates}.items():
            df[k] = v
        df = df[EPISODE_COLUMNS + [c for c in df.columns if c not in EPISODE_COLUMNS]]
        mean, se = mean_se(df["score"])
        run.log_metric("score_mean", mean, updates)
        run.log_metric("score_se", se, updates)
        run.log_metric("return_mean", mean_se(df["return"])[0], updates)
        for col in family.extra_columns:
            if col.rate:
                run.log_metric(f"{col.name}_rate", mean_se(df[col.name].astype(float))[0], updates)
        if recorder.saved is not None:
            path = self.store.save_plans(cell.key, updates, *recorder.saved)
            run.log_artifact(path, "plans")
        return df


def _plain(numbers: dict[str, Any]) -> dict[str, Any]:
    """A train report's numbers as JSON-safe Python values."""
    return {k: (v.item() if hasattr(v, "item") else v) for k, v in dict(numbers).items()}


def _params(cell: Cell) -> dict[str, Any]:
    """MLflow params: the cell's identity (less its key, a tag) and settings, config flattened."""
    params = {k: v for k, v in cell.identity().items() if k != "key"}
    settings = cell.settings()
    config = settings.pop("config") or {}
    evaluation = settings.pop("eval")
    params.update(settings)
    params.update({f"eval.{k}": v for k, v in evaluation.items()})
    params.update(config)
    return params


def _build_planner(config: PlannerConfig, obs_dim: int, act_dim: int) -> Any:
    from hdbench.planners import build

    return build(config, obs_dim=obs_dim, act_dim=act_dim)
