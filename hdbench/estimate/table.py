"""The cost table: per cell, the updates it still trains and the hours they and its evaluation
take, from timings measured elsewhere (`timing`) and the paper's rates (`paper`). Pure: no
torch, no clock, so tests build `CellWork` rows by hand.

A model (component key) shared by several cells is charged to the first unfinished cell that
needs it, at the most updates any of them asks for, less the updates finished cells already
trained it to (the runner resumes a model from its checkpoints, so a longer budget only pays
the difference).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field


@dataclass(frozen=True)
class ModelUse:
    """One component a cell trains: its component key (what the runner shares by) and the key
    of its shape (what one timing serves)."""

    name: str  # "dense", "high", "low", "policy"
    key: str
    shape: str
    paper_s_per_100: float | None = None  # the paper's training rate for it, None: no rate


@dataclass(frozen=True)
class CellWork:
    """What one cell asks of the machine. `plans` = plan calls per episode (1 open-loop,
    ceil(max_steps / replan_every) closed-loop); `plan_shape` keys its timing ('' for
    reference policies, which are not timed)."""

    key: str
    label: str
    env: str
    seed: int
    kind: str  # "planner" | "reference"
    train_steps: int
    checkpoints: int
    episodes: int
    plans: int
    models: tuple[ModelUse, ...] = ()
    plan_shape: str = ""
    paper_plan_s: float | None = None
    finished: bool = False
    refused: str = ""  # why `hdbench run` would refuse the cell before training ("": it runs)


@dataclass(frozen=True)
class Timings:
    """Measured here: seconds per update per model shape, seconds per plan per episode (its
    share of one batched plan call) per plan shape."""

    s_per_update: Mapping[str, float] = field(default_factory=dict)
    s_per_episode_plan: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class CellCost:
    """One row of the table. Hours are None where nothing could say (no timing, no paper rate)."""

    cell: CellWork
    updates: int  # updates this cell's run still trains (shared models counted once)
    train_h: float | None
    eval_h: float | None
    gpu_train_h: float | None
    gpu_eval_h: float | None
    status: str  # "finished", "to run", "reference"
    shared: tuple[str, ...] = ()  # its components an earlier cell trains (charged there)

    @property
    def hours(self) -> float:
        """This machine's training plus evaluation hours (unknown parts count 0)."""
        return (self.train_h or 0.0) + (self.eval_h or 0.0)

    @property
    def gpu_hours(self) -> float:
        return (self.gpu_train_h or 0.0) + (self.gpu_eval_h or 0.0)


def _sum(values: Iterable[float | None]) -> float | None:
    known = [v for v in values if v is not None]
    return sum(known) if known else None


def cost_table(cells: list[CellWork], timings: Timings) -> list[CellCost]:
    """cells in run order -> one CellCost per cell. Finished cells cost 0; each component key is
    trained once, by the first unfinished cell that needs it, to the largest budget asked."""
    trained: dict[str, int] = {}  # component key -> updates finished cells trained it to
    wanted: dict[str, int] = {}  # component key -> most updates an unfinished cell asks
    for cell in cells:
        for model in cell.models:
            book = trained if cell.finished else wanted
            book[model.key] = max(book.get(model.key, 0), cell.train_steps)
    charged: set[str] = set()
    rows = []
    for cell in cells:
        if cell.finished or cell.kind == "reference":
            status = "finished" if cell.finished else "reference"
            rows.append(CellCost(cell, 0, 0.0, 0.0, 0.0, 0.0, status))
            continue
        updates, train_h, gpu_h, shared = 0, [], [], []
        for model in cell.models:
            if model.key in charged:
                shared.append(model.name)
                continue
            charged.add(model.key)
            todo = max(0, wanted[model.key] - trained.get(model.key, 0))
            updates += todo
            rate = timings.s_per_update.get(model.shape)
            train_h.append(None if rate is None else todo * rate / 3600)
            paper = model.paper_s_per_100
            gpu_h.append(None if paper is None else todo / 100 * paper / 3600)
        n_plans = cell.episodes * cell.checkpoints * cell.plans
        per_plan = timings.s_per_episode_plan.get(cell.plan_shape)
        eval_h = None if per_plan is None else n_plans * per_plan / 3600
        gpu_eval = None if cell.paper_plan_s is None else n_plans * cell.paper_plan_s / 3600
        # A cell whose models all came with earlier cells trains nothing: 0, not unknown.
        rows.append(
            CellCost(
                cell,
                updates,
                _sum(train_h) if train_h else 0.0,
                eval_h,
                _sum(gpu_h) if gpu_h else 0.0,
                gpu_eval,
                # Refused here (not timed, its hours unknown), it still costs a GPU its hours.
                cell.refused or "to run",
                tuple(shared),
            )
        )
    return rows


def totals(rows: list[CellCost]) -> dict[str, float]:
    """Sums over the table: updates, this machine's and the paper GPU's hours."""
    return {
        "updates": float(sum(r.updates for r in rows)),
        "train_h": sum(r.train_h or 0.0 for r in rows),
        "eval_h": sum(r.eval_h or 0.0 for r in rows),
        "hours": sum(r.hours for r in rows),
        "gpu_train_h": sum(r.gpu_train_h or 0.0 for r in rows),
        "gpu_eval_h": sum(r.gpu_eval_h or 0.0 for r in rows),
        "gpu_hours": sum(r.gpu_hours for r in rows),
    }
