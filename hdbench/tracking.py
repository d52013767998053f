"""MLflow tracking: an experiment per suite, a parent run per (baseline, env), a run per seed.

Everything goes through an explicit `MlflowClient` (no active-run global state), so several
trackers (tests, sweeps) can coexist in one process. The default store is
`sqlite:///<project root>/mlflow.db`, overridable by `MLFLOW_TRACKING_URI`; artifacts go beside a
sqlite store in `mlruns/` (the `./mlruns` *file* store is refused by MLflow 3 unless
MLFLOW_ALLOW_FILE_STORE=true, so we never use it as the tracking store).

Kills and concurrent runs. Every run hdbench creates carries the host, pid and process start time
of its process (`hdbench.host`, `hdbench.pid`, `hdbench.pid_start`); `Tracker.reap` (called by the
runner when a suite starts and when it takes over a cell whose holder died, and by `report`)
closes the RUNNING runs of an experiment whose process is gone, so a `kill -9` never leaves a run
RUNNING for ever. `report` keeps one report run per suite (`Tracker.log_report`). Creating the
store's tables, an experiment or a group's parent run happens under a file lock beside the sqlite
file (`mlruns/.locks/<db>/`; in the temp folder for a tracking server), so processes started
together on a new suite do not race; an experiment created meanwhile elsewhere ("already exists")
is read back. Parent runs are found by a tag holding a hash of (label, env) (`hdbench.group`),
never by quoting a label in a filter.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import socket
import subprocess
import tempfile
import time
from collections.abc import Collection
from contextlib import contextmanager
from pathlib import Path
from typing import Any
from urllib.parse import urlparse
from urllib.request import url2pathname

from filelock import FileLock

from hdbench.paths import contained, project_root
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


def _artifact_location(uri: str, experiment: str) -> str | None:
    """An experiment's artifact folder, `mlruns/<experiment>` beside a sqlite store (None: the
    server decides). The suite name must not climb out of mlruns/: `..` would put every run's
    artifacts into the project root."""
    root = artifact_root_for(uri)
    if root is None:
        return None
    folder = Path(url2pathname(urlparse(root).path))
    return contained(folder, experiment, what="suite name", flat=True).as_uri()


def _process_start(pid: int) -> str:
    """A process's start time (clock ticks after boot, from /proc; '' where unknown): with the
    pid it tells the process that made a run from a later one that got the same pid."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return ""
    # The command name (field 2) may hold spaces and parentheses: count from the last ')'.
    fields = stat.rsplit(")", 1)[-1].split()
    return fields[19] if len(fields) > 19 else ""


def process_tags() -> dict[str, str]:
    """Tags naming this process, so a later run can tell whether it is still alive."""
    pid = os.getpid()
    tags = {f"{_TAG}host": socket.gethostname(), f"{_TAG}pid": str(pid)}
    start = _process_start(pid)
    if start:
        tags[f"{_TAG}pid_start"] = start
    return tags


def process_alive(host: str | None, pid: int, start: str | None = None) -> bool | None:
    """Whether the process named by `process_tags` still runs: None for another host (unknown)."""
    if host != socket.gethostname():
        return None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass  # alive, under another user
    if start:
        now = _process_start(pid)
        if now and now != start:
            return False  # the pid was reused by a later process
    return True


