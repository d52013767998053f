"""`hdbench results migrate SUITE`: carry stored cells over a change in how cell keys are made.

A cell's key hashes everything that determines its result, so a schema change that moves or
drops a field changes every key, and a rerun would no longer find the finished cells. Each such
change adds a `legacy_key_*` function here that recomputes a current cell's key as the old schema
made it; the migration renames the stored cells whose old key matches and records the old key as
`previous_key`. A cell the old schema could not express (e.g. a closed-loop evaluation) has no
legacy key and is never matched.

v1 -> v2 (the env-family seam): `PlannerConfig.replan_every` and `sd_waypoint_mode` left the
planner config (the first became `EvalSpec.replan_every`, the second was never read), cells
gained `family` and `evaluation`, a dataset may name a real Minari id, and the key leaves out
fields at their default value (so adding a field with a default needs no migration again).
"""

from __future__ import annotations

import hashlib
import json

from hdbench.families.base import EvalSpec
from hdbench.results import ResultStore
from hdbench.suites import Cell, LoadedSuite, expand

# The v1 evaluation protocol: planners open loop, reference policies closed loop, env lengths.
_V1_EVAL = {"planner": EvalSpec(mode="open"), "reference": EvalSpec(mode="closed")}


def legacy_key_v1(cell: Cell) -> str | None:
    """The key `cell` had before the env-family seam, or None if v1 could not express it."""
    if cell.family != "maze2d" or cell.dataset.minari_id is not None:
        return None
    # v1 scored mazes on hdbench's own scale only: its results are not this cell's.
    if cell.scoring:
        return None
    if cell.evaluation != _V1_EVAL[cell.kind]:
        return None
    blob = cell.model_dump(mode="json", exclude={"suite", "family", "evaluation", "scoring"})
    blob["dataset"].pop("minari_id")
    if blob["config"] is not None:
        blob["config"].update(replan_every=1, sd_waypoint_mode="every_k")
    return hashlib.sha256(json.dumps(blob, sort_keys=True).encode()).hexdigest()[:16]


def migrate(loaded: LoadedSuite, store: ResultStore) -> list[tuple[str, str]]:
    """Rename every stored cell of the suite whose key is a v1 key of a current cell; returns the
    (old, new) pairs. Idempotent: a cell already under its current key is left alone."""
    moved = []
    for cell in expand(loaded):
        old = legacy_key_v1(cell)
        if old is None or old == cell.key or store.record(old) is None:
            continue
        if store.record(cell.key) is not None:
            raise RuntimeError(
                f"{store.root}: both the v1 key {old} and the current key {cell.key} of "
                f"{cell.label} / {cell.env} / seed {cell.seed} are stored; remove one"
            )
        updates = {**cell.identity(), **cell.settings(), "previous_key": old}
        updates.pop("key")
        store.rename_cell(old, cell.key, updates)
        moved.append((old, cell.key))
    if moved:
        store.consolidate()
    return moved
