"""The runner: suite -> cells -> dataset -> train -> evaluate -> results (cached, resumable).

It knows no benchmark: each cell's env family (`hdbench.families`) provides the dataset, the
reference policies and the evaluation protocol; planners keep the `TrainablePlanner` contract
(hdbench.planners.interfaces).

`Runner(loaded_suite, RunOptions(...)).run()` goes through every cell of the suite. A cell whose
record says `finished` is skipped (its key hashes the resolved config, env, seed and evaluation
settings, so a changed suite never reuses a stale result); `force` redoes it from scratch (its
models retrained from update 0, then evaluated) and `reeval` evaluates it again from its stored
checkpoints, each saying so. Training resumes by itself: every planner checkpoints under
`model_root/<component key>/` (one store for all suites). A cell that raises (NaN loss, a bug, a
missing dataset) is recorded as failed with its error and the suite goes on.

Kills. A killed run leaves its cell `running` on disk, which the next run redoes (training
resumes from the last checkpoint; every file on the way is written atomically), and its MLflow
runs RUNNING, which the next run of the suite closes (`Tracker.reap`: KILLED, or FINISHED when
the cell's result had been stored).

Concurrent runs. A cell is computed under a file lock (`ResultStore.lock_path`), and its
component model folders under locks of their own (hdbench.runner.model_store). A cell locked by
another process is put off until the others are done, then waited for; after taking a lock the
runner reads the cell's record again and skips a cell another process finished meanwhile.

The parts, each with one job: `options` (RunOptions, checked once, and their flags), `suite`
(the loop: Runner), `cell_job` (one cell start to end), `training`, `evaluation`,
`model_store` (locks, restarts, progress), `provenance` (dataset contents and their checks),
`copies` (cells copied between suites), `value_errors` (Table 4's J errors), `mlflow_log`,
`outcomes` (RunSummary, CellFailed, CellPruned).

The names below load on first use: the command line reads `hdbench.runner.options` to build its
parser, and a bad suite is refused before the imports a run needs.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

# name -> the module of this package that holds it
_HOMES = {
    "Runner": "suite",
    "default_results_dir": "suite",
    "build_planner": "suite",
    "select_cells": "suite",
    "RunOptions": "options",
    "add_option_flags": "options",
    "set_threads": "options",
    "RunSummary": "outcomes",
    "CellFailed": "outcomes",
    "CellPruned": "outcomes",
    "CellContext": "training",
    "PlannerFactory": "training",
    "EvaluatedCallback": "cell_job",
    "CellJob": "cell_job",
    "RecordingPolicy": "evaluation",
    "EVAL_CHECKPOINT_SECONDS": "evaluation",
    "PlanFigure": "evaluation",
    "default_model_root": "model_store",
    "eval_progress_path": "model_store",
    "running_progress": "model_store",
    "ModelStore": "model_store",
    "copy_conflict": "provenance",
    "other_contents": "provenance",
    "data_conflict": "provenance",
}

__all__ = [
    "CellContext",
    "CellFailed",
    "CellJob",
    "CellPruned",
    "EVAL_CHECKPOINT_SECONDS",
    "EvaluatedCallback",
    "ModelStore",
    "PlanFigure",
    "PlannerFactory",
    "RecordingPolicy",
    "RunOptions",
    "RunSummary",
    "Runner",
    "add_option_flags",
    "build_planner",
    "select_cells",
    "copy_conflict",
    "data_conflict",
    "default_model_root",
    "default_results_dir",
    "eval_progress_path",
    "other_contents",
    "running_progress",
    "set_threads",
]

if TYPE_CHECKING:
    from hdbench.runner.cell_job import CellJob, EvaluatedCallback
    from hdbench.runner.evaluation import EVAL_CHECKPOINT_SECONDS, PlanFigure, RecordingPolicy
    from hdbench.runner.model_store import (
        ModelStore,
        default_model_root,
        eval_progress_path,
        running_progress,
    )
    from hdbench.runner.options import RunOptions, add_option_flags, set_threads
    from hdbench.runner.outcomes import CellFailed, CellPruned, RunSummary
    from hdbench.runner.provenance import copy_conflict, data_conflict, other_contents
    from hdbench.runner.suite import Runner, build_planner, default_results_dir, select_cells
    from hdbench.runner.training import CellContext, PlannerFactory


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'hdbench.runner' has no attribute {name!r}")
    return getattr(importlib.import_module(f"hdbench.runner.{home}"), name)