def _digest(*parts: str) -> str:
    return hashlib.sha256(json.dumps(parts).encode()).hexdigest()[:32]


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
        from mlflow.exceptions import MlflowException

        items = [Param(k, str(v)) for k, v in sorted(params.items())]
        for i in range(0, len(items), _PARAM_BATCH):
            batch = items[i : i + _PARAM_BATCH]
            try:
                self.client.log_batch(self.run_id, params=batch)
            except MlflowException as err:
                # Seen under load with two processes on one sqlite store: a batch of this run's
                # own params fails its UNIQUE constraint (params.key, params.run_uuid). MLflow
                # skips params already logged with the same value, so one retry either finds
                # them all there or inserts them; a changed value still fails.
                if "UNIQUE constraint" not in str(err):
                    raise
                self.client.log_batch(self.run_id, params=batch)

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

    def log_dataset(self, name: str, digest: str, source: str, context: str = "training") -> None:
        """The training data as an MLflow dataset input (the UI's Datasets column)."""
        from mlflow.entities import Dataset, DatasetInput, InputTag
        from mlflow.exceptions import MlflowException

        dataset = Dataset(
            name=name,
            digest=digest,
            source_type="minari",
            source=json.dumps({"dataset_id": source}),
        )
        tags = [InputTag("mlflow.data.context", context)]
        inputs = [DatasetInput(dataset, tags=tags)]
        try:
            self.client.log_inputs(self.run_id, datasets=inputs)
        except MlflowException:
            # Processes logging one new dataset into one experiment at once race on its row
            # (unique per experiment, name and digest): the loser's retry finds the row made.
            self.client.log_inputs(self.run_id, datasets=inputs)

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

    def log_dataset(self, name: str, digest: str, source: str, context: str = "training") -> None:
        pass

    def end(self, status: str = "FINISHED") -> None:
        pass


# MLflow 3's UI opens an experiment of unknown kind on its GenAI view ("Send your first
# trace"); this tag (the UI's own) makes it open on the runs table.
EXPERIMENT_KIND_TAG = "mlflow.experimentKind"
EXPERIMENT_KIND = "custom_model_development"


def runs_url(experiment_id: str, host: str = "127.0.0.1", port: int = 5000) -> str:
    """The MLflow UI's runs table of one experiment (the `workflowType` parameter picks the
    classic ML view for experiments created before they carried the kind tag)."""
    return f"http://{host}:{port}/#/experiments/{experiment_id}?workflowType=machine_learning"


