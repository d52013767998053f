"""Tables from results: which records count, per (row, column) mean ± s.e., Markdown and LaTeX.

Only finished cells whose key is in the suite's current expansion count: a result computed under
another config (a stale key) or a failed cell never enters a table; `select` reports them.
The table's number is each cell's evaluation at its full budget (the last evaluation checkpoint);
episodes are pooled over training seeds. A row spanning several envs (Table 3's averages) is the
mean of its envs' means, with s.e. sqrt(sum s.e.^2) / n_envs.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from hdbench.report.precision import stand_ins
from hdbench.stats import mean_se
from hdbench.suites import Cell, LoadedSuite, expand


@dataclass
class Selection:
    """The records a report uses, and what it left out and why."""

    cells: list[Cell]
    episodes: pd.DataFrame  # finished, current cells, every evaluation checkpoint
    final: pd.DataFrame  # the same, at each cell's full budget only
    records: pd.DataFrame  # cell records of the finished, current cells
    missing: list[Cell] = field(default_factory=list)
    failed: pd.DataFrame = field(default_factory=pd.DataFrame)
    stale: pd.DataFrame = field(default_factory=pd.DataFrame)


def select(loaded: LoadedSuite, cells_df: pd.DataFrame, episodes: pd.DataFrame) -> Selection:
    """Match result records to the suite's current cells by key."""
    cells = expand(loaded)
    keys = {c.key for c in cells}
    if cells_df.empty:
        cells_df = pd.DataFrame(columns=["key", "status", "label", "env", "seed", "error"])
    # Results computed at the other precision for a cell (hdbench.report.precision) count as it.
    standing_in = stand_ins(cells, cells_df)
    keys |= set(standing_in)
    current = cells_df[cells_df["key"].isin(keys)]
    finished = current[current["status"] == "finished"]
    failed = current[current["status"] == "failed"]
    stale = cells_df[~cells_df["key"].isin(keys)]
    done = set(finished["key"])
    done_for = {standing_in[k] for k in done if k in standing_in}
    # A canonical order (not the files' key order), so bootstrap resamples, which depend on the
    # order of each sample, do not change when the recipe of cell keys does.
    eps = episodes[episodes["cell_key"].isin(done)].sort_values(
        ["env", "label", "seed", "updates", "episode"], kind="stable"
    )
    last = eps.groupby("cell_key")["updates"].transform("max")
    return Selection(
        cells=cells,
        episodes=eps,
        final=eps[eps["updates"] == last],
        records=finished,
        missing=[c for c in cells if c.key not in done and c.key not in done_for],
        failed=failed,
        stale=stale,
    )


def score_table(loaded: LoadedSuite, final: pd.DataFrame, value: str = "score") -> pd.DataFrame:
    """Long table: one row per (row id, column) with mean, se, n_episodes, n_seeds, and the
    paper's mean / se. `value` is an episode column (`score`, or a family's rate column)."""
    suite = loaded.suite
    out = []
    for row in suite.table_rows():
        for col in suite.columns():
            means, ses, n_eps, seeds = [], [], 0, set()
            for env in row.envs:
                sel = final[(final["env"] == env) & (final["label"] == col)]
                x = sel[value].astype(float).to_numpy()
                if len(x) == 0:
                    means = []
                    break
                m, s = mean_se(x)
                means.append(m)
                ses.append(s)
                n_eps += len(x)
                seeds |= set(sel["seed"])
            paper = suite.paper_value(row.id, col)
            if means:
                mean = float(np.mean(means))
                se = float(math.sqrt(sum(s * s for s in ses)) / len(ses))
            else:
                mean = se = math.nan
            out.append(
                {
                    "row": row.id,
                    "row_label": row.label or row.id,
                    "column": col,
                    "mean": mean,
                    "se": se,
                    "n_episodes": n_eps,
                    "n_seeds": len(seeds),
                    "paper_mean": paper.mean if paper else math.nan,
                    "paper_se": paper.se if paper and paper.se is not None else math.nan,
                }
            )
    return pd.DataFrame(out)


def budget_table(loaded: LoadedSuite, episodes: pd.DataFrame) -> pd.DataFrame:
    """Wide table: one row per (table row, planner column), one `mean ± s.e.` column per
    evaluation checkpoint (updates), from every checkpoint's episodes pooled over seeds; a
    multi-env row's value is the mean of its envs' means, and exists only where every env has
    that checkpoint."""
    planners = [b.label for b in loaded.suite.baselines]
    eps = episodes[episodes["label"].isin(planners)] if not episodes.empty else episodes
    if eps.empty:
        return pd.DataFrame()
    steps = sorted(int(u) for u in eps["updates"].unique())
    out = []
    for row in loaded.suite.table_rows():
        for col in planners:
            entry = {"row": row.label or row.id, "column": col}
            for step in steps:
                at = eps[(eps["label"] == col) & (eps["updates"] == step)]
                stats = [mean_se(at.loc[at["env"] == env, "score"]) for env in row.envs]
                if any(math.isnan(m) for m, _ in stats):
                    entry[f"{step:,}"] = "–"
                    continue
                mean = float(np.mean([m for m, _ in stats]))
                se = math.sqrt(sum(s * s for _, s in stats if not math.isnan(s))) / len(stats)
                entry[f"{step:,}"] = fmt(mean, se)
            if any(v != "–" for k, v in entry.items() if k not in ("row", "column")):
                out.append(entry)
    return pd.DataFrame(out)


