"""One cell, start to end: its record, MLflow run and dataset checks, the training of its
models (in stages when a pruner watches), the evaluation of each checkpoint, and the outcome
(finished, pruned, failed or killed) written to results/ and MLflow.

Early stopping. `on_evaluated(cell, updates, episodes) -> bool` (the sweep's pruner) is asked
as soon as each evaluation checkpoint is evaluated; True stops the cell there, recorded
`pruned` with `pruned_at` and no episodes, so every later run computes it again (training
resumes). With a callback a planner cell trains in stages, to each evaluation step in turn;
component keys leave out the budget and training resumes exactly, so the stages are the same
run as one fit to the full budget. A finished cell evaluated again (reeval) is never stopped.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from hdbench.families.base import DatasetInfo
from hdbench.machine import describe, machine_info
from hdbench.planners.interfaces import Policy
from hdbench.results import ResultStore
from hdbench.runner.device import device_name
from hdbench.runner.evaluation import Evaluator
from hdbench.runner.mlflow_log import cell_params, finish_cell_run, plain
from hdbench.runner.model_store import ModelLocks, ModelStore
from hdbench.runner.options import RunOptions
from hdbench.runner.outcomes import CellPruned
from hdbench.runner.precision import Precision
from hdbench.runner.provenance import DataSource, check_same_data
from hdbench.runner.training import CellContext, CellTrainer
from hdbench.suites import Cell, LoadedSuite
from hdbench.tracking import CellRun, Tracker

# (cell, updates, that checkpoint's episode rows) -> True to stop the cell there (pruned).
EvaluatedCallback = Callable[[Cell, int, pd.DataFrame], bool]


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S")


@dataclass(frozen=True)
class CellJob:
    """Computes cells of `loaded` (see the module docstring); `locks` holds model folders'
    locks (the runner's, so a test can watch them)."""

    loaded: LoadedSuite
    store: ResultStore
    models: ModelStore
    locks: ModelLocks
    data: DataSource
    trainer: CellTrainer
    evaluator: Evaluator
    tracker: Tracker
    options: RunOptions
    commit: str
    device: str  # the resolved --device the planners are built on
    echo: Callable[[str], None]
    # Cell key -> its precision and why, where the runner's policy chose it (else the recipe).
    precisions: Mapping[str, Precision] = field(default_factory=dict)
    on_evaluated: EvaluatedCallback | None = None
    # A sweep trial's run: the cell's run nests under it (no (label, env) group run).
    mlflow_parent: str | None = None

    def run(
        self, cell: Cell, *, train: bool = True, previous: dict[str, Any] | None = None
    ) -> dict[str, Any]:
        """Train (or resume) and evaluate `cell`; returns its stored record. `train=False`
        evaluates from existing checkpoints, keeping `previous`'s training fields. The caller
        holds the cell's lock (the runner does; a lone caller such as the sweep needs none)."""
        record: dict[str, Any] = {
            **cell.identity(),
            **cell.settings(),
            "git_commit": self.commit,
            # Read here, not at start-up: a Ray worker's machine and threads are its own.
            "machine": machine_info(),
            "device": self.device,
            "device_name": device_name(self.device),
            **self._precision(cell),
            "status": "running",
            "error": "",
            "started": _now(),
        }
        if not train:
            kept = ("train_keys", "train_seconds", "train_report")
            record.update({k: previous[k] for k in kept if previous and k in previous})
            # The training's seconds were measured where it ran, perhaps not here.
            trained_on = (previous or {}).get("train_machine") or (previous or {}).get("machine")
            if trained_on:
                record["train_machine"] = trained_on
            record["reevaluated"] = _now()
        self.store.remove_episodes(cell.key)
        self.store.write_record(record)
        run: CellRun | None = None
        try:
            tags = {
                "hdbench.git_commit": self.commit,
                "hdbench.machine": describe(record["machine"]),
                "hdbench.device": record["device"],
                "hdbench.device_name": record["device_name"],
            }
            if "precision" in record:
                tags["hdbench.precision"] = record["precision"]
                tags["hdbench.precision_reason"] = record["precision_reason"]
            if not train:
                tags["hdbench.reeval"] = "true"
            run = self.tracker.start_cell(cell, tags, parent=self.mlflow_parent)
            record["mlflow_run_id"] = run.run_id
            self._compute(cell, run, record, train)
            # The record first: killed between the two, the result stands and the next run
            # closes this MLflow run as FINISHED (the record names it).
            self.store.write_record(record)
            finish_cell_run(
                run,
                record,
                cell=cell,
                tracker=self.tracker,
                store=self.store,
                loaded=self.loaded,
                grouped=self.mlflow_parent is None,
            )
        except KeyboardInterrupt:
            # Left `running` on disk: the next run redoes the cell (training resumes).
            if run is not None:
                run.end("KILLED")
            raise
        except CellPruned as stop:
            # No episodes stored (removed above): a pruned cell never reads as finished, and the
            # next run without a pruner computes it whole.
            record.update(status="pruned", pruned_at=stop.updates, finished=_now())
            self.store.write_record(record)
            if run is not None:
                run.set_tags({"hdbench.pruned_at": stop.updates})
                run.end("KILLED")
        except Exception as err:  # noqa: BLE001 - a failing cell must not stop the suite
            record.update(
                status="failed",
                error=f"{type(err).__name__}: {err}",
                traceback=traceback.format_exc(limit=8),
                finished=_now(),
            )
            self.store.write_record(record)
            if run is not None:
                run.set_tags({"hdbench.error": record["error"][:5000]})
                run.end("FAILED")
        return record

    def _precision(self, cell: Cell) -> dict[str, str]:
        """A planner cell's `precision` (what it trains at) and `precision_reason`."""
        if cell.config is None:
            return {}
        chosen = self.precisions.get(cell.key) or Precision(cell.config.bf16)
        return {"precision": chosen.name, "precision_reason": chosen.reason}

    def _compute(self, cell: Cell, run: CellRun, record: dict[str, Any], train: bool) -> None:
        """The dataset, its checks and params, then training and evaluation; leaves the record
        finished (its episodes stored)."""
        info = self.data.dataset(cell)
        record.update(dataset_id=info.dataset_id, dataset_hash=info.data_hash)
        check_same_data(
            self.store,
            cell,
            info,
            force=self.options.force,
            suite_name=self.loaded.name,
            echo=self.echo,
        )
        if info.summary:
            record["dataset_summary"] = plain(info.summary)
        run.set_tags(
            {"hdbench.dataset_id": info.dataset_id, "hdbench.dataset_hash": info.data_hash}
        )
        run.log_dataset(info.dataset_id, info.data_hash, info.dataset_id)
        run.log_params(cell_params(cell))
        if cell.kind == "reference":
            frames = [self._evaluate_reference(cell, info, run, train)]
        else:
            assert cell.config is not None
            planner = self.trainer.planner(cell.config, info)
            keys = planner.component_keys(info.data_key)
            ctx = CellContext(cell, info, planner, keys, run, record)
            frames = self._train_and_evaluate(ctx, train)
        path = self.store.write_episodes(cell.key, pd.concat(frames, ignore_index=True))
        run.log_artifact(path, "results")
        record.update(status="finished", finished=_now())

    def _evaluate_reference(
        self, cell: Cell, info: DatasetInfo, run: CellRun, train: bool
    ) -> pd.DataFrame:
        family = self.data.family(cell.family)
        policy = family.reference_policy(cell.planner, cell.env, cell.eval_seed)
        frame = self.evaluator.evaluate(family, cell, info, policy, 0, run, {})
        if self.on_evaluated is not None and self.on_evaluated(cell, 0, frame) and train:
            raise CellPruned(0)
        return frame

    def train_only(self, ctx: CellContext) -> None:
        """Train (or resume) the cell's models under their exclusive locks; nothing else."""
        with self.locks(ctx.keys.values()):
            self.trainer.train(ctx)

    def _train_and_evaluate(self, ctx: CellContext, train: bool) -> list[pd.DataFrame]:
        ctx.record["train_keys"] = ctx.keys
        # Written now, so `hdbench results status` can show a running cell's models' progress.
        self.store.write_record(ctx.record)
        ctx.run.set_tags({f"hdbench.train_key.{name}": key for name, key in ctx.keys.items()})
        keys = ctx.keys.values()
        if self.on_evaluated is not None:
            # Training and evaluation alternate: exclusive throughout.
            with self.locks(keys):
                frames = self._train_in_stages(ctx, train)
                self._log_checkpoints(ctx)
            return frames
        if train:
            # Models another cell finished are only loaded: under one shared hold from the
            # check through evaluation, beside the cells evaluating them (released in between,
            # a --force run elsewhere could retrain them under this cell's loaded weights).
            # Anything to train (or --force) holds them exclusively, then shared to evaluate.
            with self.locks(keys, shared=True):
                only_loads = not self.options.force and not self.models.needs_training(
                    ctx.planner, ctx.info.data_key
                )
                if only_loads:
                    self.trainer.train(ctx)
                    return self._evaluate_steps(ctx)
            with self.locks(keys):
                self.trainer.train(ctx)
        # Shared through evaluation: other cells may read these folders meanwhile, but no
        # process trains, resumes or removes them while this cell reads its snapshots.
        with self.locks(keys, shared=True):
            return self._evaluate_steps(ctx)

    def _evaluate_at(self, ctx: CellContext, step: int) -> pd.DataFrame:
        """Load the planner's weights at `step` and evaluate them."""
        planner = ctx.planner
        planner.load(self.models.root, ctx.info.data_key, step)
        # Paired evaluation: the same noise at every evaluation, shared by planners that share
        # a component (see DiffusionPlanner.reseed).
        planner.reseed()
        policy: Policy = planner
        family = self.data.family(ctx.cell.family)
        return self.evaluator.evaluate(family, ctx.cell, ctx.info, policy, step, ctx.run, ctx.keys)

    def _evaluate_steps(self, ctx: CellContext) -> list[pd.DataFrame]:
        """Evaluate the trained planner at each of the cell's evaluation steps (the caller
        holds its model locks shared); records the evaluation seconds."""
        t0 = time.perf_counter()
        frames = [self._evaluate_at(ctx, step) for step in ctx.cell.eval_steps]
        before = sum(f.attrs["eval_seconds_before"] for f in frames)
        ctx.record["eval_seconds"] = round(time.perf_counter() - t0 + before, 3)
        self._log_checkpoints(ctx)
        return frames

    def _log_checkpoints(self, ctx: CellContext) -> None:
        """With `log_checkpoints`, the cell's snapshot files as MLflow artifacts."""
        if not self.options.log_checkpoints:
            return
        files = ctx.planner.checkpoint_files(
            self.models.root, ctx.info.data_key, ctx.config.train_steps
        )
        for name, paths in files.items():
            for path in paths:
                ctx.run.log_artifact(path, f"checkpoints/{name}")

    def _train_in_stages(self, ctx: CellContext, train: bool) -> list[pd.DataFrame]:
        """Train to each evaluation step in turn and evaluate it there, asking `on_evaluated`
        after each; raises CellPruned when it says stop. The caller holds the model locks."""
        assert self.on_evaluated is not None
        record = ctx.record
        frames: list[pd.DataFrame] = []
        train_seconds = eval_seconds = 0.0
        first_report: dict[str, Any] = {}
        for step in ctx.cell.eval_steps:
            if train:
                # Evaluation uses `ctx.planner`, the cell's own config, as without stages.
                self.trainer.train(ctx, self.trainer.stage(ctx, step))
                train_seconds += record["train_seconds"]
                first_report = first_report or record["train_report"]
            t0 = time.perf_counter()
            frames.append(self._evaluate_at(ctx, step))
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
            ctx.run.flush()
            # A finished cell evaluated again (--reeval) reports its checkpoints but is never
            # stopped: its stored result must not turn into a pruned, unfinished one.
            if self.on_evaluated(ctx.cell, step, frames[-1]) and train:
                raise CellPruned(step)
        return frames
