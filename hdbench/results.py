"""Tidy result records under `results/<suite>/`, written by the runner and read by reports.

Layout (everything a report needs; small enough to commit):

    results/<suite>/cells/<key>.json       one record per cell: status, error, config, timings
    results/<suite>/episodes/<key>.csv     one row per (evaluation checkpoint, episode)
    results/<suite>/plans/<key>/<updates>.npz  a small batch of saved plans (starts, goals, plans)
    results/<suite>/value_errors/<key>.csv J's squared error per held-out window, per component
    results/<suite>/cells.csv              settled (not running) cell records, one row each
    results/<suite>/episodes.csv           the settled cells' episode rows, one row per episode
    results/<suite>/.locks/<key>.lock      a cell's file lock: held by the process computing it

The per-cell files are the source of truth; every file is written atomically (a temporary name,
then a rename), so a killed process leaves each one whole or absent. `cells.csv` and
`episodes.csv` are rebuilt from the per-cell files after every cell. Nothing outside this module
builds a path under a results directory.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hdbench.machine import describe
from hdbench.paths import contained

# Columns every episode row has; the env family adds its own (e.g. mazes' `reached`).
EPISODE_COLUMNS = [
    "cell_key",
    "suite",
    "label",
    "kind",
    "planner",
    "family",
    "env",
    "seed",
    "tier",
    "updates",
    "episode",
    "return",
    "score",
]
# `pruned`: a sweep stopped the cell at an evaluation checkpoint (no episodes stored); like a
# failed or running cell it is computed again by any later run, never read as a result.
CELL_STATUSES = ("running", "finished", "failed", "pruned")
# A sweep's results folder also holds its Optuna study as tables (optuna.db is not committed):
# one row per trial, and every trial's score at each checkpoint as Optuna received it (a pruned
# trial's cell stores no episodes, so this is where its curve survives).
# `hdbench estimate --save`: the cost of each unfinished cell, which the report shows.
ESTIMATE_FILE = "estimate.csv"
ESTIMATE_COLUMNS = (
    "key", "label", "env", "seed", "updates", "train_h", "eval_h", "gpu_train_h", "gpu_eval_h",
    "refused", "device", "threads", "load_1min", "machine", "measured", "command",
)  # fmt: skip
SWEEP_TRIALS_FILE = "trials.csv"
SWEEP_CURVES_FILE = "trial_curves.csv"


def _keyed(root: Path, folder: str, key: str, suffix: str = "") -> Path:
    # Keys come from records on disk and from callers: one holding `/` or `..` must not reach
    # past its folder (remove_cell deletes what this returns).
    path = contained(root / folder, key, what="cell key", flat=True)
    return path.with_name(path.name + suffix)


# A cell key is 16 hex digits, so pandas would read one like "58e6069550587289" as a float (inf)
# and an all-digit one as an int: every reader of a results CSV takes the key columns as text.
KEY_DTYPES = {"key": str, "cell_key": str}


def _atomic_write(path: Path, text: str) -> None:
    # Write then rename, so a killed process never leaves a half-written record behind.
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + f".tmp{os.getpid()}")
    try:
        tmp.write_text(text)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


class ResultStore:
    """Reads and writes one suite's results directory."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root)

    def _cell_path(self, key: str) -> Path:
        return _keyed(self.root, "cells", key, ".json")

    def _episodes_path(self, key: str) -> Path:
        return _keyed(self.root, "episodes", key, ".csv")

    def _plans_dir(self, key: str) -> Path:
        return _keyed(self.root, "plans", key)

    def lock_path(self, key: str) -> Path:
        """The file a process locks while it computes cell `key` (its parent folder exists)."""
        path = _keyed(self.root, ".locks", key, ".lock")
        path.parent.mkdir(parents=True, exist_ok=True)
        return path

    def record(self, key: str) -> dict[str, Any] | None:
        """The stored record of a cell, or None if it never ran."""
        path = self._cell_path(key)
        return json.loads(path.read_text()) if path.is_file() else None

    def status(self, key: str) -> str | None:
        rec = self.record(key)
        return rec["status"] if rec else None

    def write_record(self, record: dict[str, Any]) -> None:
        """Store a cell record (must carry `key` and a `status` in CELL_STATUSES)."""
        if record.get("status") not in CELL_STATUSES:
            raise ValueError(f"status must be one of {CELL_STATUSES}, got {record.get('status')}")
        _atomic_write(self._cell_path(record["key"]), json.dumps(record, indent=1, default=str))

    def write_episodes(self, key: str, episodes: pd.DataFrame) -> Path:
        """Store a cell's episode rows (columns EPISODE_COLUMNS and any extra)."""
        missing = [c for c in EPISODE_COLUMNS if c not in episodes.columns]
        if missing:
            raise ValueError(f"episode rows lack columns {missing}")
        path = self._episodes_path(key)
        _atomic_write(path, episodes.to_csv(index=False))
        return path

    def remove_episodes(self, key: str) -> None:
        self._episodes_path(key).unlink(missing_ok=True)

    def episodes(self, key: str) -> pd.DataFrame | None:
        """A cell's episode rows, or None when it has none stored."""
        path = self._episodes_path(key)
        return pd.read_csv(path, dtype=KEY_DTYPES) if path.is_file() else None

    def plans(self, key: str) -> dict[int, dict[str, np.ndarray]]:
        """Saved plans of one cell: updates -> {starts, goals, plans}."""
        return load_plans(self.root, key)

    def siblings_with(self, key: str) -> list[ResultStore]:
        """Other suites' stores (beside this one) that hold a record of `key`."""
        return [
            ResultStore(p.parent.parent)
            for p in sorted(self.root.parent.glob(f"*/cells/{key}.json"))
            if p.parent.parent.resolve() != self.root.resolve()
        ]

    def dataset_hashes(self, dataset_id: str, skip: str | None = None) -> dict[str, list[str]]:
        """Content hashes of `dataset_id` that this store's finished or pruned cells used (all
        but cell `skip`) -> the labels of those cells."""
        out: dict[str, list[str]] = {}
        for rec in load_cell_records(self.root):
            if rec.get("key") == skip or rec.get("status") not in ("finished", "pruned"):
                continue
            if rec.get("dataset_id") == dataset_id and rec.get("dataset_hash"):
                out.setdefault(str(rec["dataset_hash"]), []).append(str(rec.get("label", "")))
        return out

    def copy_cell(
        self, src: ResultStore, key: str, suite: str, label: str, value_errors: bool = True
    ) -> bool:
        """Copy a finished cell (record, episodes, plans, and J's held-out errors where `src`
        has them and `value_errors`) from `src`, relabelled to this `suite` and its baseline
        `label`; False (nothing copied) unless `src` holds it finished with its episodes."""
        record = src.record(key)
        episodes = src.episodes(key)
        if not record or record.get("status") != "finished" or episodes is None:
            return False
        self.write_episodes(key, episodes.assign(suite=suite, label=label))
        for updates, saved in src.plans(key).items():
            self.save_plans(key, updates, saved["starts"], saved["goals"], saved["plans"])
        errors = src._value_errors_path(key)
        if value_errors and errors.is_file():
            _atomic_write(self._value_errors_path(key), errors.read_text())
        self.write_record({**record, "suite": suite, "label": label, "reused_from": src.root.name})
        return True

    def rename_cell(self, old: str, new: str, updates: dict[str, Any]) -> None:
        """Move a cell's files from key `old` to `new`, updating its record with `updates` and
        its episode rows' `cell_key` (plus any of `updates` that are episode columns). Used only
        by `hdbench.migrate` when the key's recipe changes."""
        record = self.record(old)
        if record is None:
            raise ValueError(f"no cell {old} in {self.root}")
        episodes = self.episodes(old)
        if episodes is not None:
            episodes = episodes.assign(cell_key=new)
            for col, value in updates.items():
                if col in EPISODE_COLUMNS and col not in episodes.columns:
                    episodes[col] = value
            ordered = [c for c in EPISODE_COLUMNS if c in episodes.columns]
            episodes = episodes[ordered + [c for c in episodes.columns if c not in ordered]]
            _atomic_write(self._episodes_path(new), episodes.to_csv(index=False))
        old_plans = self._plans_dir(old)
        if old_plans.is_dir():
            old_plans.rename(self._plans_dir(new))
        if new != old and self._value_errors_path(old).is_file():
            self._value_errors_path(old).rename(self._value_errors_path(new))
        self.write_record({**record, **updates, "key": new})
        if new != old:
            self._cell_path(old).unlink()
            self._episodes_path(old).unlink(missing_ok=True)

    def remove_cell(self, key: str) -> None:
        """Delete a cell's record, episodes and plans (`hdbench results prune`, on request)."""
        import shutil

        self._cell_path(key).unlink(missing_ok=True)
        self._episodes_path(key).unlink(missing_ok=True)
        self._value_errors_path(key).unlink(missing_ok=True)
        shutil.rmtree(self._plans_dir(key), ignore_errors=True)

    def _value_errors_path(self, key: str) -> Path:
        return _keyed(self.root, "value_errors", key, ".csv")

    def save_value_errors(
        self, key: str, errors: dict[str, tuple[np.ndarray, np.ndarray]]
    ) -> Path | None:
        """errors: component -> (window starts (n,), J's squared errors (n,)) -> one CSV with
        columns component, window_start, squared_error; None (nothing written) when empty."""
        if not errors:
            return None
        frame = pd.concat(
            [
                pd.DataFrame({"component": name, "window_start": starts, "squared_error": sq})
                for name, (starts, sq) in sorted(errors.items())
            ],
            ignore_index=True,
        )
        path = self._value_errors_path(key)
        _atomic_write(path, frame.to_csv(index=False, float_format="%.9g"))
        return path

    def value_errors(self, key: str) -> pd.DataFrame | None:
        """One cell's J errors (component, window_start, squared_error), or None."""
        path = self._value_errors_path(key)
        if not path.is_file():
            return None
        return pd.read_csv(path, dtype={"component": str})

    def save_plans(
        self, key: str, updates: int, starts: np.ndarray, goals: np.ndarray, plans: np.ndarray
    ) -> Path:
        """starts (N, obs_dim), goals (N, goal_dim), plans (N, L, obs_dim) -> one .npz file."""
        path = self._plans_dir(key) / f"{int(updates)}.npz"
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")
        try:
            with open(tmp, "wb") as f:
                np.savez_compressed(f, starts=starts, goals=goals, plans=plans)
            tmp.replace(path)
        finally:
            tmp.unlink(missing_ok=True)
        return path

    def consolidate(self) -> None:
        """Rebuild cells.csv and episodes.csv from the per-cell files of settled cells.

        A running cell is left out of both (its per-cell files hold its progress): the CSVs are
        what gets committed and read as results, and a commit made while a run goes on must not
        carry a half-evaluated cell's episodes."""
        cells = [r for r in load_cell_records(self.root) if r["status"] != "running"]
        if cells:
            _atomic_write(self.root / "cells.csv", flatten_records(cells).to_csv(index=False))
        settled = {r["key"] for r in cells}
        frames = [f for path, f in _read_csvs(self.root / "episodes") if path.stem in settled]
        if frames:
            _atomic_write(
                self.root / "episodes.csv", pd.concat(frames, ignore_index=True).to_csv(index=False)
            )


