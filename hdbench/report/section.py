"""What one part of a report hands back (`Section`) and what every part reads (`Inputs`).

`hdbench.report.sections` lists the parts in README order; `hdbench.report.render` runs them
in turn, writes the files they return and assembles the README from them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from hdbench.families.base import ScoreScale
from hdbench.paths import project_root
from hdbench.report.tables import Selection
from hdbench.suites import LoadedSuite


@dataclass(frozen=True)
class Inputs:
    """What every section reads: the suite, its selected results, and the two folders."""

    loaded: LoadedSuite
    sel: Selection
    results_dir: Path
    # The fresh folder the report is written into (the staging folder, swapped in at the end).
    out_dir: Path
    # The suite's score scales, primary first (`caption.score_scales`).
    scales: tuple[ScoreScale, ...]


@dataclass(frozen=True)
class Section:
    """One part of a report.

    `lines`: its Markdown, in place. `files`: (file name, content) written beside the README, a
    frame as CSV and a string as text. `figures`: (title, PNG already written) shown under the
    Figures section. `summary`: (slot, line) for the Summary at the top, whose order is
    `summary.SLOTS`, not the sections'. `listed`: the names the README's Files line shows."""

    lines: Sequence[str] = ()
    files: Sequence[tuple[str, pd.DataFrame | str]] = ()
    figures: Sequence[tuple[str, Path]] = ()
    summary: Sequence[tuple[str, str]] = ()
    listed: Sequence[str] = ()

    def __post_init__(self) -> None:
        # Sections build lists; tuples keep a returned Section from changing under the reader.
        for name in ("lines", "files", "figures", "summary", "listed"):
            object.__setattr__(self, name, tuple(getattr(self, name)))


# A section function: the inputs and the sections before it (README order) -> its Section.
SectionFn = Callable[[Inputs, tuple[Section, ...]], Section]


def rel(path: Path) -> str:
    """`path` as a report names it: relative to the project root where it lies inside."""
    try:
        return str(Path(path).resolve().relative_to(project_root()))
    except ValueError:
        return str(path)
