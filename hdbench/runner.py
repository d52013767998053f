"""The runner: suite -> cells -> dataset -> train -> evaluate -> results (cached, resumable).

It knows no benchmark: each cell's env family (`hdbench.families`) provides the dataset, the
reference policies and the evaluation protocol.

`Runner(loaded_suite).run()` goes through every cell of the suite. A cell whose record says
`finished` is skipped (its key hashes the resolved config, env, seed and evaluation settings, so a
changed suite never reuses a stale result); `force=True` redoes it from scratch (its models
retrained from update 0, then evaluated) and `reeval=True` evaluates it again from its stored
checkpoints, each saying so. Training resumes by itself: every planner checkpoints under
`model_root/<component key>/`, and the same `model_root` is shared by all cells and suites, so
envs that share a dataset share its models and SD reuses HD's high level. A cell that raises (NaN
loss, a bug, a missing dataset) is recorded as failed with its error and the suite goes on.

Kills. A killed run leaves its cell `running` on disk, which the next run redoes (training
resumes from the last checkpoint; every file on the way is written atomically), and its MLflow
runs RUNNING, which the next run of the suite closes (`Tracker.reap`: KILLED, or FINISHED when
the cell's result had been stored).

Concurrent runs. Runners in several processes may share a suite: a cell is computed under a file
lock (`ResultStore.lock_path`), and its component model folders are trained and read under locks
of their own (`model_root/.locks/<key>.rwlock`, taken in sorted order): exclusive while a cell
trains, resumes or removes a model, so two cells that share a model never train it at once, and
shared while it only reads the snapshots, so cells that evaluate one finished model (HD and
HD-DA share their low level) run side by side. A cell locked by another process is put off until
the others are done, then waited for; after taking a lock the runner reads the cell's record
again and skips a cell another process finished meanwhile, saying so. Dataset generation and
MLflow's experiment creation are race-safe on their side.

Dependencies are injected (no global state): `families` maps a family name to its `EnvFamily`
(default: the registry's), `planner_factory` builds planners (tests pass fakes for both).

Early stopping. `on_evaluated(cell, updates, episodes) -> bool` (the sweep's pruner) is called
as soon as each evaluation checkpoint of a cell is evaluated; True stops the cell there: nothing
more is trained or evaluated, its record says `pruned` with `pruned_at` (the updates reached) and
no episodes are stored, so every later run computes it again like any unfinished cell (training
resumes from its checkpoints); a finished cell evaluated again (`reeval`) is reported but never
stopped. With a callback a planner cell trains in stages, to each
evaluation step in turn, evaluating in between; component keys leave out the budget and
training resumes exactly, so the stages are the same run as one fit to the full budget. Without
a callback a cell trains to its full budget, then evaluates every checkpoint.
"""

from __future__ import annotations

import inspect
import json
import math
import shutil
import time
import traceback
from collections import Counter
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from filelock import FileLock, ReadWriteLock, Timeout
from tqdm.auto import tqdm

from hdbench import families as family_registry
from hdbench.data.minari_io import generated_digest
from hdbench.errors import ConfigError, suggest
from hdbench.families.base import (
    DatasetInfo,
    DatasetSpec,
    EnvFamily,
    EvalCheckpoint,
    progress_summary_path,
)
from hdbench.machine import describe, machine_info
from hdbench.models.precision import NATIVE_BF16_FLAGS, native_bf16
from hdbench.models.trainer import snapshot_steps
from hdbench.paths import project_root, suite_folder
from hdbench.planners.config import PlannerConfig
from hdbench.planners.interfaces import Policy
from hdbench.results import EPISODE_COLUMNS, ResultStore, load_cell_records
from hdbench.stats import mean_se
from hdbench.suites import Cell, LoadedSuite, expand
from hdbench.tracking import CellRun, NullRun, Tracker, git_commit