class Tracker:
    """Creates the suite's experiment and the runs of its cells in one MLflow store."""

    def __init__(self, uri: str | None = None, enabled: bool = True) -> None:
        self.uri = uri or default_tracking_uri()
        self.enabled = enabled
        self._client = None
        self._experiments: dict[str, str] = {}

    def _lock_dir(self) -> Path:
        if self.uri.startswith("sqlite:///"):
            db = Path(self.uri.removeprefix("sqlite:///").split("?", 1)[0]).resolve()
            # Beside the artifacts (`mlruns/`, already ignored by git), one folder per database.
            return db.parent / "mlruns" / ".locks" / db.name
        return Path(tempfile.gettempdir()) / "hdbench-mlflow-locks" / _digest(self.uri)

    @contextmanager
    def _locked(self, *what: str):
        """A file lock shared by every process using this store (on this machine)."""
        folder = self._lock_dir()
        folder.mkdir(parents=True, exist_ok=True)
        with FileLock(str(folder / f"{_digest(*what)}.lock")):
            yield

    @property
    def client(self) -> Any:
        if self._client is None:
            from mlflow.tracking import MlflowClient

            # The first client of a new sqlite file creates its tables: one process at a time.
            with self._locked("store"):
                client = MlflowClient(tracking_uri=self.uri)
                client.search_experiments(max_results=1)
            self._client = client
        return self._client

    def experiment(self, name: str) -> str:
        """The experiment id for a suite, created on first use (race-safe)."""
        if name in self._experiments:
            return self._experiments[name]
        from mlflow.exceptions import MlflowException

        with self._locked("experiment", name):
            exp = self.client.get_experiment_by_name(name)
            if exp is None:
                try:
                    exp_id = self.client.create_experiment(
                        name,
                        artifact_location=_artifact_location(self.uri, name),
                        tags={EXPERIMENT_KIND_TAG: EXPERIMENT_KIND},
                    )
                except MlflowException:
                    # Created meanwhile by a process this lock does not reach (another machine).
                    exp = self.client.get_experiment_by_name(name)
                    if exp is None:
                        raise
                    exp_id = exp.experiment_id
            else:
                exp_id = exp.experiment_id
                if EXPERIMENT_KIND_TAG not in exp.tags:
                    self.client.set_experiment_tag(exp_id, EXPERIMENT_KIND_TAG, EXPERIMENT_KIND)
        self._experiments[name] = exp_id
        return exp_id

    def _search(self, experiment_id: str, query: str) -> list:
        runs, token = [], None
        while True:
            page = self.client.search_runs(
                [experiment_id], filter_string=query, max_results=1000, page_token=token
            )
            runs.extend(page)
            token = page.token
            if not token:
                return runs

    def parent_run(self, experiment_id: str, label: str, env: str, run_name: str) -> str:
        """The parent run of a (baseline, env) group: found again by tags, else created."""
        group = _digest(label, env)
        query = f"tags.`{_TAG}group` = '{group}' and tags.`{_TAG}role` = 'group'"
        with self._locked("group", experiment_id, group):
            runs = self._search(experiment_id, query)
            if runs:
                return min(runs, key=lambda r: r.info.start_time).info.run_id
            legacy = self._legacy_parent(experiment_id, label, env)
            if legacy is not None:
                self.client.set_tag(legacy, f"{_TAG}group", group)
                return legacy
            tags = {
                f"{_TAG}label": label,
                f"{_TAG}env": env,
                f"{_TAG}role": "group",
                f"{_TAG}group": group,
                **process_tags(),
            }
            return self.client.create_run(experiment_id, tags=tags, run_name=run_name).info.run_id

    def _legacy_parent(self, experiment_id: str, label: str, env: str) -> str | None:
        """A parent made before parents carried `hdbench.group`, found by label and env. Only
        values a filter can quote are searched; no such parent can hold another (an apostrophe
        in a label made the old filter fail)."""
        if any(c in v for v in (label, env) for c in "'\\\""):
            return None
        query = (
            f"tags.`{_TAG}label` = '{label}' and tags.`{_TAG}env` = '{env}' "
            f"and tags.`{_TAG}role` = 'group'"
        )
        runs = self.client.search_runs([experiment_id], filter_string=query, max_results=1)
        return runs[0].info.run_id if runs else None

    def reap(self, experiment: str, finished_run_ids: Collection[str] = ()) -> dict[str, str]:
        """Close the RUNNING runs of `experiment` whose process is gone (by their process tags):
        FINISHED when the run id is in `finished_run_ids` (its cell's result was stored, the
        process died before closing the run), else KILLED. Runs of live processes, of other
        hosts, or without process tags (made before hdbench wrote them) are left alone.
        Returns run id -> the status given."""
        if not self.enabled:
            return {}
        found = self.client.get_experiment_by_name(experiment)
        if found is None:
            return {}  # nothing to close; not created just for this
        exp = found.experiment_id
        dead = []
        for run in self._search(exp, "attributes.status = 'RUNNING'"):
            tags = run.data.tags
            pid = tags.get(f"{_TAG}pid", "")
            if not pid.isdigit():
                continue
            host = tags.get(f"{_TAG}host")
            if process_alive(host, int(pid), tags.get(f"{_TAG}pid_start")) is False:
                dead.append((run.info.run_id, f"process {pid} on {host} is gone"))
        closed = {}
        for run_id, why in dead:
            status = "FINISHED" if run_id in finished_run_ids else "KILLED"
            self.client.set_tag(run_id, f"{_TAG}closed_by", f"{why}; closed by a later run")
            self.client.set_terminated(run_id, status=status)
            closed[run_id] = status
        return closed

    def log_report(
        self, experiment: str, folder: Path, finished_run_ids: Collection[str] = ()
    ) -> str:
        """The rendered report `folder` as the artifacts of the suite's one `report` run; -> its
        id ('' when disabled). Runs that dead processes left RUNNING are closed first (`reap`).
        The new run is filled before the earlier report runs are deleted (their artifacts with
        them, where they lie under this store's mlruns/): a kill in between leaves one more,
        which the next report removes, never none."""
        if not self.enabled:
            return ""
        self.reap(experiment, finished_run_ids)
        exp = self.experiment(experiment)
        with self._locked("report", exp):
            earlier = self._search(exp, f"tags.`{_TAG}role` = 'report'")
            run = self.start_run(experiment, run_name="report", tags={f"{_TAG}role": "report"})
            try:
                run.log_artifact(Path(folder), "report")
            except BaseException:
                run.end("FAILED")
                raise
            run.end("FINISHED")
            for old in earlier:
                self._delete_run(old)
        return run.run_id

    def _delete_run(self, run: Any) -> None:
        """Delete a run and, when they are files under this store's mlruns/, its artifacts."""
        self.client.delete_run(run.info.run_id)
        root = artifact_root_for(self.uri)
        uri = run.info.artifact_uri or ""
        if root is None or not uri.startswith("file:"):
            return
        artifacts = Path(url2pathname(urlparse(uri).path))
        mlruns = Path(url2pathname(urlparse(root).path))
        # Only the run's own folder (<experiment>/<run id>/artifacts), never anything above it.
        if artifacts.name == "artifacts" and artifacts.parent.name == run.info.run_id:
            if artifacts.resolve().is_relative_to(mlruns.resolve()):
                shutil.rmtree(artifacts.parent, ignore_errors=True)

    def start_cell(self, cell: Cell, tags: dict[str, Any], parent: str | None = None) -> CellRun:
        """A nested run for one cell under `parent` (a sweep trial's run, in its experiment, so
        a trial and its cell are one tree) or else under its (label, env) group's run; tags as
        given plus the cell's identity and this process's."""
        if not self.enabled:
            return NullRun()
        group = parent is None
        if group:
            exp = self.experiment(cell.suite)
            parent = self.parent_run(exp, cell.label, cell.env, f"{cell.label} / {cell.env}")
        else:
            exp = self.client.get_run(parent).info.experiment_id
        identity = cell.identity()
        identity["cell_key"] = identity.pop("key")
        all_tags = {
            "mlflow.parentRunId": parent,
            f"{_TAG}role": "cell",
            **{f"{_TAG}{k}": v for k, v in identity.items()},
            **process_tags(),
            **tags,
        }
        run = self.client.create_run(
            exp,
            tags={k: str(v) for k, v in all_tags.items()},
            run_name=f"{cell.label} / {cell.env} / seed {cell.seed}",
        )
        if group:
            # The parent shows the group's latest state in the UI's run list.
            self.client.set_terminated(parent, status="FINISHED")
        return CellRun(self.client, run.info.run_id)

    def update_group(
        self, cell: Cell, params: dict[str, Any], metrics: dict[str, float], step: int
    ) -> None:
        """Give the (label, env) parent run what its seeds share: `params` (the config less the
        seed, identical across seeds) and `metrics` pooled over its finished seeds, so the
        collapsed run list shows a value per group."""
        if not self.enabled:
            return
        exp = self.experiment(cell.suite)
        parent = CellRun(
            self.client, self.parent_run(exp, cell.label, cell.env, f"{cell.label} / {cell.env}")
        )
        logged = self.client.get_run(parent.run_id).data.params
        # Params are immutable in MLflow: log only the ones not there yet.
        parent.log_params({k: v for k, v in params.items() if k not in logged})
        for name, value in metrics.items():
            parent.log_metric(name, value, step)
        parent.flush()

    def start_run(self, experiment: str, run_name: str, tags: dict[str, Any]) -> CellRun:
        """A top-level run (e.g. a sweep) in the named experiment."""
        if not self.enabled:
            return NullRun()
        exp = self.experiment(experiment)
        run = self.client.create_run(
            exp, tags={k: str(v) for k, v in {**process_tags(), **tags}.items()}, run_name=run_name
        )
        return CellRun(self.client, run.info.run_id)

    def start_child(self, parent: CellRun, run_name: str, tags: dict[str, Any]) -> CellRun:
        """A run nested under `parent` in the same experiment."""
        if not self.enabled or not parent.run_id:
            return NullRun()
        exp = self.client.get_run(parent.run_id).info.experiment_id
        run = self.client.create_run(
            exp,
            tags={
                "mlflow.parentRunId": parent.run_id,
                **{k: str(v) for k, v in {**process_tags(), **tags}.items()},
            },
            run_name=run_name,
        )
        return CellRun(self.client, run.info.run_id)
