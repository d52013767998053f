"""Cells: a suite expanded into units of work, each with a key that hashes what determines its
result.

A cell is one baseline (or reference policy) on one env with one training seed. Its config is
the tier's defaults for the env's family and group plus the baseline's overrides; its evaluation
protocol resolves the same way. `Cell.identity()` is the one mapping from a cell to the columns
that identify it in records, episode rows, MLflow tags and params.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, ValidationError

from hdbench import families, planners
from hdbench.errors import ConfigError, short
from hdbench.families.base import DatasetSpec, EnvSpec, EvalSpec
from hdbench.planners.config import PlannerConfig
from hdbench.suites.schema import Baseline, LoadedSuite


class Cell(BaseModel):
    """One unit of work: a baseline (or reference policy) on one env with one training seed.

    `eval_steps` are the training updates at which the planner is evaluated (the budget curve);
    the last one is the full budget and gives the table's number.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    suite: str
    tier: str
    label: str
    kind: Literal["planner", "reference"]
    planner: str
    family: str
    env: str
    seed: int
    config: PlannerConfig | None
    dataset: DatasetSpec
    evaluation: EvalSpec
    episodes: int
    eval_seed: int
    eval_steps: tuple[int, ...]
    save_plans: int
    # The family's scoring version (`EnvFamily.scoring`): a family that changes what its
    # episode rows hold bumps it, so results scored the old way are never reused.
    scoring: str = ""
    # The env's definition digest (`EnvSpec.digest`: a user maze's map), "" for fixed envs.
    env_digest: str = ""
    # A plugin planner's "<distribution> <version>" (hdbench.planners.source), "" for built-ins:
    # upgrading the plugin changes its cells' keys, so a stale result is never reused, while a
    # built-in cell's key (this field at its default, left out) stays what it always was.
    planner_source: str = ""

    @property
    def key(self) -> str:
        """Hash of everything that determines this cell's results (not the suite's name, nor the
        baseline's label: Table 7's "K1 (Diffuser)" is Table 1's "Diffuser", and reuses it).

        Fields at their default value are left out, so a new field with a default (a new planner
        option, say) leaves every existing key, and so every stored result, valid. Changing a
        default would silently change what old keys mean: tests/test_suites.py pins the defaults,
        and such a change needs a migration (hdbench/migrate.py).
        """
        blob = self.model_dump(mode="json", exclude={"suite", "label"}, exclude_defaults=True)
        return hashlib.sha256(json.dumps(blob, sort_keys=True).encode()).hexdigest()[:16]

    def identity(self) -> dict[str, Any]:
        """The columns that identify this cell wherever it is recorded."""
        return {
            "key": self.key,
            "suite": self.suite,
            "label": self.label,
            "kind": self.kind,
            "planner": self.planner,
            "family": self.family,
            "env": self.env,
            "seed": self.seed,
            "tier": self.tier,
            # Only plugins name a source: built-in records and MLflow params stay as they were.
            **({"planner_source": self.planner_source} if self.planner_source else {}),
        }

    def settings(self) -> dict[str, Any]:
        """What was run: evaluation and data settings, and the resolved planner config."""
        return {
            "episodes": self.episodes,
            "eval_seed": self.eval_seed,
            "eval_steps": list(self.eval_steps),
            "eval": self.evaluation.model_dump(mode="json"),
            "dataset_name": self.dataset.name,
            "dataset_tier": self.dataset.tier,
            "dataset_minari_id": self.dataset.minari_id,
            "config": self.config.model_dump(mode="json") if self.config else None,
        }


def _pick(value: Any, env: EnvSpec) -> Any:
    """A per-env/per-group override mapping -> this env's value (env name wins over group)."""
    if not isinstance(value, dict):
        return value
    if env.name in value:
        return value[env.name]
    if env.group in value:
        return value[env.group]
    return _MISSING


_MISSING = object()


def resolve_config(loaded: LoadedSuite, baseline: Baseline, env: str, seed: int) -> PlannerConfig:
    """Tier defaults + the baseline's overrides for one env and seed -> a validated config."""
    spec = families.env_spec(env)
    structure = planners.structure(baseline.planner)
    values: dict[str, Any] = {}
    for layer in loaded.tier.planner_layers(spec.family, spec.group, structure):
        values.update(layer)
    for key, value in baseline.overrides.items():
        picked = _pick(value, spec)
        if picked is not _MISSING:
            values[key] = picked
    values.update(planner=baseline.planner, seed=seed)
    where = f"{loaded.path}: baselines[{baseline.label}] on {env}"
    try:
        config = PlannerConfig.model_validate(values)
    except ValidationError as err:
        msgs = "; ".join(
            f"key {'.'.join(map(str, e['loc']))}: {e['msg']} (got {short(e.get('input'))})"
            for e in err.errors()
        )
        raise ConfigError(f"{where}: {msgs}") from None
    try:
        planners.check(config)
    except ConfigError as err:
        raise ConfigError(f"{where}: {err}") from None
    return config


