"""Table 4 (`figures: [{kind: guidance, lower: [[HD-DA, HD]]}]`): how well the return model J
that guides a planner's high level is learned, beside the score it guides to.

Read from results only: each finished planner cell's train report holds its high-level (or, for
Diffuser, dense) component's J loss on held-out windows (`value_val_fraction` of the window
starts), in return units, as the paper's Table 4 reports it. Per row the loss is averaged over
the row's envs and training seeds; the paper's values sit beside ours (the suite's `paper:` rows
named `j_loss.<row id>`). Each `lower` pair [a, b] is the claim that a's J loss is below b's
on that row: one number per training seed, so the verdict is the sign of the difference in
every seed (reproduced / not reproduced; inconclusive when the seeds disagree), with the seeds'
range, not a bootstrap interval.
"""

from __future__ import annotations

import math

import pandas as pd

from hdbench.report.tables import Selection, md_table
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


def lower_table(loaded: LoadedSuite, sel: Selection, pairs: list[list[str]]) -> pd.DataFrame:
    """One row per (table row, pair [a, b]): the per-seed differences' mean and range, the
    paper's difference, and the verdict on the claim that a's loss is below b's (`reproduced`
    when below for every training seed, `not reproduced` when above for every seed,
    `inconclusive` when the seeds disagree, `missing` before both have finished)."""
    losses = _losses(sel)
    out = []
    for row in loaded.suite.table_rows():
        paper = loaded.suite.paper.get(f"{PAPER_PREFIX}{row.id}", {})
        for a, b in pairs:
            per_seed = []
            for seed in sorted(set(losses["seed"])):
                at = losses[(losses["seed"] == seed) & losses["env"].isin(row.envs)]
                la = at[at["label"] == a].set_index("env")["loss"]
                lb = at[at["label"] == b].set_index("env")["loss"]
                if set(la.index) == set(row.envs) == set(lb.index):
                    per_seed.append(float(la.mean() - lb.mean()))
            pa, pb = paper.get(a), paper.get(b)
            if not per_seed:
                verdict, diff, spread = "missing", "–", "–"
            else:
                diff = f"{sum(per_seed) / len(per_seed):+.1f}"
                spread = f"[{min(per_seed):+.1f}, {max(per_seed):+.1f}]"
                if all(d < 0 for d in per_seed):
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
                    "seeds' range": spread,
                    "training seeds": len(per_seed),
                    "paper: difference": (
                        f"{pa.mean - pb.mean:+.1f}" if pa is not None and pb is not None else "–"
                    ),
                    "verdict": verdict,
                }
            )
    return pd.DataFrame(out)


def section(
    loaded: LoadedSuite, sel: Selection
) -> tuple[list[str], list[tuple[str, pd.DataFrame]], pd.DataFrame]:
    """The report's Table 4 lines, its CSV tables (stem, frame), and the J-loss claims (one
    `verdict` per `lower` pair and row, for the summary); all empty for suites without a
    `guidance` figure."""
    spec = figure_spec(loaded)
    if spec is None:
        return [], [], pd.DataFrame()
    labels = spec.labels or [b.label for b in loaded.suite.baselines]
    pairs = spec.lower or []
    losses = loss_table(loaded, sel, labels)
    lower = lower_table(loaded, sel, pairs)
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
            "Claims on J's loss, as the paper's Table 4 reads (dense actions lower it): "
            "reproduced when the first planner's loss is below the second's for every training "
            "seed, not reproduced when above for every seed, inconclusive when the seeds "
            "disagree (one number per training seed: no interval, so with one seed the verdict "
            "is the sign of one difference).",
            "",
            md_table(lower),
            "",
        ]
    return lines, [("guidance_loss", losses), ("guidance_lower", lower)], lower
