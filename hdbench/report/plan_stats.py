"""How jagged saved plans are along the training budget.

A well-trained planner's consecutive states are about as far apart as the data's (the expert
moves at a bounded speed); an undertrained one adds noise of a roughly constant size in
normalised units, which grows in maze units with the maze. The statistic is the median distance
in (x, y) between consecutive plan states, pooled over a cell's saved plans and its seeds.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from hdbench.report.tables import Selection
from hdbench.results import ResultStore
from hdbench.suites import LoadedSuite


def median_step(plans: np.ndarray) -> float:
    """plans: (batch, horizon, obs_dim), (x, y) first -> median |s_{t+1} - s_t| over (x, y)."""
    xy = np.asarray(plans, dtype=float)[..., :2]
    return float(np.median(np.linalg.norm(np.diff(xy, axis=1), axis=-1)))


def held_waypoints(plans: np.ndarray) -> bool:
    """True when most steps do not move: SD's plans hold each subgoal for K steps, so a step
    size says nothing about them."""
    xy = np.asarray(plans, dtype=float)[..., :2]
    return bool(np.mean(np.all(np.diff(xy, axis=1) == 0, axis=-1)) > 0.5)


def plan_step_table(loaded: LoadedSuite, sel: Selection, results_dir: Path) -> pd.DataFrame:
    """Long table: one row per (baseline, env, updates) with the median plan step."""
    records = sel.records
    if records.empty:
        return pd.DataFrame()
    planners = records[records["kind"] == "planner"]
    rows = []
    store = ResultStore(results_dir)
    for baseline in loaded.suite.baselines:
        for env in loaded.suite.envs:
            sub = planners[(planners["label"] == baseline.label) & (planners["env"] == env)]
            by_updates: dict[int, list[np.ndarray]] = {}
            for key in sub["key"]:
                for updates, saved in store.plans(key).items():
                    by_updates.setdefault(updates, []).append(saved["plans"])
            for updates, batches in sorted(by_updates.items()):
                # Plans of one planner share a length, so seeds pool into one batch.
                pooled = np.concatenate(batches)
                if held_waypoints(pooled):
                    continue
                rows.append(
                    {
                        "baseline": baseline.label,
                        "env": env,
                        "updates": updates,
                        "median_step": median_step(pooled),
                    }
                )
    return pd.DataFrame(rows)


def to_markdown(steps: pd.DataFrame) -> str:
    """Wide Markdown table: (baseline, env) rows, one column per evaluated checkpoint."""
    wide = steps.pivot_table(
        index=["baseline", "env"], columns="updates", values="median_step", sort=False
    )
    cols = list(wide.columns)
    lines = [
        "| baseline | env | " + " | ".join(f"{c:,}" for c in cols) + " |",
        "|---|---|" + "---|" * len(cols),
    ]
    for (label, env), r in wide.iterrows():
        vals = ["–" if np.isnan(r[c]) else f"{r[c]:.3f}" for c in cols]
        lines.append(f"| {label} | {env} | " + " | ".join(vals) + " |")
    return "\n".join(lines)
