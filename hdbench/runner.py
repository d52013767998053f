"""The runner: suite -> cells -> dataset -> train -> evaluate -> results (cached, resumable).

`Runner(loaded_suite).run()` goes through every cell of the suite. A cell whose record says
`finished` is skipped (its key hashes the resolved config, env, seed and evaluation settings, so a
changed suite never reuses a stale result); `force=True` redoes it, saying so. Training resumes by
itself: every planner checkpoints under `model_root/<component key>/`, and the same `model_root`
is shared by all cells and suites, so Multi2D reuses the Maze2D models and SD reuses HD's high
level. A cell that raises (NaN loss, a bug, a missing dataset) is recorded as failed with its
error and the suite goes on; a killed run leaves the cell `running`, which the next run redoes.

Dependencies are injected (no global state): the `Backend` provides datasets, evaluation and
reference policies, `planner_factory` builds planners (tests pass fakes for both).
"""

from __future__ import annotations

import math
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from hdbench.models.trainer import snapshot_path
from hdbench.planners.base import Policy
from hdbench.planners.config import PlannerConfig
from hdbench.results import EPISODE_COLUMNS, ResultStore
from hdbench.suites import Cell, DatasetSpec, LoadedSuite, expand, project_root
from hdbench.tracking import CellRun, Tracker, git_commit

PlannerFactory = Callable[[PlannerConfig, int, int], Any]


@dataclass(frozen=True)
class DatasetInfo:
    """A dataset ready for training: its id, a content hash, and the env's dimensions."""

    dataset_id: str
    data_hash: str
    obs_dim: int
    act_dim: int

    @property
    def data_key(self) -> str:
        """What planners hash into their component keys."""
        return f"{self.dataset_id}@{self.data_hash}"


class Backend(Protocol):
    """Datasets, evaluation and reference policies for the runner."""

    def dataset(self, spec: DatasetSpec) -> DatasetInfo:
        """Generate (once, cached) and describe the dataset."""
        ...

    def episodes(self, info: DatasetInfo) -> list:
        """The training episodes of a dataset."""
        ...

    def reference_policy(self, name: str, cell: Cell, info: DatasetInfo) -> Policy:
        """`expert`, `random` or `straight` for the cell's env."""
        ...

    def evaluate(self, policy: Policy, cell: Cell, info: DatasetInfo) -> list[dict[str, Any]]:
        """`cell.episodes` episodes seeded from `cell.eval_seed`; one dict per episode with at
        least `return`, `score` (normalised), `reached` (bool), `first_goal_step` (int or -1)."""
        ...