def _read_csvs(folder: Path) -> list[tuple[Path, pd.DataFrame]]:
    """Every CSV of `folder` with its path, sorted by name."""
    # A file another process removes between the listing and the read is skipped.
    frames = []
    for path in sorted(Path(folder).glob("*.csv")):
        try:
            frames.append((path, pd.read_csv(path, dtype=KEY_DTYPES)))
        except FileNotFoundError:
            continue
    return frames


def load_cell_records(root: Path) -> list[dict[str, Any]]:
    """All per-cell records of a results directory."""
    records = []
    for path in sorted((Path(root) / "cells").glob("*.json")):
        try:
            records.append(json.loads(path.read_text()))
        except FileNotFoundError:
            continue  # removed by another process since the listing
    return records


def flatten_records(records: list[dict[str, Any]]) -> pd.DataFrame:
    """Cell records -> one row per cell; config fields become cfg_<name> columns, the train
    report's per-component numbers become train.<component>.<metric> columns, the machine one
    line (`hdbench.machine.describe`)."""
    rows = []
    for rec in records:
        row = {k: v for k, v in rec.items() if k not in ("config", "train_report", "train_keys")}
        for k, v in (rec.get("config") or {}).items():
            row[f"cfg_{k}"] = json.dumps(v) if isinstance(v, list | tuple) else v
        for comp, numbers in (rec.get("train_report") or {}).items():
            for k, v in numbers.items():
                row[f"train.{comp}.{k}"] = v
        for k in ("machine", "train_machine"):
            if isinstance(rec.get(k), dict):
                row[k] = describe(rec[k])
        row["train_keys"] = json.dumps(rec.get("train_keys") or {})
        row["eval_steps"] = json.dumps(rec.get("eval_steps") or [])
        rows.append(row)
    return pd.DataFrame(rows)


