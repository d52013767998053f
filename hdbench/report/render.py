"""`hdbench report SUITE`: render `reports/<suite>/` from `results/<suite>/`.

Writes README.md (a summary first: what ran, verdict counts, compute, the suite's caveat; then
tables, claims, figures, differences from the paper's recipe, cell status and training cost),
table.tex, table.csv, claims.csv and floors.csv, and PNG figures. Every number comes from the
results files or the suite file; nothing is typed by hand. Report code reads results only; it
never imports the runner.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from hdbench import families
from hdbench.families.base import DEFAULT_SCALES, ScoreScale
from hdbench.paths import contained, project_root, suite_folder
from hdbench.report import claims as claims_mod
from hdbench.report import coverage as coverage_mod
from hdbench.report import floors as floors_mod
from hdbench.report import guidance as guidance_mod
from hdbench.report import ood as ood_mod
from hdbench.report import plan_stats, plots, tables
from hdbench.report import selection as selection_mod
from hdbench.report import sweep as sweep_mod
from hdbench.report import time_to_score as tts
from hdbench.report.staging import staged
from hdbench.results import load_cells, load_episodes
from hdbench.suites import Cell, LoadedSuite, load_suite, resolve_config


def _rel(path: Path) -> str:
    try:
        return str(Path(path).resolve().relative_to(project_root()))
    except ValueError:
        return str(path)


def budget_summary(cells: list[Cell]) -> str:
    """A one-line budget for captions: updates and T per planner label (from resolved configs)."""
    parts: dict[str, set[str]] = {}
    for c in cells:
        if c.config is None:
            continue
        parts.setdefault(c.label, set()).add(
            f"{c.config.train_steps:,} updates, T={c.config.n_diffusion_steps}"
        )
    return "; ".join(f"{label}: {' / '.join(sorted(v))}" for label, v in parts.items())


def score_scales(loaded: LoadedSuite) -> list[ScoreScale]:
    """The scales of the suite's families, primary first (one family: its own list; several:
    the shared primary, then each family's further scales once)."""
    out: dict[str, ScoreScale] = {}
    for name in dict.fromkeys(families.env_spec(e).family for e in loaded.suite.envs):
        for scale in getattr(families.create(name), "scales", DEFAULT_SCALES):
            out.setdefault(scale.column, scale)
    return list(out.values()) or list(DEFAULT_SCALES)


def _tier_text(loaded: LoadedSuite) -> str:
    """The tier's description for this suite (a family's own where all its envs share one)."""
    return loaded.tier.describe([families.env_spec(e).family for e in loaded.suite.envs])


def caption(loaded: LoadedSuite, sel: tables.Selection, scale: ScoreScale | None = None) -> str:
    """Tier, budget, episodes, seeds, the scale, paper source and the command, from the suite,
    its families and the results."""
    suite = loaded.suite
    scale = scale or score_scales(loaded)[0]
    planner_cells = [c for c in sel.cells if c.kind == "planner"]
    episodes = sorted({c.episodes for c in sel.cells})
    path = _rel(loaded.path)
    text = (
        f"{suite.description or suite.name}. Scale: {scale.title} ({scale.description}). "
        f"Ours: normalised score, mean ± s.e. over "
        f"{'/'.join(map(str, episodes))} evaluation episodes per cell, pooled over training "
        f"seed(s) {', '.join(map(str, suite.seeds))}; tier `{suite.tier}` ({_tier_text(loaded)})"
    )
    if planner_cells:
        text += f"; budget: {budget_summary(planner_cells)}"
    if suite.paper and scale.paper:
        text += f". Paper: {suite.paper_source or 'as reported'}"
        derived = [r.label or r.id for r in suite.table_rows() if r.paper_mean_of_envs]
        if derived:
            text += (
                f"; the paper prints no row {', '.join(derived)}: its paper values there are "
                "the mean of the paper's values on that row's envs"
            )
    return text + f". Reproduce: `hdbench run {path} && hdbench report {path}`."


