"""The committed per-dataset table (`hdbench data refs --csv`), updated without losing rows.

One machine rarely holds every dataset (a session may regenerate hopper's and not
halfcheetah's), and a regenerated dataset can have other contents under the same id (a SAC run
resumed after a kill is not bit-identical to an uninterrupted one). So the table is merged by
`dataset_id`, not overwritten: a row of a dataset this machine holds replaces the file's, a row
of a dataset it does not hold is kept, and every replacement whose contents changed is said.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pandas as pd


def merge_rows(
    path: Path,
    rows: list[dict[str, Any]],
    fill: Callable[[dict[str, str]], dict[str, Any]] | None = None,
) -> tuple[pd.DataFrame, list[str]]:
    """The table in `path` (if any) with `rows` (one per `dataset_id`, this machine's) merged
    in -> (the table, sorted by dataset_id; one line per kept or changed row). `fill(row)`
    gives a kept row values for columns it has none in (a column added after it was written),
    where the family can tell them from the row alone."""
    new = pd.DataFrame(rows)
    if not path.is_file():
        return new.sort_values("dataset_id", ignore_index=True), []
    old = pd.read_csv(path, dtype=str, keep_default_na=False)
    if "dataset_id" not in old.columns:
        from hdbench.errors import ConfigError

        raise ConfigError(f"{path}: no dataset_id column; it is not a table of datasets")
    ours = set(new["dataset_id"]) if not new.empty else set()
    lines = []
    fresh = {str(r["dataset_id"]): r for r in new.astype(str).to_dict("records")}
    for row in old.to_dict("records"):
        dataset_id = row["dataset_id"]
        if dataset_id not in ours:
            lines.append(f"kept {dataset_id}: not on this machine (the file's row stands)")
            continue
        mine = fresh[dataset_id]
        before, after = row.get("content_hash", ""), mine.get("content_hash", "")
        if before and before != after:
            lines.append(f"replaced {dataset_id}: other contents ({before} -> {after})")
        elif not before:
            changed = [
                c for c in old.columns if c in mine and c != "content_hash" and row[c] != mine[c]
            ]
            if changed:
                lines.append(
                    f"replaced {dataset_id}: other values ({', '.join(changed)}; the file's row "
                    "had no content hash)"
                )
    kept = old[~old["dataset_id"].isin(ours)]
    if fill is not None and not kept.empty:
        kept = pd.DataFrame([_filled(row, fill) for row in kept.to_dict("records")])
    table = pd.concat([kept, new.astype(str)], ignore_index=True)
    # The family's column order (a column it added sits where it puts it), the file's leftovers
    # after; a kept row has no value in a column its row predates.
    if not new.empty:
        order = [*new.columns, *(c for c in old.columns if c not in new.columns)]
        table = table[order].fillna("")
    return table.sort_values("dataset_id", ignore_index=True), lines


def _filled(row: dict[str, str], fill: Callable[[dict[str, str]], dict[str, Any]]) -> dict:
    """`row` with `fill`'s values in the columns it lacks or has empty; its own values stand."""
    extra = {k: str(v) for k, v in fill(row).items() if row.get(k, "") == ""}
    return {**row, **extra}