def load_cells(root: Path) -> pd.DataFrame:
    """cells.csv of a results directory (rebuilt from per-cell files if only those exist)."""
    root = Path(root)
    if (root / "cells").is_dir():
        records = load_cell_records(root)
        if records:
            return flatten_records(records)
    if (root / "cells.csv").is_file():
        return pd.read_csv(root / "cells.csv", dtype=KEY_DTYPES)
    return pd.DataFrame()


def load_episodes(root: Path) -> pd.DataFrame:
    """episodes.csv of a results directory (or the per-cell files), empty if nothing ran."""
    root = Path(root)
    frames = [f for _, f in _read_csvs(root / "episodes")]
    if frames:
        return pd.concat(frames, ignore_index=True)
    if (root / "episodes.csv").is_file():
        return pd.read_csv(root / "episodes.csv", dtype=KEY_DTYPES)
    return pd.DataFrame(columns=EPISODE_COLUMNS)


def load_plans(root: Path, key: str) -> dict[int, dict[str, np.ndarray]]:
    """Saved plans of one cell: updates -> {starts, goals, plans}."""
    out = {}
    for path in sorted(_keyed(Path(root), "plans", key).glob("*.npz")):
        with np.load(path) as z:
            out[int(path.stem)] = {k: z[k] for k in z.files}
    return out


def load_estimate(root: Path) -> pd.DataFrame:
    """The saved estimate of a suite's results folder (`ESTIMATE_COLUMNS`; empty without one)."""
    path = Path(root) / ESTIMATE_FILE
    if not path.exists():
        return pd.DataFrame(columns=list(ESTIMATE_COLUMNS))
    return pd.read_csv(path, dtype={**KEY_DTYPES, "label": str, "env": str})
