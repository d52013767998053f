"""What a suite's finished cells cost: training and evaluation seconds per cell and component,
each model's training compute counted once, totals per planner, the machines they ran on, and
the text that says what the totals count."""

from __future__ import annotations

import json

import pandas as pd

from hdbench.report.tables import Selection


def training_cost(sel: Selection) -> pd.DataFrame:
    """Per planner cell and component: updates, where the last run resumed from (= updates when
    the model was trained by another cell, e.g. Multi2D reusing Maze2D's), seconds per 100
    updates, final loss, J's updates and held-out loss where it has a J, the cell's wall
    time."""
    rec = sel.records
    if rec.empty or "train_seconds" not in rec:
        return pd.DataFrame()
    rec = rec[rec["kind"] == "planner"]
    comps = sorted({c.split(".")[1] for c in rec.columns if c.startswith("train.")})
    rows = []
    for _, r in rec.sort_values(["label", "env", "seed"]).iterrows():
        for comp in comps:
            if pd.isna(r.get(f"train.{comp}.updates")):
                continue
            row = {
                "baseline": r["label"],
                "env": r["env"],
                "seed": r["seed"],
                "component": comp,
                "updates": r.get(f"train.{comp}.updates"),
                "resumed from": r.get(f"train.{comp}.resumed_from"),
                "s / 100 updates": r.get(f"train.{comp}.sec_per_100_updates"),
                "final loss": r.get(f"train.{comp}.final_loss"),
            }
            if pd.notna(r.get(f"train.{comp}.val_loss")):
                # The diffusion loss on the held-out last steps of each episode (val_fraction).
                row["held-out loss"] = r.get(f"train.{comp}.val_loss")
            if pd.notna(r.get(f"train.{comp}.value_updates")):
                # The return model J (reward tasks): its budget and its loss on held-out
                # windows, in return units (the paper's Table 4 metric).
                row["J updates"] = r.get(f"train.{comp}.value_updates")
                row["J held-out loss"] = r.get(f"train.{comp}.value_val_loss")
            row["cell train s"] = r.get("train_seconds")
            row["cell eval s"] = r.get("eval_seconds")
            rows.append(row)
    return pd.DataFrame(rows)


def model_train_seconds(sel: Selection) -> dict[str, float]:
    """Per finished planner cell (key): the training compute of the component models it is
    the first cell (in suite order) to use, each = updates x its measured seconds per update.

    Counted from the models rather than the cells' wall time, so a model trained by another
    cell, by `--train-only` or across several resumed processes is counted once, wherever it
    was trained. The rate excludes the first few updates and checkpoint writing."""
    rec = sel.records
    out: dict[str, float] = {}
    if rec.empty or "train_keys" not in rec:
        return out
    by_key = rec.set_index("key")
    seen: set[str] = set()
    for cell in sel.cells:
        if cell.kind != "planner" or cell.key not in by_key.index:
            continue
        row = by_key.loc[cell.key]
        total = 0.0
        for comp, model in json.loads(row.get("train_keys") or "{}").items():
            if model in seen:
                continue
            seen.add(model)
            for prefix in ("", "value_"):
                updates = pd.to_numeric(row.get(f"train.{comp}.{prefix}updates"), errors="coerce")
                rate = pd.to_numeric(
                    row.get(f"train.{comp}.{prefix}sec_per_100_updates"), errors="coerce"
                )
                if pd.notna(updates) and pd.notna(rate):
                    total += float(updates) * float(rate) / 100
        out[cell.key] = total
    return out


def cost_totals(sel: Selection) -> pd.DataFrame:
    """Per planner label (suite order), then `Total`: finished cells, their summed wall
    seconds of training (in those cells) and evaluation, the training compute of their models
    (`model_train_seconds`: each model once), and core-hours = (model training + evaluation)
    seconds / 3600 (one thread per process)."""
    rec = sel.records
    if rec.empty or "train_seconds" not in rec:
        return pd.DataFrame()
    rec = rec[rec["kind"] == "planner"]
    models = model_train_seconds(sel)
    rows = []
    for label in planner_labels(sel):
        sub = rec[rec["label"] == label]
        if sub.empty:
            continue
        rows.append(_cost_row(label, sub, models))
    if not rows:
        return pd.DataFrame()
    rows.append(_cost_row("Total", rec, models))
    return pd.DataFrame(rows)


