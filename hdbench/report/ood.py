"""Table 5 and Figure 6 (`figures: [{kind: ood, plans: 32}]`): the compositional OOD task.

Read from results only. The numbers are episode columns the maze family adds on maps with
`optimal_paths` (`hdbench/families/maze/episode_extras.py`): `reached` (success: the goal
reached within the episode), `plan_cosine` and `plan_mse` (each open-loop plan against the
task's optimal expert paths, averaged over those paths). Table 5 pools every final-budget
episode of a planner (its plans over all test tasks, all training seeds); the paper's values
sit beside ours (the suite's `paper:` rows `success`, `cosine`, `mse`). Figure 6 draws the
first `plans` saved plans of each planner over the map.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from hdbench import families
from hdbench.report.plots import fitted_suptitle
from hdbench.report.section import Section
from hdbench.report.tables import Selection, fmt, md_table
from hdbench.results import ResultStore
from hdbench.stats import mean_se
from hdbench.suites import LoadedSuite

# (paper row id, title, episode column, scale, digits)
METRICS = (
    ("success", "Success rate (%)", "reached", 100.0, 1),
    ("cosine", "Cosine similarity", "plan_cosine", 1.0, 3),
    ("mse", "Deviation (MSE)", "plan_mse", 1.0, 1),
)
DEFAULT_PLANS = 32


def figure_spec(loaded: LoadedSuite):
    """The suite's `ood` figure entry, or None."""
    return next((f for f in loaded.suite.figures if f.kind == "ood"), None)


def ood_envs(loaded: LoadedSuite, final: pd.DataFrame) -> list[str]:
    """The suite's envs whose final episodes carry plan scores (maps with `optimal_paths`)."""
    if "plan_cosine" not in final.columns:
        return []
    has = final.groupby("env")["plan_cosine"].apply(lambda x: x.notna().any())
    return [e for e in loaded.suite.envs if bool(has.get(e, False))]


def _columns(loaded: LoadedSuite, final: pd.DataFrame, env: str) -> list[str]:
    """Planner columns, then reference rows that ran on `env` (success only: no plans)."""
    ran = set(final.loc[final["env"] == env, "label"])
    return [c for c in loaded.suite.columns() if c in ran or c in _planners(loaded)]


def _planners(loaded: LoadedSuite) -> list[str]:
    return [b.label for b in loaded.suite.baselines]


def metric_table(loaded: LoadedSuite, final: pd.DataFrame, env: str) -> pd.DataFrame:
    """Long table: one row per (metric, column) with mean, se, n (episodes with the metric)
    and the paper's value (success in %)."""
    rows = []
    for metric, title, column, scale, _ in METRICS:
        paper = loaded.suite.paper.get(metric, {})
        for label in _columns(loaded, final, env):
            at = final[(final["env"] == env) & (final["label"] == label)]
            x = at[column].dropna().astype(float).to_numpy() if column in at else np.array([])
            mean, se = mean_se(x) if len(x) else (math.nan, math.nan)
            value = paper.get(label)
            rows.append(
                {
                    "metric": metric,
                    "title": title,
                    "column": label,
                    "mean": scale * mean,
                    "se": scale * se,
                    "n": len(x),
                    # The suite states success as a fraction, like `reached`.
                    "paper": scale * value.mean if value else math.nan,
                }
            )
    return pd.DataFrame(rows)


def to_markdown(loaded: LoadedSuite, table: pd.DataFrame) -> str:
    """Table 5's layout: a row per metric, each column ours then the paper's beside it."""
    labels = list(dict.fromkeys(table["column"]))
    with_paper = {c for c in labels if table.loc[table["column"] == c, "paper"].notna().any()}
    head = ["Metric"]
    for c in labels:
        head += [c] + ([f"{c} (paper)"] if c in with_paper else [])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for metric, title, _, _, digits in METRICS:
        cells = [title]
        for c in labels:
            r = table[(table["metric"] == metric) & (table["column"] == c)].iloc[0]
            cells.append(fmt(r["mean"], r["se"], digits) + (f" (n {r['n']})" if r["n"] else ""))
            if c in with_paper:
                cells.append(fmt(r["paper"], math.nan, digits))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def task_table(loaded: LoadedSuite, final: pd.DataFrame, env: str) -> pd.DataFrame:
    """Per test task and planner: episodes, success (%), mean cosine and MSE, and how the
    task's optimal paths were cut to the plans' length (plan length, mean stopping radius,
    paths resampled)."""
    at = final[(final["env"] == env) & final["label"].isin(_planners(loaded))]
    if at.empty or "task" not in at:
        return pd.DataFrame()
    rows = []
    for label in _planners(loaded):
        for task, sub in at[at["label"] == label].groupby("task", sort=True):
            rows.append(
                {
                    "task": task,
                    "planner": label,
                    "episodes": len(sub),
                    "success %": 100.0 * sub["reached"].astype(float).mean(),
                    "cosine": sub["plan_cosine"].mean(),
                    "MSE": sub["plan_mse"].mean(),
                    "plan length": int(sub["plan_length"].max()),
                    "stop radius": sub["ref_radius"].mean(),
                    "paths resampled": int(sub["ref_resampled"].max()),
                }
            )
    return pd.DataFrame(rows)


