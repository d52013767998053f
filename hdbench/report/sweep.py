"""The sweep section of a suite's report (suites with a `sweep:` section whose study has run).

Read from results only: `results/<suite>-sweep/trials.csv` and `trial_curves.csv` (the Optuna
study as tables, written by `hdbench sweep` after every trial) and the finished trials' episodes
under the same folder. It lists every trial (its choices, state, score at each evaluation
checkpoint, final score with its s.e.), names the best completed trial, counts the pruned ones
(stopped at a checkpoint, or unable to run), and says how many updates pruning saved against
training every trial that ran to its full budget. A proposal that repeated an earlier trial's
choices (`repeat_of`) reused that trial's result: it is counted, not listed.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from hdbench.report.plots import budget_axis
from hdbench.report.section import Section
from hdbench.report.tables import fmt, md_table
from hdbench.results import KEY_DTYPES, SWEEP_CURVES_FILE, SWEEP_TRIALS_FILE, ResultStore
from hdbench.stats import mean_se
from hdbench.suites import LoadedSuite
from hdbench.suites.cells import resolve_config

METRIC = "score_mean"


def sweep_dir(loaded: LoadedSuite, results_root: Path) -> Path:
    """Where `hdbench sweep` keeps this suite's trials (`results/<suite>-sweep/`)."""
    return Path(results_root) / f"{loaded.name}-sweep"


def _budget(loaded: LoadedSuite) -> int:
    """The training budget of the sweep's baseline on its env (every trial's, unless the space
    itself varies `train_steps`)."""
    spec = loaded.suite.sweep
    assert spec is not None
    base = next(b for b in loaded.suite.baselines if b.label == spec.baseline)
    return resolve_config(loaded, base, spec.env, spec.seed).train_steps


def _read_trials(folder: Path) -> tuple[pd.DataFrame, int]:
    """trials.csv without the proposals that repeated an earlier trial -> (trials, repeats)."""
    trials = pd.read_csv(
        folder / SWEEP_TRIALS_FILE, keep_default_na=False, na_values=[""], dtype=KEY_DTYPES
    )
    if "repeat_of" not in trials.columns:  # a study exported before repeats were marked
        return trials, 0
    repeat = trials["repeat_of"].notna()
    return trials[~repeat].reset_index(drop=True), int(repeat.sum())


def trials_table(loaded: LoadedSuite, folder: Path) -> pd.DataFrame:
    """One row per trial: its choices, state, score (`score_mean`) at each checkpoint as
    columns named by updates, `final` (mean ± s.e. over the finished cell's episodes, else –)
    and `note` (where it was pruned, or why it could not run). Empty without a study."""
    trials_path = folder / SWEEP_TRIALS_FILE
    if loaded.suite.sweep is None or not trials_path.is_file():
        return pd.DataFrame()
    space = list(loaded.suite.sweep.space)
    trials, _ = _read_trials(folder)
    curves_path = folder / SWEEP_CURVES_FILE
    curves = (
        pd.read_csv(curves_path)
        if curves_path.is_file()
        else pd.DataFrame(columns=["trial", "updates", METRIC])
    )
    steps = sorted(int(u) for u in curves["updates"].unique())
    store = ResultStore(folder)
    rows = []
    for t in trials.itertuples(index=False):
        row = {"trial": int(t.trial), **{k: getattr(t, k) for k in space}, "state": t.state}
        mine = curves[curves["trial"] == t.trial].set_index("updates")[METRIC]
        for u in steps:
            row[str(u)] = fmt(float(mine[u]), None) if u in mine.index else "–"
        final = "–"
        key = t.cell_key if isinstance(t.cell_key, str) else ""
        if t.state == "COMPLETE" and key:
            eps = store.episodes(key)
            if eps is not None and not eps.empty:
                last = eps[eps["updates"] == eps["updates"].max()]
                mean, se = mean_se(last["score"])
                final = fmt(mean, se)
        row["final"] = final
        retry_of = getattr(t, "retry_of", None)
        retried = pd.notna(retry_of) if retry_of is not None else False
        # Optuna numbers every retry by the first killed trial: the next one in that chain.
        first = retry_of if retried else t.trial
        later = trials.get("retry_of", pd.Series(dtype=float)) == first
        retries = trials.loc[later & (trials["trial"] > t.trial), "trial"]
        notes = []
        if t.state == "PRUNED" and pd.notna(t.pruned_at):
            notes.append(f"pruned at {int(t.pruned_at)} updates")
        elif t.state == "PRUNED":
            notes.append(f"could not run: {_reason(str(t.pruned_because))}")
        elif t.state == "FAIL":
            notes.append("failed or killed")
        if len(retries):
            notes.append(f"re-run as #{int(retries.iloc[0])}")
        if retried:
            notes.append(f"re-runs killed #{int(retry_of)}{_resumed(store, key, t.state)}")
        row["note"] = "; ".join(notes)
        rows.append(row)
    return pd.DataFrame(rows)