def planner_labels(sel: Selection) -> list[str]:
    """Planner labels in the suite's order."""
    return list(dict.fromkeys(c.label for c in sel.cells if c.kind == "planner"))


def copied_from(sel: Selection) -> tuple[int, list[str]]:
    """How many finished planner cells were copied from another suite's results, and which."""
    rec = sel.records
    if rec.empty or "reused_from" not in rec:
        return 0, []
    src = rec.loc[rec["kind"] == "planner", "reused_from"].dropna()
    return len(src), sorted(set(src))


def _cost_row(label: str, rec: pd.DataFrame, models: dict[str, float]) -> dict:
    def seconds(col: str) -> float:
        return (
            float(pd.to_numeric(rec[col], errors="coerce").fillna(0).sum()) if col in rec else 0.0
        )

    train, ev = seconds("train_seconds"), seconds("eval_seconds")
    model = float(sum(models.get(k, 0.0) for k in rec["key"]))
    return {
        "planner": label,
        "cells": len(rec),
        "train s": train,
        "model train s": model,
        "eval s": ev,
        "core-hours": (model + ev) / 3600,
    }


def machines_line(records: pd.DataFrame) -> str:
    """`Machines: ...`: how many finished cells ran on each machine their records name (and,
    for cells re-evaluated on another machine, where their training ran); '' when no record
    names one, as in results from before cells recorded it. Seconds compare only within one."""
    if records.empty or "machine" not in records:
        return ""
    done = records[records["status"] == "finished"] if "status" in records else records
    counts: dict[tuple[str, str], int] = {}
    for _, r in done.iterrows():
        ran = r.get("machine") if isinstance(r.get("machine"), str) else ""
        counts[(ran, "")] = counts.get((ran, ""), 0) + 1
        trained = r.get("train_machine")
        if isinstance(trained, str) and trained != ran:
            key = (trained, " of their training, re-evaluated elsewhere")
            counts[key] = counts.get(key, 0) + 1
    parts = [
        (f"`{name}`" if name else "not recorded") + f" ({n} cell{'s' if n != 1 else ''}{role})"
        for (name, role), n in counts.items()
    ]
    return "Machines (seconds compare only within one): " + ", ".join(parts) if parts else ""


def cost_text(sel: Selection, cost: pd.DataFrame) -> str:
    """What the totals count: reuse within the suite, partial resumes, copies from another
    suite; every count comes from the records."""
    rec = sel.records[sel.records["kind"] == "planner"]
    text = (
        "Per planner: `train s` and `eval s`, its cells' wall seconds of training and evaluation "
        "(each cell once; the per-cell table below repeats a cell's seconds on each of its "
        "component rows); `model train s`, the training compute of the models those cells are "
        "the first to use (updates x the model's measured seconds per update, each model once, "
        "wherever it was trained: in the cell, in another process, by `--train-only`); "
        "core-hours = (model train + eval) seconds / 3600 (the runs use one thread per process). A "
        "model reused by another cell (Multi2D reusing Maze2D's; `resumed from` = updates) costs "
        "that cell nothing but loading it, so the totals count each training once."
    )
    partial = 0
    if not cost.empty:
        partial = int(((cost["resumed from"] > 0) & (cost["resumed from"] < cost["updates"])).sum())
    if partial:
        text += (
            f" {partial} component run(s) resumed from an earlier run's checkpoint "
            "(0 < `resumed from` < updates); their cells record only the last run's seconds, so "
            "the totals are a lower bound."
        )
    copied, sources = copied_from(sel)
    if copied:
        text += (
            f" {copied} of these {len(rec)} planner cells were copied from the results of "
            + ", ".join(f"`{s}`" for s in sources)
            + " (`reused_from`): their seconds were spent there, not again for this suite."
        )
    return text
