"""`hdbench estimate`: what a suite will cost before it runs. `table` computes the per-cell
table from timings (pure), `timing` measures them on this machine, `work` reads a suite's cells
(component keys, plans per episode, finished), `paper` maps cells to the paper's Table 6 rates,
`command` is the CLI (`add_parser`, `main`) and `total_hours` for `hdbench run`."""

from hdbench.estimate.command import RUN_CONFIRM_HOURS, add_parser, estimate, main, total_hours
from hdbench.estimate.table import CellCost, CellWork, ModelUse, Timings, cost_table, totals

__all__ = [
    "RUN_CONFIRM_HOURS",
    "CellCost",
    "CellWork",
    "ModelUse",
    "Timings",
    "add_parser",
    "cost_table",
    "estimate",
    "main",
    "total_hours",
    "totals",
]
