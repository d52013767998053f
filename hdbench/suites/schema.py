"""The suite file's schema: what a suite may say, checked before anything runs.

A suite names a tier, envs (from the families' catalogue), training seeds, baselines (a label, a
planner and overrides of `PlannerConfig` fields), reference rows, the table layout, the paper's
values, claims, floors and figures. Every error names the key and what is allowed; the loader
adds the file.
"""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    StrictInt,
    field_validator,
    model_validator,
)

from hdbench import families, planners
from hdbench.errors import short, suggest
from hdbench.planners import available as available_planners
from hdbench.planners.config import Float, Int, PlannerConfig, field_problem
from hdbench.suites.reporting import (
    GUIDANCE_PAPER_PREFIX,
    MIN_EPISODES,
    OOD_PAPER_ROWS,
    Aggregates,
    Claim,
    Figure,
    Floor,
    Row,
)
from hdbench.suites.strict import Strict
from hdbench.suites.tiers import EvalOverride, TierFile, TierSpec

# Column labels go into Markdown and LaTeX tables, file names and MLflow filters: letters,
# digits, spaces and _ . , + = ( ) [ ] - only (no quotes, pipes, slashes, backslashes or
# backticks), and not dots alone (`..` as a file name is the folder above).
LABEL_PATTERN = r"^[A-Za-z0-9 _.,+=()\[\]-]+$"
# A suite's name is a folder name (results/<name>, reports/<name>): letters, digits, _ . -,
# not starting with a dot (`.` and `..` are this folder and the one above; `.x` is hidden).
NAME_PATTERN = r"^[A-Za-z0-9_-][A-Za-z0-9_.-]*$"
NAME_MAX = 100

# Seeds (training, env, data) are non-negative: numpy's and torch's generators refuse others.
Seed = Annotated[Int, Field(ge=0)]


class PaperValue(Strict):
    """A value the paper reports: mean and, where given, standard error."""

    mean: Float
    se: Float | None = Field(None, ge=0)

    @model_validator(mode="before")
    @classmethod
    def _parse(cls, value: Any) -> Any:
        # Accept 113.9, [113.9, 3.1], "113.9 ± 3.1", "113.9 +- 3.1" or {mean:, se:}.
        if isinstance(value, bool):
            raise ValueError("a paper value is a number, [mean, se] or 'mean ± se'")
        if isinstance(value, int | float):
            return {"mean": float(value)}
        if isinstance(value, list | tuple) and len(value) in (1, 2):
            return {"mean": value[0], "se": value[1] if len(value) == 2 else None}
        if isinstance(value, str):
            m = re.fullmatch(r"\s*(-?[\d.]+)\s*(?:(?:±|\+-|\+/-)\s*([\d.]+))?\s*", value)
            if not m:
                raise ValueError(f"cannot read {short(value)}; write '113.9 ± 3.1' or 113.9")
            return {"mean": float(m[1]), "se": float(m[2]) if m[2] else None}
        return value


def _check_keyed(key: str, value: dict) -> None:
    """A per-env / per-group mapping must be keyed by known env or group names."""
    envs = families.catalogue()
    groups = sorted({e.group for e in envs.values()})
    bad = [k for k in value if k not in envs and k not in groups]
    if bad:
        raise ValueError(
            f"{key!r} is keyed by {short(bad)}; allowed keys: env names ({', '.join(envs)}) or "
            f"env groups ({', '.join(groups)}){suggest(bad[0], [*envs, *groups])}"
        )


def _known(what: str, name: str, allowed: list[str]) -> None:
    """`name` must be one of `allowed` (a column label, row id, env): else ValueError naming
    `what`, the allowed ones and the closest of them."""
    if name not in allowed:
        raise ValueError(f"{what} {short(name)}; allowed: {allowed}{suggest(name, allowed)}")


