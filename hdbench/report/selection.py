"""A hyperparameter chosen on validation episodes (`figures: [{kind: select, field: guide_scale,
groups: {HD-DA: [...], ...}}]`), for the suites that report with it.

Read from results only. A select suite runs every candidate (baselines that differ only in
`field`) on episodes its reporting suites never show (its own `eval_seed`); per group and table
row the chosen value is the candidate with the highest mean score over the row's final-budget
episodes (pooled over training seeds; a tie goes to the candidate listed first). A row is chosen
only when every candidate has finished on every env of it. The section writes `choices.csv` and
the per-env override mapping each group's reporting baseline takes (`overrides: {field: {env:
value}}`); a test checks that the committed reporting suites hold exactly these values.
"""

from __future__ import annotations

import pandas as pd
import yaml

from hdbench.report.section import Section
from hdbench.report.tables import Selection, fmt, md_table
from hdbench.stats import mean_se
from hdbench.suites import LoadedSuite, expand


def figure_spec(loaded: LoadedSuite):
    """The suite's `select` figure entry, or None."""
    return next((f for f in loaded.suite.figures if f.kind == "select"), None)


def choices_table(loaded: LoadedSuite, sel: Selection) -> pd.DataFrame:
    """One row per (group, table row): every candidate's `mean ± se`, the chosen value and its
    label, the validation episodes behind the choice; `chosen` is empty where a candidate is
    missing."""
    spec = figure_spec(loaded)
    assert spec is not None and spec.groups is not None
    field = str(spec.field)
    by_label = {b.label: b for b in loaded.suite.baselines}
    final = sel.final
    out = []
    for group, members in spec.groups.items():
        for row in loaded.suite.table_rows():
            entry: dict[str, object] = {"group": group, "row": row.id, "field": field}
            stats = []
            for label in members:
                eps = final[(final["label"] == label) & final["env"].isin(row.envs)]
                complete = not eps.empty and set(eps["env"]) == set(row.envs)
                mean, se = mean_se(eps["score"]) if complete else (float("nan"), float("nan"))
                value = by_label[label].overrides[field]
                entry[f"{field}={value}"] = fmt(mean, se)
                stats.append((label, value, mean, se, len(eps), complete))
            if all(s[5] for s in stats):
                best = max(stats, key=lambda s: s[2])  # max keeps the first of equal means
                entry.update(
                    chosen=best[1], chosen_label=best[0], mean=best[2], se=best[3], episodes=best[4]
                )
            else:
                entry.update(chosen="", chosen_label="", mean=None, se=None, episodes=0)
            out.append(entry)
    return pd.DataFrame(out)


def overrides_by_group(loaded: LoadedSuite, table: pd.DataFrame) -> dict[str, dict]:
    """group -> `{field: {env: value}}` for the rows of one env that have a choice: what the
    group's reporting baseline takes as its `overrides`."""
    spec = figure_spec(loaded)
    assert spec is not None
    rows = {r.id: r for r in loaded.suite.table_rows()}
    out: dict[str, dict] = {}
    for group, at in table.groupby("group", sort=False):
        per_env = {
            rows[r.row].envs[0]: r.chosen
            for r in at.itertuples()
            if len(rows[r.row].envs) == 1 and r.chosen != ""
        }
        out[str(group)] = {str(spec.field): per_env}
    return out


def choices_by_planner(loaded: LoadedSuite, table: pd.DataFrame) -> dict[str, dict]:
    """planner -> the per-env choices (`{env: value}`, empty before any) that every reporting
    baseline of that planner takes as `overrides: {field: ...}`."""
    spec = figure_spec(loaded)
    assert spec is not None and spec.groups is not None
    field = str(spec.field)
    chosen = overrides_by_group(loaded, table)
    planner_of = {b.label: b.planner for b in loaded.suite.baselines}
    return {planner_of[m[0]]: chosen[g][field] for g, m in spec.groups.items()}


def _max_episodes(loaded: LoadedSuite) -> int:
    return max((c.episodes for c in expand(loaded)), default=0)


def mismatches(loaded: LoadedSuite, table: pd.DataFrame, users: list[LoadedSuite]) -> list[str]:
    """Where a reporting suite (`users`: the figure's `used_by`, loaded) disagrees with
    the choices: every baseline whose planner is a group's must set `field` to exactly the
    group's per-env choices (no override at all before any choice exists), and its episodes
    must not be the validation ones."""
    spec = figure_spec(loaded)
    assert spec is not None
    field = str(spec.field)
    by_planner = choices_by_planner(loaded, table)
    out = []
    first, n = loaded.suite.eval_seed, _max_episodes(loaded)
    for user in users:
        u_first, u_n = user.suite.eval_seed, _max_episodes(user)
        if first < u_first + u_n and u_first < first + n:
            out.append(
                f"{user.path}: eval_seed {u_first} ({u_n} episodes) overlaps the validation "
                f"episodes of {loaded.name} (env seeds {first}..{first + n - 1})"
            )
        for b in user.suite.baselines:
            if b.planner not in by_planner:
                continue
            held = b.overrides.get(field) or {}
            if held != by_planner[b.planner]:
                out.append(
                    f"{user.path}: baselines[{b.label}] overrides {field}: {held!r}; the "
                    f"choices of {loaded.name} are {by_planner[b.planner]!r}"
                )
    return out


def section(loaded: LoadedSuite, sel: Selection) -> Section:
    """The report's `Selection` lines and its CSV (`choices`); empty without a select figure."""
    spec = figure_spec(loaded)
    if spec is None:
        return Section()
    table = choices_table(loaded, sel)
    chosen = int((table["chosen"] != "").sum())
    snippet = yaml.safe_dump(overrides_by_group(loaded, table), sort_keys=False, width=100)
    shown = table.drop(columns=["field", "chosen_label", "mean", "se"])
    lines = [
        "## Selection",
        "",
        f"`{spec.field}` chosen per group and row on this suite's episodes (env seeds from "
        f"{loaded.suite.eval_seed:,}: validation episodes that the suites reporting with these "
        "choices never show): the candidate with the highest mean score at the full budget; a "
        f"tie goes to the one listed first. {chosen} of {len(table)} rows chosen; a row without "
        "a choice waits for a candidate's cells.",
        "",
        md_table(shown),
        "",
        "Each group's reporting baseline takes (`overrides:`, per env):",
        "",
        "```yaml",
        snippet.rstrip(),
        "```",
        "",
    ]
    return Section(lines=lines, files=[("choices.csv", table)])
