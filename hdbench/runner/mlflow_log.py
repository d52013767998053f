"""What a cell's MLflow run holds beyond its metrics: its params, its closing tags, the group
run of its (label, env), the run of a copied cell, and the closing of killed processes' runs."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from typing import Any

import pandas as pd

from hdbench.results import ResultStore, load_cell_records
from hdbench.stats import mean_se
from hdbench.suites import Cell, LoadedSuite, expand
from hdbench.tracking import CellRun, Tracker


def plain(numbers: dict[str, Any]) -> dict[str, Any]:
    """A train report's numbers as JSON-safe Python values."""
    return {k: (v.item() if hasattr(v, "item") else v) for k, v in dict(numbers).items()}


def cell_params(cell: Cell) -> dict[str, Any]:
    """MLflow params: the cell's identity (less its key, a tag) and settings, config flattened."""
    params = {k: v for k, v in cell.identity().items() if k != "key"}
    settings = cell.settings()
    config = settings.pop("config") or {}
    evaluation = settings.pop("eval")
    params.update(settings)
    params.update({f"eval.{k}": v for k, v in evaluation.items()})
    params.update(config)
    return params


def close_dead_runs(
    tracker: Tracker, store: ResultStore, suite_name: str, echo: Callable[[str], None]
) -> None:
    """Close this suite's MLflow runs left RUNNING by killed processes (see Tracker.reap)."""
    if not tracker.enabled:
        return
    finished = {
        str(rec.get("mlflow_run_id"))
        for rec in load_cell_records(store.root)
        if rec.get("status") == "finished" and rec.get("mlflow_run_id")
    }
    try:
        closed = tracker.reap(suite_name, finished)
    except Exception as err:  # noqa: BLE001 - bookkeeping; the cells report MLflow errors
        echo(f"MLflow: could not close runs of killed processes: {err}")
        return
    if closed:
        counts = Counter(closed.values())
        said = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
        echo(f"MLflow: closed {len(closed)} runs left RUNNING by killed processes: {said}")


def log_copied(tracker: Tracker, store: ResultStore, cell: Cell, source: str, commit: str) -> None:
    """A copied cell's own MLflow run, tagged with the suite it came from, so the suite's
    experiment lists every column it reports: its params and the copied scores per
    evaluation checkpoint (no artifacts; the source's run holds them)."""
    run = tracker.start_cell(cell, {"hdbench.copied_from": source, "hdbench.git_commit": commit})
    run.log_params(cell_params(cell))
    episodes = store.episodes(cell.key)
    for updates, frame in [] if episodes is None else episodes.groupby("updates"):
        mean, se = mean_se(frame["score"])
        run.log_metric("score_mean", mean, int(updates))
        run.log_metric("score_se", se, int(updates))
    run.end("FINISHED")


def finish_cell_run(
    run: CellRun,
    record: dict[str, Any],
    *,
    cell: Cell,
    tracker: Tracker,
    store: ResultStore,
    loaded: LoadedSuite,
    grouped: bool,
) -> None:
    """Close the cell's run with its one-off numbers as tags (not single-point metrics), and
    (`grouped`) give its (label, env) parent the config and the score pooled over finished
    seeds."""
    tags = {
        f"hdbench.train.{comp}.{name}": value
        for comp, numbers in (record.get("train_report") or {}).items()
        for name, value in numbers.items()
    }
    for key in ("train_seconds", "eval_seconds"):
        if key in record:
            tags[f"hdbench.{key}"] = record[key]
    if tags:
        run.set_tags(tags)
    run.end("FINISHED")
    if not tracker.enabled or not grouped:
        return
    finals = []
    for other in expand(loaded):
        same = (other.label, other.env) == (cell.label, cell.env)
        if same and store.status(other.key) == "finished":
            eps = store.episodes(other.key)
            if eps is not None:
                finals.append(eps[eps["updates"] == eps["updates"].max()]["score"])
    if not finals:
        return
    pooled = pd.concat(finals)
    mean, se = mean_se(pooled)
    params = {k: v for k, v in cell_params(cell).items() if k not in ("seed",)}
    metrics = {"score_mean": mean, "score_se": se, "n_seeds": float(len(finals))}
    tracker.update_group(cell, params, metrics, step=cell.eval_steps[-1])
