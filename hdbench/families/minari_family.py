"""The shape every shipped family shares: datasets generated once as local Minari datasets (or a
real Minari id), a catalogue of envs, uniform random actions as the `random` reference, and the
optional `EnvFamily` members at their defaults. A family extends `MinariFamily` with its
catalogue, its data module's functions and its evaluation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hdbench.data.minari_io import load_episodes
from hdbench.errors import ConfigError
from hdbench.families.base import (
    DEFAULT_SCALES,
    DataCost,
    DatasetInfo,
    DatasetSpec,
    EnvSpec,
    EvalSpec,
    ExtraColumn,
    ScoreScale,
    dataset_info,
)
from hdbench.families.common.random_policy import UniformRandomPolicy


class MinariFamily:
    """An `EnvFamily` with the members every family writes alike. A subclass sets `name`,
    `references`, `extra_columns` (and any of the optional members it has) and defines `envs`,
    `dataset_names`, `check_dataset`, `generate_dataset`, `dims`, `describe_references` and
    `evaluate`."""

    name: str
    references: dict[str, str] = {"random": "Random"}
    extra_columns: tuple[ExtraColumn, ...] = ()
    # The optional members of `EnvFamily`, at the values a family without them gets.
    scales: tuple[ScoreScale, ...] = DEFAULT_SCALES
    scoring: str = ""
    task: str | None = None
    optional_columns: tuple[str, ...] = ()
    learners: tuple[str, ...] = ()
    level_rows: Callable[[str, int], list[dict[str, Any]]] | None = None
    level_row_fill: Callable[[dict[str, str]], dict[str, Any]] | None = None
    data_cost: Callable[[DatasetSpec], DataCost | None] | None = None
    replay_plans: Callable[..., tuple[Any, list[dict[str, Any]]]] | None = None
    # How `load_episodes` reads this family's data (e.g. `stitched`, `observe`).
    episode_options: dict[str, Any] = {}
    # Which real Minari datasets `real_dataset` maps this family's envs to, in words: the error
    # refusing an env without one (`real_data: true`) quotes it.
    real_data_note: str = "Minari publishes no real dataset for this family's envs"
    # Imported on first use, and by `families.pin` when a run starts (see EnvFamily).
    deferred_modules: tuple[str, ...] = ()

    # ---- what a family defines ----------------------------------------------------------------
    def envs(self) -> dict[str, EnvSpec]:
        raise NotImplementedError

    def dataset_names(self) -> tuple[str, ...]:
        raise NotImplementedError

    def check_dataset(self, spec: DatasetSpec) -> None:
        raise NotImplementedError

    def generate_dataset(
        self, name: str, *, tier: str, seed: int, steps: int | None, progress: bool = True
    ) -> str:
        """Make the dataset `name` once (its Minari id)."""
        raise NotImplementedError

    def dims(self, dataset: str) -> tuple[int, int]:
        """(obs_dim, act_dim) of the env the dataset `dataset` is recorded in."""
        raise NotImplementedError

    def action_dim(self, env: str) -> int:
        """The action size of `env` (the random reference's)."""
        return self.dims(self._env(env).dataset)[1]

    def summarize(self, spec: DatasetSpec, meta: dict[str, Any]) -> dict[str, Any] | None:
        """The report's Data-table entry for a dataset's metadata; None: nothing to say."""
        return None

    def real_dataset(self, env: str) -> str | None:
        """The Minari id of `env`'s real D4RL data, which a suite's `real_data: true` (or
        `hdbench run --real-data`) trains it on; None where Minari publishes none."""
        return None

    # ---- shared -------------------------------------------------------------------------------
    def default_eval(self) -> EvalSpec:
        return EvalSpec(mode="closed", replan_every=1)

    def min_dataset_steps(self, dataset: str, span: int) -> int:
        """The fewest generated steps whose data holds one training window of `span` steps."""
        return span

    def _env(self, env: str) -> EnvSpec:
        return self.envs()[env]

    def dataset(self, spec: DatasetSpec, progress: bool = True) -> DatasetInfo:
        obs_dim, act_dim = self.dims(spec.name)
        return dataset_info(
            self,
            spec,
            self.generate_dataset,
            progress,
            obs_dim=obs_dim,
            act_dim=act_dim,
            summarize=lambda meta: self.summarize(spec, meta),
        )

    def episodes(self, info: DatasetInfo) -> list:
        return load_episodes(info.dataset_id, **self.episode_options)

    def generate(
        self, name: str, tier: str, seed: int, steps: int | None, learner: str = ""
    ) -> str:
        """`hdbench data generate NAME [--learner L]`: the dataset's Minari id."""
        if learner and learner not in self.learners:
            allowed = ", ".join(self.learners) or "none"
            raise ConfigError(
                f"--learner {learner!r}: {self.name} data is not made by a learner of that name; "
                f"allowed: {allowed}"
            )
        extra = {"learner": learner} if learner else {}
        return self.generate_dataset(name, tier=tier, seed=seed, steps=steps, **extra)

    def reference_policy(self, name: str, env: str, seed: int) -> Any:
        if name == "random":
            return UniformRandomPolicy(self.action_dim(env), seed=seed)
        raise ValueError(
            f"unknown {self.name} reference {name!r}; known: {', '.join(self.references)}"
        )

    def draw(self, ax: Any, env: str) -> None:
        """The env's background under saved plans: none unless a family draws one."""

    def close(self) -> None:
        """Nothing kept between evaluations unless a family keeps simulators."""
