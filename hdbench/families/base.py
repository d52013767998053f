"""The seam between the harness and a benchmark family (mazes, locomotion, ...).

The runner, the suite schema and the reports know only what is here: an env is an `EnvSpec` in
some family's catalogue, its data is described by a `DatasetSpec` and comes back as a
`DatasetInfo`, and evaluation follows an `EvalSpec`. Everything else (maps, controllers,
reference policies, reward thresholds, normalisers) belongs to the family module.
"""

from __future__ import annotations

import json
import os
import pickle
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Protocol

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from hdbench.data.minari_io import dataset_digest, read_local_metadata


class _Frozen(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class EnvSpec(_Frozen):
    """An env a suite may name. `group` keys per-group tier settings and overrides (for mazes:
    the maze, shared by Maze2D and Multi2D); `dataset` is the family's dataset name;
    `options` holds what only the family reads."""

    name: str
    family: str
    group: str
    dataset: str
    title: str
    options: dict[str, Any] = Field(default_factory=dict)
    # A digest of the env's definition where a user may edit it (a maze map); "" where it is
    # fixed. Cell keys take it, so an edited env never reuses the old one's results.
    digest: str = ""


class EvalSpec(_Frozen):
    """How a policy is evaluated.

    `open`: one batched `plan` call per episode batch, then the family's controller follows it.
    `closed`: the policy is asked again every `replan_every` env steps (the family says what it
    does between calls; mazes follow the latest plan, reward tasks execute its actions).
    `max_steps` overrides the family's episode length (None: the env's own).
    """

    mode: Literal["open", "closed"] = "open"
    replan_every: int = Field(1, ge=1)
    max_steps: int | None = Field(None, ge=1)


class DatasetSpec(_Frozen):
    """Which data a cell trains on: a dataset the family generates (`name` at `tier`, `seed`,
    optionally `steps`), or a real Minari id (`minari_id`) loaded as is. `learner`: the online
    learner whose policies make a generated dataset, for families that train one (locomotion:
    "crossq"); "" is the family's default (SAC) and stays out of cell keys."""

    name: str
    tier: str
    seed: int = 0
    steps: int | None = None
    minari_id: str | None = None
    learner: str = ""


@dataclass(frozen=True)
class DataCost:
    """What making a dataset that is not on this machine costs before a run can train on it:
    the learner env steps still to train in `run` (several datasets share one run, counted
    once), and their hours at `rate` seconds per step, which `rate_from` names."""

    dataset_id: str
    run: str
    steps: int
    rate: float
    rate_from: str
    how: str

    @property
    def hours(self) -> float:
        return self.steps * self.rate / 3600.0


@dataclass(frozen=True)
class DatasetInfo:
    """A dataset ready for training: its id, a content hash, and the env's dimensions.
    `summary`: what a report should say about the data (size, behaviour policy, its return), as
    flat name -> number or text; the runner stores it with every cell that trains on it."""

    dataset_id: str
    data_hash: str
    obs_dim: int
    act_dim: int
    summary: dict[str, Any] | None = field(default=None, compare=False, hash=False)

    @property
    def data_key(self) -> str:
        """What planners hash into their component keys."""
        return f"{self.dataset_id}@{self.data_hash}"


@dataclass(frozen=True)
class ExtraColumn:
    """A per-episode column a family adds to the results (e.g. mazes' `reached`), and how a
    report shows it: `rate` columns (bool) as % of episodes."""

    name: str
    description: str
    rate: bool = False


@dataclass(frozen=True)
class ScoreScale:
    """One normalised score a family's episode rows carry. A family's first scale is its
    primary score (column `score`: tables, claims, floors); reports add a table per further
    scale. `description` goes into the table's caption: which scale, and whether (and why)
    the paper's values are comparable (`paper`: its values are shown beside this table)."""

    column: str
    title: str
    description: str
    paper: bool = True


# A family that declares no `scales`: one score, on the family's own normalisation.
DEFAULT_SCALES = (ScoreScale("score", "normalised score", "the family's normalised score"),)


def progress_summary_path(progress: Path) -> Path:
    """The small JSON beside an evaluation's saved progress (`hdbench results status` reads it
    without unpickling envs): when it was saved, the seconds spent, and the caller's `note`."""
    return progress.with_suffix(".json")


@dataclass
class EvalCheckpoint:
    """Where a closed-loop evaluation keeps its progress while it runs, so a killed one resumes
    at the env step it saved, bit for bit (envs, observations, returns, the policy's random
    state), instead of from its first step. The runner makes one per evaluation and removes it
    once the episodes are stored; a family's `evaluate` may accept it as `checkpoint=`.

    `ident`: what a saved progress must match to be resumed (the cell's key, the checkpoint's
    updates, the models' keys, episodes and seed); anything else is started over. `every_s`:
    seconds between saves. `resumed_at`: the env step the last `load` resumed from, or None.
    `seconds_before`: the evaluation seconds the resumed progress had cost the runs before
    (up to their last save; what a kill lost after it is done again and counted again), so a
    cell's evaluation time is the whole evaluation's, not its last run's."""

    path: Path
    ident: dict[str, Any]
    every_s: float = 300.0
    resumed_at: int | None = None
    seconds_before: float = 0.0
    _last: float = field(default_factory=time.monotonic, repr=False)
    _started: float = field(default_factory=time.monotonic, repr=False)

    def load(self) -> dict[str, Any] | None:
        """The saved progress of this evaluation, or None (none saved, or another's)."""
        try:
            with open(self.path, "rb") as f:
                saved = pickle.load(f)
        except FileNotFoundError:
            return None
        except Exception:  # noqa: BLE001 - written by another version: start over
            return None
        if not isinstance(saved, dict) or saved.get("ident") != self.ident:
            return None
        self.resumed_at = int(saved["state"]["t"])
        self.seconds_before = float(saved.get("seconds", 0.0))
        self._started = time.monotonic()
        return saved["state"]

    def due(self) -> bool:
        """Whether `every_s` has passed since the last save (or since this object was made)."""
        return time.monotonic() - self._last >= self.every_s

    @property
    def summary_path(self) -> Path:
        return progress_summary_path(self.path)

    def start_over(self) -> None:
        """Drop what `load` found (a caller that cannot resume it): no resume point, and none
        of its seconds counted."""
        self.resumed_at = None
        self.seconds_before = 0.0

    def save(self, state: dict[str, Any], note: str = "") -> None:
        """Write `state` (it holds `t`, the next env step) atomically: a kill mid-write leaves
        the previous save. `note`: where the evaluation stands, in words (for the summary)."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(f".{self.path.name}.tmp")
        seconds = self.seconds_before + time.monotonic() - self._started
        with open(tmp, "wb") as f:
            pickle.dump({"ident": self.ident, "state": state, "seconds": seconds}, f)
        os.replace(tmp, self.path)
        summary = {
            "saved": time.strftime("%Y-%m-%dT%H:%M:%S"),
            "t": int(state["t"]),
            "seconds": round(seconds, 1),
            "note": note,
        }
        tmp.write_text(json.dumps(summary))
        os.replace(tmp, self.summary_path)
        self._last = time.monotonic()

    def clear(self) -> None:
        self.path.unlink(missing_ok=True)
        self.summary_path.unlink(missing_ok=True)


class EnvFamily(Protocol):
    """What one benchmark family provides. A new family is one module implementing this plus
    one line in `hdbench.families._REGISTRY`."""

    name: str
    # reference policy name -> column label (e.g. "expert" -> "Expert").
    references: dict[str, str]
    # per-episode columns beyond `return`, `score` (and `episode`, `length`).
    extra_columns: tuple[ExtraColumn, ...]
    # The members below have defaults (`hdbench.families.minari_family.MinariFamily` holds
    # them); callers also read them with getattr, so a family that is no MinariFamily may leave
    # them out.
    # The scores an episode row carries, primary first (default DEFAULT_SCALES).
    scales: tuple[ScoreScale, ...]
    # A version string in every cell key (default "": none).
    scoring: str
    # "goal" or "reward" (hdbench.planners: which planners serve it; default None: any).
    task: str | None
    # Episode columns only some envs' rows have, which claims may name (default ()).
    optional_columns: tuple[str, ...]
    # `hdbench data refs --csv`: (tier, seed) -> one row per dataset; None: no such table.
    level_rows: Callable[[str, int], list[dict[str, Any]]] | None
    # Values a kept row of that table (a dataset not on this machine) gets for columns added
    # after it was written, from the row alone: (row) -> {column: value}; None: none.
    level_row_fill: Callable[[dict[str, str]], dict[str, Any]] | None
    # `hdbench estimate`: (spec) -> the learner training a dataset not on this machine needs
    # first, None where it is here or takes no learner (default None: not estimated).
    data_cost: Callable[[DatasetSpec], DataCost | None] | None
    # Online learners other than the default that can make the generated data (default ()).
    learners: tuple[str, ...]
    # Retrace saved open-loop plans: (env, plans, seed, EvalSpec) -> (executed positions,
    # episode rows); None: plans cannot be replayed (Figure 4 is drawn only where they can).
    replay_plans: Callable[..., tuple[Any, list[dict[str, Any]]]] | None
    # `real_dataset(env) -> Minari id | None`: the published id of an env's real D4RL data
    # (`real_data: true`), and `real_data_note`, which ids those are in words (default: none).
    real_dataset: Callable[[str], str | None]
    real_data_note: str
    # The hdbench modules the family imports only when first used, for a measured start-up
    # cost (its data module: the catalogue does without it); `hdbench.families.pin` imports
    # them when a run starts, so the run computes with the code it started with (default ()).
    deferred_modules: tuple[str, ...]

    def min_dataset_steps(self, dataset: str, span: int) -> int:
        """The fewest generated steps whose data holds one training window of `span` steps
        (default: `span`)."""
        ...

    def envs(self) -> dict[str, EnvSpec]:
        """The env catalogue (cheap: no simulator is built)."""
        ...

    def default_eval(self) -> EvalSpec:
        """The evaluation protocol when neither the tier nor the suite sets one."""
        ...

    def check_dataset(self, spec: DatasetSpec) -> None:
        """Raise a HdbenchError now (at suite validation) if `spec` cannot be had, e.g. a real
        Minari id that is not on this machine."""
        ...

    def dataset(self, spec: DatasetSpec, progress: bool = True) -> DatasetInfo:
        """Generate (once, cached) or locate the dataset and describe it."""
        ...

    def episodes(self, info: DatasetInfo) -> list:
        """The training episodes (hdbench.data.minari_io.Episode) of a dataset."""
        ...

    def dataset_names(self) -> tuple[str, ...]:
        """Names `hdbench data generate NAME` accepts for this family."""
        ...

    def generate(
        self, name: str, tier: str, seed: int, steps: int | None, learner: str = ""
    ) -> str:
        """`hdbench data generate NAME`: make the dataset (once) and return its id; `learner`
        one of `learners` ("" the family's default)."""
        ...

    def describe_references(self, tier: str, seed: int) -> str:
        """`hdbench data refs`: the family's reference scores as text."""
        ...

    def reference_policy(self, name: str, env: str, seed: int) -> Any:
        """One of `references` for `env` (a Policy; reference policies act in closed loop)."""
        ...

    def evaluate(
        self, policy: Any, env: str, info: DatasetInfo, episodes: int, seed: int, spec: EvalSpec
    ) -> list[dict[str, Any]]:
        """`episodes` episodes seeded from `seed`, one dict per episode with at least `episode`,
        `return`, `score` (normalised on the family's scale) and every `extra_columns` name.
        A family whose evaluation is long may also take `checkpoint: EvalCheckpoint | None`
        (keyword): the runner passes one where the signature has it."""
        ...

    def draw(self, ax: Any, env: str) -> None:
        """Draw the env's background (e.g. maze walls) under saved plans; may do nothing."""
        ...

    def close(self) -> None:
        """Release simulators kept between evaluations."""
        ...


def normalized_score(ret: float | np.ndarray, ref_min: float, ref_max: float) -> np.ndarray:
    """D4RL's normalisation: 100 * (R - min) / (max - min)."""
    return 100.0 * (np.asarray(ret, dtype=np.float64) - ref_min) / (ref_max - ref_min)


def dataset_info(
    family: EnvFamily,
    spec: DatasetSpec,
    generate: Any,
    progress: bool,
    *,
    obs_dim: int,
    act_dim: int,
    summarize: Any = None,
) -> DatasetInfo:
    """A family's `dataset()`: the dataset `locate_or_generate` finds or makes, with the env's
    dimensions and `summarize(metadata)` (the report's Data-table entry, or None)."""
    dataset_id, meta, digest = locate_or_generate(family, spec, generate, progress)
    return DatasetInfo(
        dataset_id=dataset_id,
        data_hash=digest,
        obs_dim=obs_dim,
        act_dim=act_dim,
        summary=summarize(meta) if summarize is not None else None,
    )


def locate_or_generate(
    family: EnvFamily, spec: DatasetSpec, generate: Any, progress: bool = True
) -> tuple[str, dict[str, Any], str]:
    """A family's dataset for `spec`: the real Minari id it names (checked by the family), or
    the one `generate(name, tier=, seed=, steps=, progress=)` makes once. -> (dataset id, its
    metadata, a 16-character content digest for model keys)."""
    if spec.minari_id is not None:
        family.check_dataset(spec)
        dataset_id = spec.minari_id
    else:
        # Only a family that declares learners takes the argument.
        extra = {"learner": spec.learner} if spec.learner else {}
        dataset_id = generate(
            spec.name, tier=spec.tier, seed=spec.seed, steps=spec.steps, progress=progress, **extra
        )
    meta = read_local_metadata(dataset_id) or {}
    # A real Minari dataset has no content hash: its data file's, so a changed copy is a new
    # model key.
    return dataset_id, meta, str(dataset_digest(dataset_id, meta))[:16]