def fmt(mean: float, se: float, digits: int = 1, pm: str = "±") -> str:
    """`mean ± se`, `mean` without an s.e., `–` for a missing value."""
    if mean is None or (isinstance(mean, float) and math.isnan(mean)):
        return "–"
    if se is None or (isinstance(se, float) and math.isnan(se)):
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} {pm} {se:.{digits}f}"


# A row whose env's real Minari dataset is not on this machine (LoadedSuite.missing_data) says
# so instead of a number it cannot have.
NEEDS_DATA = "needs the Minari dataset"


def _ours(loaded: LoadedSuite, row_envs: list[str], text: str) -> str:
    """Our cell's text, or NEEDS_DATA where it has no value for want of a dataset."""
    if text == "–" and any(env in loaded.missing_data for env in row_envs):
        return NEEDS_DATA
    return text


def _layout(loaded: LoadedSuite, table: pd.DataFrame) -> list[tuple[str, str, bool]]:
    """(header, column label, is_paper) in display order: each column, then the paper's value
    beside it where the paper reports one."""
    cols = []
    for col in loaded.suite.columns():
        cols.append((col, col, False))
        if table.loc[table["column"] == col, "paper_mean"].notna().any():
            cols.append((f"{col} (paper)", col, True))
    return cols


def to_markdown(
    loaded: LoadedSuite, table: pd.DataFrame, percent: bool = False, paper: bool = True
) -> str:
    """The paper's layout: a row per env (or env group), our value beside the paper's (`paper`
    False, or `percent`: ours alone)."""
    layout = (
        _layout(loaded, table)
        if paper and not percent
        else [(c, c, False) for c in loaded.suite.columns()]
    )
    baselines = {b.label for b in loaded.suite.baselines}
    n_seeds = len(loaded.suite.seeds)
    head = "| Environment | " + " | ".join(h for h, _, _ in layout) + " |"
    lines = [head, "|" + "---|" * (len(layout) + 1)]
    for row in loaded.suite.table_rows():
        cells = []
        for _, col, is_paper in layout:
            r = table[(table["row"] == row.id) & (table["column"] == col)].iloc[0]
            if percent:
                # An average row over envs not all finished has episodes but no mean.
                known = r["n_episodes"] and math.isfinite(r["mean"])
                cells.append(fmt(100 * r["mean"], math.nan, 0) + ("%" if known else ""))
            elif is_paper:
                cells.append(fmt(r["paper_mean"], r["paper_se"]))
            else:
                text = _ours(loaded, row.envs, fmt(r["mean"], r["se"]))
                # Say so when a planner's value pools fewer training seeds than the suite asks.
                if col in baselines and 0 < r["n_seeds"] < n_seeds and math.isfinite(r["mean"]):
                    text += f" ({r['n_seeds']} of {n_seeds} seeds)"
                cells.append(text)
        lines.append(f"| {row.label or row.id} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _tex_escape(text: str) -> str:
    # Markdown `code` -> \texttt{code}; escape the rest.
    parts = re.split(r"`([^`]*)`", text)
    if len(parts) > 1:
        return "".join(
            f"\\texttt{{{_tex_escape(p)}}}" if i % 2 else _tex_escape(p)
            for i, p in enumerate(parts)
        )
    for a, b in (
        ("&", r"\&"),
        ("%", r"\%"),
        ("_", r"\_"),
        ("#", r"\#"),
        ("$", r"\$"),
        ("±", r"$\pm$"),
    ):
        text = text.replace(a, b)
    return text


def to_latex(loaded: LoadedSuite, table: pd.DataFrame, caption: str, label: str) -> str:
    """A booktabs table in the paper's layout (needs \\usepackage{booktabs})."""
    layout = _layout(loaded, table)
    lines = [
        r"\begin{table}[t]",
        r"\centering",
        f"\\caption{{{_tex_escape(caption)}}}",
        f"\\label{{{label}}}",
        r"\begin{tabular}{l" + "r" * len(layout) + "}",
        r"\toprule",
        r"\textbf{Environment} & "
        + " & ".join(
            r"\textit{paper}" if p else f"\\textbf{{{_tex_escape(c)}}}" for _, c, p in layout
        )
        + r" \\",
        r"\midrule",
    ]
    for row in loaded.suite.table_rows():
        cells = []
        for _, col, is_paper in layout:
            r = table[(table["row"] == row.id) & (table["column"] == col)].iloc[0]
            text = (
                fmt(r["paper_mean"], r["paper_se"], pm=r"\pm")
                if is_paper
                else _ours(loaded, row.envs, fmt(r["mean"], r["se"], pm=r"\pm"))
            )
            if text == NEEDS_DATA:
                cells.append(f"\\textit{{{text}}}")
            else:
                cells.append("--" if text == "–" else f"${text}$")
        lines.append(f"{_tex_escape(row.label or row.id)} & " + " & ".join(cells) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}", r"\end{table}"]
    return "\n".join(lines) + "\n"


def _three_digits(column: str, v: float) -> str:
    return f"{v:,.3g}" if abs(v) < 1000 else f"{v:,.0f}"


def md_table(df: pd.DataFrame, number: Callable[[str, float], str] = _three_digits) -> str:
    """A frame as a Markdown table: floats through `number(column, value)` (default 3
    significant digits), `–` for NaN, `|` inside a value written as `/`."""
    if df.empty:
        return "_none_"
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, r in df.iterrows():
        vals = []
        for c in cols:
            v = r[c]
            if isinstance(v, float):
                v = "–" if math.isnan(v) else number(c, v)
            vals.append(str(v).replace("|", "/"))
        lines.append("| " + " | ".join(vals) + " |")
    return "\n".join(lines)