class MazeBackend:
    """The real backend: hdbench.data (Minari datasets) and hdbench.eval (batched rollouts).

    Planners are evaluated open loop in the mazes (Diffuser's maze2d protocol) unless they say
    otherwise with an `eval_mode` attribute; reference controllers run closed loop. Env batches are
    kept between evaluations (building a MuJoCo env costs ~0.1 s).
    """

    def __init__(self, progress: bool = True) -> None:
        self.progress = progress
        self._batches: dict[tuple[str, bool], Any] = {}
        self._refs: dict[str, Any] = {}

    def dataset(self, spec: DatasetSpec) -> DatasetInfo:
        from hdbench.data.generate import generate_dataset
        from hdbench.data.minari_io import read_local_metadata
        from hdbench.envs.maze2d import MazeBatch

        dataset_id = generate_dataset(
            spec.name, tier=spec.tier, seed=spec.seed, steps=spec.steps, progress=self.progress
        )
        meta = (read_local_metadata(dataset_id) or {}).get("hdbench", {})
        return DatasetInfo(
            dataset_id=dataset_id,
            data_hash=str(meta.get("content_sha256", "unknown"))[:16],
            obs_dim=MazeBatch.obs_dim,
            act_dim=MazeBatch.act_dim,
        )

    def episodes(self, info: DatasetInfo) -> list:
        from hdbench.data.minari_io import load_episodes

        return load_episodes(info.dataset_id)

    def reference_policy(self, name: str, cell: Cell, info: DatasetInfo) -> Policy:
        from hdbench.envs.maze2d import get_maze
        from hdbench.eval.rollout import ExpertPolicy, RandomPolicy, StraightToGoalPolicy

        if name == "expert":
            return ExpertPolicy(get_maze(cell.env_spec.maze))
        if name == "random":
            return RandomPolicy(seed=cell.eval_seed)
        return StraightToGoalPolicy()

    def evaluate(self, policy: Policy, cell: Cell, info: DatasetInfo) -> list[dict[str, Any]]:
        from hdbench.data.minari_io import reference_scores
        from hdbench.envs.maze2d import MazeBatch, get_maze
        from hdbench.eval.rollout import rollout

        spec = get_maze(cell.env_spec.maze)
        multi = cell.env_spec.goals == "random"
        if info.dataset_id not in self._refs:
            self._refs[info.dataset_id] = reference_scores(info.dataset_id)
        ref = self._refs[info.dataset_id].for_task(cell.env.split("-")[0])
        if (spec.name, multi) not in self._batches:
            self._batches[(spec.name, multi)] = MazeBatch(
                spec, min(cell.episodes, 50), multi_goal=multi
            )
        mode = "closed" if cell.kind == "reference" else getattr(policy, "eval_mode", "open")
        records = rollout(
            policy,
            spec,
            cell.episodes,
            seed=cell.eval_seed,
            multi_goal=multi,
            mode=mode,
            replan_every=cell.config.replan_every if cell.config else 1,
            ref=ref,
            batch=self._batches[(spec.name, multi)],
        )
        rows = []
        for rec in records:
            row = _as_dict(rec)
            # hdbench.eval's names -> the results schema's.
            row["return"] = row.pop("ret")
            row["reached"] = row.pop("reached_goal")
            row["first_goal_step"] = row.pop("first_at_goal")
            row["eval_episode_seed"] = row.pop("seed")
            rows.append(row)
        return rows

    def close(self) -> None:
        for batch in self._batches.values():
            batch.close()
        self._batches.clear()


def _as_dict(record: Any) -> dict[str, Any]:
    import dataclasses

    if dataclasses.is_dataclass(record):
        return dataclasses.asdict(record)
    return dict(vars(record))