def plans_figure(
    loaded: LoadedSuite, sel: Selection, results_dir: Path, out_dir: Path, env: str, n: int
) -> Path | None:
    """Figure 6: each planner's first `n` saved plans at its full budget (lowest training
    seed) over the map, coloured by test task; start o, goal *. None without saved plans."""
    store = ResultStore(results_dir)
    rec = sel.records
    if rec.empty:
        return None
    panels = []
    for label in _planners(loaded):
        sub = rec[(rec["env"] == env) & (rec["label"] == label)].sort_values("seed")
        if sub.empty:
            continue
        key = sub.iloc[0]["key"]
        plans = store.plans(key)
        if plans:
            updates = max(plans)
            # The saved plans are the evaluation's first episodes, in order: their rows say
            # which task each belongs to.
            eps = sel.episodes[sel.episodes["cell_key"] == key]
            eps = eps[eps["updates"] == updates]
            tasks = eps.sort_values("episode")["task"].tolist()
            panels.append((label, updates, plans[updates], tasks))
    if not panels:
        return None
    spec = families.env_spec(env)
    family = families.create(spec.family)
    fig, axes = plt.subplots(1, len(panels), figsize=(3.3 * len(panels), 3.4), squeeze=False)
    names = sorted({t for *_, tasks in panels for t in tasks})
    for ax, (label, updates, saved, tasks) in zip(axes[0], panels, strict=True):
        family.draw(ax, env)
        starts, goals, plans = saved["starts"][:n], saved["goals"][:n], saved["plans"][:n]
        for i, (s, g, p) in enumerate(zip(starts, goals, plans, strict=True)):
            color = f"C{names.index(tasks[i]) % 10}" if i < len(tasks) else "C0"
            ax.plot(p[:, 0], p[:, 1], lw=0.8, alpha=0.6, color=color)
            ax.plot(*s[:2], "o", ms=3, color=color)
            ax.plot(*g[:2], "*", ms=8, color=color, mec="k", mew=0.4)
        ax.set_title(f"{label} ({len(plans)} plans, {updates:,} updates)", fontsize=8)
    fitted_suptitle(fig, f"{spec.title}: sampled plans, coloured by test task (start o, goal *)")
    fig.tight_layout()
    path = out_dir / f"ood_plans_{env}.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def section(loaded: LoadedSuite, sel: Selection, results_dir: Path, out_dir: Path) -> Section:
    """The `Table 5` section, its CSV tables and its Figure 6; empty without an ood figure."""
    spec = figure_spec(loaded)
    if spec is None:
        return Section()
    envs = ood_envs(loaded, sel.final)
    lines = ["## Table 5: compositional OOD task", ""]
    if not envs:
        return Section(lines=lines + ["_No finished cell with plan scores yet._", ""])
    csvs: list[tuple[str, pd.DataFrame]] = []
    figures: list[tuple[str, Path]] = []
    for env in envs:
        table = metric_table(loaded, sel.final, env)
        tasks = task_table(loaded, sel.final, env)
        csvs += [(f"table_ood_{env}.csv", table), (f"table_ood_tasks_{env}.csv", tasks)]
        lines += [
            f"**{families.env_spec(env).title}** (`{env}`), final budget, pooled over test tasks "
            "and training seeds: mean ± s.e. over episodes (n). Success: the goal reached "
            "within the episode (D4RL's 0.5 radius). Cosine similarity and deviation (MSE): "
            "each episode's open-loop plan against its task's optimal paths (the noise-free "
            "expert, stopped at the radius that makes its path as long as the plan), averaged "
            "over those paths; positions in D4RL's (row, col) frame, MSE summed over the "
            "plan's steps and both coordinates (`hdbench/families/maze/plan_metrics.py`). "
            f"Paper: {loaded.suite.paper_source or 'Table 5'}.",
            "",
            to_markdown(loaded, table),
            "",
        ]
        if not tasks.empty:
            lines += [
                "Per test task (`start cell > goal cell`); `stop radius`: the mean radius at "
                "which the optimal paths were cut to the plan's length; `paths resampled`: of "
                "the task's paths, those that had already arrived and were interpolated "
                "instead.",
                "",
                md_table(tasks, _ood_number),
                "",
            ]
        path = plans_figure(loaded, sel, results_dir, out_dir, env, spec.plans or DEFAULT_PLANS)
        if path is not None:
            figures.append(("Figure 6: sampled plans", path))
    return Section(lines=lines, files=csvs, figures=figures)


def _ood_number(column: str, v: float) -> str:
    # Cosines and MSEs are small: three significant digits; step counts one decimal.
    return f"{v:.3g}" if abs(v) < 10 else f"{v:.1f}"
