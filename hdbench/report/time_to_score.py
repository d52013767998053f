"""Time to score: from the budget curves, the training updates and wall-clock seconds until each
planner first reaches a score the suite states (`figures: [{kind: time_to_score, score: 100}]`).

Read from results only. A planner's curve on an env is its mean score at each evaluation
checkpoint over the episodes of its finished cells, pooled over training seeds (as
`tables.budget_table` pools them). Seconds = updates x the planner's seconds per update, summed
over the component models it plans with (each component's `train.<component>.sec_per_100_updates`
as its cells record it, averaged over seeds), so HD pays for both of its levels.
"""

from __future__ import annotations

import json
import math

import pandas as pd

from hdbench import families
from hdbench.report.section import Section
from hdbench.report.tables import Selection, fmt
from hdbench.stats import mean_se
from hdbench.suites import LoadedSuite

# The long table beside the README, one row per threshold, env and planner.
CSV = "time_to_score.csv"
COLUMNS = [
    "threshold",
    "env",
    "planner",
    "n_seeds",
    "reached",
    "updates",
    "train_seconds",
    "score_mean",
    "score_se",
    "best_mean",
    "best_updates",
    "budget_updates",
    "sec_per_100_updates",
    "components",
    "value_seconds",
]


def thresholds(loaded: LoadedSuite) -> list[float]:
    """Every threshold the suite's `time_to_score` figures state, in the file's order, once."""
    out: list[float] = []
    for spec in loaded.suite.figures:
        if spec.kind == "time_to_score":
            out += [s for s in spec.score or [] if s not in out]
    return out


def score_curve(episodes: pd.DataFrame, label: str, env: str, value: str = "score") -> pd.DataFrame:
    """One planner on one env. episodes: rows with label, env, seed, updates and `value`.
    Returns columns updates, mean, se, n_seeds: one row per evaluation checkpoint, increasing,
    the mean over every episode there, pooled over training seeds."""
    sub = episodes[(episodes["label"] == label) & (episodes["env"] == env)]
    rows = []
    for updates, at in sub.groupby("updates", sort=True):
        mean, se = mean_se(at[value])
        rows.append(
            {"updates": int(updates), "mean": mean, "se": se, "n_seeds": at["seed"].nunique()}
        )
    return pd.DataFrame(rows, columns=["updates", "mean", "se", "n_seeds"])


def first_reaching(curve: pd.DataFrame, threshold: float) -> pd.Series | None:
    """The first row of `curve` (score_curve's columns) whose mean is at least `threshold`, or
    None when no checkpoint reaches it."""
    hit = curve[curve["mean"] >= threshold]
    return None if hit.empty else hit.iloc[0]


def _components(cells: pd.DataFrame) -> list[str]:
    """The component models the cells plan with, from their `train_keys` (a JSON mapping), or
    from their `train.<component>.updates` columns in records that lack it."""
    if "train_keys" in cells:
        names: dict[str, None] = {}
        for keys in cells["train_keys"].dropna():
            names.update(dict.fromkeys(json.loads(keys) if isinstance(keys, str) else keys))
        if names:
            return sorted(names)
    cols = [c for c in cells.columns if c.startswith("train.") and c.endswith(".updates")]
    return sorted(c.split(".")[1] for c in cols if c.count(".") == 2 and cells[c].notna().any())


def _mean_over_cells(cells: pd.DataFrame, column: str) -> float:
    """The mean of a numeric record column over the cells that have it; NaN where none does."""
    if column not in cells:
        return math.nan
    values = pd.to_numeric(cells[column], errors="coerce").dropna()
    return float(values.mean()) if len(values) else math.nan


def component_rates(records: pd.DataFrame, label: str, env: str) -> dict[str, float]:
    """Per component model of one planner on one env: its measured seconds per 100 updates, the
    mean over the finished planner cells (training seeds) that recorded one; NaN where none
    did. records: flattened cell records (`hdbench.results.flatten_records`)."""
    cells = _cells(records, label, env)
    return {
        comp: _mean_over_cells(cells, f"train.{comp}.sec_per_100_updates")
        for comp in _components(cells)
    }