def _resumed(store: ResultStore, key: str, state: str) -> str:
    """How a retry that ran its cell started: from the killed trial's checkpoints (its record's
    `resumed_from`, the first stage's), or from 0 where no checkpoint of it was kept."""
    record = store.record(key) if key and state in ("COMPLETE", "PRUNED") else None
    if record is None:
        return ""
    starts = [int(c.get("resumed_from") or 0) for c in record.get("train_report", {}).values()]
    if any(starts):
        return f", resuming its models at {max(starts)} updates"
    return ", training from 0 (no checkpoint of it was kept)"


def _reason(error: str) -> str:
    """A config error without its location and advice: `K=7 does not fit horizon=120`."""
    return re.split(r"\] on [^:]+: ", error, maxsplit=1)[-1].split(" (", 1)[0]


def summary(loaded: LoadedSuite, folder: Path) -> dict[str, object]:
    """Counts for the section's text: trials, completed, pruned at a checkpoint, unable to
    run, failed, running (when the study was exported), the best completed trial (row of
    trials.csv or None), the updates trained (per distinct cell) against those a sweep without
    pruning would train, and `repeats`: proposals that repeated a tried choice (in none of the
    other counts)."""
    trials, repeats = _read_trials(folder)
    budget = _budget(loaded)
    complete = trials[trials["state"] == "COMPLETE"]
    at_checkpoint = trials[(trials["state"] == "PRUNED") & trials["pruned_at"].notna()]
    unable = trials[(trials["state"] == "PRUNED") & trials["pruned_at"].isna()]
    best = complete.loc[complete["value"].idxmax()] if not complete.empty else None
    # Per distinct cell: a choice proposed twice trains once (the second trial finds it done),
    # and a pruned cell that a later trial finished counts once, at the full budget.
    reached: dict[str, int] = {}
    for t in at_checkpoint.itertuples():
        reached[str(t.cell_key)] = max(reached.get(str(t.cell_key), 0), int(t.pruned_at))
    for t in complete.itertuples():
        reached[str(t.cell_key)] = budget
    ran = len(reached)
    trained = sum(reached.values())
    return {
        "trials": len(trials),
        "complete": len(complete),
        "pruned_at_checkpoint": len(at_checkpoint),
        "unable": len(unable),
        "failed": int((trials["state"] == "FAIL").sum()),
        "running": int((trials["state"] == "RUNNING").sum()),
        "repeats": repeats,
        "best": best,
        "budget": budget,
        "updates_trained": trained,
        "updates_unpruned": ran * budget,
    }


STATE_WORDS = {"PRUNED": "pruned", "FAIL": "failed", "RUNNING": "running when exported"}


def _trial_label(t: Any, space: list[str], has_curve: bool) -> str:
    """`#7 K=5, kernel_size=5 (pruned)`; a trial with no curve says it reached no checkpoint."""
    label = f"#{t.trial} " + ", ".join(f"{k}={getattr(t, k)}" for k in space)
    words = [STATE_WORDS[t.state]] if t.state in STATE_WORDS else []
    if not has_curve:
        words.append("no checkpoint scored")
    return label + (f" ({', '.join(words)})" if words else "")