class RecordingPolicy:
    """Wraps a policy and keeps the first `n` (start, goal, plan) triples it produces."""

    def __init__(self, policy: Policy, n: int) -> None:
        self.policy = policy
        self.n = n
        self.saved: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def plan(self, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
        plans = self.policy.plan(starts, goals)
        if self.saved is None and self.n > 0:
            k = min(self.n, len(starts))
            self.saved = (np.asarray(starts[:k]), np.asarray(goals[:k]), np.asarray(plans[:k]))
        return plans

    def act(self, obs: np.ndarray, goals: np.ndarray) -> np.ndarray:
        return self.policy.act(obs, goals)

    def __getattr__(self, name: str) -> Any:
        # Rollouts may look for optional attributes (e.g. a replan interval) on the policy.
        return getattr(self.policy, name)


class CellFailed(RuntimeError):
    """A cell's training or evaluation produced something unusable (e.g. a non-finite loss)."""


@dataclass
class RunSummary:
    """What a run did, by cell key."""

    finished: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    reused: list[str] = field(default_factory=list)
    not_run: list[str] = field(default_factory=list)  # reuse_only: nothing to copy

    def __str__(self) -> str:
        text = (
            f"{len(self.finished)} finished, {len(self.skipped)} skipped (already finished), "
            f"{len(self.reused)} copied from other suites, {len(self.failed)} failed"
        )
        return text + (f", {len(self.not_run)} not run (--reuse-only)" if self.not_run else "")


def default_results_dir(suite_name: str, root: Path | None = None) -> Path:
    return (root or project_root()) / "results" / suite_name


def default_model_root(root: Path | None = None) -> Path:
    # One store for every suite: a model is keyed by what determines its weights, not by suite.
    return (root or project_root()) / "runs" / "models"


class Runner:
    """Runs a loaded suite's cells; see the module docstring."""

    def __init__(
        self,
        loaded: LoadedSuite,
        *,
        results_dir: Path | None = None,
        model_root: Path | None = None,
        tracker: Tracker | None = None,
        backend: Backend | None = None,
        planner_factory: PlannerFactory | None = None,
        force: bool = False,
        only: list[str] | None = None,
        seeds: list[int] | None = None,
        reuse_only: bool = False,
        progress: bool = True,
        log_checkpoints: bool = True,
        echo: Callable[[str], None] = print,
    ) -> None:
        self.loaded = loaded
        self.store = ResultStore(results_dir or default_results_dir(loaded.name))
        self.model_root = Path(model_root or default_model_root())
        self.tracker = tracker or Tracker()
        self.backend = backend or MazeBackend()
        self.planner_factory = planner_factory or _build_planner
        self.force = force
        self.only = only
        # Splitting a suite by seed lets two processes (or machines) share it without ever
        # training the same model directory at once.
        self.seeds = seeds
        # Only copy finished cells from sibling suites, compute nothing (safe beside a run that
        # is training the same models).
        self.reuse_only = reuse_only
        self.progress = progress
        self.log_checkpoints = log_checkpoints
        self.echo = echo
        self._datasets: dict[DatasetSpec, DatasetInfo] = {}
        self._commit = git_commit()

    def cells(self) -> list[Cell]:
        """The suite's cells, filtered by `only` (baseline labels) and `seeds`."""
        from hdbench.errors import ConfigError

        cells = expand(self.loaded)
        if self.only:
            labels = {c.label for c in cells}
            unknown = [x for x in self.only if x not in labels]
            if unknown:
                raise ConfigError(f"--only {unknown}: no such baseline; allowed: {sorted(labels)}")
            cells = [c for c in cells if c.label in self.only]
        if self.seeds is not None:
            allowed = sorted(set(self.loaded.suite.seeds))
            unknown_seeds = [x for x in self.seeds if x not in allowed]
            if unknown_seeds:
                raise ConfigError(
                    f"--seeds {unknown_seeds}: not among the suite's seeds; allowed: {allowed}"
                )
            cells = [c for c in cells if c.seed in self.seeds]
        return cells

    def run(self) -> RunSummary:
        """Run (or skip) every cell; failures are recorded and do not stop the suite."""
        summary = RunSummary()
        cells = self.cells()
        bar = tqdm(cells, desc=f"{self.loaded.name} cells", unit="cell", disable=not self.progress)
        for cell in bar:
            bar.set_postfix_str(f"{cell.label} {cell.env} seed {cell.seed}")
            status = self.store.status(cell.key)
            if status == "finished" and not self.force:
                summary.skipped.append(cell.key)
                continue
            if status == "finished":
                self.echo(
                    f"--force: re-running finished cell {cell.label} {cell.env} seed "
                    f"{cell.seed} ({cell.key}); its old results are replaced"
                )
            record = None if self.force else self._reuse(cell)
            if record is not None:
                summary.reused.append(cell.key)
                continue
            if self.reuse_only:
                summary.not_run.append(cell.key)
                continue
            record = self.run_cell(cell)
            # Keep the tidy CSVs current, so a long run killed later still leaves them whole.
            self.store.consolidate()
            (summary.finished if record["status"] == "finished" else summary.failed).append(
                cell.key
            )
            if record["status"] == "failed":
                self.echo(
                    f"cell {cell.label} {cell.env} seed {cell.seed} failed: {record['error']}"
                )
        self.store.consolidate()
        if hasattr(self.backend, "close"):
            self.backend.close()
        return summary

    def _reuse(self, cell: Cell) -> dict[str, Any] | None:
        """Copy a finished cell with the same key from a sibling suite's results (e.g. Table 3
        shares Table 1's cells): same config, env, seed and evaluation, so the same result."""
        for other in sorted(self.store.root.parent.glob(f"*/cells/{cell.key}.json")):
            src = ResultStore(other.parent.parent)
            if src.root == self.store.root:
                continue
            record = src.record(cell.key)
            episodes = src.root / "episodes" / f"{cell.key}.csv"
            if not record or record.get("status") != "finished" or not episodes.is_file():
                continue
            eps = pd.read_csv(episodes).assign(suite=cell.suite)
            self.store.write_episodes(cell.key, eps)
            for plan in sorted((src.root / "plans" / cell.key).glob("*.npz")):
                with np.load(plan) as z:
                    self.store.save_plans(
                        cell.key, int(plan.stem), z["starts"], z["goals"], z["plans"]
                    )
            record = {**record, "suite": cell.suite, "reused_from": src.root.name}
            self.store.write_record(record)
            self.echo(f"{cell.label} {cell.env} seed {cell.seed}: copied from {src.root.name}")
            return record
        return None

    # ------------------------------------------------------------------------------------
    def _dataset(self, spec: DatasetSpec) -> DatasetInfo:
        if spec not in self._datasets:
            self._datasets[spec] = self.backend.dataset(spec)
        return self._datasets[spec]

    def _base_record(self, cell: Cell) -> dict[str, Any]:
        return {
            "key": cell.key,
            "suite": cell.suite,
            "label": cell.label,
            "kind": cell.kind,
            "planner": cell.planner,
            "env": cell.env,
            "seed": cell.seed,
            "tier": cell.tier,
            "episodes": cell.episodes,
            "eval_seed": cell.eval_seed,
            "eval_steps": list(cell.eval_steps),
            "dataset_name": cell.dataset.name,
            "dataset_tier": cell.dataset.tier,
            "config": cell.config.model_dump(mode="json") if cell.config else None,
            "git_commit": self._commit,
            "status": "running",
            "error": "",
            "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
        }

    def run_cell(self, cell: Cell) -> dict[str, Any]:
        """Train (or resume) and evaluate one cell; returns its stored record."""
        record = self._base_record(cell)
        self.store.remove_episodes(cell.key)
        self.store.write_record(record)
        run: CellRun | None = None
        try:
            run = self.tracker.start_cell(cell, {"hdbench.git_commit": self._commit})
            record["mlflow_run_id"] = run.run_id
            info = self._dataset(cell.dataset)
            record.update(dataset_id=info.dataset_id, dataset_hash=info.data_hash)
            run.set_tags(
                {"hdbench.dataset_id": info.dataset_id, "hdbench.dataset_hash": info.data_hash}
            )
            run.log_params(_params(cell))
            frames = self._train_and_evaluate(cell, info, run, record)
            episodes = pd.concat(frames, ignore_index=True)
            path = self.store.write_episodes(cell.key, episodes)
            run.log_artifact(path, "results")
            record.update(status="finished", finished=time.strftime("%Y-%m-%dT%H:%M:%S"))
            self.store.write_record(record)
            run.end("FINISHED")
        except KeyboardInterrupt:
            # Left `running` on disk: the next run redoes the cell (training resumes).
            if run is not None:
                run.end("KILLED")
            raise
        except Exception as err:  # noqa: BLE001 - a failing cell must not stop the suite
            record.update(
                status="failed",
                error=f"{type(err).__name__}: {err}",
                traceback=traceback.format_exc(limit=8),
                finished=time.strftime("%Y-%m-%dT%H:%M:%S"),
            )
            self.store.write_record(record)
            if run is not None:
                run.set_tags({"hdbench.error": record["error"][:5000]})
                run.end("FAILED")
        return record

    def _train_and_evaluate(
        self, cell: Cell, info: DatasetInfo, run: CellRun, record: dict[str, Any]
    ) -> list[pd.DataFrame]:
        if cell.kind == "reference":
            policy = self.backend.reference_policy(cell.planner, cell, info)
            return [self._evaluate(cell, info, policy, 0, run)]

        assert cell.config is not None
        planner = self.planner_factory(cell.config, info.obs_dim, info.act_dim)
        keys = planner.component_keys(info.data_key)
        record["train_keys"] = keys
        run.set_tags({f"hdbench.train_key.{name}": key for name, key in keys.items()})
        episodes = self.backend.episodes(info)
        t0 = time.perf_counter()
        # Snapshots at every evaluation step, so the budget curve reloads exactly those weights.
        report = planner.fit(
            episodes,
            self.model_root,
            log=run.log_metric,
            data_key=info.data_key,
            snapshot_steps=tuple(cell.eval_steps),
        )
        record["train_seconds"] = round(time.perf_counter() - t0, 3)
        record["train_report"] = {k: _plain(v) for k, v in report.components.items()}
        for comp, numbers in record["train_report"].items():
            loss = numbers.get("final_loss")
            if loss is not None and not math.isfinite(float(loss)):
                raise CellFailed(f"component {comp!r} ended training with loss {loss}")
            for name, value in numbers.items():
                if isinstance(value, int | float):
                    run.log_metric(f"{comp}/{name}", float(value), cell.config.train_steps)
        frames = []
        t0 = time.perf_counter()
        for step in cell.eval_steps:
            planner.load(self.model_root, info.data_key, step)
            frames.append(self._evaluate(cell, info, planner, step, run))
        record["eval_seconds"] = round(time.perf_counter() - t0, 3)
        if self.log_checkpoints:
            for name, key in keys.items():
                for path in _final_checkpoint_files(self.model_root / key, cell.config.train_steps):
                    run.log_artifact(path, f"checkpoints/{name}")
        return frames

    def _evaluate(
        self, cell: Cell, info: DatasetInfo, policy: Policy, updates: int, run: CellRun
    ) -> pd.DataFrame:
        recorder = RecordingPolicy(policy, cell.save_plans)
        rows = self.backend.evaluate(recorder, cell, info)
        if len(rows) != cell.episodes:
            raise CellFailed(f"evaluation returned {len(rows)} episodes, expected {cell.episodes}")
        df = pd.DataFrame(rows)
        for col in ("return", "score", "reached", "first_goal_step"):
            if col not in df.columns:
                raise CellFailed(f"evaluation records lack {col!r}")
        if "episode" not in df.columns:
            df["episode"] = np.arange(len(df))
        ident = dict(
            cell_key=cell.key,
            suite=cell.suite,
            label=cell.label,
            kind=cell.kind,
            planner=cell.planner,
            env=cell.env,
            seed=cell.seed,
            tier=cell.tier,
            updates=updates,
        )
        for k, v in ident.items():
            df[k] = v
        df = df[EPISODE_COLUMNS + [c for c in df.columns if c not in EPISODE_COLUMNS]]
        scores = df["score"].to_numpy(dtype=float)
        run.log_metric("score_mean", float(scores.mean()), updates)
        run.log_metric(
            "score_se",
            float(scores.std(ddof=1) / math.sqrt(len(scores))) if len(scores) > 1 else 0.0,
            updates,
        )
        run.log_metric("reached_rate", float(df["reached"].astype(float).mean()), updates)
        run.log_metric("return_mean", float(df["return"].astype(float).mean()), updates)
        if recorder.saved is not None:
            path = self.store.save_plans(cell.key, updates, *recorder.saved)
            run.log_artifact(path, "plans")
        return df


def _plain(numbers: dict[str, Any]) -> dict[str, Any]:
    """A train report's numbers as JSON-safe Python values."""
    return {k: (v.item() if hasattr(v, "item") else v) for k, v in dict(numbers).items()}


def _final_checkpoint_files(ckpt_dir: Path, step: int) -> list[Path]:
    """The EMA snapshot at this cell's budget and the extras beside it (not the optimiser-carrying
    resume point). The folder is shared across budgets, so its last snapshot may be a longer
    run's."""
    snap = snapshot_path(ckpt_dir, step)
    return [p for p in (snap, ckpt_dir / "extra.pt") if p.is_file()]


def _params(cell: Cell) -> dict[str, Any]:
    params: dict[str, Any] = {
        "env": cell.env,
        "seed": cell.seed,
        "episodes": cell.episodes,
        "eval_seed": cell.eval_seed,
        "eval_steps": list(cell.eval_steps),
        "dataset": cell.dataset.name,
        "dataset_tier": cell.dataset.tier,
        "kind": cell.kind,
        "planner": cell.planner,
    }
    if cell.config is not None:
        params.update(cell.config.model_dump(mode="json"))
    return params


def _build_planner(config: PlannerConfig, obs_dim: int, act_dim: int) -> Any:
    from hdbench.planners import build

    return build(config, obs_dim=obs_dim, act_dim=act_dim)
