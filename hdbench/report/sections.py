"""The sections of a suite's README, in order (`SECTIONS`), each a `SectionFn`: the inputs and
the sections before it -> a `Section`. The title, the Summary (gathered from every section) and
the Files line around them are `hdbench.report.render`'s."""

from __future__ import annotations

import pandas as pd

from hdbench import families
from hdbench.data.minari_io import datasets_root
from hdbench.paths import contained
from hdbench.report import aggregates as aggregates_mod
from hdbench.report import claims as claims_mod
from hdbench.report import coverage as coverage_mod
from hdbench.report import floors as floors_mod
from hdbench.report import guidance as guidance_mod
from hdbench.report import ood as ood_mod
from hdbench.report import plan_stats, plots, tables
from hdbench.report import selection as selection_mod
from hdbench.report import sweep as sweep_mod
from hdbench.report import time_to_score as tts
from hdbench.report.caption import caption
from hdbench.report.cost import copied_from, cost_text, cost_totals, machines_line, training_cost
from hdbench.report.provenance import compact, data_table, recipe_differences
from hdbench.report.section import Inputs, Section, SectionFn, rel
from hdbench.report.summary import counts_line
from hdbench.results import load_estimate
from hdbench.suites import LoadedSuite


def table(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """`Table`: the scores beside the paper's (also as `table.csv` and `table.tex`), then the
    same episodes on the suite's further scales and its families' rate columns."""
    loaded, sel, scales = inputs.loaded, inputs.sel, inputs.scales
    cap = caption(loaded, sel, scales[0])
    scores = tables.score_table(loaded, sel.final)
    files: list[tuple[str, pd.DataFrame | str]] = [
        ("table.csv", scores),
        ("table.tex", tables.to_latex(loaded, scores, cap, f"tab:{loaded.name}")),
    ]
    lines = ["## Table", "", cap, "", tables.to_markdown(loaded, scores), ""]
    if loaded.missing_data:
        lines += [
            f"Rows marked _{tables.NEEDS_DATA}_ cannot run on this machine yet:",
            "",
            *[f"- {env}: {portable(why)}" for env, why in loaded.missing_data.items()],
            "",
        ]
    for scale in scales[1:]:
        if scale.column not in sel.final.columns:
            continue
        other = tables.score_table(loaded, sel.final, scale.column)
        lines += [
            f"The same episodes on {scale.title}"
            + ("" if scale.paper else " (the paper's values are not on this scale)")
            + f". {caption(loaded, sel, scale)}",
            "",
            tables.to_markdown(loaded, other, paper=scale.paper),
            "",
        ]
        files.append((f"table_{scale.column}.csv", other))
    # Rate columns the suite's env families add (mazes: goal reached), shown as percentages.
    rates = [
        col
        for name in dict.fromkeys(families.env_spec(e).family for e in loaded.suite.envs)
        for col in families.create(name).extra_columns
        if col.rate and col.name in sel.final.columns
    ]
    for col in rates:
        lines += [
            f"{col.description[0].upper()}{col.description[1:]}, at the full budget; read the "
            "score first, a rate alone is misleading:",
            "",
            tables.to_markdown(loaded, tables.score_table(loaded, sel.final, col.name), True),
            "",
        ]
    return Section(lines=lines, files=files, listed=("table.tex", "table.csv"))


# Table 5 / Figure 6, Figure 4, Table 4 and the validation choices: suites that ask for them.
def ood(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    return ood_mod.section(inputs.loaded, inputs.sel, inputs.results_dir, inputs.out_dir)


def coverage(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    return coverage_mod.section(inputs.loaded, inputs.sel, inputs.results_dir, inputs.out_dir)


def guidance(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    return guidance_mod.section(inputs.loaded, inputs.sel, inputs.results_dir)


def selection(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    return selection_mod.section(inputs.loaded, inputs.sel)


def sweep(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """The suite's Optuna sweep, from results/<suite>-sweep/ beside this suite's results."""
    root = inputs.results_dir.parent
    where = rel(sweep_mod.sweep_dir(inputs.loaded, root))
    return sweep_mod.section(inputs.loaded, root, inputs.out_dir, where)


def _other_metrics(loaded: LoadedSuite) -> str:
    """What the Claims paragraph adds when a claim compares another episode column."""
    if all(c.metric == "score" and not c.lower_is_better for c in loaded.suite.claims):
        return ""
    return (
        "; a claim that names another episode column compares that one, with the sign that "
        "favours `better`"
    )


def claims(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """`Claims`: each of the suite's claims with its interval and verdict (`claims.csv`)."""
    loaded = inputs.loaded
    found = claims_mod.claims_table(loaded, inputs.sel.final)
    lines = [
        "## Claims",
        "",
        f"Difference of mean scores ({inputs.scales[0].title}{_other_metrics(loaded)}), bootstrap "
        f"{int(claims_mod.CONFIDENCE * 100)}% interval (scipy, percentile, "
        f"{claims_mod.N_RESAMPLES} resamples). Paired: every column is evaluated on the same "
        "episodes (same env seeds: starts and goals; planners that share a component also share "
        "its sampling noise, so SD's subgoals are HD's), so the interval resamples the "
        "per-episode differences within each env; `Paired: no` where episodes do not pair, which "
        "resamples each column's episodes independently, as the unpaired interval beside it "
        "does. Verdict, on the ordering only: ordering reproduced if the interval lies above 0, "
        "ordering not reproduced if below, inconclusive if it contains 0; the paper's difference "
        f"beside ours shows the size. Level: {claims_mod.LEVEL_RULE}. "
        f"{_episodes_text(loaded, found)}"
        f"Summary: {claims_mod.summary(found)}.",
        "",
        claims_mod.to_markdown(found),
        "",
    ]
    if found.empty:
        line = "- **Claims**: none declared."
    else:
        line = counts_line("Claims", found, claims_mod.VERDICTS)
        few = claims_mod.too_few_count(found)
        if few:
            line = (
                f"{line[:-1]}; {few} of the inconclusive rest on fewer than "
                f"{loaded.suite.min_episodes} episodes per env (the rule under Claims)."
            )
    return Section(
        lines=lines,
        files=[("claims.csv", found)],
        summary=[("claims", line)],
        listed=("claims.csv",),
    )


def _episodes_text(loaded: LoadedSuite, found: pd.DataFrame) -> str:
    """The minimum-episodes rule, where it decided a verdict here or the suite sets it (every
    Gym suite does, so its report states the rule whatever its episodes); reports where neither
    holds keep the text they always had."""
    few = claims_mod.too_few_count(found)
    if not few and "min_episodes" not in loaded.suite.model_fields_set:
        return ""
    rule = claims_mod.episodes_rule(loaded.suite.min_episodes)
    return f"Episodes: {rule}; here {few} of {len(found)} claims fall under it. "


def aggregates(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """`Aggregates across datasets` (rliable's IQM and probability of improvement), for suites
    with `aggregates:`."""
    return aggregates_mod.section(inputs.loaded, inputs.sel.final, inputs.scales[0].title)


def floors(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """`Sanity floors` (`floors.csv`), for suites that declare floors."""
    found = floors_mod.floors_table(inputs.loaded, inputs.sel.final)
    if found.empty:
        return Section()
    lines = [
        "## Sanity floors",
        "",
        "Not paper claims: whether a planner works at all. A `score ≥` floor reads the mean "
        "(interval shown); an `above` floor passes when the interval of the difference lies "
        "above 0.",
        "",
        floors_mod.to_markdown(found),
        "",
    ]
    return Section(
        lines=lines,
        files=[("floors.csv", found)],
        summary=[("floors", counts_line("Sanity floors", found, floors_mod.VERDICTS))],
        listed=("floors.csv",),
    )


def portable(why: str) -> str:
    """A missing-dataset message with this machine's Minari folder written as
    `$MINARI_DATASETS_PATH`: a committed report must re-render the same on any machine, and must
    not carry a home path."""
    return why.replace(str(datasets_root()), "$MINARI_DATASETS_PATH")


def notes(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """`Notes`: the suite file's findings, verbatim. The heading says they are hand-written: they
    are the one part of a report no code computed, and can lag the numbers above them."""
    if not inputs.loaded.suite.notes:
        return Section()
    lines = ["## Notes (hand-written, from the suite file)", ""]
    return Section(lines=lines + [f"- {n}" for n in inputs.loaded.suite.notes] + [""])


def data(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """`Data`: the datasets the cells trained on, as their provenance describes them."""
    found = data_table(inputs.sel)
    if found.empty:
        return Section()
    lines = [
        "## Data",
        "",
        "The datasets the cells trained on, as their provenance describes them (returns are "
        "per episode; `a / b`: medium-expert's two halves).",
        "",
        tables.md_table(found),
        "",
    ]
    return Section(lines=lines)


def budget(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """`Score along the budget`, for suites with a budget figure."""
    loaded = inputs.loaded
    if not any(spec.kind == "budget" for spec in loaded.suite.figures):
        return Section()
    found = tables.budget_table(loaded, inputs.sel.episodes)
    if found.empty:
        return Section()
    lines = [
        "## Score along the budget",
        "",
        f"Mean ± s.e. ({inputs.scales[0].title}) at each evaluation checkpoint "
        "(updates), every checkpoint evaluated on the same episodes with the same "
        "sampling noise; the last column is the table's. `–`: not evaluated there.",
        "",
        tables.md_table(found),
        "",
    ]
    return Section(lines=lines)


def claims_along_budget(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """Every claim at each evaluation checkpoint (`claims_budget.csv`), for a budget figure
    with `claims: true`."""
    loaded = inputs.loaded
    if not any(spec.kind == "budget" and spec.claims for spec in loaded.suite.figures):
        return Section()
    along = claims_mod.claims_along_budget(loaded, inputs.sel.episodes)
    if along.empty:
        return Section()
    lines = [
        "**Claims along the budget**: each claim at every evaluation checkpoint (updates) "
        "where both its sides were evaluated, as in the Claims section (the same episodes "
        "at every checkpoint, so the intervals pair alike); a lead that shrinks as the "
        "budget grows is one the trailing planner is catching up on.",
        "",
        claims_mod.budget_markdown(along),
        "",
    ]
    return Section(lines=lines, files=[("claims_budget.csv", along)])


def time_to_score(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    loaded = inputs.loaded
    return tts.section(loaded, inputs.sel, inputs.scales[0].title, rel(loaded.path))


def figures(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """`Figures`: the suite's budget, param and plans figures, then those of the sections
    before this one."""
    loaded, sel, out_dir = inputs.loaded, inputs.sel, inputs.out_dir
    drawn = []
    for spec in loaded.suite.figures:
        if spec.kind == "budget":
            p = plots.budget_curves(loaded, sel, out_dir / "budget_curve.png")
            if p:
                drawn.append(("Score along the training budget", p))
        elif spec.kind == "param":
            where = contained(out_dir, f"{spec.field}.png", what="figure field", flat=True)
            p = plots.param_figure(loaded, spec, sel, where)
            if p:
                drawn.append((f"Score against {spec.field}", p))
        elif spec.kind == "plans":
            for p in plots.plan_figures(loaded, sel, inputs.results_dir, out_dir):
                drawn.append((f"Plans: {p.stem.removeprefix('plans_')}", p))
    drawn += [figure for section in before for figure in section.figures]
    if not drawn:
        return Section()
    lines = ["## Figures", ""]
    for title, path in drawn:
        lines += [f"**{title}**", "", f"![{title}]({path.name})", ""]
    return Section(lines=lines)


def plan_steps(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """The saved plans' step size along the budget, for suites with a plans figure."""
    loaded = inputs.loaded
    if not any(spec.kind == "plans" for spec in loaded.suite.figures):
        return Section()
    steps = plan_stats.plan_step_table(loaded, inputs.sel, inputs.results_dir)
    if steps.empty:
        return Section()
    lines = [
        "**Plan step size along the budget**: median distance (env units) between "
        "consecutive states of the saved plans, pooled over seeds. Noise in an "
        "undertrained model makes plans jagged; this falls as a planner converges. "
        "Plans that hold waypoints (SD's subgoals, K steps each) are left out.",
        "",
        plan_stats.to_markdown(steps),
        "",
    ]
    return Section(lines=lines)


def recipe(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """`Differences from the paper's recipe`: resolved config fields unlike the paper tier's."""
    diffs = recipe_differences(inputs.loaded)
    lines = [
        "## Differences from the paper's recipe",
        "",
        "Resolved config fields that differ from the `paper` tier (the official hyperparameters):",
        "",
        tables.md_table(compact(diffs)) if not diffs.empty else "_none: this is the paper tier_",
        "",
    ]
    return Section(lines=lines)


def cells(inputs: Inputs, before: tuple[Section, ...]) -> Section:
    """`Cells`: what did not finish or failed, provenance, and the training cost (whose total
    is the Summary's compute line)."""
    sel = inputs.sel
    lines = ["## Cells", ""]
    if sel.missing:
        lines += [
            f"Not finished ({len(sel.missing)}): "
            + ", ".join(f"{c.label} / {c.env} / seed {c.seed}" for c in sel.missing),
            "",
        ]
        lines += missing_costs(sel.missing, load_estimate(inputs.results_dir))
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
    cost = training_cost(sel)
    totals = cost_totals(sel)
    if totals.empty:
        lines += [f"Training cost ({where}):", "", tables.md_table(cost), ""]
        return Section(lines=lines)
    lines += [
        f"Training cost ({where}): totals per planner, then per cell and component.",
        "",
        cost_text(sel, cost),
        "",
        tables.md_table(totals),
        "",
        "Per cell and component:",
        "",
        tables.md_table(cost),
        "",
    ]
    return Section(lines=lines, summary=[("compute", _compute_line(sel, totals))])


def _compute_line(sel: tables.Selection, totals: pd.DataFrame) -> str:
    """The Summary's `Compute` line: the `Total` row of `cost_totals`."""
    total = totals.iloc[-1]
    copied, sources = copied_from(sel)
    where = (
        f", {copied} of them copied from {', '.join(f'`{s}`' for s in sources)}, which spent "
        "these seconds"
        if copied
        else ""
    )
    return (
        f"- **Compute**: {total['core-hours']:.3g} core-hours ({total['model train s']:,.0f} s "
        f"training the models, {total['eval s']:,.0f} s evaluation) over the "
        f"{int(total['cells'])} "
        f"finished planner cells{where}; per planner under Cells."
    )


# README order. The Figures section shows the figures of the sections before it.
SECTIONS: tuple[SectionFn, ...] = (
    table,
    ood,
    coverage,
    guidance,
    selection,
    sweep,
    claims,
    aggregates,
    floors,
    notes,
    data,
    budget,
    claims_along_budget,
    time_to_score,
    figures,
    plan_steps,
    recipe,
    cells,
)


def _hours(x: object) -> str:
    return "-" if pd.isna(x) else f"{float(x):,.1f}"


def missing_costs(missing: list, est: pd.DataFrame) -> list[str]:
    """What each unfinished cell would cost, from `hdbench estimate --save` (its
    results/<suite>/estimate.csv), matched by baseline, env and seed (the estimate times a bf16
    recipe at the precision the run would use, under that cell's key). Nothing without one."""
    if est.empty:
        return []
    by_cell = {(r.label, r.env, int(r.seed)): r for r in est.itertuples()}
    rows = [(c, by_cell.get((c.label, c.env, c.seed))) for c in missing]
    if all(r is None for _, r in rows):
        return []
    first = next(r for _, r in rows if r is not None)
    if str(first.device) == "none":  # `--device none`: nothing timed on this machine
        source = (
            f"`hdbench estimate --device none --save`, {first.measured}: the paper's GPU rates "
            "only, no CPU-hours (nothing was timed here)"
        )
    else:
        source = (
            f"`hdbench estimate --save`, measured {first.measured} on {first.machine}, "
            f"{first.device}, {first.threads} torch thread(s), 1-minute load {first.load_1min}"
        )
    lines = [
        f"What computing them costs ({source}; a shared model is charged to the first cell "
        "that trains it):",
        "",
        "| cell | updates to train | CPU-hours here (train + eval) | GPU-hours at the paper's "
        "Table 6 rates | command |",
        "|---|---|---|---|---|",
    ]
    for c, r in rows:
        name = f"{c.label} / {c.env} / seed {c.seed}"
        if r is None:
            lines.append(f"| {name} | not estimated | - | - | - |")
            continue
        here = pd.to_numeric(pd.Series([r.train_h, r.eval_h]), errors="coerce")
        gpu = pd.to_numeric(pd.Series([r.gpu_train_h, r.gpu_eval_h]), errors="coerce")
        here_h = _hours(here.sum(min_count=1))
        if isinstance(r.refused, str) and r.refused:
            here_h += f" ({r.refused})"
        lines.append(
            f"| {name} | {int(r.updates):,} | {here_h} | {_hours(gpu.sum(min_count=1))} "
            f"| `{r.command}` |"
        )
    return [*lines, ""]