PlannerFactory = Callable[[PlannerConfig, int, int], Any]
# (cell, updates, that checkpoint's episode rows) -> True to stop the cell there (pruned).
EvaluatedCallback = Callable[[Cell, int, pd.DataFrame], bool]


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

    def plan_actions(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """Action sequences (N, L, act_dim), for rollouts that execute several per plan."""
        return self.policy.plan_actions(obs, goals)

    def __getattr__(self, name: str) -> Any:
        # get_state / set_state exactly where the policy has them: a rollout saves its
        # progress only for a policy whose random state it can put back.
        if name in ("get_state", "set_state") and hasattr(self.policy, name):
            return getattr(self, f"_{name}")
        raise AttributeError(name)

    def _get_state(self) -> dict[str, Any]:
        return {"policy": self.policy.get_state(), "saved": self.saved}

    def _set_state(self, state: dict[str, Any]) -> None:
        self.policy.set_state(state["policy"])
        self.saved = state["saved"]


class CellFailed(RuntimeError):
    """A cell's training or evaluation produced something unusable (e.g. a non-finite loss)."""


class CellPruned(Exception):
    """`on_evaluated` stopped a cell after the checkpoint at `updates` (not an error)."""

    def __init__(self, updates: int) -> None:
        super().__init__(f"pruned at {updates} updates")
        self.updates = updates


@dataclass
class RunSummary:
    """What a run did, by cell key (`removed_models`: model folders, by path)."""

    finished: list[str] = field(default_factory=list)  # computed: trained (or resumed), evaluated
    reevaluated: list[str] = field(default_factory=list)  # reeval: evaluated from checkpoints
    skipped: list[str] = field(default_factory=list)  # already finished
    concurrent: list[str] = field(default_factory=list)  # finished by another process meanwhile
    failed: list[str] = field(default_factory=list)
    pruned: list[str] = field(default_factory=list)  # stopped early by `on_evaluated`
    reused: list[str] = field(default_factory=list)
    not_run: list[str] = field(default_factory=list)  # reuse_only: nothing to copy
    trained: list[str] = field(default_factory=list)  # train_only: models trained, no result
    removed_models: list[str] = field(default_factory=list)  # force: retrained from update 0

    def __str__(self) -> str:
        text = f"{len(self.finished)} finished"
        if self.reevaluated:
            text += f", {len(self.reevaluated)} re-evaluated from checkpoints"
        text += f", {len(self.skipped)} skipped (already finished)"
        if self.concurrent:
            text += f", {len(self.concurrent)} finished by another process meanwhile"
        text += f", {len(self.reused)} copied from other suites, {len(self.failed)} failed"
        if self.pruned:
            text += f", {len(self.pruned)} pruned (stopped early, not finished)"
        if self.removed_models:
            text += f", {len(self.removed_models)} model folders retrained from scratch (--force)"
        if self.trained:
            text += f", {len(self.trained)} trained and not evaluated (--train-only)"
        return text + (f", {len(self.not_run)} not run (--reuse-only)" if self.not_run else "")


def default_results_dir(suite_name: str, root: Path | None = None) -> Path:
    return suite_folder("results", suite_name, root)


# Seconds between saves of a closed-loop evaluation's progress (EvalCheckpoint).
EVAL_CHECKPOINT_SECONDS = 300.0


def default_model_root(root: Path | None = None) -> Path:
    # One store for every suite: a model is keyed by what determines its weights, not by suite.
    return (root or project_root()) / "runs" / "models"


def other_contents(
    store: ResultStore, key: str, dataset_id: str, data_hash: str
) -> dict[str, list[str]]:
    """The contents of `dataset_id` other than `data_hash` that the finished (or pruned) cells
    of `store`, cell `key` aside, used: content hash -> their labels."""
    return {
        h: labels
        for h, labels in store.dataset_hashes(dataset_id, skip=key).items()
        if h != data_hash
    }


def _used(others: Mapping[str, list[str]]) -> str:
    return "; ".join(f"{', '.join(sorted(set(v)))} on {h}" for h, v in sorted(others.items()))


def copy_conflict(store: ResultStore, key: str, theirs: dict[str, Any], here: str | None) -> str:
    """Why another suite's finished record `theirs` of cell `key` must not be copied into
    `store` ('' when it may): it used another content of its dataset than `here` (the content
    this machine has; None: unknown) or than `store`'s own finished cells."""
    dataset_id, data_hash = theirs.get("dataset_id"), theirs.get("dataset_hash")
    if not dataset_id or not data_hash:
        return ""
    if here is not None and here != data_hash:
        return (
            f"its cell used {dataset_id} with content hash {data_hash}, this machine's copy "
            f"has {here}"
        )
    others = other_contents(store, key, str(dataset_id), str(data_hash))
    if others:
        return (
            f"its cell used {dataset_id} with content hash {data_hash}, this suite's finished "
            f"cells used other contents ({_used(others)})"
        )
    return ""


def eval_progress_path(model_root: Path, key: str, updates: int) -> Path:
    """Where cell `key`'s closed-loop evaluation at `updates` saves its progress."""
    return Path(model_root).parent / "evals" / f"{key}-u{updates}.pkl"


def _updates_on_disk(ckpt_dir: Path) -> int:
    # Every checkpoint writes the snapshots with `latest.pt`, and their names carry the step:
    # no weights need loading to see how far a model got.
    return max(snapshot_steps(ckpt_dir, any_tag=True), default=0)


def running_progress(record: dict[str, Any], model_root: Path) -> list[str]:
    """Where a running (or killed) cell stands, from the model store alone: each model's
    checkpointed updates (of the cell's budget) and any saved evaluation progress. A rerun
    resumes from exactly these points."""
    config = record.get("config") or {}
    out = []
    for name, key in (record.get("train_keys") or {}).items():
        ckpt = Path(model_root) / key
        part = f"{name} {_updates_on_disk(ckpt)} of {config.get('train_steps', '?')} updates"
        if (ckpt / "value").is_dir():
            part += f" (its J {_updates_on_disk(ckpt / 'value')} of "
            part += f"{config.get('value_train_steps', '?')})"
        out.append(part)
    for updates in record.get("eval_steps") or []:
        summary = progress_summary_path(eval_progress_path(model_root, record["key"], updates))
        if summary.exists():
            saved = json.loads(summary.read_text())
            out.append(
                f"evaluation at {updates} updates saved {saved['saved']}: {saved['note']} "
                f"({saved['seconds']:.0f} s spent)"
            )
    return out


def _try_lock(lock: FileLock) -> bool:
    try:
        lock.acquire(timeout=0)
    except Timeout:
        return False
    return True


class Runner:
    """Runs a loaded suite's cells; see the module docstring.

    Keyword arguments that choose what is computed:
      force       redo every selected cell from scratch: the component model folders it trains
                  are removed (under their locks, once per run, each named via `echo`), trained
                  again from update 0, and the cell evaluated; finished results are replaced.
                  Other cells that share those folders keep their results; their next forced or
                  resumed run finds the retrained weights.
      reeval      evaluate each finished cell again from its existing checkpoints, training
                  nothing (a cell whose checkpoints are missing is reported failed and its
                  stored result kept); cells not finished run as usual. Excludes `force`.
      only        baseline labels to run; seeds, envs: training seeds and envs to run (splits
                  of the suite between processes); reuse_only: only copy finished cells from
                  sibling suites.
      train_only  train (or resume) the models of every unfinished planner cell and stop there:
                  no evaluation, no result, no MLflow run (the training is fetched later by a
                  plain run, whose cells then only evaluate). Excludes `reeval`.
      on_evaluated  called after each evaluation checkpoint of a cell; True stops the cell
                  there, recorded `pruned` (see the module docstring). Planner cells then train
                  in stages, one per evaluation step.
      parallel_components  train a planner's independent components (HD's two levels) at
                  the same time, one process each, sharing this process's torch threads; the
                  cell's `train_seconds` is then the wall-clock of the slowest, while each
                  model's measured rate (and so the cost table's compute) counts its own.
    """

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
        reeval: bool = False,
        only: list[str] | None = None,
        seeds: list[int] | None = None,
        envs: list[str] | None = None,
        reuse_only: bool = False,
        train_only: bool = False,
        progress: bool = True,
        log_checkpoints: bool = False,
        echo: Callable[[str], None] = print,
        on_evaluated: EvaluatedCallback | None = None,
        parallel_components: bool = False,
        slow_bf16: bool = False,
        mlflow_parent: str | None = None,
    ) -> None:
        if force and reeval:
            raise ConfigError(
                "force (retrain and evaluate) and reeval (evaluate only) exclude each other"
            )
        if train_only and reeval:
            raise ConfigError("train_only (train, no evaluation) and reeval exclude each other")
        self.loaded = loaded
        self.store = ResultStore(results_dir or default_results_dir(loaded.name))
        self.model_root = Path(model_root or default_model_root())
        self.tracker = tracker or Tracker()
        self._families: dict[str, EnvFamily] = dict(families or {})
        # Families created here are closed by `run`; given ones belong to the caller (a sweep
        # shares one across its trials and closes it at the end).
        self._created: set[str] = set()
        self.planner_factory = planner_factory or _build_planner
        self.force = force
        self.reeval = reeval
        self.only = only
        # Splitting a suite by seed lets two processes (or machines) share it without ever
        # training the same model directory at once.
        self.seeds = seeds
        self.envs = envs
        # Only copy finished cells from sibling suites, train and evaluate nothing (safe beside
        # a run that is training the same models; a copy that needs J's errors scored waits).
        self.reuse_only = reuse_only
        self.train_only = train_only
        self.progress = progress
        self.log_checkpoints = log_checkpoints
        self.echo = echo
        self.on_evaluated = on_evaluated
        # HD's two levels train at once, one process each (sharing this process's threads).
        self.parallel_components = parallel_components
        # Train a bf16 recipe on a CPU that emulates bf16 (see _check_precision) all the same.
        self.slow_bf16 = slow_bf16
        # A sweep trial's run: its cells' runs nest under it (no (label, env) group runs).
        self.mlflow_parent = mlflow_parent
        self._datasets: dict[tuple[str, DatasetSpec], DatasetInfo] = {}
        # Model folders this runner retrained under `force` (never removed twice in one run).
        self._retrained: set[str] = set()
        self._summary: RunSummary | None = None
        self._commit = git_commit()

    def family(self, name: str) -> EnvFamily:
        """The family instance that serves `name` (created from the registry on first use)."""
        if name not in self._families:
            self._families[name] = family_registry.create(name)
            self._created.add(name)
        return self._families[name]

    def cells(self) -> list[Cell]:
        """The suite's cells, filtered by `only` (baseline labels), `seeds` and `envs`."""
        cells = expand(self.loaded)
        if self.only:
            # Labels match whatever their case (`--only hd` is HD); a misspelt one gets the
            # closest label offered.
            labels = {c.label.casefold(): c.label for c in cells}
            unknown = [x for x in self.only if x.casefold() not in labels]
            if unknown:
                raise ConfigError(
                    f"--only {unknown}: no such baseline; allowed: {sorted(labels.values())}"
                    f"{suggest(unknown[0], labels.values())}"
                )
            wanted = {x.casefold() for x in self.only}
            cells = [c for c in cells if c.label.casefold() in wanted]
        if self.seeds is not None:
            allowed = sorted(set(self.loaded.suite.seeds))
            unknown_seeds = [x for x in self.seeds if x not in allowed]
            if unknown_seeds:
                raise ConfigError(
                    f"--seeds {unknown_seeds}: not among the suite's seeds; allowed: {allowed}"
                )
            cells = [c for c in cells if c.seed in self.seeds]
        if self.envs is not None:
            allowed_envs = list(self.loaded.suite.envs)
            unknown_envs = [x for x in self.envs if x not in allowed_envs]
            if unknown_envs:
                raise ConfigError(
                    f"--envs {unknown_envs}: not among the suite's envs; allowed: {allowed_envs}"
                )
            cells = [c for c in cells if c.env in self.envs]
        return cells

    def run(self, cells: Iterable[Cell] | None = None) -> RunSummary:
        """Run (or skip) every cell; failures are recorded and do not stop the suite. Cells
        another process is computing are put off to the end, then waited for. `cells` (default
        `self.cells()`) runs only those: an executor runs one cell per task this way
        (`hdbench.executors`)."""
        summary = RunSummary()
        self._summary = summary
        cells = self.cells() if cells is None else list(cells)
        self._retrained.clear()
        bar = tqdm(
            total=len(cells),
            desc=f"{self.loaded.name} cells",
            unit="cell",
            disable=not self.progress,
        )
        try:
            self._close_dead_runs()
            put_off: list[tuple[Cell, dict[str, Any] | None]] = []
            for cell in cells:
                bar.set_postfix_str(f"{cell.label} {cell.env} seed {cell.seed}")
                seen = self.store.record(cell.key)
                if self._run_one(cell, summary, seen, wait=False):
                    bar.update()
                else:
                    put_off.append((cell, seen))
            for cell, seen in put_off:
                bar.set_postfix_str(f"{cell.label} {cell.env} seed {cell.seed}")
                self._run_one(cell, summary, seen, wait=True)
                bar.update()
        finally:
            bar.close()
            self.store.consolidate()
            for name in self._created:
                self._families[name].close()
        return summary

    def _close_dead_runs(self) -> None:
        """Close this suite's MLflow runs left RUNNING by killed processes (see Tracker.reap)."""
        if not self.tracker.enabled:
            return
        finished = {
            str(rec.get("mlflow_run_id"))
            for rec in load_cell_records(self.store.root)
            if rec.get("status") == "finished" and rec.get("mlflow_run_id")
        }
        try:
            closed = self.tracker.reap(self.loaded.name, finished)
        except Exception as err:  # noqa: BLE001 - bookkeeping; the cells report MLflow errors
            self.echo(f"MLflow: could not close runs of killed processes: {err}")
            return
        if closed:
            counts = Counter(closed.values())
            said = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
            self.echo(f"MLflow: closed {len(closed)} runs left RUNNING by killed processes: {said}")

    def _name(self, cell: Cell) -> str:
        return f"cell {cell.label} {cell.env} seed {cell.seed}"

    def _settled(self, record: dict[str, Any] | None, seen: dict[str, Any] | None) -> str | None:
        """'skipped' (finished when first looked at), 'concurrent' (finished by another process
        since), or None: the cell is to be computed."""
        if record is None or record.get("status") != "finished":
            return None
        if record != seen:
            return "concurrent"
        return None if (self.force or self.reeval) else "skipped"

    def _run_one(
        self, cell: Cell, summary: RunSummary, seen: dict[str, Any] | None, wait: bool
    ) -> bool:
        """Compute, skip or copy one cell; False (nothing done) when another process holds the
        cell and `wait` is off."""
        settled = self._settled(self.store.record(cell.key), seen)
        if settled is not None:
            getattr(summary, settled).append(cell.key)
            return True
        lock = FileLock(str(self.store.lock_path(cell.key)))
        if not _try_lock(lock):
            if not wait:
                self.echo(
                    f"{self._name(cell)}: another process is computing it; coming back to it "
                    "after the other cells"
                )
                return False
            self.echo(f"{self._name(cell)}: waiting for the other process computing it")
            lock.acquire()
        try:
            record = self.store.record(cell.key)
            if record is not None and record.get("status") == "running":
                # Its holder died after this run began (the lock is ours now): close the MLflow
                # run it left RUNNING before this one opens another.
                self._close_dead_runs()
            settled = self._settled(record, seen)
            if settled == "concurrent":
                self.echo(f"{self._name(cell)}: finished by another process meanwhile; not redone")
            if settled is not None:
                getattr(summary, settled).append(cell.key)
                return True
            self._compute(cell, record, summary)
        finally:
            lock.release()
        return True

    def _compute(self, cell: Cell, previous: dict[str, Any] | None, summary: RunSummary) -> None:
        was_finished = previous is not None and previous.get("status") == "finished"
        if was_finished and self.force:
            self.echo(
                f"--force: re-running finished {self._name(cell)} ({cell.key}) from scratch; "
                "its old results are replaced"
            )
        if not self.force and not was_finished and self._reuse(cell):
            summary.reused.append(cell.key)
            return
        if self.reuse_only:
            summary.not_run.append(cell.key)
            return
        if self.train_only:
            if cell.kind == "planner":
                self.train_models(cell)
                summary.trained.append(cell.key)
            return
        reeval = self.reeval and was_finished
        if reeval:
            missing = self._missing_checkpoints(cell)
            if missing:
                self.echo(
                    f"--reeval: {self._name(cell)} cannot be evaluated again ({missing}); its "
                    "stored result is kept (run without --reeval to train it)"
                )
                summary.failed.append(cell.key)
                return
            self.echo(f"--reeval: evaluating finished {self._name(cell)} again from checkpoints")
        record = self.run_cell(cell, train=not reeval, previous=previous if reeval else None)
        # Keep the tidy CSVs current, so a long run killed later still leaves them whole.
        self.store.consolidate()
        if record["status"] == "pruned":
            summary.pruned.append(cell.key)
            self.echo(f"{self._name(cell)} pruned at {record['pruned_at']} updates")
        elif record["status"] != "finished":
            summary.failed.append(cell.key)
            self.echo(f"{self._name(cell)} failed: {record['error']}")
        else:
            (summary.reevaluated if reeval else summary.finished).append(cell.key)

    def train_models(self, cell: Cell) -> None:
        """Train (or resume) a planner cell's component models, under their locks; nothing
        is evaluated or recorded."""
        assert cell.config is not None
        info = self._dataset(cell)
        planner = self.planner_factory(cell.config, info.obs_dim, info.act_dim)
        keys = planner.component_keys(info.data_key)
        self.echo(f"--train-only: training {self._name(cell)} ({', '.join(sorted(keys))})")
        with self._model_locks(keys.values()):
            self._train(cell, info, planner, keys, NullRun(), {})

    def store_value_errors(self, cell: Cell) -> str:
        """For a finished planner cell whose J held-out errors are not in results yet (cells
        from before they were kept): score them from its trained models, which are only loaded
        (shared locks, nothing trained), and store them beside its record, which is untouched;
        -> one line saying what was done or why not."""
        name = self._name(cell)
        record = self.store.record(cell.key)
        if cell.kind == "reference" or not record or record.get("status") != "finished":
            return f"{name}: not a finished planner cell, skipped"
        if self.store.value_errors(cell.key) is not None:
            return f"{name}: already stored"
        reported = {
            comp: numbers["value_val_loss"]
            for comp, numbers in (record.get("train_report") or {}).items()
            if numbers.get("value_val_loss") is not None
        }
        if not reported:
            return f"{name}: no J held-out loss in its record, nothing to score"
        assert cell.config is not None
        info = self._dataset(cell)
        if info.data_hash != record.get("dataset_hash"):
            return (
                f"{name}: the data here ({info.dataset_id}, hash {info.data_hash}) is not what it "
                f"ran on (hash {record.get('dataset_hash')}), skipped"
            )
        planner = self.planner_factory(cell.config, info.obs_dim, info.act_dim)
        keys = planner.component_keys(info.data_key)
        if dict(keys) != record.get("train_keys"):
            return f"{name}: its models' keys changed since it ran, skipped"
        with self._model_locks(keys.values(), shared=True):
            if self._needs_training(planner, keys):
                return f"{name}: its models are not all trained in {self.model_root}, skipped"
            # Every component is trained: fit only loads them and scores J's held-out windows.
            planner.fit(
                self.family(cell.family).episodes(info),
                self.model_root,
                data_key=info.data_key,
                snapshot_steps=tuple(cell.eval_steps),
            )
            errors = planner.value_errors(self.model_root, info.data_key)
        for comp, loss in reported.items():
            scored = errors.get(comp)
            mean = float(np.mean(scored[1])) if scored is not None else math.nan
            if not math.isclose(mean, float(loss), rel_tol=1e-4):
                return (
                    f"{name}: component {comp!r} scores {mean:.6g} on its held-out windows now, "
                    f"its record {float(loss):.6g}: not the models it ran with, skipped"
                )
        self.store.save_value_errors(cell.key, errors)
        windows_ = ", ".join(f"{c} {len(e[0])}" for c, e in sorted(errors.items()))
        return f"{name}: stored J's errors on held-out windows ({windows_})"

    def _missing_checkpoints(self, cell: Cell) -> str:
        """Why a finished cell cannot be evaluated from its checkpoints ('' when it can)."""
        if cell.kind == "reference":
            return ""
        assert cell.config is not None
        try:
            info = self._dataset(cell)
            planner = self.planner_factory(cell.config, info.obs_dim, info.act_dim)
            keys = planner.component_keys(info.data_key).values()
            with self._model_locks(keys, shared=True):
                for step in cell.eval_steps:
                    planner.load(self.model_root, info.data_key, step)
        except Exception as err:  # noqa: BLE001 - reported, the stored result is kept
            return f"{type(err).__name__}: {err}"
        return ""

    def _data_conflict(self, cell: Cell, dataset_id: str, data_hash: str) -> str:
        """Why `cell` on `dataset_id` with content `data_hash` would not compare with this
        suite's finished cells ('' when it would): they used another content under that id."""
        others = other_contents(self.store, cell.key, dataset_id, data_hash)
        if not others:
            return ""
        return (
            f"{self._name(cell)} would use {dataset_id} with content hash {data_hash}, but this "
            f"suite's finished cells used other contents under that id ({_used(others)}) in "
            f"{self.store.root}: a dataset regenerated on another machine or library version "
            "can differ (e.g. a SAC policy's float rounding), and cells on two datasets would "
            "be compared as if on one"
        )

    def _check_same_data(self, cell: Cell, dataset_id: str, data_hash: str) -> None:
        """CellFailed before training when the suite's finished cells used another content of
        this dataset; --force (redo the suite on this data) only warns."""
        conflict = self._data_conflict(cell, dataset_id, data_hash)
        if not conflict:
            return
        if self.force:
            self.echo(f"--force: {conflict}; the report flags the mix until every cell is redone")
            return
        raise CellFailed(
            f"{conflict}. Either restore the dataset those cells used, or redo the suite on this "
            f"one: `hdbench run {self.loaded.name} --force` (retrains every cell)"
        )

    def _copy_conflict(self, cell: Cell, theirs: dict[str, Any]) -> str:
        """Why a sibling's record of `cell` must not be copied here ('' when it may): see
        `copy_conflict`, with the data this run located (or else this machine's copy)."""
        here = self._data_hash_here(cell, theirs.get("dataset_id"))
        return copy_conflict(self.store, cell.key, theirs, here)

    def _data_hash_here(self, cell: Cell, dataset_id: str | None) -> str | None:
        """The content hash of `dataset_id` as this run located it for `cell`, or else of this
        machine's generated copy; None when neither is at hand."""
        mine = self._datasets.get((cell.family, cell.dataset))
        if mine is not None and mine.dataset_id == dataset_id:
            return mine.data_hash
        # Not located by this run yet: this machine's generated copy, if it has one (locating
        # could mean generating it, for hours).
        return generated_digest(str(dataset_id)) if dataset_id else None

    def _reuse(self, cell: Cell) -> bool:
        """Copy a finished cell with the same key from a sibling suite's results (e.g. Table 3
        shares Table 1's cells): same config, env, seed and evaluation, so the same result. Not
        one that used another content of its dataset than this suite's cells or this run's."""
        keeps = self.loaded.suite.keeps_value_errors()
        for src in self.store.siblings_with(cell.key):
            conflict = self._copy_conflict(cell, src.record(cell.key) or {})
            if conflict:
                self.echo(f"{self._name(cell)}: not copied from {src.root.name}: {conflict}")
                continue
            if self.store.copy_cell(
                src, cell.key, suite=cell.suite, label=cell.label, value_errors=keeps
            ):
                self.echo(f"{cell.label} {cell.env} seed {cell.seed}: copied from {src.root.name}")
                if keeps and self.store.value_errors(cell.key) is None:
                    self._score_copied_value_errors(cell)
                self._log_copied(cell, src.root.name)
                return True
        return False

    def _log_copied(self, cell: Cell, source: str) -> None:
        """A copied cell's own MLflow run, tagged with the suite it came from, so the suite's
        experiment lists every column it reports: its params and the copied scores per
        evaluation checkpoint (no artifacts; the source's run holds them)."""
        if not self.tracker.enabled:
            return
        try:
            run = self.tracker.start_cell(
                cell, {"hdbench.copied_from": source, "hdbench.git_commit": self._commit}
            )
            run.log_params(_params(cell))
            episodes = self.store.episodes(cell.key)
            for updates, frame in [] if episodes is None else episodes.groupby("updates"):
                mean, se = mean_se(frame["score"])
                run.log_metric("score_mean", mean, int(updates))
                run.log_metric("score_se", se, int(updates))
            run.end("FINISHED")
        except Exception as err:  # noqa: BLE001 - bookkeeping: the copy itself has landed
            self.echo(f"MLflow: no run for copied {self._name(cell)}: {err}")

    def _score_copied_value_errors(self, cell: Cell) -> None:
        """A copied cell from a suite that keeps no J errors: score them from its models, when
        its dataset is on this machine (locating it could mean generating it, for hours)."""
        dataset_id = (self.store.record(cell.key) or {}).get("dataset_id")
        if self._data_hash_here(cell, dataset_id) is None:
            self.echo(
                f"{self._name(cell)}: J's held-out errors not scored (its dataset {dataset_id} "
                f"is not on this machine): `hdbench results value-errors {self.loaded.name}` "
                "scores them where it and the models are"
            )
            return
        self.echo(self.store_value_errors(cell))

    @contextmanager
    def _model_locks(self, keys: Iterable[str], *, shared: bool = False) -> Iterator[None]:
        """Hold the locks of these component model folders (sorted: no deadlock): exclusive to
        train, resume or remove them; `shared` to read their snapshots beside other readers."""
        folder = self.model_root / ".locks"
        folder.mkdir(parents=True, exist_ok=True)
        with ExitStack() as stack:
            for key in sorted(set(keys)):
                # One instance per hold: a waiting hold must not reuse another's (filelock).
                lock = ReadWriteLock(
                    str(folder / f"{key.replace('/', '_')}.rwlock"), is_singleton=False
                )
                stack.callback(lock.close)
                acquire = lock.acquire_read if shared else lock.acquire_write
                try:
                    acquire(timeout=0)
                except Timeout:
                    doing = "training" if shared else "training or reading"
                    self.echo(f"model {key}: another process is {doing} it; waiting for it")
                    acquire()
                stack.callback(lock.release)
            yield

    def _restart_models(self, keys: Mapping[str, str]) -> None:
        """--force: remove the cell's component folders (their locks held), once per run."""
        for name, key in sorted(keys.items()):
            folder = self.model_root / key
            if key in self._retrained:
                continue
            self._retrained.add(key)
            if folder.exists():
                shutil.rmtree(folder)
                self.echo(f"--force: removed {folder} ({name}); it trains again from update 0")
                if self._summary is not None:
                    self._summary.removed_models.append(str(folder))

    # ------------------------------------------------------------------------------------
    def _dataset(self, cell: Cell) -> DatasetInfo:
        spec_key = (cell.family, cell.dataset)
        if spec_key not in self._datasets:
            family = self.family(cell.family)
            self._datasets[spec_key] = family.dataset(cell.dataset, progress=self.progress)
        return self._datasets[spec_key]

    def run_cell(
        self, cell: Cell, *, train: bool = True, previous: dict[str, Any] | None = None
    ) -> dict[str, Any]:
        """Train (or resume) and evaluate one cell; returns its stored record. `train=False`
        evaluates from existing checkpoints, keeping `previous`'s training fields. The caller
        holds the cell's lock (`run` does; a lone caller such as the sweep needs none)."""
        record: dict[str, Any] = {
            **cell.identity(),
            **cell.settings(),
            "git_commit": self._commit,
            # Read here, not at start-up: a Ray worker's machine and threads are its own.
            "machine": machine_info(),
            "status": "running",
            "error": "",
            "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
        }
        if not train:
            kept = ("train_keys", "train_seconds", "train_report")
            record.update({k: previous[k] for k in kept if previous and k in previous})
            # The training's seconds were measured where it ran, perhaps not here.
            trained_on = (previous or {}).get("train_machine") or (previous or {}).get("machine")
            if trained_on:
                record["train_machine"] = trained_on
            record["reevaluated"] = time.strftime("%Y-%m-%dT%H:%M:%S")
        self.store.remove_episodes(cell.key)
        self.store.write_record(record)
        run: CellRun | None = None
        try:
            tags = {
                "hdbench.git_commit": self._commit,
                "hdbench.machine": describe(record["machine"]),
            }
            if not train:
                tags["hdbench.reeval"] = "true"
            run = self.tracker.start_cell(cell, tags, parent=self.mlflow_parent)
            record["mlflow_run_id"] = run.run_id
            info = self._dataset(cell)
            record.update(dataset_id=info.dataset_id, dataset_hash=info.data_hash)
            self._check_same_data(cell, info.dataset_id, info.data_hash)
            if info.summary:
                record["dataset_summary"] = _plain(info.summary)
            run.set_tags(
                {"hdbench.dataset_id": info.dataset_id, "hdbench.dataset_hash": info.data_hash}
            )
            run.log_dataset(info.dataset_id, info.data_hash, info.dataset_id)
            run.log_params(_params(cell))
            frames = self._train_and_evaluate(cell, info, run, record, train)
            path = self.store.write_episodes(cell.key, pd.concat(frames, ignore_index=True))
            run.log_artifact(path, "results")
            record.update(status="finished", finished=time.strftime("%Y-%m-%dT%H:%M:%S"))
            # The record first: killed between the two, the result stands and the next run
            # closes this MLflow run as FINISHED (the record names it).
            self.store.write_record(record)
            self._finish_run(cell, run, record)
        except KeyboardInterrupt:
            # Left `running` on disk: the next run redoes the cell (training resumes).
            if run is not None:
                run.end("KILLED")
            raise
        except CellPruned as stop:
            # No episodes stored (removed above): a pruned cell never reads as finished, and the
            # next run without a pruner computes it whole.
            record.update(
                status="pruned",
                pruned_at=stop.updates,
                finished=time.strftime("%Y-%m-%dT%H:%M:%S"),
            )
            self.store.write_record(record)
            if run is not None:
                run.set_tags({"hdbench.pruned_at": stop.updates})
                run.end("KILLED")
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
        self, cell: Cell, info: DatasetInfo, run: CellRun, record: dict[str, Any], train: bool
    ) -> list[pd.DataFrame]:
        family = self.family(cell.family)
        if cell.kind == "reference":
            policy = family.reference_policy(cell.planner, cell.env, cell.eval_seed)
            frame = self._evaluate(cell, info, policy, 0, run)
            if self.on_evaluated is not None and self.on_evaluated(cell, 0, frame) and train:
                raise CellPruned(0)
            return [frame]

        assert cell.config is not None
        planner = self.planner_factory(cell.config, info.obs_dim, info.act_dim)
        keys = planner.component_keys(info.data_key)
        record["train_keys"] = keys
        # Written now, so `hdbench results status` can show a running cell's models' progress.
        self.store.write_record(record)
        run.set_tags({f"hdbench.train_key.{name}": key for name, key in keys.items()})
        if self.on_evaluated is not None:
            # Training and evaluation alternate: exclusive throughout.
            with self._model_locks(keys.values()):
                frames = self._train_in_stages(cell, info, planner, keys, run, record, train)
                self._log_checkpoints(cell, info, planner, run)
            return frames
        if train:
            # Models another cell finished are only loaded: under one shared hold from the
            # check through evaluation, beside the cells evaluating them (released in between,
            # a --force run elsewhere could retrain them under this cell's loaded weights).
            # Anything to train (or --force) holds them exclusively, then shared to evaluate.
            with self._model_locks(keys.values(), shared=True):
                only_loads = not self.force and not self._needs_training(planner, keys)
                if only_loads:
                    self._train(cell, info, planner, keys, run, record)
                    return self._evaluate_steps(cell, info, planner, run, record)
            with self._model_locks(keys.values()):
                self._train(cell, info, planner, keys, run, record)
        # Shared through evaluation: other cells may read these folders meanwhile, but no
        # process trains, resumes or removes them while this cell reads its snapshots.
        with self._model_locks(keys.values(), shared=True):
            return self._evaluate_steps(cell, info, planner, run, record)

    def _evaluate_steps(
        self, cell: Cell, info: DatasetInfo, planner: Any, run: CellRun, record: dict[str, Any]
    ) -> list[pd.DataFrame]:
        """Evaluate the trained planner at each of the cell's evaluation steps (the caller
        holds its model locks shared); records the evaluation seconds."""
        frames = []
        t0 = time.perf_counter()
        for step in cell.eval_steps:
            self._load_for_evaluation(planner, info, step)
            frames.append(self._evaluate(cell, info, planner, step, run))
        before = sum(f.attrs["eval_seconds_before"] for f in frames)
        record["eval_seconds"] = round(time.perf_counter() - t0 + before, 3)
        self._log_checkpoints(cell, info, planner, run)
        return frames

    def _log_checkpoints(self, cell: Cell, info: DatasetInfo, planner: Any, run: CellRun) -> None:
        """With `log_checkpoints`, the cell's snapshot files as MLflow artifacts."""
        assert cell.config is not None
        if not self.log_checkpoints:
            return
        files = planner.checkpoint_files(self.model_root, info.data_key, cell.config.train_steps)
        for name, paths in files.items():
            for path in paths:
                run.log_artifact(path, f"checkpoints/{name}")

    def _needs_training(self, planner: Any, keys: Mapping[str, str]) -> bool:
        """Whether fitting `planner` would train any of its components (True for a planner
        whose components cannot say)."""
        components = getattr(planner, "components", None)
        if not isinstance(components, Mapping) or set(components) != set(keys):
            return True
        return any(
            not hasattr(c, "needs_training") or c.needs_training(self.model_root / keys[name])
            for name, c in components.items()
        )

    def _load_for_evaluation(self, planner: Any, info: DatasetInfo, step: int) -> None:
        planner.load(self.model_root, info.data_key, step)
        # Paired evaluation: the same noise at every evaluation, shared by planners that share
        # a component (see DiffusionPlanner.reseed).
        if hasattr(planner, "reseed"):
            planner.reseed()

    def _train_in_stages(
        self,
        cell: Cell,
        info: DatasetInfo,
        planner: Any,
        keys: Mapping[str, str],
        run: CellRun,
        record: dict[str, Any],
        train: bool,
    ) -> list[pd.DataFrame]:
        """Train to each evaluation step in turn and evaluate it there, asking `on_evaluated`
        after each; raises CellPruned when it says stop. The caller holds the model locks."""
        assert cell.config is not None and self.on_evaluated is not None
        frames: list[pd.DataFrame] = []
        train_seconds = eval_seconds = 0.0
        first_report: dict[str, Any] = {}
        for step in cell.eval_steps:
            if train:
                # A planner whose budget is this stage's step: it trains on (resuming) to
                # there. Evaluation uses `planner`, the cell's own config, as without stages.
                stage = planner
                if step != cell.config.train_steps:
                    config = cell.config.model_copy(update={"train_steps": step})
                    stage = self.planner_factory(config, info.obs_dim, info.act_dim)
                    if stage.component_keys(info.data_key) != dict(keys):
                        raise CellFailed(
                            f"planner {cell.planner!r}: its component keys depend on the budget, "
                            "so it cannot be trained in stages (needed by on_evaluated)"
                        )
                self._train(cell, info, stage, keys, run, record)
                train_seconds += record["train_seconds"]
                first_report = first_report or record["train_report"]
            t0 = time.perf_counter()
            self._load_for_evaluation(planner, info, step)
            frames.append(self._evaluate(cell, info, planner, step, run))
            eval_seconds += time.perf_counter() - t0 + frames[-1].attrs["eval_seconds_before"]
            if train:
                # The record describes the whole training: its time over every stage, and
                # where the first stage resumed from.
                record["train_seconds"] = round(train_seconds, 3)
                for comp, numbers in record["train_report"].items():
                    if "resumed_from" in numbers and comp in first_report:
                        numbers["resumed_from"] = first_report[comp]["resumed_from"]
            record["eval_seconds"] = round(eval_seconds, 3)
            # The cell's MLflow run shows this checkpoint's scores while the next stage trains.
            run.flush()
            # A finished cell evaluated again (--reeval) reports its checkpoints but is never
            # stopped: its stored result must not turn into a pruned, unfinished one.
            if self.on_evaluated(cell, step, frames[-1]) and train:
                raise CellPruned(step)
        return frames

    def _train(
        self,
        cell: Cell,
        info: DatasetInfo,
        planner: Any,
        keys: Mapping[str, str],
        run: CellRun,
        record: dict[str, Any],
    ) -> None:
        assert cell.config is not None
        self._check_precision(cell, planner)
        if self.force:
            self._restart_models(keys)
        self._check_snapshots(cell, planner, keys)
        episodes = self.family(cell.family).episodes(info)
        t0 = time.perf_counter()
        # Snapshots at every evaluation step, so the budget curve reloads exactly those weights.
        # Only asked when wanted: a custom planner's fit need not know the flag.
        extra = {"parallel": True} if self.parallel_components else {}
        report = planner.fit(
            episodes,
            self.model_root,
            log=run.log_metric,
            data_key=info.data_key,
            snapshot_steps=tuple(cell.eval_steps),
            **extra,
        )
        record["train_seconds"] = round(time.perf_counter() - t0, 3)
        record["train_report"] = {k: _plain(v) for k, v in report.components.items()}
        if self.loaded.suite.keeps_value_errors() and hasattr(planner, "value_errors"):
            errors = planner.value_errors(self.model_root, info.data_key)
            self.store.save_value_errors(cell.key, errors)
        for comp, numbers in record["train_report"].items():
            loss = numbers.get("final_loss")
            if loss is not None and not math.isfinite(float(loss)):
                raise CellFailed(f"component {comp!r} ended training with loss {loss}")

    def _check_snapshots(self, cell: Cell, planner: Any, keys: Mapping[str, str]) -> None:
        """ConfigError before any component trains when a shared model folder, trained past
        this cell's budget or evaluation steps by another run, lacks a snapshot it needs."""
        components = getattr(planner, "components", None)
        if not isinstance(components, Mapping):
            return
        for name, component in components.items():
            check = getattr(component, "snapshot_problem", None)
            if check is None or name not in keys:
                continue
            problem = check(self.model_root / keys[name], cell.eval_steps)
            if problem:
                raise ConfigError(problem)

    def _check_precision(self, cell: Cell, planner: Any) -> None:
        """CellFailed, before any training, for a bf16 recipe on a CPU without native bf16:
        torch emulates it there, ~10x slower than fp32 (hdbench.models.precision), so a
        cpu-tier Diffuser meant for hours would train for days. `slow_bf16` trains it anyway."""
        assert cell.config is not None
        device = str(getattr(planner, "device", "cpu"))
        if not cell.config.bf16 or self.slow_bf16 or native_bf16(device) is not False:
            return
        raise CellFailed(
            f"{cell.label} trains with bf16: true (suites/tiers.yaml, tier {cell.tier!r}, or "
            f"the baseline's overrides in {self.loaded.path}), and this CPU has no native bf16 "
            f"({'/'.join(sorted(NATIVE_BF16_FLAGS))} absent from /proc/cpuinfo): torch emulates "
            "it, ~10x slower than fp32 (bench/unet.py measures both). Either add `bf16: false` "
            "to the baseline's overrides (fp32 cells, with keys of their own) or pass "
            "--slow-bf16 to train the recipe as it is"
        )

    def _evaluate(
        self, cell: Cell, info: DatasetInfo, policy: Policy, updates: int, run: CellRun
    ) -> pd.DataFrame:
        family = self.family(cell.family)
        recorder = RecordingPolicy(policy, cell.save_plans)
        checkpoint = self._eval_checkpoint(cell, info, policy, updates, family)
        extra = {} if checkpoint is None else {"checkpoint": checkpoint}
        try:
            rows = family.evaluate(
                recorder, cell.env, info, cell.episodes, cell.eval_seed, cell.evaluation, **extra
            )
        except Exception:
            # Progress that failed to resume (saved by other code) must not fail every rerun.
            if checkpoint is not None and checkpoint.resumed_at is not None:
                checkpoint.clear()
            raise
        if checkpoint is not None:
            checkpoint.clear()
            if checkpoint.resumed_at is not None:
                run.set_tags({f"hdbench.eval_resumed_at.{updates}": str(checkpoint.resumed_at)})
                self.echo(
                    f"{cell.label} / {cell.env} / seed {cell.seed}: the evaluation at {updates} "
                    f"updates resumed at env step {checkpoint.resumed_at}"
                )
        if len(rows) != cell.episodes:
            raise CellFailed(f"evaluation returned {len(rows)} episodes, expected {cell.episodes}")
        df = pd.DataFrame(rows)
        # The callers time this run only; runs killed after saving the progress it resumed
        # spent these seconds on the same evaluation.
        df.attrs["eval_seconds_before"] = 0.0 if checkpoint is None else checkpoint.seconds_before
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
        # Said as it lands, so a long run shows its scores without waiting for the report.
        when = f" at {updates:,} updates" if cell.kind == "planner" else ""
        self.echo(
            f"{cell.label} / {cell.env} / seed {cell.seed}{when}: score {mean:.1f} ± {se:.1f} "
            f"({len(df)} episodes)"
        )
        run.log_metric("score_mean", mean, updates)
        run.log_metric("score_se", se, updates)
        run.log_metric("return_mean", mean_se(df["return"])[0], updates)
        for col in family.extra_columns:
            if col.rate:
                run.log_metric(f"{col.name}_rate", mean_se(df[col.name].astype(float))[0], updates)
        if recorder.saved is not None:
            path = self.store.save_plans(cell.key, updates, *recorder.saved)
            run.log_artifact(path, "plans")
            if updates == cell.eval_steps[-1] and run.run_id:
                self._log_plan_figure(cell, recorder.saved, updates, run)
        return df

    def _eval_checkpoint(
        self, cell: Cell, info: DatasetInfo, policy: Any, updates: int, family: EnvFamily
    ) -> EvalCheckpoint | None:
        """Where an evaluation saves its progress (`<model_root>/../evals/`), for a family
        whose `evaluate` takes `checkpoint` (closed-loop rollouts); None otherwise. Saved
        progress resumes only for the same cell, checkpoint, episodes, data and model keys;
        --force (new weights under the same keys) starts it over."""
        if "checkpoint" not in inspect.signature(family.evaluate).parameters:
            return None
        keys = policy.component_keys(info.data_key) if hasattr(policy, "component_keys") else {}
        checkpoint = EvalCheckpoint(
            path=eval_progress_path(self.model_root, cell.key, updates),
            ident={
                "cell": cell.key,
                "updates": updates,
                "episodes": cell.episodes,
                "eval_seed": cell.eval_seed,
                "data": info.data_key,
                "models": dict(keys),
            },
            every_s=EVAL_CHECKPOINT_SECONDS,
        )
        if self.force:
            checkpoint.clear()
        return checkpoint

    def _log_plan_figure(self, cell: Cell, saved: tuple, updates: int, run: CellRun) -> None:
        """The cell's saved plans at its full budget, drawn over the env, in its MLflow run."""
        import tempfile

        from hdbench.report.plots import plans_panel

        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"plans_{updates}.png"
            title = f"{cell.label} / {cell.env} / seed {cell.seed} ({updates:,} updates)"
            plans_panel(self.family(cell.family), cell.env, *saved, title, path)
            run.log_artifact(path, "plans")

    def _finish_run(self, cell: Cell, run: CellRun, record: dict[str, Any]) -> None:
        """Close the cell's run with its one-off numbers as tags (not single-point metrics),
        and give its (label, env) parent the config and the score pooled over finished seeds."""
        tags = {
            f"hdbench.train.{comp}.{name}": value
            for comp, numbers in (record.get("train_report") or {}).items()
            for name, value in numbers.items()
        }
        for key in ("train_seconds", "eval_seconds"):
            if key in record:
                tags[f"hdbench.{key}"] = record[key]
        if tags:
            run.set_tags(tags)
        run.end("FINISHED")
        if not self.tracker.enabled or self.mlflow_parent is not None:
            return
        finals = []
        for other in expand(self.loaded):
            same = (other.label, other.env) == (cell.label, cell.env)
            if same and self.store.status(other.key) == "finished":
                eps = self.store.episodes(other.key)
                if eps is not None:
                    finals.append(eps[eps["updates"] == eps["updates"].max()]["score"])
        if not finals:
            return
        pooled = pd.concat(finals)
        mean, se = mean_se(pooled)
        params = {k: v for k, v in _params(cell).items() if k not in ("seed",)}
        metrics = {"score_mean": mean, "score_se": se, "n_seeds": float(len(finals))}
        self.tracker.update_group(cell, params, metrics, step=cell.eval_steps[-1])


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
