"""J's held-out errors (Table 4) for a finished cell that ran before they were kept: scored
from its trained models, which are only loaded, and stored beside its untouched record."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hdbench.results import ResultStore
from hdbench.runner.model_store import ModelLocks, ModelStore
from hdbench.runner.provenance import DataSource, cell_name
from hdbench.runner.training import PlannerFactory
from hdbench.suites import Cell


@dataclass(frozen=True)
class ValueErrorScorer:
    """Scores and stores J's held-out errors of finished cells of `store`."""

    store: ResultStore
    models: ModelStore
    locks: ModelLocks
    data: DataSource
    planner_factory: PlannerFactory

    def __call__(self, cell: Cell) -> str:
        """Score and store `cell`'s errors (shared model locks, nothing trained) -> one line
        saying what was done or why not."""
        name = cell_name(cell)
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
        info = self.data.dataset(cell)
        if info.data_hash != record.get("dataset_hash"):
            return (
                f"{name}: the data here ({info.dataset_id}, hash {info.data_hash}) is not what it "
                f"ran on (hash {record.get('dataset_hash')}), skipped"
            )
        planner = self.planner_factory(cell.config, info.obs_dim, info.act_dim)
        keys = planner.component_keys(info.data_key)
        if dict(keys) != record.get("train_keys"):
            return f"{name}: its models' keys changed since it ran, skipped"
        root = self.models.root
        with self.locks(keys.values(), shared=True):
            if self.models.needs_training(planner, info.data_key):
                return f"{name}: its models are not all trained in {root}, skipped"
            # Every component is trained: fit only loads them and scores J's held-out windows.
            planner.fit(
                self.data.family(cell.family).episodes(info),
                root,
                data_key=info.data_key,
                snapshot_steps=tuple(cell.eval_steps),
            )
            errors = planner.value_errors(root, info.data_key) or {}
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