def recipe_differences(loaded: LoadedSuite) -> pd.DataFrame:
    """Per baseline and env group: every config field whose value differs from the paper
    tier's."""
    if loaded.suite.tier == "paper":
        return pd.DataFrame()
    paper = loaded.model_copy(update={"suite": loaded.suite.model_copy(update={"tier": "paper"})})
    rows = []
    seen = set()
    for baseline in loaded.suite.baselines:
        for env in loaded.suite.envs:
            group = families.env_spec(env).group
            if (baseline.label, group) in seen:
                continue
            seen.add((baseline.label, group))
            ours = resolve_config(loaded, baseline, env, 0).model_dump()
            theirs = resolve_config(paper, baseline, env, 0).model_dump()
            for key in ours:
                if ours[key] != theirs[key]:
                    rows.append(
                        {
                            "baseline": baseline.label,
                            "group": group,
                            "field": key,
                            "ours": ours[key],
                            "paper recipe": theirs[key],
                        }
                    )
    return pd.DataFrame(rows)


def data_table(sel: tables.Selection) -> pd.DataFrame:
    """One row per dataset the finished cells trained on, with the summary its family gave
    (`DatasetInfo.summary`, stored in each cell's record); empty when no record has one."""
    if "dataset_summary" not in sel.records.columns:
        return pd.DataFrame()
    rows = {}
    for rec in sel.records.itertuples():
        summary = getattr(rec, "dataset_summary", None)
        if isinstance(summary, dict) and rec.dataset_id not in rows:
            # Structured entries (a coverage map's route counts) have sections of their own.
            flat = {k: v for k, v in summary.items() if not isinstance(v, dict | list)}
            rows[rec.dataset_id] = {"dataset": f"`{rec.dataset_id}`", **flat}
    return pd.DataFrame([rows[k] for k in sorted(rows)])


def _compact(df: pd.DataFrame) -> pd.DataFrame:
    """Rows of identical fields collapse: one line per (baseline, field) listing its groups."""
    if df.empty:
        return df
    df = df.assign(ours=df["ours"].astype(str), **{"paper recipe": df["paper recipe"].astype(str)})
    out = (
        df.groupby(["baseline", "field", "ours", "paper recipe"], sort=False)["group"]
        .apply(lambda m: ", ".join(m))
        .reset_index()
    )
    return out[["baseline", "group", "field", "ours", "paper recipe"]]


def training_cost(sel: tables.Selection) -> pd.DataFrame:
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


def model_train_seconds(sel: tables.Selection) -> dict[str, float]:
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


def cost_totals(sel: tables.Selection) -> pd.DataFrame:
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
    for label in _planner_labels(sel):
        sub = rec[rec["label"] == label]
        if sub.empty:
            continue
        rows.append(_cost_row(label, sub, models))
    if not rows:
        return pd.DataFrame()
    rows.append(_cost_row("Total", rec, models))
    return pd.DataFrame(rows)


def _planner_labels(sel: tables.Selection) -> list[str]:
    """Planner labels in the suite's order."""
    return list(dict.fromkeys(c.label for c in sel.cells if c.kind == "planner"))


def _copied_from(sel: tables.Selection) -> tuple[int, list[str]]:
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


def _cost_text(sel: tables.Selection, cost: pd.DataFrame) -> str:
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
    copied, sources = _copied_from(sel)
    if copied:
        text += (
            f" {copied} of these {len(rec)} planner cells were copied from the results of "
            + ", ".join(f"`{s}`" for s in sources)
            + " (`reused_from`): their seconds were spent there, not again for this suite."
        )
    return text


def caveat(loaded: LoadedSuite) -> str:
    """The suite's own caveat: its first note that starts with `Caveat:`, without that word."""
    for note in loaded.suite.notes:
        if note.startswith("Caveat:"):
            return note.removeprefix("Caveat:").strip()
    if loaded.suite.notes:
        return (
            "none marked in the suite (no note starts with `Caveat:`); the notes below hold "
            "the findings."
        )
    return "none marked in the suite, which has no notes."