def resolve_eval(loaded: LoadedSuite, baseline: Baseline | None, env: str) -> EvalSpec:
    """The evaluation protocol of one baseline on one env (None: a reference policy, which acts
    in closed loop every step and keeps only the episode length)."""
    spec = families.env_spec(env)
    values = families.create(spec.family).default_eval().model_dump()
    fam = loaded.tier.families.get(spec.family)
    for layer in (
        fam.eval if fam else None,
        loaded.suite.eval,
        baseline.eval if baseline else None,
    ):
        if layer is not None:
            values.update(layer.values())
    if baseline is None:
        values.update(mode="closed", replan_every=1)
    return EvalSpec.model_validate(values)


def dataset_spec(loaded: LoadedSuite, env: str) -> DatasetSpec:
    """The env's training data: the family's generated dataset at the tier's size, or a real
    Minari id (`Suite.dataset_for`: the one the suite names for the env, its group or every env,
    else with `real_data` the family's). A real id is in the cell's key, so cells on real data
    never share results with cells on generated data."""
    suite, spec = loaded.suite, families.env_spec(env)
    minari_id = suite.dataset_for(env)
    return DatasetSpec(
        name=spec.dataset,
        tier=loaded.tier.dataset_tier,
        seed=suite.dataset_seed,
        steps=suite.dataset_steps,
        minari_id=minari_id,
        # A real Minari id is read as is: no learner makes it.
        learner=(suite.dataset_learner or "") if minari_id is None else "",
    )


def eval_steps(train_steps: int, fractions: list[float]) -> tuple[int, ...]:
    """Fractions of the budget -> update counts, each on a checkpoint (the planner reloads it)."""
    steps = sorted({max(1, round(f * train_steps)) for f in fractions} | {train_steps})
    return tuple(steps)


def expand(loaded: LoadedSuite) -> list[Cell]:
    """Every cell of the suite, in run order: per env, planners (by baseline, seed) first so that
    shared models are trained once, then reference policies (one cell per env, seed 0)."""
    suite, tier = loaded.suite, loaded.tier
    cells: list[Cell] = []
    for env in suite.envs:
        family = families.env_spec(env).family
        fractions = suite.eval_checkpoints or tier.for_family(family, "eval_checkpoints")
        save_plans = (
            suite.save_plans
            if suite.save_plans is not None
            else tier.for_family(family, "save_plans")
        )
        common = dict(
            suite=suite.name,
            tier=suite.tier,
            family=family,
            scoring=getattr(families.create(family), "scoring", ""),
            env=env,
            env_digest=families.env_spec(env).digest,
            dataset=dataset_spec(loaded, env),
            episodes=suite.episodes or tier.for_family(family, "episodes"),
            eval_seed=suite.eval_seed,
        )
        for baseline in suite.baselines:
            if baseline.envs is not None and env not in baseline.envs:
                continue
            for seed in suite.seeds:
                config = resolve_config(loaded, baseline, env, seed)
                cells.append(
                    Cell(
                        label=baseline.label,
                        kind="planner",
                        planner=baseline.planner,
                        planner_source=planners.source(baseline.planner),
                        seed=seed,
                        config=config,
                        evaluation=resolve_eval(loaded, baseline, env),
                        eval_steps=eval_steps(config.train_steps, fractions),
                        save_plans=save_plans,
                        **common,
                    )
                )
        for ref in suite.references:
            cells.append(
                Cell(
                    label=suite.reference_label(ref),
                    kind="reference",
                    planner=ref,
                    seed=0,
                    config=None,
                    evaluation=resolve_eval(loaded, None, env),
                    eval_steps=(0,),
                    save_plans=0,
                    **common,
                )
            )
    _check_distinct(loaded, cells)
    _check_dataset_steps(loaded, cells)
    return cells


def _check_dataset_steps(loaded: LoadedSuite, cells: list[Cell]) -> None:
    """A suite's `dataset_steps` must give every planner cell at least one training window: the
    family's minimum for the window the cell's config trains on (its horizon; BC: one step).
    A real Minari dataset (`dataset:`) is what it is, and is not checked here."""
    n = loaded.suite.dataset_steps
    if n is None:
        return
    for cell in cells:
        if cell.config is None or cell.dataset.minari_id is not None:
            continue
        family = families.create(cell.family)
        span = planners.window_span(cell.config)
        least = getattr(family, "min_dataset_steps", lambda _name, s: s)(cell.dataset.name, span)
        if n < least:
            raise ConfigError(
                f"{loaded.path}: dataset_steps: {n} is too few for baselines[{cell.label}] on "
                f"{cell.env} (its training windows span {span} steps); allowed: at least {least}"
            )


def _check_distinct(loaded: LoadedSuite, cells: list[Cell]) -> None:
    """Two labels that resolve to the same cell would share one stored result: a suite error."""
    seen: dict[str, Cell] = {}
    for cell in cells:
        other = seen.setdefault(cell.key, cell)
        if other is not cell:
            raise ConfigError(
                f"{loaded.path}: baselines {other.label!r} and {cell.label!r} are the same cell on "
                f"{cell.env} (seed {cell.seed}): same planner, config and evaluation; give one "
                "of them different overrides or remove it"
            )