def curves_figure(loaded: LoadedSuite, folder: Path, path: Path) -> Path | None:
    """The sweep's curves (`curves_plot`) as a PNG at `path`; None without curves."""
    fig = curves_plot(loaded, folder)
    if fig is None:
        return None
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def curves_plot(loaded: LoadedSuite, folder: Path) -> plt.Figure | None:
    """Score against updates (log-2 axis, as the budget curves) for every trial; pruned trials
    dashed, the best bold. Every trial of the trials table has a legend entry, those that
    scored no checkpoint (failed, or still running) included, so legend and table agree. The
    caller saves and closes the figure."""
    curves_path = folder / SWEEP_CURVES_FILE
    if not curves_path.is_file():
        return None
    curves = pd.read_csv(curves_path)
    if curves.empty:
        return None
    trials, _ = _read_trials(folder)
    info = summary(loaded, folder)
    best = None if info["best"] is None else int(info["best"]["trial"])
    space = list(loaded.suite.sweep.space) if loaded.suite.sweep else []
    fig, ax = plt.subplots(figsize=(9.6, 4.6))
    # More trials than the default cycle's 10 colours: tab20's 10 dark shades, then its 10
    # light ones (in its own order a trial's neighbour would be its pale twin); then markers.
    tab20 = plt.get_cmap("tab20").colors
    colours = tab20[0::2] + tab20[1::2]
    markers = "osD^v<>ph*"
    budget_axis(ax, [int(u) for u in curves["updates"].unique()])
    for i, t in enumerate(trials.itertuples(index=False)):
        mine = curves[curves["trial"] == t.trial].sort_values("updates")
        style = {
            "color": colours[i % len(colours)],
            "marker": markers[(i // len(colours)) % len(markers)],
            "linestyle": "--" if t.state == "PRUNED" else "-",
            "linewidth": 2.5 if t.trial == best else 1.2,
            "label": _trial_label(t, space, not mine.empty),
        }
        # A trial without a curve draws nothing but keeps its legend entry.
        ax.plot(mine["updates"], mine[METRIC], **style)
    ax.set_xlabel("updates (log scale)" if ax.get_xscale() == "log" else "updates")
    ax.set_ylabel("mean score")
    ax.set_title(f"{loaded.name} sweep: {loaded.suite.sweep.baseline} on {loaded.suite.sweep.env}")
    ax.grid(alpha=0.3)
    # Beside the axes: one entry per trial would cover the curves inside them.
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.tight_layout()
    return fig


def section(loaded: LoadedSuite, results_root: Path, out_dir: Path, rel: str) -> Section:
    """The report's `Sweep` lines, its CSV table and figure; empty for a suite without a
    sweep or whose study has not run. `rel`: the sweep folder as the report names it."""
    spec = loaded.suite.sweep
    folder = sweep_dir(loaded, results_root)
    table = trials_table(loaded, folder)
    if spec is None or table.empty:
        return Section()
    info = summary(loaded, folder)
    space = ", ".join(f"{k} ∈ {{{', '.join(map(str, v))}}}" for k, v in spec.space.items())
    pruner = (
        "none (every trial trains to its full budget)"
        if spec.pruner == "none"
        else f"median (from the {spec.prune_startup_trials + 1}th trial on, past "
        f"{spec.prune_warmup:.0%} of the budget, never at the full budget)"
    )
    best = info["best"]
    if best is None:
        best_line = "- Best trial: none completed yet."
    else:
        choice = ", ".join(f"{k} = {best[k]}" for k in spec.space)
        final = table.loc[table["trial"] == int(best["trial"]), "final"].iloc[0]
        best_line = f"- Best trial: #{int(best['trial'])} ({choice}), score {final}."
    first_seed = spec.validation_seed(loaded.suite.eval_seed)
    saved = info["updates_unpruned"] - info["updates_trained"]
    share = saved / info["updates_unpruned"] if info["updates_unpruned"] else 0.0
    lines = [
        "## Sweep",
        "",
        f"Optuna study `{loaded.name}-sweep`: {spec.baseline} on {spec.env}, training seed "
        f"{spec.seed}, over {space}; TPE sampler (seed {spec.seed}; worker i of a parallel sweep: "
        f"{spec.seed} + 1000 (i + 1)); objective `{METRIC}` (the "
        f"mean score at the full budget of {info['budget']} updates, maximised) on validation "
        f"episodes (env seeds from {first_seed:,}, none of them the episodes this report's "
        f"tables show); pruner "
        f"{pruner}. Rendered from `{rel}/{SWEEP_TRIALS_FILE}` and `{rel}/{SWEEP_CURVES_FILE}`; "
        f"run with `hdbench sweep {loaded.name}`.",
        "",
        f"- Trials: {info['trials']}: {info['complete']} completed, "
        f"{info['pruned_at_checkpoint']} pruned at a checkpoint, {info['unable']} could not "
        f"run (pruned before training), {info['failed']} failed"
        + (f", {info['running']} still running when exported" if info["running"] else "")
        + (
            f"; besides them, {info['repeats']} "
            + ("proposal" if info["repeats"] == 1 else "proposals")
            + " repeated a tried choice and reused its result (not listed)."
            if info["repeats"]
            else "."
        ),
        best_line,
        f"- Updates trained: {info['updates_trained']} of the {info['updates_unpruned']} that "
        f"the distinct configs which ran would train without pruning ({share:.0%} saved).",
        "",
        "Score at each evaluation checkpoint (updates) as Optuna received it; `final`: mean ± "
        "s.e. over the finished cell's episodes.",
        "",
        md_table(table),
        "",
    ]
    figures = []
    path = curves_figure(loaded, folder, out_dir / "sweep_curves.png")
    if path is not None:
        figures.append(("Sweep: score along the budget, per trial", path))
    return Section(lines=lines, files=[("sweep_trials.csv", table)], figures=figures)
