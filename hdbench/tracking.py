"""MLflow tracking: an experiment per suite, a parent run per (baseline, env), a run per seed.

Everything goes through an explicit `MlflowClient` (no active-run global state), so several
trackers (tests, sweeps) can coexist in one process. The default store is
`sqlite:///<project root>/mlflow.db`, overridable by `MLFLOW_TRACKING_URI`; artifacts go beside a
sqlite store in `mlruns/` (the `./mlruns` *file* store is refused by MLflow 3 unless
MLFLOW_ALLOW_FILE_STORE=true, so we never use it as the tracking store).
"""

from __future__ import annotations

import math
import os
import subprocess
import time
from pathlib import Path
from typing import Any

from hdbench.paths import project_root
from hdbench.suites import Cell

_TAG = "hdbench."
# MLflow accepts at most 1000 metrics and 100 params per log_batch call.
_METRIC_BATCH = 1000
_PARAM_BATCH = 100


def default_tracking_uri(root: Path | None = None) -> str:
    """MLFLOW_TRACKING_URI if set, else the sqlite store in the project root."""
    uri = os.environ.get("MLFLOW_TRACKING_URI")
    if uri:
        return uri
    return f"sqlite:///{(root or project_root()).resolve() / 'mlflow.db'}"


def artifact_root_for(uri: str) -> str | None:
    """Where artifacts go for a sqlite store: `mlruns/` beside the database file."""
    if not uri.startswith("sqlite:///"):
        return None  # a tracking server decides its own artifact store
    # sqlite:////abs/db is absolute, sqlite:///rel.db is relative to the working directory.
    db = Path(uri.removeprefix("sqlite:///")).resolve()
    return (db.parent / "mlruns").as_uri()


