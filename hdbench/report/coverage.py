"""Figure 4 (`figures: [{kind: coverage, labels: [...], closer: [[a, b], ...]}]`): does a
planner's executed trajectories cover the data's distinct routes between a start and a goal?

Read from results. Every final-budget episode on a map with via cells carries `route` (the via
cell its executed trajectory passes first; `none`: none before the goal); the data's routes are
its legs from the start cell to the goal cell, counted the same way when the data was generated
(the cells' `dataset_summary.route_legs`). Per route: its share of episodes (of data legs),
with a 95% Wilson interval (scipy); per planner: the total variation distance between its
route shares and the data's, with a 95% percentile bootstrap interval over episodes (the data's
shares held fixed: its thousands of legs vary far less than a planner's ~100 episodes). Each
`closer: [a, b]` pair is a verdict on "a's shares are closer to the data's than b's": the
paired bootstrap interval of TV(b) - TV(a) (same episodes, so resampled together).

The figure draws each planner's executed trajectories, retraced by executing its saved plans
again (`EnvFamily.replay_plans`: resets and physics are deterministic in the episode seed); the
section says how many retraced routes agree with the evaluated ones.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from scipy import stats

from hdbench import families
from hdbench.report import claims as claims_mod
from hdbench.report.plots import fitted_suptitle
from hdbench.report.section import Section
from hdbench.report.summary import counts_line
from hdbench.report.tables import Selection
from hdbench.results import ResultStore
from hdbench.suites import LoadedSuite, expand

CONFIDENCE = claims_mod.CONFIDENCE
N_RESAMPLES = claims_mod.N_RESAMPLES
NONE = "none"


def figure_spec(loaded: LoadedSuite):
    """The suite's `coverage` figure entry, or None."""
    return next((f for f in loaded.suite.figures if f.kind == "coverage"), None)


def coverage_envs(loaded: LoadedSuite, final: pd.DataFrame) -> list[str]:
    """The suite's envs whose final episodes carry a `route` (maps with via cells)."""
    if "route" not in final.columns:
        return []
    has = final.groupby("env")["route"].apply(lambda x: x.notna().any())
    return [e for e in loaded.suite.envs if bool(has.get(e, False))]


def data_counts(sel: Selection, env: str) -> dict[str, int] | None:
    """The data's start-to-goal legs per route, from a finished cell's dataset summary."""
    rec = sel.records
    if rec.empty or "dataset_summary" not in rec:
        return None
    for summary in rec.loc[rec["env"] == env, "dataset_summary"]:
        if isinstance(summary, dict) and isinstance(summary.get("route_legs"), dict):
            return {str(k): int(v) for k, v in summary["route_legs"].items()}
    return None


def wilson(k: int, n: int) -> tuple[float, float]:
    """95% Wilson interval of a share k / n (NaN for n = 0)."""
    if n == 0:
        return math.nan, math.nan
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=CONFIDENCE, method="wilson")
    return float(ci.low), float(ci.high)


def _shares(codes: np.ndarray, n_routes: int, axis: int = -1) -> np.ndarray:
    """codes: (..., n) route indices -> (..., n_routes) shares along `axis`."""
    return np.stack([np.mean(codes == r, axis=axis) for r in range(n_routes)], axis=-1)


def tv_distance(codes: np.ndarray, data: np.ndarray, axis: int = -1) -> np.ndarray:
    """codes: (..., n) route indices of episodes, data: (R,) the data's shares -> total
    variation distance 0.5 * sum |share - data share| (0: the same distribution, 1: disjoint)."""
    return 0.5 * np.abs(_shares(codes, len(data), axis) - data).sum(axis=-1)


def _bootstrap(samples: tuple[np.ndarray, ...], statistic, paired: bool) -> tuple[float, float]:
    if any(len(x) < 2 for x in samples):
        return math.nan, math.nan
    value = float(statistic(*samples))
    if all(np.all(x == x[0]) for x in samples):
        return value, value
    res = stats.bootstrap(
        samples,
        statistic,
        vectorized=True,
        paired=paired,
        confidence_level=CONFIDENCE,
        n_resamples=N_RESAMPLES,
        method="percentile",
        random_state=np.random.default_rng(0),
    )
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def _codes(final: pd.DataFrame, env: str, label: str, routes: list[str]) -> pd.DataFrame:
    """One planner's final episodes on `env`: seed, eval_episode_seed, code (route index)."""
    at = final[(final["env"] == env) & (final["label"] == label)]
    at = at.assign(code=at["route"].map({r: i for i, r in enumerate(routes)}).fillna(-1))
    return at[["seed", "eval_episode_seed", "code"]].astype(int)


