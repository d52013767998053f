"""The interface every planner (and every reference controller) offers to training and evaluation.

Evaluation only needs `plan` (open loop) or `act` (closed loop), so the expert controller, random
actions and steer-straight-at-goal rows run through the same rollout code as the planners.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

# log(name, value, step): the runner forwards these to MLflow.
MetricLogger = Callable[[str, float, int], None]


def no_log(name: str, value: float, step: int) -> None:
    """A MetricLogger that drops everything."""


@runtime_checkable
class Policy(Protocol):
    """What a rollout needs. Goals are goal observations (N, obs_dim), built by the env family
    (a maze goal is its position at rest), or None for reward tasks.

    Optional (every diffusion planner has it; reference policies may lack it, so it is not part
    of the protocol's check): `plan_actions(obs, goals) -> (N, L, act_dim)`, the actions a
    closed-loop rollout executes from each observation, in order, so a rollout can execute
    several actions of one plan before re-planning; `act(obs, goals)` is its first action.
    """

    def plan(self, starts: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """starts: (N, obs_dim), goals: (N, obs_dim) or None -> state plans (N, L, obs_dim)."""
        ...

    def act(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """obs: (N, obs_dim), goals: (N, obs_dim) or None -> actions (N, act_dim)."""
        ...


@dataclass
class TrainReport:
    """What `fit` did: per component, updates done, seconds per 100 updates, last loss."""

    components: dict[str, dict[str, float]] = field(default_factory=dict)


@dataclass
class PlanTiming:
    """Seconds per `plan` call, measured after a warm-up call."""

    batch_size: int
    seconds: float


class TrainablePlanner(Policy, Protocol):
    """A planner the runner trains and evaluates: it trains from episodes, checkpoints under
    `model_root/<component key>/`, resumes, and answers the runner's questions about its models.
    `PlannerDefaults` (hdbench.planners.base) gives every method but `fit`, `load` and
    `component_keys` a default, so a planner implements only what it has."""

    # Where it computes ("cpu", "cuda"): the bf16 guard asks whether that device has native bf16.
    device: str

    def fit(
        self,
        episodes: list,
        model_root: Path,
        log: MetricLogger = no_log,
        data_key: str | None = None,
        snapshot_steps: tuple[int, ...] = (),
        parallel: bool = False,
    ) -> TrainReport:
        """Train (resuming) and load the result; with `parallel`, independent components
        (HD's two levels) may train at the same time in separate processes."""
        ...

    def load(self, model_root: Path, data_key: str, step: int | None = None) -> int:
        """Load the EMA weights at `step` (default: the configured budget); returns the step."""
        ...

    def component_keys(self, data_key: str) -> dict[str, str]:
        """Component name -> hash of what determines its weights (shared across planners)."""
        ...

    def checkpoint_files(self, model_root: Path, data_key: str, step: int) -> dict[str, list[Path]]:
        """Component name -> the files holding its weights at `step` (archived in MLflow)."""
        ...

    def needs_training(self, model_root: Path, data_key: str) -> bool:
        """Whether `fit` would train any component (False: it would only load them)."""
        ...

    def snapshot_problem(self, model_root: Path, data_key: str, steps: Iterable[int]) -> str:
        """Why a component's folder, trained past its budget by another run, lacks a snapshot at
        one of `steps` ('' when none is missing): said before anything trains."""
        ...

    def reseed(self, seed: int | None = None) -> None:
        """Restart the sampling noise (before every evaluation: paired evaluations)."""
        ...

    def value_errors(
        self, model_root: Path, data_key: str
    ) -> dict[str, tuple[np.ndarray, np.ndarray]] | None:
        """Per component with a scored value model J: (held-out window starts (n,), J's squared
        errors (n,)), as its last fit scored them (Table 4); None for a planner that has no
        value models at all."""
        ...
