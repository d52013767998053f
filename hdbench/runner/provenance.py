"""Which content of a dataset a cell uses: the datasets this run located, the families that
serve them, and the checks that keep one suite's cells (and cells copied between suites) on one
content of each dataset id."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from hdbench import families as family_registry
from hdbench.data.minari_io import generated_digest
from hdbench.families.base import DatasetInfo, DatasetSpec, EnvFamily
from hdbench.results import ResultStore
from hdbench.runner.outcomes import CellFailed
from hdbench.suites import Cell


def cell_name(cell: Cell) -> str:
    return f"cell {cell.label} {cell.env} seed {cell.seed}"


class DataSource:
    """The env families (given ones, or created from the registry on first use) and the
    datasets located through them this run, by (family, spec)."""

    def __init__(self, families: Mapping[str, EnvFamily] | None, progress: bool) -> None:
        self.families: dict[str, EnvFamily] = dict(families or {})
        # Families created here are closed by `close`; given ones belong to the caller (a sweep
        # shares one across its trials and closes it at the end).
        self._created: set[str] = set()
        self._datasets: dict[tuple[str, DatasetSpec], DatasetInfo] = {}
        self.progress = progress

    def family(self, name: str) -> EnvFamily:
        """The family instance that serves `name` (created from the registry on first use)."""
        if name not in self.families:
            self.families[name] = family_registry.create(name)
            self._created.add(name)
        return self.families[name]

    def given(self) -> dict[str, EnvFamily]:
        """The families the caller gave (a Ray task gets the same ones)."""
        return {k: v for k, v in self.families.items() if k not in self._created}

    def dataset(self, cell: Cell) -> DatasetInfo:
        """`cell`'s dataset, located (or generated) once per run."""
        spec_key = (cell.family, cell.dataset)
        if spec_key not in self._datasets:
            family = self.family(cell.family)
            self._datasets[spec_key] = family.dataset(cell.dataset, progress=self.progress)
        return self._datasets[spec_key]

    def hash_here(self, cell: Cell, dataset_id: str | None) -> str | None:
        """The content hash of `dataset_id` as this run located it for `cell`, or else of this
        machine's generated copy; None when neither is at hand."""
        mine = self._datasets.get((cell.family, cell.dataset))
        if mine is not None and mine.dataset_id == dataset_id:
            return mine.data_hash
        # Not located by this run yet: this machine's generated copy, if it has one (locating
        # could mean generating it, for hours).
        return generated_digest(str(dataset_id)) if dataset_id else None

    def close(self) -> None:
        """Close the families created here."""
        for name in self._created:
            self.families[name].close()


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


def data_conflict(store: ResultStore, cell: Cell, dataset_id: str, data_hash: str) -> str:
    """Why `cell` on `dataset_id` with content `data_hash` would not compare with the finished
    cells of `store` ('' when it would): they used another content under that id."""
    others = other_contents(store, cell.key, dataset_id, data_hash)
    if not others:
        return ""
    return (
        f"{cell_name(cell)} would use {dataset_id} with content hash {data_hash}, but this "
        f"suite's finished cells used other contents under that id ({_used(others)}) in "
        f"{store.root}: a dataset regenerated on another machine or library version "
        "can differ (e.g. a SAC policy's float rounding), and cells on two datasets would "
        "be compared as if on one"
    )


def check_same_data(
    store: ResultStore,
    cell: Cell,
    info: DatasetInfo,
    *,
    force: bool,
    suite_name: str,
    echo: Callable[[str], None],
) -> None:
    """CellFailed before training when the suite's finished cells used another content of
    this dataset; --force (redo the suite on this data) only warns."""
    conflict = data_conflict(store, cell, info.dataset_id, info.data_hash)
    if not conflict:
        return
    if force:
        echo(f"--force: {conflict}; the report flags the mix until every cell is redone")
        return
    raise CellFailed(
        f"{conflict}. Either restore the dataset those cells used, or redo the suite on this "
        f"one: `hdbench run {suite_name} --force` (retrains every cell)"
    )
