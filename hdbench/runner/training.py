"""Training one planner cell's models: the checks made before any update (bf16 on this CPU,
snapshots a shared folder lacks, --force restarts), the fit, its report, J's held-out errors."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hdbench.families.base import DatasetInfo
from hdbench.models.precision import NATIVE_BF16_FLAGS, native_bf16
from hdbench.planners.config import PlannerConfig
from hdbench.planners.interfaces import TrainablePlanner
from hdbench.results import ResultStore
from hdbench.runner.mlflow_log import plain
from hdbench.runner.model_store import ModelStore
from hdbench.runner.options import RunOptions
from hdbench.runner.outcomes import CellFailed
from hdbench.runner.provenance import DataSource
from hdbench.suites import Cell
from hdbench.tracking import CellRun

# (config, obs_dim, act_dim) -> a planner that keeps the runner's contract.
PlannerFactory = Callable[[PlannerConfig, int, int], TrainablePlanner]


@dataclass
class CellContext:
    """One planner cell being computed: its dataset, its planner (the cell's own config), the
    planner's component keys, its MLflow run and the record being filled in."""

    cell: Cell
    info: DatasetInfo
    planner: TrainablePlanner
    keys: dict[str, str]
    run: CellRun
    record: dict[str, Any]

    @property
    def config(self) -> PlannerConfig:
        assert self.cell.config is not None  # planner cells only
        return self.cell.config


@dataclass(frozen=True)
class CellTrainer:
    """Trains planner cells into `models` (see the module docstring)."""

    models: ModelStore
    data: DataSource
    store: ResultStore
    options: RunOptions
    planner_factory: PlannerFactory
    keeps_value_errors: bool  # the suite's figures read J's held-out errors (Table 4)
    suite_path: Path
    echo: Callable[[str], None]

    def planner(self, config: PlannerConfig, info: DatasetInfo) -> TrainablePlanner:
        return self.planner_factory(config, info.obs_dim, info.act_dim)

    def stage(self, ctx: CellContext, step: int) -> TrainablePlanner:
        """The planner that trains on (resuming) to `step`, an evaluation step of the cell:
        the cell's own at its budget, else one whose budget is `step`, with the same keys."""
        if step == ctx.config.train_steps:
            return ctx.planner
        stage = self.planner(ctx.config.model_copy(update={"train_steps": step}), ctx.info)
        if stage.component_keys(ctx.info.data_key) != dict(ctx.keys):
            raise CellFailed(
                f"planner {ctx.cell.planner!r}: its component keys depend on the budget, "
                "so it cannot be trained in stages (needed by on_evaluated)"
            )
        return stage

    def train(self, ctx: CellContext, planner: TrainablePlanner | None = None) -> None:
        """Fit `planner` (default: the cell's) on the cell's episodes, the caller holding the
        model locks exclusively (or shared where nothing trains); fills the record's training
        fields."""
        planner = ctx.planner if planner is None else planner
        cell, record = ctx.cell, ctx.record
        self.check_precision(cell, planner)
        if self.options.force:
            self.models.restart(ctx.keys)
        self.models.check_snapshots(planner, ctx.info.data_key, cell.eval_steps)
        episodes = self.data.family(cell.family).episodes(ctx.info)
        t0 = time.perf_counter()
        # Snapshots at every evaluation step, so the budget curve reloads exactly those weights.
        report = planner.fit(
            episodes,
            self.models.root,
            log=ctx.run.log_metric,
            data_key=ctx.info.data_key,
            snapshot_steps=tuple(cell.eval_steps),
            parallel=self.options.parallel_components,
        )
        record["train_seconds"] = round(time.perf_counter() - t0, 3)
        record["train_report"] = {k: plain(v) for k, v in report.components.items()}
        if self.keeps_value_errors:
            errors = planner.value_errors(self.models.root, ctx.info.data_key)
            if errors is not None:
                self.store.save_value_errors(cell.key, errors)
        for comp, numbers in record["train_report"].items():
            loss = numbers.get("final_loss")
            if loss is not None and not math.isfinite(float(loss)):
                raise CellFailed(f"component {comp!r} ended training with loss {loss}")

    def check_precision(self, cell: Cell, planner: TrainablePlanner) -> None:
        """CellFailed, before any training, for a cell at bf16 on a CPU without native bf16:
        torch emulates it there, ~10x slower than fp32 (hdbench.models.precision), so a
        cpu-tier Diffuser meant for hours would train for days. Under `--precision auto` such a
        recipe reaches here only as fp32 (hdbench.runner.precision); `--precision bf16` does,
        and `slow_bf16` trains it anyway."""
        assert cell.config is not None
        if not cell.config.bf16 or self.options.slow_bf16:
            return
        if native_bf16(str(planner.device)) is not False:
            return
        if self.options.precision == "bf16":
            asked = "--precision bf16 asks bf16"
            way_out = "Either drop --precision bf16 (auto: fp32 here, a cell of its own)"
        else:
            asked = (
                f"trains with bf16: true (suites/tiers.yaml, tier {cell.tier!r}, or the "
                f"baseline's overrides in {self.suite_path})"
            )
            way_out = (
                "Either add `bf16: false` to the baseline's overrides (fp32 cells, with keys of "
                "their own)"
            )
        raise CellFailed(
            f"{cell.label} {asked}, and this CPU has no native bf16 "
            f"({'/'.join(sorted(NATIVE_BF16_FLAGS))} absent from /proc/cpuinfo): torch emulates "
            f"it, ~10x slower than fp32 (bench/unet.py measures both). {way_out} or pass "
            "--slow-bf16 to train it at bf16 as it is"
        )