class Baseline(Strict):
    """One column of the table: a planner and its overrides of the tier defaults.

    An override value may be a mapping from env or env group to a value, for hyperparameters
    that differ per group (e.g. `horizon: {<group>: 126, <other group>: 252}`). `eval`
    overrides the suite's evaluation protocol for this baseline. `envs` (default: all of the
    suite's) limits the baseline to some of the suite's envs: a diagnostic column that has no
    cell of its own on the others.
    """

    label: str
    planner: str
    overrides: dict[str, Any] = Field(default_factory=dict)
    eval: EvalOverride | None = None
    envs: list[str] | None = Field(default=None, min_length=1)

    @field_validator("label")
    @classmethod
    def _clean_label(cls, label: str) -> str:
        dots_only = not label.strip(". ")
        if len(label) > 80 or not re.fullmatch(LABEL_PATTERN, label) or dots_only:
            raise ValueError(
                f"label {short(label)}: allowed are 1-80 letters, digits, spaces and _ . , + = ( ) "
                "[ ] -, not only dots and spaces (labels go into tables, file names and MLflow "
                "queries)"
            )
        return label

    @field_validator("planner")
    @classmethod
    def _known_planner(cls, name: str) -> str:
        if name not in available_planners():
            raise ValueError(
                f"unknown planner {short(name)}; allowed: {', '.join(available_planners())}"
                f"{suggest(name, available_planners())}"
            )
        return name

    @field_validator("overrides")
    @classmethod
    def _known_fields(cls, overrides: dict[str, Any]) -> dict[str, Any]:
        allowed = sorted(set(PlannerConfig.model_fields) - {"planner", "seed"})
        for key, value in overrides.items():
            if key not in allowed:
                raise ValueError(
                    f"unknown override {short(key)}; allowed: {', '.join(allowed)}"
                    f"{suggest(key, allowed)}"
                )
            if isinstance(value, dict):
                _check_keyed(f"override {key}", value)
        return overrides

    def override_problems(self) -> list[str]:
        """`baselines[<label>].overrides.<key>[.<env or group>]: why` for each override value
        that is no valid value of its PlannerConfig field (a per-env / per-group mapping's
        values one by one)."""
        out = []
        for key, value in self.overrides.items():
            where = f"baselines[{self.label}].overrides.{key}"
            picks = value.items() if isinstance(value, dict) else [(None, value)]
            for sub, picked in picks:
                problem = field_problem(key, picked)
                if problem is not None:
                    out.append(f"{where}{'' if sub is None else f'.{sub}'}: {problem}")
        return out


# A sweep's default validation episodes start this far past the suite's reported ones.
VALIDATION_SEED_OFFSET = 1_000_000


class SweepSpec(Strict):
    """An Optuna search over categorical choices of config fields for one baseline and env."""

    baseline: str
    env: str
    # Choices keep their YAML type (a bool stays a bool, not 1), and each must be a valid value
    # of its field.
    space: dict[str, list[StrictBool | StrictInt | float | str]]
    trials: Int = Field(8, ge=1)
    seed: Seed = 0
    # Early stopping: `median` stops a trial at an evaluation checkpoint where its score is below
    # the median of earlier trials' scores there (Optuna's MedianPruner); `none` trains every
    # trial to its full budget. No trial is pruned before `prune_startup_trials` trials have
    # completed (the median of fewer is noise), nor before it has trained `prune_warmup` of its
    # budget (early diffusion checkpoints rank configs poorly), nor at its full budget.
    pruner: Literal["median", "none"] = "median"
    prune_startup_trials: Int = Field(3, ge=0)
    prune_warmup: Float = Field(0.25, ge=0.0, le=1.0)
    # Trials are scored on validation episodes, not the ones the suite's tables report: env
    # seeds from `eval_seed` (default: the suite's eval_seed + VALIDATION_SEED_OFFSET), which
    # must not overlap the suite's own episode seeds.
    eval_seed: Seed | None = None

    def validation_seed(self, suite_eval_seed: int) -> int:
        """The first env seed of the trials' evaluation episodes."""
        if self.eval_seed is None:
            return suite_eval_seed + VALIDATION_SEED_OFFSET
        return self.eval_seed

    @field_validator("space")
    @classmethod
    def _fields(cls, space: dict[str, list]) -> dict[str, list]:
        fields = list(PlannerConfig.model_fields)
        for key, choices in space.items():
            if key not in fields:
                raise ValueError(
                    f"unknown sweep field {short(key)}; allowed: {', '.join(fields)}"
                    f"{suggest(key, fields)}"
                )
            if not choices:
                raise ValueError(f"sweep field {key!r} needs at least one choice")
            for choice in choices:
                problem = field_problem(key, choice)
                if problem is not None:
                    raise ValueError(f"sweep.space.{key}: {problem}")
        return space