def summary_block(
    loaded: LoadedSuite,
    sel: tables.Selection,
    claims: pd.DataFrame,
    floors: pd.DataFrame,
    totals: pd.DataFrame,
    coverage: pd.DataFrame | None = None,
    guidance: pd.DataFrame | None = None,
) -> list[str]:
    """Lines of the `Summary` section: what ran, verdict counts, compute, the caveat. Every number
    comes from the results; the caveat comes from the suite file's notes."""
    suite = loaded.suite
    planners = _planner_labels(sel)
    refs = list(dict.fromkeys(c.label for c in sel.cells if c.kind == "reference"))
    per_cell = sorted(set(sel.final.groupby("cell_key").size())) if not sel.final.empty else []
    if per_cell:
        episodes = f"{'/'.join(map(str, per_cell))} evaluation episodes per cell"
    else:
        episodes = "no episodes evaluated yet"
    done = len(sel.cells) - len(sel.missing)
    ran = (
        f"{suite.description or suite.name}; tier `{suite.tier}` ({_tier_text(loaded)}); "
        f"envs {', '.join(f'`{e}`' for e in suite.envs)}; planners {', '.join(planners) or 'none'}"
        + (f"; references {', '.join(refs)}" if refs else "")
        + f"; training seeds {', '.join(map(str, suite.seeds))}; {episodes}; "
        f"**{done} of {len(sel.cells)} cells finished**"
    )
    if not sel.failed.empty:
        ran += f" ({len(sel.failed)} failed)"
    lines = ["## Summary", "", f"- **What ran**: {ran}."]
    lines += _mixed_data(sel.records, suite.name)

    def counts_line(title: str, table: pd.DataFrame, verdicts: list[str]) -> str:
        counts = claims_mod.verdict_counts(table, verdicts)
        return (
            f"- **{title}** ({len(table)}): "
            + ", ".join(f"{n} {v}" for v, n in counts.items())
            + "."
        )

    if claims.empty:
        lines.append("- **Claims**: none declared.")
    else:
        lines.append(counts_line("Claims", claims, claims_mod.VERDICTS))
    if not floors.empty:
        lines.append(counts_line("Sanity floors", floors, floors_mod.VERDICTS))
    if coverage is not None and not coverage.empty:
        lines.append(counts_line("Coverage verdicts", coverage, claims_mod.VERDICTS))
    if guidance is not None and not guidance.empty:
        lines.append(counts_line("J-loss claims", guidance, claims_mod.VERDICTS))
    if not totals.empty:
        total = totals.iloc[-1]
        copied, sources = _copied_from(sel)
        where = (
            f", {copied} of them copied from {', '.join(f'`{s}`' for s in sources)}, which spent "
            "these seconds"
            if copied
            else ""
        )
        lines.append(
            f"- **Compute**: {total['core-hours']:.3g} core-hours ({total['model train s']:,.0f} s "
            f"training the models, {total['eval s']:,.0f} s evaluation) over the "
            f"{int(total['cells'])} "
            f"finished planner cells{where}; per planner under Cells."
        )
    lines += [f"- **Caveat**: {caveat(loaded)}", ""]
    return lines


def _mixed_data(records: pd.DataFrame, suite: str) -> list[str]:
    """A warning line for each dataset id whose finished cells used more than one content
    (hash): their numbers are not comparable as if on one dataset. No lines when none did."""
    if records.empty or not {"dataset_id", "dataset_hash"} <= set(records.columns):
        return []
    lines = []
    used = records.dropna(subset=["dataset_id", "dataset_hash"])
    for dataset_id, group in used.groupby("dataset_id", sort=True):
        if group["dataset_hash"].nunique() < 2:
            continue
        parts = [
            f"`{h}`: {', '.join(sorted(set(g['label'].astype(str))))}"
            for h, g in group.groupby("dataset_hash", sort=True)
        ]
        lines.append(
            f"- **Warning, mixed data**: the cells on `{dataset_id}` used {len(parts)} different "
            f"contents of it ({'; '.join(parts)}), so they do not compare as if on one dataset; "
            f"redo the suite on one of them (`hdbench run {suite} --force`)."
        )
    return lines


