"""What a run reports: a cell that failed or was pruned, and the summary of a whole run."""

from __future__ import annotations

from dataclasses import dataclass, field


class CellFailed(RuntimeError):
    """A cell's training or evaluation produced something unusable (e.g. a non-finite loss)."""


class CellPruned(Exception):
    """`on_evaluated` stopped a cell after the checkpoint at `updates` (not an error)."""

    def __init__(self, updates: int) -> None:
        super().__init__(f"pruned at {updates} updates")
        self.updates = updates


@dataclass
class RunSummary:
    """What a run did, by cell key (`removed_models`: model folders, by path)."""

    finished: list[str] = field(default_factory=list)  # computed: trained (or resumed), evaluated
    reevaluated: list[str] = field(default_factory=list)  # reeval: evaluated from checkpoints
    skipped: list[str] = field(default_factory=list)  # already finished
    concurrent: list[str] = field(default_factory=list)  # finished by another process meanwhile
    failed: list[str] = field(default_factory=list)
    pruned: list[str] = field(default_factory=list)  # stopped early by `on_evaluated`
    reused: list[str] = field(default_factory=list)
    not_run: list[str] = field(default_factory=list)  # reuse_only: nothing to copy
    trained: list[str] = field(default_factory=list)  # train_only: models trained, no result
    removed_models: list[str] = field(default_factory=list)  # force: retrained from update 0

    def __str__(self) -> str:
        text = f"{len(self.finished)} finished"
        if self.reevaluated:
            text += f", {len(self.reevaluated)} re-evaluated from checkpoints"
        text += f", {len(self.skipped)} skipped (already finished)"
        if self.concurrent:
            text += f", {len(self.concurrent)} finished by another process meanwhile"
        text += f", {len(self.reused)} copied from other suites, {len(self.failed)} failed"
        if self.pruned:
            text += f", {len(self.pruned)} pruned (stopped early, not finished)"
        if self.removed_models:
            text += f", {len(self.removed_models)} model folders retrained from scratch (--force)"
        if self.trained:
            text += f", {len(self.trained)} trained and not evaluated (--train-only)"
        return text + (f", {len(self.not_run)} not run (--reuse-only)" if self.not_run else "")
