"""Sanity floors: checks that are not about the paper's ordering but about whether a planner works
at all, e.g. "Diffuser and HD reach 60 on Maze2D U-Maze" or "a planner beats steering straight at
the goal without a plan".

A `min` floor compares the mean score (the table's value: the mean of per-env means) with the
threshold and shows its bootstrap 95% interval; its verdict reads the mean. An `above` floor is a
claim against a column: the bootstrap interval of the difference (paired by episode where the
episodes pair, as for claims) must lie above 0 to pass, below 0 to fail, and is inconclusive
otherwise.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from hdbench.report.claims import compare, mean_of_means_ci, samples, verdict
from hdbench.suites import LoadedSuite

# An `above` floor is a claim against a column; its verdict reads as a floor's.
_FLOOR_WORDS = {"reproduced": "pass", "not reproduced": "below", "inconclusive": "inconclusive"}
VERDICTS = ["pass", "below", "inconclusive", "missing"]


def mean_ci(per_env: list[np.ndarray], seed: int = 0) -> tuple[float, float, float]:
    """per_env: score arrays -> (mean of per-env means, CI low, CI high)."""
    return mean_of_means_ci(per_env, seed)


def floors_table(loaded: LoadedSuite, final: pd.DataFrame) -> pd.DataFrame:
    """One row per (floor, table row, label): the value, its interval, and pass / below /
    inconclusive / missing."""
    rows = {r.id: r for r in loaded.suite.table_rows()}
    out = []
    for floor in loaded.suite.floors:
        for row_id in floor.rows:
            row = rows[row_id]
            for label in floor.labels:
                ours = samples(final, label, row.envs)
                ref = samples(final, floor.above, row.envs) if floor.above else None
                value = low = high = math.nan
                if ours is None or (floor.above and ref is None):
                    result = "missing"
                elif floor.min is not None:
                    value, low, high = mean_ci(ours)
                    result = "pass" if value >= floor.min else "below"
                else:
                    c = compare(final, label, floor.above, row.envs)
                    value, low, high = c["difference"], c["ci_low"], c["ci_high"]
                    result = _FLOOR_WORDS[verdict(low, high)]
                out.append(
                    {
                        "row": row_id,
                        "row_label": row.label or row_id,
                        "label": label,
                        "floor": f"score ≥ {floor.min:g}"
                        if floor.min is not None
                        else f"above {floor.above}",
                        "value": value,
                        "ci_low": low,
                        "ci_high": high,
                        "verdict": result,
                    }
                )
    return pd.DataFrame(out)


def to_markdown(floors: pd.DataFrame) -> str:
    """The floors as a Markdown table; an `above` floor's value is the difference."""
    lines = [
        "| Row | Planner | Floor | Ours [95% CI] | Verdict |",
        "|---|---|---|---|---|",
    ]
    for _, r in floors.iterrows():
        if r["verdict"] == "missing":
            ours = "–"
        else:
            sign = "+" if r["floor"].startswith("above") else ""
            ci = (
                "n/a"
                if math.isnan(r["ci_low"])
                else f"{r['ci_low']:{sign}.1f}, {r['ci_high']:{sign}.1f}"
            )
            ours = f"{r['value']:{sign}.1f} [{ci}]"
        lines.append(
            f"| {r['row_label']} | {r['label']} | {r['floor']} | {ours} | {r['verdict']} |"
        )
    return "\n".join(lines)