def share_table(
    loaded: LoadedSuite, final: pd.DataFrame, env: str, data: dict[str, int]
) -> pd.DataFrame:
    """Rows: the data, then each planner: n, and per route its share and Wilson interval,
    then the TV distance to the data with its bootstrap interval (planners only)."""
    routes = list(data)
    total = sum(data.values())
    p_data = np.array([data[r] / total for r in routes]) if total else np.zeros(len(routes))
    rows = [_share_row("data (start > goal legs)", [data[r] for r in routes], routes)]
    for label in [b.label for b in loaded.suite.baselines]:
        codes = _codes(final, env, label, routes)["code"].to_numpy()
        if len(codes) == 0:
            continue
        row = _share_row(label, [int((codes == i).sum()) for i in range(len(routes))], routes)
        tv = float(tv_distance(codes, p_data))
        low, high = _bootstrap((codes,), lambda x, axis=-1: tv_distance(x, p_data, axis), False)
        row.update({"TV to data": tv, "TV low": low, "TV high": high})
        rows.append(row)
    return pd.DataFrame(rows)


def _share_row(source: str, counts: list[int], routes: list[str]) -> dict[str, Any]:
    n = int(sum(counts))
    row: dict[str, Any] = {"source": source, "n": n}
    for route, k in zip(routes, counts, strict=True):
        low, high = wilson(int(k), n)
        row[route] = k / n if n else math.nan
        row[f"{route} low"] = low
        row[f"{route} high"] = high
    return row


def closer_table(
    final: pd.DataFrame, env: str, data: dict[str, int], pairs: list[list[str]]
) -> pd.DataFrame:
    """One row per `closer` pair [a, b]: TV(b) - TV(a) and its paired bootstrap interval, and
    the verdict (reproduced: a is closer to the data's route shares)."""
    routes = list(data)
    total = sum(data.values())
    p_data = np.array([data[r] / total for r in routes]) if total else np.zeros(len(routes))
    rows = []
    for better, worse in pairs:
        a, b = _codes(final, env, better, routes), _codes(final, env, worse, routes)
        merged = a.merge(b, on=["seed", "eval_episode_seed"], suffixes=("_a", "_b"))
        paired = len(merged) == len(a) == len(b) and len(a) > 0
        xa = (merged["code_a"] if paired else a["code"]).to_numpy()
        xb = (merged["code_b"] if paired else b["code"]).to_numpy()

        def statistic(x, y, axis=-1):
            return tv_distance(y, p_data, axis) - tv_distance(x, p_data, axis)

        if len(xa) and len(xb):
            diff = float(statistic(xa, xb))
            low, high = _bootstrap((xa, xb), statistic, paired)
            verdict = claims_mod.verdict(low, high)
        else:
            diff = low = high = math.nan
            verdict = "missing"
        rows.append(
            {
                "claim": f"{better} closer to the data than {worse}",
                "TV difference": diff,
                "ci_low": low,
                "ci_high": high,
                "paired": paired,
                "verdict": verdict,
            }
        )
    return pd.DataFrame(rows)


def trajectories_figure(
    loaded: LoadedSuite, sel: Selection, results_dir: Path, out_dir: Path, env: str, labels
) -> tuple[Path | None, list[str]]:
    """Figure 4: the executed trajectories of `labels` (lowest training seed, full budget),
    retraced from their saved plans, coloured by route. -> (path or None, notes on the
    retracing)."""
    store = ResultStore(results_dir)
    rec = sel.records
    family = families.create(families.env_spec(env).family)
    if rec.empty or getattr(family, "replay_plans", None) is None:
        return None, []
    cells = {c.key: c for c in expand(loaded)}
    panels, notes = [], []
    for label in labels:
        sub = rec[(rec["env"] == env) & (rec["label"] == label)].sort_values("seed")
        if sub.empty:
            continue
        key = sub.iloc[0]["key"]
        plans = store.plans(key)
        cell = cells.get(key)
        if not plans or cell is None:
            continue
        updates = max(plans)
        saved = plans[updates]["plans"]
        xy, rows = family.replay_plans(env, saved, cell.eval_seed, cell.evaluation)
        eps = sel.episodes[sel.episodes["cell_key"] == key]
        eps = eps[eps["updates"] == updates]
        evaluated = eps.sort_values("episode")["route"].tolist()[: len(rows)]
        same = sum(r.get("route") == e for r, e in zip(rows, evaluated, strict=False))
        notes.append(f"{label}: {same} of {len(rows)} retraced routes equal the evaluated ones")
        panels.append((label, updates, xy, [r.get("route", NONE) for r in rows]))
    if not panels:
        return None, notes
    spec = families.env_spec(env)
    routes = sorted({r for *_, rs in panels for r in rs})
    fig, axes = plt.subplots(1, len(panels), figsize=(3.6 * len(panels), 2.8), squeeze=False)
    for ax, (label, updates, xy, rs) in zip(axes[0], panels, strict=True):
        family.draw(ax, env)
        for path, route in zip(xy, rs, strict=True):
            color = "0.6" if route == NONE else f"C{routes.index(route) % 10}"
            ax.plot(path[:, 0], path[:, 1], lw=0.7, alpha=0.5, color=color)
        ax.set_title(f"{label} ({len(xy)} episodes, {updates:,} updates)", fontsize=8)
    handles = [
        plt.Line2D([], [], color="0.6" if r == NONE else f"C{routes.index(r) % 10}", label=r)
        for r in routes
    ]
    axes[0][0].legend(handles=handles, fontsize=6, loc="center", framealpha=0.8)
    fitted_suptitle(fig, f"{spec.title}: executed trajectories, coloured by route (grey: none)")
    fig.tight_layout()
    path = out_dir / f"coverage_{env}.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path, notes


