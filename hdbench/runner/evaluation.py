"""One evaluation of a policy at one checkpoint of a cell: the family's rollouts (resumable
where the family saves progress), the episode rows, their metrics and the saved plans."""

from __future__ import annotations

import inspect
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from hdbench.families.base import DatasetInfo, EnvFamily, EvalCheckpoint
from hdbench.planners.interfaces import Policy
from hdbench.results import EPISODE_COLUMNS, ResultStore
from hdbench.runner.model_store import eval_progress_path
from hdbench.runner.outcomes import CellFailed
from hdbench.stats import mean_se
from hdbench.suites import Cell
from hdbench.tracking import CellRun

# Seconds between saves of a closed-loop evaluation's progress (EvalCheckpoint).
EVAL_CHECKPOINT_SECONDS = 300.0

# (family, env, starts (n, obs_dim), goals (n, goal_dim), plans (n, L, obs_dim), title, png path)
# -> None: draws a cell's saved plans (the command line passes hdbench.report.plots.plans_panel;
# the runner draws nothing itself).
PlanFigure = Callable[[EnvFamily, str, np.ndarray, np.ndarray, np.ndarray, str, Path], None]


class RecordingPolicy:
    """Wraps a policy and keeps the first `n` (start, goal, plan) triples it produces."""

    def __init__(self, policy: Policy, n: int) -> None:
        self.policy = policy
        self.n = n
        self.saved: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def plan(self, starts: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        plans = self.policy.plan(starts, goals)
        if self.saved is None and self.n > 0:
            k = min(self.n, len(starts))
            kept_goals = np.zeros((k, 0)) if goals is None else np.asarray(goals[:k])
            self.saved = (np.asarray(starts[:k]), kept_goals, np.asarray(plans[:k]))
        return plans

    def act(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        return self.policy.act(obs, goals)

    def plan_actions(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """Action sequences (N, L, act_dim), for rollouts that execute several per plan."""
        return self.policy.plan_actions(obs, goals)

    def __getattr__(self, name: str) -> Any:
        # get_state / set_state exactly where the policy has them: a family's rollout saves its
        # progress only for a policy whose random state it can put back.
        if name in ("get_state", "set_state") and hasattr(self.policy, name):
            return getattr(self, f"_{name}")
        raise AttributeError(name)

    def _get_state(self) -> dict[str, Any]:
        return {"policy": self.policy.get_state(), "saved": self.saved}

    def _set_state(self, state: dict[str, Any]) -> None:
        self.policy.set_state(state["policy"])
        self.saved = state["saved"]


@dataclass(frozen=True)
class Evaluator:
    """Evaluates policies for one run: results go to `store`, saved progress under
    `model_root/../evals/` (started over under `force`), plan figures through `plan_figure`."""

    store: ResultStore
    model_root: Path
    force: bool
    echo: Callable[[str], None]
    plan_figure: PlanFigure | None = None

    def evaluate(
        self,
        family: EnvFamily,
        cell: Cell,
        info: DatasetInfo,
        policy: Policy,
        updates: int,
        run: CellRun,
        model_keys: Mapping[str, str],
    ) -> pd.DataFrame:
        """`policy` at `updates` over the cell's episodes -> its episode rows; `model_keys`
        (empty for a reference policy) name the weights its saved progress belongs to."""
        recorder = RecordingPolicy(policy, cell.save_plans)
        checkpoint = self._checkpoint(family, cell, info, updates, model_keys)
        extra = {} if checkpoint is None else {"checkpoint": checkpoint}
        try:
            rows = family.evaluate(
                recorder, cell.env, info, cell.episodes, cell.eval_seed, cell.evaluation, **extra
            )
        except Exception:
            # Progress that failed to resume (saved by other code) must not fail every rerun.
            if checkpoint is not None and checkpoint.resumed_at is not None:
                checkpoint.clear()
            raise
        if checkpoint is not None:
            checkpoint.clear()
            if checkpoint.resumed_at is not None:
                run.set_tags({f"hdbench.eval_resumed_at.{updates}": str(checkpoint.resumed_at)})
                self.echo(
                    f"{cell.label} / {cell.env} / seed {cell.seed}: the evaluation at {updates} "
                    f"updates resumed at env step {checkpoint.resumed_at}"
                )
        if len(rows) != cell.episodes:
            raise CellFailed(f"evaluation returned {len(rows)} episodes, expected {cell.episodes}")
        df = pd.DataFrame(rows)
        # The callers time this run only; runs killed after saving the progress it resumed
        # spent these seconds on the same evaluation.
        df.attrs["eval_seconds_before"] = 0.0 if checkpoint is None else checkpoint.seconds_before
        required = ["return", "score"] + [c.name for c in family.extra_columns]
        missing = [c for c in required if c not in df.columns]
        if missing:
            raise CellFailed(f"family {family.name!r} returned episodes without {missing}")
        if "episode" not in df.columns:
            df["episode"] = np.arange(len(df))
        ident = cell.identity()
        ident["cell_key"] = ident.pop("key")
        for k, v in {**ident, "updates": updates}.items():
            df[k] = v
        df = df[EPISODE_COLUMNS + [c for c in df.columns if c not in EPISODE_COLUMNS]]
        self._log(family, cell, df, updates, run)
        if recorder.saved is not None:
            path = self.store.save_plans(cell.key, updates, *recorder.saved)
            run.log_artifact(path, "plans")
            if updates == cell.eval_steps[-1] and run.run_id and self.plan_figure is not None:
                self._log_plan_figure(family, cell, recorder.saved, updates, run)
        return df

    def _log(
        self, family: EnvFamily, cell: Cell, df: pd.DataFrame, updates: int, run: CellRun
    ) -> None:
        mean, se = mean_se(df["score"])
        # Said as it lands, so a long run shows its scores without waiting for the report.
        when = f" at {updates:,} updates" if cell.kind == "planner" else ""
        self.echo(
            f"{cell.label} / {cell.env} / seed {cell.seed}{when}: score {mean:.1f} ± {se:.1f} "
            f"({len(df)} episodes)"
        )
        run.log_metric("score_mean", mean, updates)
        run.log_metric("score_se", se, updates)
        run.log_metric("return_mean", mean_se(df["return"])[0], updates)
        for col in family.extra_columns:
            if col.rate:
                run.log_metric(f"{col.name}_rate", mean_se(df[col.name].astype(float))[0], updates)

    def _checkpoint(
        self,
        family: EnvFamily,
        cell: Cell,
        info: DatasetInfo,
        updates: int,
        model_keys: Mapping[str, str],
    ) -> EvalCheckpoint | None:
        """Where an evaluation saves its progress (`<model_root>/../evals/`), for a family
        whose `evaluate` takes `checkpoint` (closed-loop rollouts); None otherwise. Saved
        progress resumes only for the same cell, checkpoint, episodes, data and model keys;
        --force (new weights under the same keys) starts it over."""
        if "checkpoint" not in inspect.signature(family.evaluate).parameters:
            return None
        checkpoint = EvalCheckpoint(
            path=eval_progress_path(self.model_root, cell.key, updates),
            ident={
                "cell": cell.key,
                "updates": updates,
                "episodes": cell.episodes,
                "eval_seed": cell.eval_seed,
                "data": info.data_key,
                "models": dict(model_keys),
            },
            every_s=EVAL_CHECKPOINT_SECONDS,
        )
        if self.force:
            checkpoint.clear()
        return checkpoint

    def _log_plan_figure(
        self, family: EnvFamily, cell: Cell, saved: tuple, updates: int, run: CellRun
    ) -> None:
        """The cell's saved plans at its full budget, drawn over the env, in its MLflow run."""
        assert self.plan_figure is not None
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"plans_{updates}.png"
            title = f"{cell.label} / {cell.env} / seed {cell.seed} ({updates:,} updates)"
            self.plan_figure(family, cell.env, *saved, title, path)
            run.log_artifact(path, "plans")