def git_commit(root: Path | None = None) -> str:
    """HEAD's commit, with `+dirty` when tracked files changed; `unknown` outside git."""
    root = root or project_root()
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=root,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        return sha + ("+dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


class CellRun:
    """The nested MLflow run of one cell. Metrics are buffered and sent in batches."""

    def __init__(self, client: Any, run_id: str) -> None:
        self.client = client
        self.run_id = run_id
        self._buffer: list = []

    def log_params(self, params: dict[str, Any]) -> None:
        from mlflow.entities import Param

        items = [Param(k, str(v)) for k, v in sorted(params.items())]
        for i in range(0, len(items), _PARAM_BATCH):
            self.client.log_batch(self.run_id, params=items[i : i + _PARAM_BATCH])

    def set_tags(self, tags: dict[str, Any]) -> None:
        from mlflow.entities import RunTag

        self.client.log_batch(self.run_id, tags=[RunTag(k, str(v)) for k, v in tags.items()])

    def log_metric(self, name: str, value: float, step: int) -> None:
        """A MetricLogger: buffered; non-finite values are kept out (MLflow rejects NaN)."""
        from mlflow.entities import Metric

        value = float(value)
        if not math.isfinite(value):
            return
        self._buffer.append(Metric(name, value, int(time.time() * 1000), int(step)))
        if len(self._buffer) >= _METRIC_BATCH:
            self.flush()

    def flush(self) -> None:
        if self._buffer:
            self.client.log_batch(self.run_id, metrics=self._buffer)
            self._buffer = []

    def log_artifact(self, path: Path, artifact_path: str | None = None) -> None:
        path = Path(path)
        if path.is_dir():
            self.client.log_artifacts(self.run_id, str(path), artifact_path)
        elif path.is_file():
            self.client.log_artifact(self.run_id, str(path), artifact_path)

    def end(self, status: str = "FINISHED") -> None:
        self.flush()
        self.client.set_terminated(self.run_id, status=status)


class NullRun(CellRun):
    """A CellRun that records nothing (tracking disabled)."""

    def __init__(self) -> None:
        self.run_id = ""
        self._buffer = []

    def log_params(self, params: dict[str, Any]) -> None:
        pass

    def set_tags(self, tags: dict[str, Any]) -> None:
        pass

    def log_metric(self, name: str, value: float, step: int) -> None:
        pass

    def flush(self) -> None:
        pass

    def log_artifact(self, path: Path, artifact_path: str | None = None) -> None:
        pass

    def end(self, status: str = "FINISHED") -> None:
        pass


class Tracker:
    """Creates the suite's experiment and the runs of its cells in one MLflow store."""

    def __init__(self, uri: str | None = None, enabled: bool = True) -> None:
        self.uri = uri or default_tracking_uri()
        self.enabled = enabled
        self._client = None

    @property
    def client(self) -> Any:
        if self._client is None:
            from mlflow.tracking import MlflowClient

            self._client = MlflowClient(tracking_uri=self.uri)
        return self._client

    def experiment(self, name: str) -> str:
        """The experiment id for a suite, created on first use."""
        exp = self.client.get_experiment_by_name(name)
        if exp is not None:
            return exp.experiment_id
        location = artifact_root_for(self.uri)
        return self.client.create_experiment(
            name, artifact_location=f"{location}/{name}" if location else None
        )

    def _find_run(self, experiment_id: str, tags: dict[str, str]) -> str | None:
        query = " and ".join(f"tags.`{k}` = '{v}'" for k, v in tags.items())
        runs = self.client.search_runs([experiment_id], filter_string=query, max_results=1)
        return runs[0].info.run_id if runs else None

    def parent_run(self, experiment_id: str, label: str, env: str, run_name: str) -> str:
        """The parent run of a (baseline, env) group: found again by tags, else created."""
        tags = {f"{_TAG}label": label, f"{_TAG}env": env, f"{_TAG}role": "group"}
        run_id = self._find_run(experiment_id, tags)
        if run_id is None:
            run = self.client.create_run(experiment_id, tags=tags, run_name=run_name)
            run_id = run.info.run_id
        return run_id

    def start_cell(self, cell: Cell, tags: dict[str, Any]) -> CellRun:
        """A nested run for one cell under its (label, env) parent; tags as given plus the
        cell's identity."""
        if not self.enabled:
            return NullRun()
        exp = self.experiment(cell.suite)
        parent = self.parent_run(exp, cell.label, cell.env, f"{cell.label} / {cell.env}")
        identity = cell.identity()
        identity["cell_key"] = identity.pop("key")
        all_tags = {
            "mlflow.parentRunId": parent,
            f"{_TAG}role": "cell",
            **{f"{_TAG}{k}": v for k, v in identity.items()},
            **tags,
        }
        run = self.client.create_run(
            exp,
            tags={k: str(v) for k, v in all_tags.items()},
            run_name=f"{cell.label} / {cell.env} / seed {cell.seed}",
        )
        # The parent shows the group's latest state in the UI's run list.
        self.client.set_terminated(parent, status="FINISHED")
        return CellRun(self.client, run.info.run_id)

    def start_run(self, experiment: str, run_name: str, tags: dict[str, Any]) -> CellRun:
        """A top-level run (e.g. a sweep) in the named experiment."""
        if not self.enabled:
            return NullRun()
        exp = self.experiment(experiment)
        run = self.client.create_run(
            exp, tags={k: str(v) for k, v in tags.items()}, run_name=run_name
        )
        return CellRun(self.client, run.info.run_id)

    def start_child(self, parent: CellRun, run_name: str, tags: dict[str, Any]) -> CellRun:
        """A run nested under `parent` in the same experiment."""
        if not self.enabled or not parent.run_id:
            return NullRun()
        exp = self.client.get_run(parent.run_id).info.experiment_id
        run = self.client.create_run(
            exp,
            tags={"mlflow.parentRunId": parent.run_id, **{k: str(v) for k, v in tags.items()}},
            run_name=run_name,
        )
        return CellRun(self.client, run.info.run_id)