def value_seconds(records: pd.DataFrame, label: str, env: str) -> float:
    """Seconds training the return models J of one planner on one env (reward tasks; 0 where
    none): value updates x J's rate, each component's mean over seeds. J trains apart from the
    diffusion model's updates, so it is counted in full at every checkpoint."""
    cells = _cells(records, label, env)
    total = 0.0
    for comp in _components(cells):
        updates, rate = f"train.{comp}.value_updates", f"train.{comp}.value_sec_per_100_updates"
        if updates not in cells or rate not in cells:
            continue
        per_cell = pd.to_numeric(cells[updates], errors="coerce") * pd.to_numeric(
            cells[rate], errors="coerce"
        )
        if per_cell.notna().any():
            total += float(per_cell.dropna().mean()) / 100
    return total


def _cells(records: pd.DataFrame, label: str, env: str) -> pd.DataFrame:
    if records.empty:
        return records
    return records[
        (records["kind"] == "planner") & (records["label"] == label) & (records["env"] == env)
    ]


def _row(
    threshold: float, env: str, label: str, curve: pd.DataFrame, rates: dict, value_s: float
) -> dict:
    """One (threshold, env, planner) row of `time_to_score_table` (COLUMNS)."""
    rate = sum(rates.values()) if rates else math.nan  # NaN propagates: an unmeasured level
    hit = first_reaching(curve, threshold)
    best = curve.loc[curve["mean"].idxmax()]
    updates = int(hit["updates"]) if hit is not None else None
    return {
        "threshold": threshold,
        "env": env,
        "planner": label,
        "n_seeds": int(curve["n_seeds"].max()),
        "reached": hit is not None,
        "updates": updates,
        "train_seconds": updates * rate / 100 + value_s if updates is not None else math.nan,
        "score_mean": hit["mean"] if hit is not None else math.nan,
        "score_se": hit["se"] if hit is not None else math.nan,
        "best_mean": float(best["mean"]),
        "best_updates": int(best["updates"]),
        "budget_updates": int(curve["updates"].max()),
        "sec_per_100_updates": rate,
        "components": " + ".join(f"{c} {r:.3g}" for c, r in rates.items()),
        "value_seconds": value_s,
    }


def time_to_score_table(
    loaded: LoadedSuite, sel: Selection, levels: list[float], value: str = "score"
) -> pd.DataFrame:
    """Long table (COLUMNS): one row per threshold, env (suite order) and planner label (suite
    order) that has finished episodes. `updates` is the first evaluation checkpoint whose mean
    reaches the threshold (None if none does: `reached` False, then `best_mean` at
    `best_updates` says how close it came); `train_seconds` = updates x `sec_per_100_updates` /
    100 (the components' rates summed) + `value_seconds`; `components` lists each rate."""
    eps = sel.episodes
    rows = []
    if eps.empty:
        return pd.DataFrame(columns=COLUMNS)
    for threshold in levels:
        for env in loaded.suite.envs:
            for label in [b.label for b in loaded.suite.baselines]:
                curve = score_curve(eps, label, env, value)
                if curve["mean"].notna().any():
                    rates = component_rates(sel.records, label, env)
                    value_s = value_seconds(sel.records, label, env)
                    rows.append(_row(threshold, env, label, curve, rates, value_s))
    table = pd.DataFrame(rows, columns=COLUMNS)
    # Whole updates, empty where not reached (a plain column of ints and None would be float).
    return table.astype({"updates": "Int64"})


def _threshold_text(r: pd.Series) -> str:
    """One Markdown cell: `N updates: S s (H h)`, or `not within budget (best X at N updates)`."""
    if not r["reached"]:
        best = fmt(r["best_mean"], math.nan)
        return f"not within budget (best {best} at {int(r['best_updates']):,} updates)"
    seconds = r["train_seconds"]
    if math.isnan(seconds):
        return f"{int(r['updates']):,} updates: – s (no measured rate)"
    return f"{int(r['updates']):,} updates: {seconds:,.0f} s ({seconds / 3600:.2g} h)"