class Suite(Strict):
    """A suite file, validated."""

    name: str
    description: str = ""
    tier: Literal["smoke", "cpu", "paper"]
    envs: list[str] = Field(min_length=1)
    seeds: list[Seed] = Field(default=[0], min_length=1)
    baselines: list[Baseline]
    references: list[str] = Field(default_factory=list)
    episodes: Int | None = Field(None, ge=1)
    eval_checkpoints: list[Float] | None = None
    eval_seed: Seed = 0
    # How planners are evaluated (open / closed loop, re-planning interval, episode length);
    # unset fields come from the tier's family settings, then the family's default.
    eval: EvalOverride | None = None
    # A real Minari id for every env (e.g. a `D4RL/...` id), or a mapping from env or env
    # group to an id; envs not named train on the family's generated dataset.
    dataset: str | dict[str, str] | None = None
    # The one switch to the real D4RL data: every env trains on the Minari id its family maps it
    # to (`hdbench.families.real_dataset`: `D4RL/pointmaze/umaze-v2`, `mujoco/hopper/medium-v0`,
    # ...), except where `dataset:` names one; `hdbench run --real-data` sets it for one run.
    # An env with no real counterpart is refused here.
    real_data: StrictBool = False
    dataset_seed: Seed = 0
    # The online learner whose policies make the generated data, for the families that train
    # one (locomotion: `crossq`, D4RL's levels; unset: the family's default, SAC).
    dataset_learner: str | None = None
    # At least one training window per generated episode: the family's minimum, checked
    # against each baseline's window when the suite's cells are expanded.
    dataset_steps: Int | None = Field(None, ge=1)
    save_plans: Int | None = Field(None, ge=0)
    rows: list[Row] | None = None
    paper: dict[str, dict[str, PaperValue]] = Field(default_factory=dict)
    paper_source: str = ""
    claims: list[Claim] = Field(default_factory=list)
    # The fewest episodes per env and side on which a claim gets a verdict (`MIN_EPISODES`);
    # a suite that sets it has its report state the rule even where no claim falls under it.
    min_episodes: Int = Field(MIN_EPISODES, ge=2)
    aggregates: Aggregates | None = None
    floors: list[Floor] = Field(default_factory=list)
    figures: list[Figure] = Field(default_factory=lambda: [Figure(kind="budget")])
    sweep: SweepSpec | None = None
    # Findings written by people (what a defect hunt found, what differs from the paper and
    # why); rendered verbatim under "Notes". Numbers belong in results, not here.
    notes: list[str] = Field(default_factory=list)

    @field_validator("name")
    @classmethod
    def _folder_name(cls, name: str) -> str:
        if len(name) > NAME_MAX or not re.fullmatch(NAME_PATTERN, name):
            raise ValueError(
                f"name {short(name)}: allowed are 1-{NAME_MAX} letters, digits and _ . -, not "
                "starting with a dot (the name is the folder of its results and reports)"
            )
        return name

    @field_validator("seeds")
    @classmethod
    def _distinct_seeds(cls, seeds: list[int]) -> list[int]:
        twice = sorted(s for s, n in Counter(seeds).items() if n > 1)
        if twice:
            raise ValueError(
                f"{short(seeds)} lists {short(twice)[1:-1]} more than once; allowed: distinct "
                "seeds (each names one training run)"
            )
        return seeds

    @field_validator("baselines")
    @classmethod
    def _some_baselines(cls, baselines: list[Baseline]) -> list[Baseline]:
        if not baselines:
            raise ValueError(
                "no baselines: list at least one, e.g. `- {label: HD, planner: hd}`; planners: "
                f"{', '.join(available_planners())}"
            )
        return baselines

    @field_validator("envs")
    @classmethod
    def _known_envs(cls, envs: list[str]) -> list[str]:
        known = families.catalogue()
        for env in envs:
            if env not in known:
                raise ValueError(
                    f"unknown env {short(env)}; allowed: {', '.join(known)}{suggest(env, known)}"
                )
        return envs

    @field_validator("dataset")
    @classmethod
    def _dataset_keys(cls, dataset: str | dict[str, str] | None) -> str | dict[str, str] | None:
        if isinstance(dataset, dict):
            _check_keyed("dataset", dataset)
        return dataset

    @model_validator(mode="after")
    def _real_data_exists(self) -> Suite:
        """With `real_data`, every env has a real Minari dataset, its family's or `dataset:`'s."""
        if not self.real_data:
            return self
        for env in self.envs:
            if self.dataset_for(env) is not None:
                continue
            spec = families.env_spec(env)
            note = getattr(families.create(spec.family), "real_data_note", "")
            allowed = list(families.real_datasets(spec.family))
            raise ValueError(
                f"real_data (the suite's `real_data: true` or `--real-data`): env {env!r} has no "
                f"real Minari dataset ({note}); allowed with real_data: "
                f"{', '.join(allowed) or f'no env of family {spec.family}'}, or this env with an "
                f"id of your own in `dataset:` (e.g. `dataset: {{{env}: <namespace>/<name>-v0}}`)"
            )
        return self

    def dataset_for(self, env: str) -> str | None:
        """The Minari id `env` trains on: the one `dataset:` names for it (or its group, or
        every env), else with `real_data` its family's real one; None: the generated data."""
        named = self.dataset
        if isinstance(named, dict):
            spec = families.env_spec(env)
            named = named.get(spec.name, named.get(spec.group))
        if named is not None or not self.real_data:
            return named
        return families.real_dataset(env)

    @field_validator("eval_checkpoints")
    @classmethod
    def _fractions(cls, fractions: list[float] | None) -> list[float] | None:
        if fractions is not None and not all(0 < f <= 1 for f in fractions):
            raise ValueError("eval_checkpoints are fractions of train_steps in (0, 1]")
        return fractions

    @model_validator(mode="after")
    def _baseline_envs(self) -> Suite:
        """A baseline's `envs` name envs of the suite."""
        for baseline in self.baselines:
            for env in baseline.envs or []:
                if env not in self.envs:
                    raise ValueError(
                        f"baselines[{baseline.label}].envs: {short(env)} is not one of the "
                        f"suite's envs; allowed: {', '.join(self.envs)}{suggest(env, self.envs)}"
                    )
        return self

    @model_validator(mode="after")
    def _baselines_fit(self) -> Suite:
        """Every override value valid for its field, and every planner able to act on every
        env (BC, which ignores goals, cannot reach a maze's)."""
        for baseline in self.baselines:
            problems = baseline.override_problems()
            if problems:
                raise ValueError(problems[0])
        for env in self.envs:
            family = families.create(families.env_spec(env).family)
            task = getattr(family, "task", None)
            for baseline in self.baselines:
                name = baseline.planner
                if not planners.serves(name, task):
                    raise ValueError(
                        f"baselines[{baseline.label}].planner: {name!r} cannot act on env "
                        f"{env!r} (family {family.name} sets {task!r} tasks; {name!r} serves "
                        f"{' and '.join(planners.tasks(name))} ones); allowed there: "
                        f"{', '.join(planners.for_task(task))}"
                    )
        return self

    @model_validator(mode="after")
    def _consistent(self) -> Suite:
        for ref in self.references:
            for env in self.envs:
                family = families.create(families.env_spec(env).family)
                if ref not in family.references:
                    raise ValueError(
                        f"references: {short(ref)} is not a reference policy of env {env!r} "
                        f"(family {family.name}); allowed: {', '.join(family.references)}"
                        f"{suggest(ref, family.references)}"
                    )
        labels = self.columns()
        dupes = {x for x, n in Counter(labels).items() if n > 1}
        if dupes:
            raise ValueError(f"duplicate baseline labels {short(sorted(dupes))}")
        row_ids = [r.id for r in self.table_rows()]
        # Table 5's metric rows are paper rows too when an `ood` section reads them.
        paper_ids = row_ids + (
            list(OOD_PAPER_ROWS) if any(f.kind == "ood" for f in self.figures) else []
        )
        # Table 4's J losses are paper rows too when a `guidance` section reads them.
        if any(f.kind == "guidance" for f in self.figures):
            paper_ids += [f"{GUIDANCE_PAPER_PREFIX}{r}" for r in row_ids]
        for row in self.rows or []:
            for env in row.envs:
                if env not in self.envs:
                    raise ValueError(
                        f"row {short(row.id)} names env {short(env)}; allowed: {self.envs}"
                        f"{suggest(env, self.envs)}"
                    )
            if row.paper_mean_of_envs and row.id in self.paper:
                raise ValueError(
                    f"row {short(row.id)} has paper_mean_of_envs, so the paper's values are its "
                    f"envs' mean; remove paper[{short(row.id)}] or the flag"
                )
        for row_id, values in self.paper.items():
            if row_id not in paper_ids:
                raise ValueError(
                    f"paper row {short(row_id)} is not a table row; allowed: {paper_ids}"
                    f"{suggest(row_id, paper_ids)}"
                )
            for label in values:
                _known(f"paper[{short(row_id)}] names column", label, labels)
        for fig in self.figures:
            pairs = (fig.closer or []) + (fig.lower or []) + list((fig.groups or {}).values())
            for label in (fig.labels or []) + [x for pair in pairs for x in pair]:
                _known(f"figure {fig.kind!r} names column", label, labels)
            for name, members in (fig.groups or {}).items():
                self._check_select_group(name, members, str(fig.field))
        if self.sweep is not None:
            _known("sweep.baseline", self.sweep.baseline, [b.label for b in self.baselines])
            _known("sweep.env", self.sweep.env, self.envs)
        metrics = self.episode_metrics()
        for claim in self.claims:
            for label in (claim.better, claim.worse):
                _known("claim names column", label, labels)
            if claim.metric not in metrics:
                raise ValueError(
                    f"claim {claim.better} > {claim.worse}: metric {short(claim.metric)}; "
                    f"allowed: {', '.join(metrics)} (episode columns of the suite's env families)"
                    f"{suggest(claim.metric, metrics)}"
                )
            if claim.paper_row is not None:
                _known(
                    f"claim {claim.better} > {claim.worse}: paper_row (a row of `paper:`)",
                    claim.paper_row,
                    sorted(self.paper),
                )
            for row_id in claim.rows or []:
                _known(f"claim {claim.better} > {claim.worse}: rows names", row_id, row_ids)
        if self.aggregates is not None:
            agg = self.aggregates
            for row_id in agg.rows:
                _known("aggregates.rows names row", row_id, row_ids)
            for label in (agg.labels or []) + [x for pair in agg.pairs for x in pair]:
                _known("aggregates names column", label, labels)
        for floor in self.floors:
            for row_id in floor.rows:
                _known("floor names row", row_id, row_ids)
            for label in floor.labels + ([floor.above] if floor.above else []):
                _known("floor names column", label, labels)
        return self

    def _check_select_group(self, name: str, members: list[str], field: str) -> None:
        """A select group's candidates: the same planner and overrides but for `field`, which
        each sets to a value of its own."""
        by_label = {b.label: b for b in self.baselines}
        if not members or any(m not in by_label for m in members):
            raise ValueError(f"select group {short(name)}: {short(members)} must name baselines")
        chosen = [by_label[m] for m in members]
        rest = [({k: v for k, v in b.overrides.items() if k != field}, b.planner) for b in chosen]
        values = [b.overrides.get(field) for b in chosen]
        if any(r != rest[0] for r in rest) or any(b.eval != chosen[0].eval for b in chosen):
            raise ValueError(
                f"select group {short(name)}: its baselines must differ only in {field!r} (same "
                "planner, other overrides and eval)"
            )
        if None in values or len({repr(v) for v in values}) < len(values):
            raise ValueError(
                f"select group {short(name)}: every baseline sets its own {field!r} override "
                f"(got {short(dict(zip(members, values, strict=True)))})"
            )

    def episode_metrics(self) -> list[str]:
        """Episode columns a claim may compare: `score`, then each of the suite's families'
        scale columns, rate and other extra columns, and optional columns (`optional_columns`:
        columns only some of its envs' rows have, e.g. a maze's plan scores)."""
        out = ["score"]
        for name in dict.fromkeys(families.env_spec(e).family for e in self.envs):
            family = families.create(name)
            columns = [s.column for s in getattr(family, "scales", ())]
            columns += [c.name for c in getattr(family, "extra_columns", ())]
            columns += list(getattr(family, "optional_columns", ()))
            out += [c for c in columns if c not in out]
        return out

    def reference_label(self, name: str) -> str:
        """A reference policy's column label (from its family; the first env's family when the
        suite mixes families that label it differently)."""
        for env in self.envs:
            family = families.create(families.env_spec(env).family)
            if name in family.references:
                return family.references[name]
        return name

    def keeps_value_errors(self) -> bool:
        """Whether the suite's cells keep J's error on each held-out window (results/<suite>/
        value_errors/): only a guidance figure's `lower` pairs read them (Table 4's interval),
        and a Gym cell's errors run to hundreds of KB."""
        return any(f.kind == "guidance" and f.lower for f in self.figures)

    def table_rows(self) -> list[Row]:
        """The declared rows, or one row per env."""
        if self.rows:
            return list(self.rows)
        return [Row(id=env, label=families.env_spec(env).title, envs=[env]) for env in self.envs]

    def paper_value(self, row_id: str, column: str) -> PaperValue | None:
        """The paper's value of `column` on `row_id` (a row of `paper:`): as typed, or for a table
        row with `paper_mean_of_envs` the mean of its envs' single-env rows' values (no s.e.;
        None unless each env has one)."""
        # Only declared rows carry the flag, so the default one-row-per-env layout is not built.
        rows = self.rows or []
        row = next((r for r in rows if r.id == row_id), None)
        if row is None or not row.paper_mean_of_envs:
            return self.paper.get(row_id, {}).get(column)
        values = []
        for env in row.envs:
            single = [r.id for r in rows if r.envs == [env] and r.id in self.paper]
            value = self.paper[single[0]].get(column) if single else None
            if value is None:
                return None
            values.append(value.mean)
        return PaperValue(mean=sum(values) / len(values))

    def columns(self) -> list[str]:
        """Column labels in table order: baselines, then reference rows."""
        return [b.label for b in self.baselines] + [
            self.reference_label(r) for r in self.references
        ]


class LoadedSuite(BaseModel):
    """A validated suite together with its file and the tier table it resolves against."""

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)

    suite: Suite
    path: Path
    tiers: TierFile
    # env -> why its real Minari dataset is missing (only `load_suite(missing_data_ok=True)`, for
    # reports, lets such a suite load).
    missing_data: dict[str, str] = Field(default_factory=dict)

    @property
    def tier(self) -> TierSpec:
        return getattr(self.tiers, self.suite.tier)

    @property
    def name(self) -> str:
        return self.suite.name
