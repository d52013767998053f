"""A planner cell at the other precision: the same recipe with `bf16` flipped, a cell (and a
key) of its own. The runner computes a bf16 recipe at fp32 this way where the device has no
native bf16 (hdbench.runner.precision), and the report reads such a cell's result for the
recipe (hdbench.report.tables.select)."""

from __future__ import annotations

from hdbench.suites.cells import Cell


def with_bf16(cell: Cell, bf16: bool) -> Cell:
    """`cell` with its config's `bf16` set to `bf16` (the cell itself where it already is); its
    key is whatever key that config gives, e.g. a bf16 recipe at fp32 has the fp32 recipe's."""
    if cell.config is None or cell.config.bf16 == bf16:
        return cell
    return cell.model_copy(update={"config": cell.config.model_copy(update={"bf16": bf16})})