def _time_to_score(
    loaded: LoadedSuite, sel: tables.Selection, scale: ScoreScale, out_dir: Path
) -> list[str]:
    """The `Time to score` section's lines, writing `time_to_score.csv` beside them, for suites
    whose figures ask for it; otherwise no lines, and a CSV left by an earlier render goes."""
    path = out_dir / "time_to_score.csv"
    if not tts.thresholds(loaded):
        path.unlink(missing_ok=True)
        return []
    lines, table = tts.section(loaded, sel, scale.title, _rel(loaded.path))
    table.to_csv(path, index=False)
    return lines


def _other_metrics(loaded: LoadedSuite) -> str:
    """What the Claims paragraph adds when a claim compares another episode column."""
    if all(c.metric == "score" and not c.lower_is_better for c in loaded.suite.claims):
        return ""
    return (
        "; a claim that names another episode column compares that one, with the sign that "
        "favours `better`"
    )


def render_report(
    suite: str | Path, results_dir: Path | None = None, out_dir: Path | None = None
) -> Path:
    """Render the report of a suite; returns the README's path. The folder is replaced whole
    (`hdbench.report.staging`): files of an earlier render that this one does not write go (a
    plan figure of a cell no longer current, say), files a person put there stay."""
    # A real Minari dataset not on this machine leaves its rows without numbers, not the report.
    loaded = load_suite(suite, missing_data_ok=True)
    results_dir = Path(results_dir or suite_folder("results", loaded.name))
    out_dir = Path(out_dir or suite_folder("reports", loaded.name))
    with staged(out_dir) as stage:
        _render(loaded, results_dir, stage)
    return out_dir / "README.md"


