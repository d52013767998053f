"""The default executor: every cell in this process, one after the other (`Runner.run`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from hdbench.runner import Runner, RunSummary


class LocalExecutor:
    name = "local"

    def run(self, runner: Runner) -> RunSummary:
        return runner.run()
