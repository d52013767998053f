"""Table 4 (`figures: [{kind: guidance, lower: [[HD-DA, HD]]}]`): how well the return model J
that guides a planner's high level is learned, beside the score it guides to.

Read from results only: each finished planner cell's train report holds its high-level (or, for
Diffuser, dense) component's J loss on held-out windows (`value_val_fraction` of the window
starts), in return units, as the paper's Table 4 reports it. Per row the loss is averaged over
the row's envs and training seeds; the paper's values sit beside ours (the suite's `paper:` rows
named `j_loss.<row id>`). Each `lower` pair [a, b] is the claim that a's J loss is below b's
on that row, with a paired bootstrap interval over the held-out windows both J's scored
(`results/<suite>/value_errors/`; see `lower_table`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from hdbench.report.claims import VERDICTS, mean_of_means_ci
from hdbench.report.claims import verdict as claims_verdict
from hdbench.report.section import Section
from hdbench.report.summary import counts_line
from hdbench.report.tables import Selection, md_table
from hdbench.results import ResultStore
from hdbench.suites import LoadedSuite
from hdbench.suites.schema import GUIDANCE_PAPER_PREFIX as PAPER_PREFIX

# The component whose J guides sampling: HD's and SD's high level, Diffuser's only model.
GUIDED_COMPONENTS = ("high", "dense")


def figure_spec(loaded: LoadedSuite):
    """The suite's `guidance` figure entry, or None."""
    return next((f for f in loaded.suite.figures if f.kind == "guidance"), None)


def _losses(sel: Selection) -> pd.DataFrame:
    """label, env, seed, loss: the guided component's J held-out loss of each finished cell."""
    rec = sel.records
    rows = []
    for r in rec.to_dict("records") if not rec.empty else []:
        for comp in GUIDED_COMPONENTS:
            value = r.get(f"train.{comp}.value_val_loss")
            if value is not None and not (isinstance(value, float) and math.isnan(value)):
                rows.append(
                    {"label": r["label"], "env": r["env"], "seed": r["seed"], "loss": value}
                )
                break
    return pd.DataFrame(rows, columns=["label", "env", "seed", "loss"])


def loss_table(loaded: LoadedSuite, sel: Selection, labels: list[str]) -> pd.DataFrame:
    """One row per table row: for each label, our mean J loss (over the row's envs and seeds)
    and the paper's; `–` where no cell has finished."""
    losses = _losses(sel)
    out = []
    for row in loaded.suite.table_rows():
        entry: dict[str, object] = {"row": row.label or row.id}
        paper = loaded.suite.paper.get(f"{PAPER_PREFIX}{row.id}", {})
        for label in labels:
            mine = losses[(losses["label"] == label) & losses["env"].isin(row.envs)]
            complete = set(mine["env"]) == set(row.envs)
            entry[label] = round(float(mine["loss"].mean()), 1) if complete else "–"
            value = paper.get(label)
            entry[f"{label} (paper)"] = value.mean if value is not None else "–"
        out.append(entry)
    return pd.DataFrame(out)


def _window_errors(
    sel: Selection, results_dir: Path | None
) -> dict[tuple[str, str, int], pd.Series]:
    """(label, env, seed) -> the guided component's squared error per held-out window (indexed
    by window start), for the finished cells whose errors are stored."""
    out: dict[tuple[str, str, int], pd.Series] = {}
    rec = sel.records
    if results_dir is None or rec.empty:
        return out
    store = ResultStore(results_dir)
    for r in rec.to_dict("records"):
        frame = store.value_errors(str(r["key"]))
        if frame is None:
            continue
        for comp in GUIDED_COMPONENTS:
            part = frame[frame["component"] == comp]
            if not part.empty:
                errors = part.set_index("window_start")["squared_error"].astype(float)
                out[(str(r["label"]), str(r["env"]), int(r["seed"]))] = errors
                break
    return out


def _paired_windows(
    errors: dict[tuple[str, str, int], pd.Series], a: str, b: str, envs: list, seeds: list[int]
) -> list[np.ndarray] | None:
    """Per env, a's minus b's squared error on the held-out windows both scored, pooled over
    `seeds`; None unless every (env, seed) has both sides' errors on common windows."""
    per_env = []
    for env in envs:
        diffs = []
        for seed in seeds:
            ea, eb = errors.get((a, env, seed)), errors.get((b, env, seed))
            if ea is None or eb is None:
                return None
            common = ea.index.intersection(eb.index)
            if common.empty:
                return None
            diffs.append((ea.loc[common] - eb.loc[common]).to_numpy(dtype=float))
        per_env.append(np.concatenate(diffs))
    return per_env


