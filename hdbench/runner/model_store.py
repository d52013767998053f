"""The shared model store `model_root/<component key>/`: its locks, --force restarts, the
checks made before training, and where a killed cell's training and evaluation stand.

One store serves every suite: a model is keyed by what determines its weights, not by suite, so
envs that share a dataset share its models and SD reuses HD's high level. A component folder is
locked (`model_root/.locks/<key>.rwlock`, taken in sorted order) exclusively while a cell trains,
resumes or removes it, and shared while cells only read its snapshots.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable, Iterable, Iterator, Mapping, MutableSet
from contextlib import AbstractContextManager, ExitStack, contextmanager
from pathlib import Path
from typing import Any, Protocol

from filelock import ReadWriteLock, Timeout

from hdbench.errors import ConfigError
from hdbench.families.base import progress_summary_path
from hdbench.models.trainer import snapshot_steps
from hdbench.paths import project_root
from hdbench.planners.interfaces import TrainablePlanner


class ModelLocks(Protocol):
    """`locks(keys, shared=False)`: hold these component folders' locks for a `with` block."""

    def __call__(
        self, keys: Iterable[str], *, shared: bool = False
    ) -> AbstractContextManager[None]: ...


def default_model_root(root: Path | None = None) -> Path:
    # One store for every suite: a model is keyed by what determines its weights, not by suite.
    return (root or project_root()) / "runs" / "models"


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


class ModelStore:
    """The component folders under `root`, their locks, and what --force removed this run.

    `retrained` holds the keys removed under --force in this run (each folder is removed once
    per run, however many cells share it); a Ray run swaps in a set shared by its tasks.
    `removed` lists the folders this process removed, for the run's summary.
    """

    def __init__(self, root: Path, echo: Callable[[str], None]) -> None:
        self.root = Path(root)
        self.echo = echo
        self.retrained: MutableSet[str] = set()
        self.removed: list[str] = []

    def start_run(self) -> None:
        """Forget the previous run's restarts (a shared `retrained` keeps its own)."""
        self.retrained.clear()
        self.removed = []

    @contextmanager
    def locks(self, keys: Iterable[str], *, shared: bool = False) -> Iterator[None]:
        """Hold the locks of these component model folders (sorted: no deadlock): exclusive to
        train, resume or remove them; `shared` to read their snapshots beside other readers."""
        folder = self.root / ".locks"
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

    def restart(self, keys: Mapping[str, str]) -> None:
        """--force: remove these component folders (their locks held), once per run."""
        for name, key in sorted(keys.items()):
            folder = self.root / key
            if key in self.retrained:
                continue
            self.retrained.add(key)
            if folder.exists():
                shutil.rmtree(folder)
                self.echo(f"--force: removed {folder} ({name}); it trains again from update 0")
                self.removed.append(str(folder))

    def needs_training(self, planner: TrainablePlanner, data_key: str) -> bool:
        """Whether fitting `planner` here would train any of its components."""
        return planner.needs_training(self.root, data_key)

    def check_snapshots(
        self, planner: TrainablePlanner, data_key: str, steps: Iterable[int]
    ) -> None:
        """ConfigError before any component trains when a shared model folder, trained past
        this cell's budget or evaluation steps by another run, lacks a snapshot it needs."""
        problem = planner.snapshot_problem(self.root, data_key, steps)
        if problem:
            raise ConfigError(problem)

    def missing_checkpoints(
        self, planner: TrainablePlanner, data_key: str, steps: Iterable[int], locks: ModelLocks
    ) -> str:
        """Why `planner` cannot be loaded at every one of `steps` ('' when it can)."""
        try:
            with locks(planner.component_keys(data_key).values(), shared=True):
                for step in steps:
                    planner.load(self.root, data_key, step)
        except Exception as err:  # noqa: BLE001 - reported, the stored result is kept
            return f"{type(err).__name__}: {err}"
        return ""
