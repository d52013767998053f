"""Tier defaults (`suites/tiers.yaml`): budgets and per-family, per-env-group hyperparameters.

Resolution order, later wins: PlannerConfig defaults < `planner` < `flat` | `hierarchical` (by
the planner's structure) < `families.<family>.planner` < `families.<family>.<structure>` <
`families.<family>.groups.<group>.<structure>` < the suite baseline's overrides < the cell's seed.
The evaluation protocol resolves the same way: the family's default < `families.<family>.eval`
< the suite's `eval` < the baseline's `eval`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from hdbench import families
from hdbench.errors import ConfigError, short, suggest
from hdbench.planners.config import Float, Int, PlannerConfig, field_problem
from hdbench.suites.files import format_validation, read_yaml

TIER_NAMES = ("smoke", "cpu", "paper")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _fractions(fractions: list[float] | None) -> list[float] | None:
    if fractions is not None and not all(0 < f <= 1 for f in fractions):
        raise ValueError(
            f"eval_checkpoints {short(fractions)}; allowed: fractions of train_steps in (0, 1]"
        )
    return fractions


class EvalOverride(_Strict):
    """Fields of `hdbench.families.base.EvalSpec` to override; unset ones are inherited."""

    mode: Literal["open", "closed"] | None = None
    replan_every: Int | None = Field(None, ge=1)
    max_steps: Int | None = Field(None, ge=1)

    def values(self) -> dict[str, Any]:
        return self.model_dump(exclude_none=True)


class GroupTier(_Strict):
    """Planner settings for one env group (an env family's unit of shared data), by planner
    structure."""

    flat: dict[str, Any] = Field(default_factory=dict)
    hierarchical: dict[str, Any] = Field(default_factory=dict)


class FamilyTier(_Strict):
    """One family's settings at a tier. `description`, `episodes`, `eval_checkpoints` and
    `save_plans` replace the tier's own for this family's envs (closed-loop locomotion episodes
    cost ~1000 policy calls each, a maze episode one)."""

    description: str | None = None
    eval: EvalOverride | None = None
    episodes: Int | None = Field(None, ge=1)
    eval_checkpoints: list[Float] | None = Field(None, min_length=1)
    save_plans: Int | None = Field(None, ge=0)
    planner: dict[str, Any] = Field(default_factory=dict)
    flat: dict[str, Any] = Field(default_factory=dict)
    hierarchical: dict[str, Any] = Field(default_factory=dict)
    groups: dict[str, GroupTier] = Field(default_factory=dict)

    _checkpoints = field_validator("eval_checkpoints")(_fractions)


class TierSpec(_Strict):
    """One tier in `tiers.yaml`."""

    description: str = ""
    dataset_tier: Literal["smoke", "cpu", "paper"]
    episodes: Int = Field(ge=1)
    eval_checkpoints: list[Float] = Field(min_length=1)
    save_plans: Int = Field(0, ge=0)
    planner: dict[str, Any] = Field(default_factory=dict)
    flat: dict[str, Any] = Field(default_factory=dict)
    hierarchical: dict[str, Any] = Field(default_factory=dict)
    families: dict[str, FamilyTier] = Field(default_factory=dict)

    _checkpoints = field_validator("eval_checkpoints")(_fractions)

    def for_family(self, family: str, key: str) -> Any:
        """`description`, `episodes`, `eval_checkpoints` or `save_plans` for one family's envs:
        the family's own value at this tier where it sets one, else the tier's."""
        own = getattr(self.families.get(family, FamilyTier()), key)
        return getattr(self, key) if own is None else own

    def describe(self, family_names: list[str]) -> str:
        """The tier's description for a suite over these families: a family's own when the
        suite's envs are all of that one family and it has one, else the tier's."""
        names = set(family_names)
        return self.for_family(names.pop(), "description") if len(names) == 1 else self.description

    def planner_layers(self, family: str, group: str, structure: str) -> list[dict[str, Any]]:
        """The planner settings that apply to one (family, group, structure), in order."""
        fam = self.families.get(family, FamilyTier())
        grp = fam.groups.get(group, GroupTier())
        return [
            self.planner,
            getattr(self, structure),
            fam.planner,
            getattr(fam, structure),
            getattr(grp, structure),
        ]


class TierFile(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    smoke: TierSpec
    cpu: TierSpec
    paper: TierSpec


def load_tiers(path: Path) -> TierFile:
    """Read and validate `tiers.yaml`: planner keys must be PlannerConfig fields, families and
    groups must exist."""
    try:
        tiers = TierFile.model_validate(read_yaml(path))
    except ValidationError as err:
        raise ConfigError(format_validation(err, path, TierFile)) from None
    catalogue = families.catalogue()
    for name in TIER_NAMES:
        spec: TierSpec = getattr(tiers, name)
        layers = [("planner", spec.planner), ("flat", spec.flat)]
        layers.append(("hierarchical", spec.hierarchical))
        for fam_name, fam in spec.families.items():
            if fam_name not in families.available():
                raise ConfigError(
                    f"{path}: {name}.families.{short(fam_name)}: unknown family; allowed: "
                    f"{', '.join(families.available())}{suggest(fam_name, families.available())}"
                )
            groups = sorted({e.group for e in catalogue.values() if e.family == fam_name})
            where = f"families.{fam_name}"
            layers += [(f"{where}.{k}", getattr(fam, k)) for k in ("planner", "flat")]
            layers.append((f"{where}.hierarchical", fam.hierarchical))
            for group, grp in fam.groups.items():
                if group not in groups:
                    raise ConfigError(
                        f"{path}: {name}.{where}.groups.{short(group)}: unknown group; allowed: "
                        f"{', '.join(groups)}{suggest(group, groups)}"
                    )
                layers += [(f"{where}.groups.{group}.flat", grp.flat)]
                layers += [(f"{where}.groups.{group}.hierarchical", grp.hierarchical)]
        for where, values in layers:
            _check_layer(path, f"{name}.{where}", values)
    return tiers


def _check_layer(path: Path, where: str, values: dict[str, Any]) -> None:
    """A layer of planner settings: PlannerConfig fields, each with a valid value."""
    fields = list(PlannerConfig.model_fields)
    unknown = sorted(set(values) - set(fields))
    if unknown:
        raise ConfigError(
            f"{path}: {where}: unknown keys {short(unknown)}; allowed: {', '.join(fields)}"
            f"{suggest(unknown[0], fields)}"
        )
    for key, value in values.items():
        problem = field_problem(key, value)
        if problem is not None:
            raise ConfigError(f"{path}: {where}.{key}: {problem}")