def _pct(row: pd.Series, route: str) -> str:
    share, low, high = row[route], row[f"{route} low"], row[f"{route} high"]
    if isinstance(share, float) and math.isnan(share):
        return "–"
    return f"{100 * share:.0f}% [{100 * low:.0f}, {100 * high:.0f}]"


def shares_markdown(table: pd.DataFrame, routes: list[str]) -> str:
    """The share table: per source, n, each route's share [Wilson 95%], TV to the data."""
    head = ["Source", "n", *routes, "TV to data [95% CI]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for _, r in table.iterrows():
        tv = "–"
        if "TV to data" in r and pd.notna(r.get("TV to data")):
            ci = "n/a" if math.isnan(r["TV low"]) else f"{r['TV low']:.2f}, {r['TV high']:.2f}"
            tv = f"{r['TV to data']:.2f} [{ci}]"
        cells = [r["source"], str(int(r["n"])), *[_pct(r, x) for x in routes], tv]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def closer_markdown(table: pd.DataFrame) -> str:
    lines = [
        "| Claim | TV(worse) - TV(better) [95% CI] | Paired | Verdict |",
        "|---|---|---|---|",
    ]
    for _, r in table.iterrows():
        if r["verdict"] == "missing":
            ours = "–"
        elif math.isnan(r["ci_low"]):
            ours = f"{r['TV difference']:+.2f} [n/a]"
        else:
            ours = f"{r['TV difference']:+.2f} [{r['ci_low']:+.2f}, {r['ci_high']:+.2f}]"
        lines.append(
            f"| {r['claim']} | {ours} | {'yes' if r['paired'] else 'no'} | {r['verdict']} |"
        )
    return "\n".join(lines)


def section(loaded: LoadedSuite, sel: Selection, results_dir: Path, out_dir: Path) -> Section:
    """The `Figure 4` section, its CSV tables and figures, and the count of its closer verdicts
    for the Summary; empty without a coverage figure."""
    spec = figure_spec(loaded)
    if spec is None:
        return Section()
    lines = ["## Figure 4: coverage of the data's routes", ""]
    envs = coverage_envs(loaded, sel.final)
    if not envs:
        return Section(lines=lines + ["_No finished cell with routes yet._", ""])
    csvs, figures, verdicts = [], [], []
    planners = [b.label for b in loaded.suite.baselines]
    for env in envs:
        data = data_counts(sel, env)
        title = families.env_spec(env).title
        if data is None:
            lines += [f"**{title}**: _the data's route counts are missing from the records._", ""]
            continue
        routes = list(data)
        shares = share_table(loaded, sel.final, env, data)
        closer = closer_table(sel.final, env, data, spec.closer or [])
        csvs += [
            (f"table_coverage_{env}.csv", shares),
            (f"table_coverage_claims_{env}.csv", closer),
        ]
        lines += [
            f"**{title}** (`{env}`), final budget: each route's share of episodes (route: the "
            f"via cell the executed trajectory passes first; `{NONE}`: none before the goal), "
            "95% Wilson interval in brackets; the data row counts the dataset's legs from the "
            "start cell to the goal cell. TV: total variation distance to the data's shares, "
            "95% percentile bootstrap over episodes.",
            "",
            shares_markdown(shares, routes),
            "",
        ]
        if not closer.empty:
            verdicts.append(closer)
            lines += [
                "Coverage verdicts: reproduced if the interval of TV(worse) - TV(better) lies "
                "above 0, not reproduced if below, inconclusive if it contains 0.",
                "",
                closer_markdown(closer),
                "",
            ]
        path, notes = trajectories_figure(
            loaded, sel, results_dir, out_dir, env, spec.labels or planners
        )
        if notes:
            lines += ["Retraced for the figure: " + "; ".join(notes) + ".", ""]
        if path is not None:
            figures.append(("Figure 4: executed trajectories", path))
    summary = []
    if verdicts:
        table = pd.concat(verdicts, ignore_index=True)
        summary.append(("coverage", counts_line("Coverage verdicts", table, claims_mod.VERDICTS)))
    return Section(lines=lines, files=csvs, figures=figures, summary=summary)
