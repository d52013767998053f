"""Cells a report reads at another precision than their recipe's, and the line that says so.

The runner may compute a bf16 recipe at fp32 (no native bf16 on its device) or force one
(`--precision`): such a result sits under the other precision's key, its record saying
`precision_reason` other than "recipe" (hdbench.runner.precision). The report counts it for
the recipe's cell where that cell has no finished record of its own, and its caption says so.
Records without `precision_reason` (all computed before the policy) are never read this way,
so reports of them render as before.
"""

from __future__ import annotations

import pandas as pd

from hdbench.suites import Cell
from hdbench.suites.precision import with_bf16

RECIPE = "recipe"


def _not_recipe(records: pd.DataFrame) -> pd.DataFrame:
    if records.empty or "precision_reason" not in records.columns:
        return records.iloc[0:0]
    reason = records["precision_reason"]
    return records[reason.notna() & (reason != RECIPE)]


def stand_ins(cells: list[Cell], records: pd.DataFrame) -> dict[str, str]:
    """Key of a finished record at the other precision -> the key of the suite's cell it stands
    in for (a cell whose own key has no finished record)."""
    if records.empty:
        return {}
    finished = records[records["status"] == "finished"]
    reasons = finished.get("precision_reason", pd.Series(None, index=finished.index))
    return stand_in_keys(cells, dict(zip(finished["key"], reasons, strict=True)))


def stand_in_keys(cells: list[Cell], finished: dict[str, object]) -> dict[str, str]:
    """`stand_ins` over plain data: `finished` maps each finished record's key to its
    `precision_reason` (None or NaN where it has none)."""
    other = {k for k, r in finished.items() if isinstance(r, str) and r != RECIPE}
    if not other:
        return {}
    out = {}
    for cell in cells:
        if cell.config is None or cell.key in finished:
            continue
        twin = with_bf16(cell, not cell.config.bf16).key
        if twin in other:
            out[twin] = cell.key
    return out


def precision_line(records: pd.DataFrame) -> str:
    """'' where every record ran as its recipe says; else e.g. `precision: Diffuser at fp32
    (policy: no native bf16 on cpu, 8 cells); every other cell as its recipe says`."""
    moved = _not_recipe(records)
    if moved.empty:
        return ""
    groups = moved.groupby(["label", "precision", "precision_reason"], sort=True).size()
    parts = [
        f"{label} at {precision} ({reason}, {n} cell{'s' if n != 1 else ''})"
        for (label, precision, reason), n in groups.items()
    ]
    return f"precision: {'; '.join(parts)}; every other cell as its recipe says"
