"""The interface every planner (and every reference controller) offers to training and evaluation;
`TrainablePlanner` is the public contract a plugin planner implements (README: "Benchmark your
own planner").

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
    """The public planner contract: what the runner trains, checkpoints and evaluates. Built-in
    planners and plugins (hdbench.planners.plugins) implement the same one.

    Built from: `Factory(config, obs_dim=..., act_dim=..., device=...)`. `config` is the cell's
    resolved `PlannerConfig` (hdbench.planners.config: tier defaults plus the suite's overrides;
    `config.planner` is the suite's name for it, `config.seed` the training seed); `obs_dim` and
    `act_dim` are the dataset's dimensions; `device` is where it computes ("cpu", "cuda").

    Must: `fit` trains from a dataset's episodes (windows of `config.horizon` steps, or what the
    planner's `window_span` says) resumably under `model_root`, and loads the result; `load`
    reloads the weights of a checkpoint step (budget curves); `component_keys` names what
    determines each set of weights; `plan` (open loop) and `act` (closed loop) answer a batch of
    N episodes at once; `reseed` restarts any sampling noise, so paired evaluations draw alike.

    Optional, with defaults in `PlannerDefaults` (hdbench.planners.base; inherit it): checkpoint
    files to archive (none), whether `fit` would train (assumed yes), missing snapshots (none),
    `reseed` (nothing to restart), value guidance's held-out errors `value_errors` (None: no
    value model J). `plan_actions` (see `Policy`) lets a closed-loop rollout execute several
    actions of one plan. Hierarchical components (a sparse high level refined by a low level)
    are the planner's own business; a plugin says `structure = "hierarchical"` to get HD's tier
    defaults (`K`, the low level's settings)."""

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
        """Train for `config.train_steps` updates, resuming from checkpoints under
        `model_root/<component key>/`, and load the result. `episodes`: the dataset's episodes
        (each with `observations` (T + 1, obs_dim), `actions` (T, act_dim), `rewards` (T,)).
        `log(name, value, step)` reaches MLflow; `data_key` names the dataset (part of each
        component key); every step in `snapshot_steps` must be kept as a loadable checkpoint;
        with `parallel`, independent components (HD's two levels) may train at the same time
        in separate processes. Returns what was done per component."""
        ...

    def load(self, model_root: Path, data_key: str, step: int | None = None) -> int:
        """Load the weights saved after `step` updates (default: the configured budget) from
        `model_root`, for the dataset `data_key`; returns the step loaded."""
        ...

    def component_keys(self, data_key: str) -> dict[str, str]:
        """Component name -> hash of what determines its weights (config fields, data, the
        planner's code version): equal keys share one folder under `model_root`, across cells
        and planners; a changed meaning must change the key."""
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
        """Restart the sampling noise from `seed` (None: `config.seed`); the runner calls it
        before every evaluation, so each draws the same noise whatever ran before it."""
        ...

    def value_errors(
        self, model_root: Path, data_key: str
    ) -> dict[str, tuple[np.ndarray, np.ndarray]] | None:
        """Per component with a scored value model J: (held-out window starts (n,), J's squared
        errors (n,)), as its last fit scored them (Table 4); None for a planner that has no
        value models at all."""
        ...