def to_markdown(loaded: LoadedSuite, table: pd.DataFrame) -> str:
    """Wide Markdown: one row per (env, planner), the summed rate, then a column per
    threshold."""
    if table.empty:
        return "_none: no planner has finished cells_"
    n_seeds = len(loaded.suite.seeds)
    levels = list(dict.fromkeys(table["threshold"]))
    head = ["Environment", "Planner", "seeds", "s / 100 updates (components)"]
    head += [f"score ≥ {t:g}" for t in levels]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    first = table[table["threshold"] == levels[0]]
    for _, r in first.iterrows():
        rate = r["sec_per_100_updates"]
        rate_text = "–" if math.isnan(rate) else f"{rate:.3g}"
        if r["components"]:
            rate_text += f" ({r['components']})"
        cells = [
            families.env_spec(r["env"]).title,
            r["planner"],
            f"{r['n_seeds']} of {n_seeds}",
            rate_text,
        ]
        for t in levels:
            at = table[
                (table["threshold"] == t)
                & (table["env"] == r["env"])
                & (table["planner"] == r["planner"])
            ]
            cells.append(_threshold_text(at.iloc[0]))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _method_text(table: pd.DataFrame, steps: list[int], scale_title: str, suite_path: str) -> str:
    """What the section's table counts, and where its thresholds and rates come from."""
    stated = ", ".join(f"{t:g}" for t in dict.fromkeys(table["threshold"]))
    text = (
        f"Per planner and env: the first evaluation checkpoint (updates) at which the mean score "
        f"({scale_title}) over the cell's episodes, pooled over the finished training seeds as "
        f"in the budget table, reaches each threshold `{suite_path}` states (score ≥ {stated}), "
        "and the wall-clock training seconds to get there = updates x the planner's seconds per "
        "update summed over the component models it plans with. Rates are this machine's "
        "measured ones (each component's `s / 100 updates` as its cells record it, from that "
        "model's last training run, one thread per process; the mean over training seeds), "
        "applied to every update, including any an earlier run trained (a model resumed under "
        "another load is costed at its last run's rate). "
        "Hierarchical planners count every level they use: HD's high and low levels are summed, "
        "i.e. trained sequentially, one after the other, as the runner trains them (a record "
        "saying the levels trained in parallel would not change this sum; it is not read). "
        "Evaluation time is not counted. The resolution is the evaluated checkpoints ("
        + ", ".join(f"{u:,}" for u in steps)
        + " updates): a threshold first met at N updates may have been crossed earlier, between "
        "checkpoints. `not within budget`: no checkpoint reaches it; the best mean and where it "
        "was are given."
    )
    if (table["value_seconds"] > 0).any():
        text += (
            " The return model J, where a component has one, is counted in full at every "
            "checkpoint (it trains apart from the diffusion model's updates)."
        )
    return text


def section(loaded: LoadedSuite, sel: Selection, scale_title: str, suite_path: str) -> Section:
    """The README's `Time to score` lines and the long table behind them (`time_to_score.csv`,
    named on the Files line); empty for suites without a time_to_score figure."""
    levels = thresholds(loaded)
    if not levels:
        return Section()
    table = time_to_score_table(loaded, sel, levels)
    files = [(CSV, table)]
    if table.empty:
        stated = ", ".join(f"{t:g}" for t in levels)
        lines = ["## Time to score", "", f"_No finished planner cell yet (score ≥ {stated})._", ""]
        return Section(lines=lines, files=files, listed=(CSV,))
    # The planners' checkpoints only: reference rows are recorded at 0 updates.
    planners = sel.episodes[sel.episodes["label"].isin(set(table["planner"]))]
    steps = sorted(int(u) for u in planners["updates"].unique())
    text = _method_text(table, steps, scale_title, suite_path)
    lines = ["## Time to score", "", text, "", to_markdown(loaded, table), ""]
    return Section(lines=lines, files=files, listed=(CSV,))
