"""Copying a finished cell from a sibling suite (e.g. Table 3 shares Table 1's cells): same key,
so same config, env, seed and evaluation, so the same result; never one that used another
content of its dataset than this suite's cells or this machine's copy."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from hdbench.results import ResultStore
from hdbench.runner.mlflow_log import log_copied
from hdbench.runner.provenance import DataSource, cell_name, copy_conflict
from hdbench.suites import Cell
from hdbench.tracking import Tracker


@dataclass(frozen=True)
class SuiteCopier:
    """Copies cells into `store` from its siblings. `keeps_value_errors`: the suite's figures
    read J's held-out errors, which `score_value_errors(cell) -> line` scores for a copy from a
    suite that kept none."""

    store: ResultStore
    data: DataSource
    tracker: Tracker
    suite_name: str
    keeps_value_errors: bool
    score_value_errors: Callable[[Cell], str]
    commit: str
    echo: Callable[[str], None]

    def copy(self, cell: Cell) -> bool:
        """Copy `cell` from the first sibling suite that finished it and may give it."""
        keeps = self.keeps_value_errors
        for src in self.store.siblings_with(cell.key):
            theirs = src.record(cell.key) or {}
            here = self.data.hash_here(cell, theirs.get("dataset_id"))
            conflict = copy_conflict(self.store, cell.key, theirs, here)
            if conflict:
                self.echo(f"{cell_name(cell)}: not copied from {src.root.name}: {conflict}")
                continue
            if self.store.copy_cell(
                src, cell.key, suite=cell.suite, label=cell.label, value_errors=keeps
            ):
                self.echo(f"{cell.label} {cell.env} seed {cell.seed}: copied from {src.root.name}")
                if keeps and self.store.value_errors(cell.key) is None:
                    self._score_copied(cell)
                self._log(cell, src.root.name)
                return True
        return False

    def _log(self, cell: Cell, source: str) -> None:
        if not self.tracker.enabled:
            return
        try:
            log_copied(self.tracker, self.store, cell, source, self.commit)
        except Exception as err:  # noqa: BLE001 - bookkeeping: the copy itself has landed
            self.echo(f"MLflow: no run for copied {cell_name(cell)}: {err}")

    def _score_copied(self, cell: Cell) -> None:
        """A copied cell from a suite that keeps no J errors: score them from its models, when
        its dataset is on this machine (locating it could mean generating it, for hours)."""
        dataset_id = (self.store.record(cell.key) or {}).get("dataset_id")
        if self.data.hash_here(cell, dataset_id) is None:
            self.echo(
                f"{cell_name(cell)}: J's held-out errors not scored (its dataset {dataset_id} "
                f"is not on this machine): `hdbench results value-errors {self.suite_name}` "
                "scores them where it and the models are"
            )
            return
        self.echo(self.score_value_errors(cell))
