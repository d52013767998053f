"""`hdbench report SUITE`: render `reports/<suite>/` from `results/<suite>/`.

Writes README.md (a summary first: what ran, verdict counts, compute, the suite's caveat; then
tables, claims, figures, differences from the paper's recipe, cell status and training cost),
table.tex, table.csv, claims.csv and floors.csv, and PNG figures. Every number comes from the
results files or the suite file; nothing is typed by hand. Report code reads results only; it
never imports the runner. The sections, in README order, are `hdbench.report.sections`.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from hdbench.paths import suite_folder
from hdbench.report import tables
from hdbench.report.caption import score_scales
from hdbench.report.cost import cost_totals, machines_line, model_train_seconds, training_cost
from hdbench.report.section import Inputs, Section, rel
from hdbench.report.sections import SECTIONS
from hdbench.report.staging import staged
from hdbench.report.summary import summary_block
from hdbench.results import load_cells, load_episodes
from hdbench.suites import LoadedSuite, load_suite

# The cost helpers lived here before `hdbench.report.cost`; callers still import them from here.
__all__ = ["cost_totals", "machines_line", "model_train_seconds", "render_report", "training_cost"]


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
    """Write the report's files into `out_dir`, a fresh folder: each section's in turn, then the
    README around them."""
    sel = tables.select(loaded, load_cells(results_dir), load_episodes(results_dir))
    inputs = Inputs(loaded, sel, results_dir, out_dir, tuple(score_scales(loaded)))
    sections: list[Section] = []
    for section in SECTIONS:
        sections.append(section(inputs, tuple(sections)))
    for part in sections:
        for name, content in part.files:
            if isinstance(content, pd.DataFrame):
                content.to_csv(out_dir / name, index=False)
            else:
                (out_dir / name).write_text(content)
    done = len(sel.cells) - len(sel.missing)
    listed = ", ".join(f"`{name}`" for part in sections for name in part.listed)
    lines = [
        f"# {loaded.name}",
        "",
        f"_Rendered by `hdbench report` from `{rel(results_dir)}`: {done} of {len(sel.cells)} "
        f"cells finished; no number here is typed by hand._",
        "",
        *summary_block(inputs, sections),
        *(line for part in sections for line in part.lines),
        f"Files: {listed}, figures as PNG.",
        "",
    ]
    (out_dir / "README.md").write_text("\n".join(lines))
