"""Figures (PNG): budget curves (log-2 updates axis), score against a config field (kernel size,
K), plans over mazes."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: reports render on machines without a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FixedFormatter, FixedLocator, NullLocator  # noqa: E402

from hdbench import families  # noqa: E402
from hdbench.report.tables import Selection, score_table  # noqa: E402
from hdbench.results import ResultStore  # noqa: E402
from hdbench.stats import mean_se  # noqa: E402
from hdbench.suites import Figure, LoadedSuite  # noqa: E402


def fitted_suptitle(fig: plt.Figure, text: str) -> None:
    """A figure title wrapped to the figure's width (a one-panel figure is narrower than many
    titles, which would be cut at both edges)."""
    # ~12 characters per inch at 9 points.
    fig.suptitle(textwrap.fill(text, width=max(20, int(12 * fig.get_figwidth()))), fontsize=9)


def _grid(n: int) -> tuple[plt.Figure, np.ndarray]:
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.3 * rows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, axes.flat


def budget_axis(ax: plt.Axes, updates: list[int]) -> None:
    """A log-2 x axis for update counts that double (1k, 2k, 4k, 8k): a linear one crowds the
    early points. Ticks sit at the evaluated counts, labelled with them; no minor ticks. Counts
    that a log axis cannot show (0) keep the axis linear."""
    ticks = sorted({int(u) for u in updates})
    if not ticks or ticks[0] <= 0:
        return
    ax.set_xscale("log", base=2)
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_major_formatter(FixedFormatter([f"{u:,}" for u in ticks]))
    ax.xaxis.set_minor_locator(NullLocator())
    if len(ticks) == 1:  # one point: a span around it, not a zero-width axis
        ax.set_xlim(ticks[0] / 2**0.5, ticks[0] * 2**0.5)


def budget_figure(loaded: LoadedSuite, sel: Selection) -> plt.Figure | None:
    """Score (mean ± s.e. over episodes pooled over seeds) against training updates (log-2 axis),
    one panel per env, one line per planner; reference policies as horizontal lines. The caller
    saves and closes the figure."""
    eps = sel.episodes
    planners = eps[eps["kind"] == "planner"]
    if planners.empty:
        return None
    envs = [e for e in loaded.suite.envs if e in set(eps["env"])]
    labels = [b.label for b in loaded.suite.baselines]
    # One colour per planner across all panels, so a panel missing a planner does not shift them.
    colours = {label: f"C{i % 10}" for i, label in enumerate(labels)}
    fig, axes = _grid(len(envs))
    for ax, env in zip(axes, envs, strict=False):
        sub = planners[planners["env"] == env]
        budget_axis(ax, list(sub["updates"].unique()))
        for label in labels:
            g = sub[sub["label"] == label].groupby("updates")["score"]
            if g.ngroups == 0:
                continue
            updates = [u for u, _ in g]
            stats = np.array([mean_se(x) for _, x in g])
            ax.errorbar(
                updates,
                stats[:, 0],
                yerr=np.nan_to_num(stats[:, 1]),
                marker="o",
                capsize=3,
                label=label,
                color=colours[label],
            )
        refs = eps[(eps["kind"] == "reference") & (eps["env"] == env)]
        for label, g in refs.groupby("label"):
            ax.axhline(g["score"].mean(), ls="--", lw=1, color="gray")
            ax.annotate(
                str(label),
                (ax.get_xlim()[0], g["score"].mean()),
                fontsize=7,
                color="gray",
                va="bottom",
            )
        ax.set_title(families.env_spec(env).title)
        ax.set_xlabel(
            "training updates (log scale)" if ax.get_xscale() == "log" else "training updates"
        )
        ax.set_ylabel("normalised score")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.suptitle(
        f"{loaded.name}: score along the training budget ({loaded.suite.tier} tier)", fontsize=10
    )
    fig.tight_layout()
    return fig


def budget_curves(loaded: LoadedSuite, sel: Selection, path: Path) -> Path | None:
    """The budget figure (`budget_figure`) as a PNG at `path`; None when no planner has
    results."""
    fig = budget_figure(loaded, sel)
    if fig is None:
        return None
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


# Horizontal lines of the other columns (SD, HD): each its own dash and marker, the markers
# staggered along x, so two lines at nearly the same score stay visible and tell apart.
OTHER_STYLES = [("s", (0, (6, 3))), ("^", (0, (2, 2))), ("D", (0, (8, 2, 2, 2))), ("v", "-.")]


def param_title(loaded: LoadedSuite, spec: Figure) -> str:
    """What the figure shows and what each value averages: the suite's table or figure (its
    description), ours over each row's episodes, the paper's as its source says (e.g. averages
    over the three mazes)."""
    suite = loaded.suite
    several = any(len(row.envs) > 1 for row in suite.table_rows())
    ours = (
        "Ours: mean ± s.e. of the score over each row's evaluation episodes at the full budget, "
        "training seeds pooled" + ("; a row of several envs: the mean of its envs' means" if
        several else "")
    )  # fmt: skip
    paper = f"Paper: {suite.paper_source}" if suite.paper_source else "Paper: the suite's values"
    return f"{suite.description or loaded.name}: score against {spec.field}. {ours}. {paper}."


def _other_lines(
    ax: plt.Axes, y: float, span: tuple[float, float], i: int, n: int, paper: bool, **kw
) -> None:
    """A horizontal line at `y` over `span` in the i-th of n other columns' styles (the
    paper's dotted with hollow markers), markers staggered by i (and the paper's by half)."""
    marker, dash = OTHER_STYLES[i % len(OTHER_STYLES)]
    lo, hi = span
    k = 5  # markers per line
    step = (hi - lo) / k if hi > lo else 1.0
    shift = (i + (0.5 if paper else 0.0)) / max(n, 1) * step / 2
    xs = [lo, *(lo + step * (j + 0.25) + shift for j in range(k)), hi]
    ax.plot(
        xs,
        [y] * len(xs),
        ls=":" if paper else dash,
        marker=marker,
        markevery=list(range(1, len(xs) - 1)),
        mfc="none" if paper else None,
        ms=5,
        lw=1.2,
        **kw,
    )


def param_figure(loaded: LoadedSuite, spec: Figure, sel: Selection, path: Path) -> Path | None:
    """The param figure (`param_plot`) as a PNG at `path`; None when nothing has results."""
    fig = param_plot(loaded, spec, sel)
    if fig is None:
        return None
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def param_plot(loaded: LoadedSuite, spec: Figure, sel: Selection) -> plt.Figure | None:
    """Score against a config field (e.g. Figure 3's kernel size), one panel per table row.

    The baselines in `spec.labels` form the line (x = their resolved `spec.field`); other planner
    columns are drawn as horizontal lines, as in the paper; paper values as hollow markers. The
    title says what each value averages (`param_title`). The caller saves and closes it."""
    table = score_table(loaded, sel.final)
    if table["mean"].notna().sum() == 0:
        return None
    labels = spec.labels or [b.label for b in loaded.suite.baselines]
    xs = {}
    for cell in sel.cells:
        if cell.label in labels and cell.config is not None:
            xs[cell.label] = getattr(cell.config, spec.field)
    others = [b.label for b in loaded.suite.baselines if b.label not in labels]
    span = (min(xs.values()), max(xs.values())) if xs else (0.0, 1.0)
    rows = loaded.suite.table_rows()
    fig, axes = _grid(len(rows))
    fig.set_figheight(fig.get_figheight() + 0.7)  # room for the title's three or four lines
    for ax, row in zip(axes, rows, strict=False):
        t = table[table["row"] == row.id].set_index("column")
        order = sorted(labels, key=lambda lab: xs.get(lab, 0))
        x = [xs[lab] for lab in order if lab in xs]
        ax.errorbar(
            x,
            [t.loc[lab, "mean"] for lab in order if lab in xs],
            yerr=[t.loc[lab, "se"] for lab in order if lab in xs],
            marker="o",
            capsize=3,
            label=f"by {spec.field} (ours)",
        )
        paper = [t.loc[lab, "paper_mean"] for lab in order if lab in xs]
        if not all(math.isnan(p) for p in paper):
            ax.plot(x, paper, ls=":", marker="o", mfc="none", color="gray",
                    label=f"by {spec.field} (paper)")  # fmt: skip
        for i, lab in enumerate(others):
            color = f"C{i + 1}"
            for is_paper, col, name in ((False, "mean", lab), (True, "paper_mean", "paper")):
                if not math.isnan(t.loc[lab, col]):
                    label = f"{lab} ({name})" if is_paper else f"{lab} (ours)"
                    _other_lines(ax, t.loc[lab, col], span, i, len(others), is_paper,
                                 color=color, label=label)  # fmt: skip
        if t["mean"].isna().all() and t["paper_mean"].isna().all():
            ax.text(0.5, 0.5, "no results yet", transform=ax.transAxes, ha="center", va="center")
        ax.set_title(row.label or row.id, fontsize=9)
        ax.set_xlabel(spec.field)
        ax.set_ylabel("normalised score")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fitted_suptitle(fig, param_title(loaded, spec))
    fig.tight_layout()
    return fig


def plan_figures(
    loaded: LoadedSuite, sel: Selection, results_dir: Path, out_dir: Path
) -> list[Path]:
    """Per env: each planner's saved plans at its full budget (lowest training seed), drawn over
    the env family's background (maze walls); start o, goal *."""
    paths = []
    store = ResultStore(results_dir)
    records = sel.records
    if records.empty:
        return paths
    planners = records[records["kind"] == "planner"]
    for env in loaded.suite.envs:
        sub = planners[planners["env"] == env]
        labels = [b.label for b in loaded.suite.baselines if b.label in set(sub["label"])]
        panels = []
        for label in labels:
            rec = sub[sub["label"] == label].sort_values("seed").iloc[0]
            plans = store.plans(rec["key"])
            if plans:
                updates = max(plans)
                panels.append((label, updates, plans[updates]))
        if not panels:
            continue
        spec = families.env_spec(env)
        family = families.create(spec.family)
        fig, axes = _grid(len(panels))
        for ax, (label, updates, p) in zip(axes, panels, strict=False):
            family.draw(ax, env)
            _draw_plans(ax, p["starts"], p["goals"], p["plans"])
            ax.set_title(f"{label} ({updates:,} updates)", fontsize=9)
        fig.suptitle(f"{spec.title}: plans (start o, goal *)")
        fig.tight_layout()
        path = out_dir / f"plans_{env}.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths


def _draw_plans(ax: plt.Axes, starts: np.ndarray, goals: np.ndarray, plans: np.ndarray) -> None:
    for i, plan in enumerate(plans):
        ax.plot(plan[:, 0], plan[:, 1], lw=1, alpha=0.8, color=f"C{i % 10}")
        ax.plot(*starts[i, :2], "o", ms=4, color=f"C{i % 10}")
        if goals.shape[-1] >= 2:  # reward tasks have no goal
            ax.plot(*goals[i, :2], "*", ms=9, color=f"C{i % 10}", mec="k", mew=0.5)


def plans_panel(
    family,
    env: str,
    starts: np.ndarray,
    goals: np.ndarray,
    plans: np.ndarray,
    title: str,
    path: Path,
) -> Path:
    """One cell's saved plans over the env's background, as a PNG (the runner logs it to the
    cell's MLflow run). starts: (N, obs_dim), goals: (N, goal_dim), plans: (N, L, obs_dim)."""
    fig, ax = plt.subplots(figsize=(4.2, 3.6))
    family.draw(ax, env)
    _draw_plans(ax, np.asarray(starts), np.asarray(goals), np.asarray(plans))
    ax.set_title(title, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