def lower_table(
    loaded: LoadedSuite, sel: Selection, pairs: list[list[str]], results_dir: Path | None = None
) -> pd.DataFrame:
    """One row per (table row, pair [a, b]): the difference of a's and b's J loss, its paired
    95% interval over held-out windows, the paper's difference, and the verdict on the claim
    that a's loss is below b's (`missing` before both have finished).

    Where both cells stored J's per-window errors (`results/<suite>/value_errors/`), the
    interval is a bootstrap over the windows both J's scored (each env resampled alone, its
    training seeds pooled), and the verdict is reproduced when it lies below 0, not reproduced
    above, inconclusive across. It measures how much the held-out windows decide the
    difference between these trained J's, not how it varies with the training seed. Where a
    cell's errors are not stored, the verdict is the sign of the difference in every training
    seed (inconclusive when the seeds disagree), with no interval."""
    losses = _losses(sel)
    errors = _window_errors(sel, results_dir)
    out = []
    for row in loaded.suite.table_rows():
        paper = loaded.suite.paper.get(f"{PAPER_PREFIX}{row.id}", {})
        for a, b in pairs:
            per_seed, seeds = [], []
            for seed in sorted(set(losses["seed"])):
                at = losses[(losses["seed"] == seed) & losses["env"].isin(row.envs)]
                la = at[at["label"] == a].set_index("env")["loss"]
                lb = at[at["label"] == b].set_index("env")["loss"]
                if set(la.index) == set(row.envs) == set(lb.index):
                    per_seed.append(float(la.mean() - lb.mean()))
                    seeds.append(int(seed))
            pa, pb = paper.get(a), paper.get(b)
            diff = spread = interval = "–"
            windows_ = 0
            if not per_seed:
                verdict = "missing"
            else:
                diff = f"{sum(per_seed) / len(per_seed):+.1f}"
                spread = f"[{min(per_seed):+.1f}, {max(per_seed):+.1f}]"
                paired = _paired_windows(errors, a, b, list(row.envs), seeds)
                if paired is not None:
                    value, low, high = mean_of_means_ci(paired)
                    windows_ = sum(len(d) for d in paired)
                    diff, interval = f"{value:+.1f}", f"[{low:+.1f}, {high:+.1f}]"
                    # The claim is a's loss below b's: a negative difference.
                    verdict = claims_verdict(-high, -low)
                elif all(d < 0 for d in per_seed):
                    verdict = "reproduced"
                elif all(d > 0 for d in per_seed):
                    verdict = "not reproduced"
                else:
                    verdict = "inconclusive"
            out.append(
                {
                    "row": row.label or row.id,
                    "claim": f"{a}'s J loss < {b}'s",
                    "ours: difference": diff,
                    "95% CI (paired windows)": interval,
                    "held-out windows": windows_ or "–",
                    "training seeds": len(per_seed),
                    "seeds' range": spread,
                    "paper: difference": (
                        f"{pa.mean - pb.mean:+.1f}" if pa is not None and pb is not None else "–"
                    ),
                    "verdict": verdict,
                }
            )
    return pd.DataFrame(out)


def section(loaded: LoadedSuite, sel: Selection, results_dir: Path | None = None) -> Section:
    """The report's Table 4 lines, its CSV tables, and the count of the J-loss claims (one
    `verdict` per `lower` pair and row) for the Summary; empty for suites without a
    `guidance` figure."""
    spec = figure_spec(loaded)
    if spec is None:
        return Section()
    labels = spec.labels or [b.label for b in loaded.suite.baselines]
    pairs = spec.lower or []
    losses = loss_table(loaded, sel, labels)
    lower = lower_table(loaded, sel, pairs, results_dir)
    lines = [
        "## Guidance function (Table 4)",
        "",
        "The return model J's loss on held-out windows (the `value_val_fraction` of window "
        "starts it never trains on), in return units, for the component whose J guides "
        "sampling (HD's and SD's high level, Diffuser's model); mean over each row's datasets "
        "and training seeds. The score it guides to is the Table above. The paper's losses "
        "were measured on D4RL's data with its J; ours on this suite's data, so compare "
        "directions and ratios, not magnitudes.",
        "",
        # J's losses are read to one decimal, as the paper prints them.
        md_table(losses, lambda _column, value: f"{value:.1f}"),
        "",
    ]
    if not lower.empty:
        lines += [
            "Claims on J's loss, as the paper's Table 4 reads (dense actions lower it). The "
            "difference is the first planner's loss minus the second's; its 95% interval is a "
            "paired bootstrap over the held-out windows both J's scored (scipy, percentile, "
            "each dataset resampled alone, training seeds pooled): reproduced when it lies "
            "below 0, not reproduced when above, inconclusive when it holds 0. It says how "
            "much the choice of held-out windows (and the noise level each is scored at) "
            "decides the difference between these trained J's, not how the difference varies "
            "from one training seed to another (the seeds' range shows that). A row whose cells "
            "did not store per-window errors (`hdbench results value-errors` adds them from the "
            "trained models) has no interval; its verdict is the sign of the difference in every "
            "training seed, inconclusive when the seeds disagree.",
            "",
            md_table(lower),
            "",
        ]
    summary = []
    if not lower.empty:
        summary.append(("guidance", counts_line("J-loss claims", lower, VERDICTS)))
    return Section(
        lines=lines,
        files=[("guidance_loss.csv", losses), ("guidance_lower.csv", lower)],
        summary=summary,
    )
