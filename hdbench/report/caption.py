"""A report's table caption and the facts it is built from: the suite's score scales, its
tier's description and the planners' training budget."""

from __future__ import annotations

from hdbench import families
from hdbench.families.base import DEFAULT_SCALES, ScoreScale
from hdbench.report.precision import precision_line
from hdbench.report.section import rel
from hdbench.report.tables import Selection
from hdbench.suites import Cell, LoadedSuite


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


def tier_text(loaded: LoadedSuite) -> str:
    """The tier's description for this suite (a family's own where all its envs share one)."""
    return loaded.tier.describe([families.env_spec(e).family for e in loaded.suite.envs])


def caption(loaded: LoadedSuite, sel: Selection, scale: ScoreScale | None = None) -> str:
    """Tier, budget, episodes, seeds, the scale, paper source and the command, from the suite,
    its families and the results."""
    suite = loaded.suite
    scale = scale or score_scales(loaded)[0]
    planner_cells = [c for c in sel.cells if c.kind == "planner"]
    episodes = sorted({c.episodes for c in sel.cells})
    path = rel(loaded.path)
    text = (
        f"{suite.description or suite.name}. Scale: {scale.title} ({scale.description}). "
        f"Ours: normalised score, mean ± s.e. over "
        f"{'/'.join(map(str, episodes))} evaluation episodes per cell, pooled over training "
        f"seed(s) {', '.join(map(str, suite.seeds))}; tier `{suite.tier}` ({tier_text(loaded)})"
    )
    if planner_cells:
        text += f"; budget: {budget_summary(planner_cells)}"
    # Only where some cell ran at another precision than its recipe's: old records never do.
    line = precision_line(sel.records)
    if line:
        text += f"; {line}"
    if suite.paper and scale.paper:
        text += f". Paper: {suite.paper_source or 'as reported'}"
        derived = [r.label or r.id for r in suite.table_rows() if r.paper_mean_of_envs]
        if derived:
            text += (
                f"; the paper prints no row {', '.join(derived)}: its paper values there are "
                "the mean of the paper's values on that row's envs"
            )
    return text + f". Reproduce: `hdbench run {path} && hdbench report {path}`."
