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

v2 -> v3: the key leaves out the baseline's label, so a relabelled baseline (Table 7's
"K1 (Diffuser)", Figure 3's "Diffuser-KS5") is the same cell as Table 1's "Diffuser" and is copied
from it instead of trained and evaluated again. Their stored results were already identical.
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


def legacy_key_v2(cell: Cell) -> str:
    """The key `cell` had while keys held the baseline's label."""
    blob = cell.model_dump(mode="json", exclude={"suite"}, exclude_defaults=True)
    return hashlib.sha256(json.dumps(blob, sort_keys=True).encode()).hexdigest()[:16]


def _stored_legacy_key(cell: Cell, store: ResultStore) -> str | None:
    """The newest legacy key of `cell` that `store` holds, if any."""
    for old in (legacy_key_v2(cell), legacy_key_v1(cell)):
        if old is not None and old != cell.key and store.record(old) is not None:
            return old
    return None


def migrate(loaded: LoadedSuite, store: ResultStore) -> list[tuple[str, str]]:
    """Rename every stored cell of the suite whose key is a legacy key of a current cell; returns
    the (old, new) pairs. Idempotent: a cell already under its current key is left alone."""
    moved = []
    for cell in expand(loaded):
        old = _stored_legacy_key(cell, store)
        if old is None:
            continue
        if store.record(cell.key) is not None:
            raise RuntimeError(
                f"{store.root}: both the legacy key {old} and the current key {cell.key} of "
                f"{cell.label} / {cell.env} / seed {cell.seed} are stored; remove one"
            )
        updates = {**cell.identity(), **cell.settings(), "previous_key": old}
        updates.pop("key")
        store.rename_cell(old, cell.key, updates)
        moved.append((old, cell.key))
    if moved:
        store.consolidate()
    return moved