def _render(loaded: LoadedSuite, results_dir: Path, out_dir: Path) -> None:
    """Write the report's files into `out_dir`, a fresh folder."""
    sel = tables.select(loaded, load_cells(results_dir), load_episodes(results_dir))

    scales = score_scales(loaded)
    cap = caption(loaded, sel, scales[0])
    scores = tables.score_table(loaded, sel.final)
    # Rate columns the suite's env families add (mazes: goal reached), shown as percentages.
    rates = [
        col
        for name in dict.fromkeys(families.env_spec(e).family for e in loaded.suite.envs)
        for col in families.create(name).extra_columns
        if col.rate and col.name in sel.final.columns
    ]
    claims = claims_mod.claims_table(loaded, sel.final)
    scores.to_csv(out_dir / "table.csv", index=False)
    claims.to_csv(out_dir / "claims.csv", index=False)
    floors = floors_mod.floors_table(loaded, sel.final)
    if not floors.empty:
        floors.to_csv(out_dir / "floors.csv", index=False)
    else:
        (out_dir / "floors.csv").unlink(missing_ok=True)  # left by an earlier render
    (out_dir / "table.tex").write_text(tables.to_latex(loaded, scores, cap, f"tab:{loaded.name}"))

    figures: list[tuple[str, Path]] = []
    for spec in loaded.suite.figures:
        if spec.kind == "budget":
            p = plots.budget_curves(loaded, sel, out_dir / "budget_curve.png")
            if p:
                figures.append(("Score along the training budget", p))
        elif spec.kind == "param":
            where = contained(out_dir, f"{spec.field}.png", what="figure field", flat=True)
            p = plots.param_figure(loaded, spec, sel, where)
            if p:
                figures.append((f"Score against {spec.field}", p))
        elif spec.kind == "plans":
            for p in plots.plan_figures(loaded, sel, results_dir, out_dir):
                figures.append((f"Plans: {p.stem.removeprefix('plans_')}", p))

    # Table 5 / Figure 6 and Figure 4 sections (suites that ask for them), with their tables.
    ood_lines, ood_csvs, ood_figs = ood_mod.section(loaded, sel, results_dir, out_dir)
    cov_lines, cov_csvs, cov_figs, cov_verdicts = coverage_mod.section(
        loaded, sel, results_dir, out_dir
    )
    # The suite's Optuna sweep, from results/<suite>-sweep/ beside this suite's results.
    sweep_lines, sweep_csvs, sweep_figs = sweep_mod.section(
        loaded, results_dir.parent, out_dir, _rel(sweep_mod.sweep_dir(loaded, results_dir.parent))
    )
    guide_lines, guide_csvs, guide_claims = guidance_mod.section(loaded, sel, results_dir)
    select_lines, select_csvs = selection_mod.section(loaded, sel)
    for stem, table in ood_csvs + cov_csvs + sweep_csvs + guide_csvs + select_csvs:
        table.to_csv(out_dir / f"{stem}.csv", index=False)
    figures += ood_figs + cov_figs + sweep_figs

    done = len(sel.cells) - len(sel.missing)
    cost = training_cost(sel)
    totals = cost_totals(sel)
    lines = [
        f"# {loaded.name}",
        "",
        f"_Rendered by `hdbench report` from `{_rel(results_dir)}`: {done} of {len(sel.cells)} "
        f"cells finished; no number here is typed by hand._",
        "",
        *summary_block(loaded, sel, claims, floors, totals, cov_verdicts, guide_claims),
        "## Table",
        "",
        cap,
        "",
        tables.to_markdown(loaded, scores),
        "",
    ]
    if loaded.missing_data:
        lines += [
            f"Rows marked _{tables.NEEDS_DATA}_ cannot run on this machine yet:",
            "",
            *[f"- {env}: {why}" for env, why in loaded.missing_data.items()],
            "",
        ]
    for scale in scales[1:]:
        if scale.column not in sel.final.columns:
            continue
        table = tables.score_table(loaded, sel.final, scale.column)
        lines += [
            f"The same episodes on {scale.title}"
            + ("" if scale.paper else " (the paper's values are not on this scale)")
            + f". {caption(loaded, sel, scale)}",
            "",
            tables.to_markdown(loaded, table, paper=scale.paper),
            "",
        ]
        table.to_csv(out_dir / f"table_{scale.column}.csv", index=False)
    for col in rates:
        lines += [
            f"{col.description[0].upper()}{col.description[1:]}, at the full budget; read the "
            "score first, a rate alone is misleading:",
            "",
            tables.to_markdown(loaded, tables.score_table(loaded, sel.final, col.name), True),
            "",
        ]
    lines += ood_lines + cov_lines + guide_lines + select_lines + sweep_lines
    lines += [
        "## Claims",
        "",
        f"Difference of mean scores ({scales[0].title}{_other_metrics(loaded)}), bootstrap "
        f"{int(claims_mod.CONFIDENCE * 100)}% interval (scipy, percentile, "
        f"{claims_mod.N_RESAMPLES} resamples). Paired: every column is evaluated on the same "
        "episodes (same env seeds: starts and goals; planners that share a component also share "
        "its sampling noise, so SD's subgoals are HD's), so the interval resamples the "
        "per-episode differences within each env; `Paired: no` where episodes do not pair, which "
        "resamples each column's episodes independently, as the unpaired interval beside it "
        "does. Verdict, on the ordering only: ordering reproduced if the interval lies above 0, "
        "ordering not reproduced if below, inconclusive if it contains 0; the paper's difference "
        f"beside ours shows the size. Level: {claims_mod.LEVEL_RULE}. "
        f"Summary: {claims_mod.summary(claims)}.",
        "",
        claims_mod.to_markdown(claims),
        "",
    ]
    if not floors.empty:
        lines += [
            "## Sanity floors",
            "",
            "Not paper claims: whether a planner works at all. A `score ≥` floor reads the mean "
            "(interval shown); an `above` floor passes when the interval of the difference lies "
            "above 0.",
            "",
            floors_mod.to_markdown(floors),
            "",
        ]
    if loaded.suite.notes:
        lines += ["## Notes", ""] + [f"- {note}" for note in loaded.suite.notes] + [""]
    data = data_table(sel)
    if not data.empty:
        lines += [
            "## Data",
            "",
            "The datasets the cells trained on, as their provenance describes them (returns are "
            "per episode; `a / b`: medium-expert's two halves).",
            "",
            tables.md_table(data),
            "",
        ]
    if any(spec.kind == "budget" for spec in loaded.suite.figures):
        budget = tables.budget_table(loaded, sel.episodes)
        if not budget.empty:
            lines += [
                "## Score along the budget",
                "",
                f"Mean ± s.e. ({scales[0].title}) at each evaluation checkpoint "
                "(updates), every checkpoint evaluated on the same episodes with the same "
                "sampling noise; the last column is the table's. `–`: not evaluated there.",
                "",
                tables.md_table(budget),
                "",
            ]
    along = pd.DataFrame()
    if any(spec.kind == "budget" and spec.claims for spec in loaded.suite.figures):
        along = claims_mod.claims_along_budget(loaded, sel.episodes)
    if not along.empty:
        along.to_csv(out_dir / "claims_budget.csv", index=False)
        lines += [
            "**Claims along the budget**: each claim at every evaluation checkpoint (updates) "
            "where both its sides were evaluated, as in the Claims section (the same episodes "
            "at every checkpoint, so the intervals pair alike); a lead that shrinks as the "
            "budget grows is one the trailing planner is catching up on.",
            "",
            claims_mod.budget_markdown(along),
            "",
        ]
    else:
        (out_dir / "claims_budget.csv").unlink(missing_ok=True)  # left by an earlier render
    tts_lines = _time_to_score(loaded, sel, scales[0], out_dir)
    lines += tts_lines
    if figures:
        lines += ["## Figures", ""]
        for title, path in figures:
            lines += [f"**{title}**", "", f"![{title}]({path.name})", ""]
    if any(spec.kind == "plans" for spec in loaded.suite.figures):
        steps = plan_stats.plan_step_table(loaded, sel, results_dir)
        if not steps.empty:
            lines += [
                "**Plan step size along the budget**: median distance (env units) between "
                "consecutive states of the saved plans, pooled over seeds. Noise in an "
                "undertrained model makes plans jagged; this falls as a planner converges. "
                "Plans that hold waypoints (SD's subgoals, K steps each) are left out.",
                "",
                plan_stats.to_markdown(steps),
                "",
            ]
    diffs = recipe_differences(loaded)
    lines += [
        "## Differences from the paper's recipe",
        "",
        "Resolved config fields that differ from the `paper` tier (the official hyperparameters):",
        "",
        tables.md_table(_compact(diffs)) if not diffs.empty else "_none: this is the paper tier_",
        "",
        "## Cells",
        "",
    ]
    if sel.missing:
        lines += [
            f"Not finished ({len(sel.missing)}): "
            + ", ".join(f"{c.label} / {c.env} / seed {c.seed}" for c in sel.missing),
            "",
        ]
    if not sel.failed.empty:
        lines += ["Failed:", ""]
        lines += [
            f"- {r.label} / {r.env} / seed {r.seed}: `{r.error}`" for r in sel.failed.itertuples()
        ]
        lines += [""]
    if not sel.stale.empty:
        lines += [
            f"{len(sel.stale)} stored cell(s) from other configs (stale keys) are ignored.",
            "",
        ]
    datasets = sorted(set(sel.records.get("dataset_id", pd.Series(dtype=str)).dropna()))
    if datasets:
        lines += ["Datasets: " + ", ".join(f"`{d}`" for d in datasets), ""]
    commits = sorted(set(sel.records.get("git_commit", pd.Series(dtype=str)).dropna()))
    if commits:
        lines += ["Code: " + ", ".join(f"`{c}`" for c in commits), ""]
    machines = machines_line(sel.records)
    if machines:
        lines += [machines, ""]
    where = "the machines above" if machines else "this machine"
    if not totals.empty:
        lines += [
            f"Training cost ({where}): totals per planner, then per cell and component.",
            "",
            _cost_text(sel, cost),
            "",
            tables.md_table(totals),
            "",
            "Per cell and component:",
            "",
            tables.md_table(cost),
            "",
        ]
    else:
        lines += [f"Training cost ({where}):", "", tables.md_table(cost), ""]
    files = (
        "`table.tex`, `table.csv`, `claims.csv`"
        + (", `floors.csv`" if not floors.empty else "")
        + (", `time_to_score.csv`" if tts_lines else "")
    )
    lines += [f"Files: {files}, figures as PNG.", ""]
    (out_dir / "README.md").write_text("\n".join(lines))
