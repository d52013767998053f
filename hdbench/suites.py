"""Suite files: schema, tier defaults, and expansion into cells.

A suite file (`suites/<name>.yaml`) names a tier, environments, training seeds, baselines (a label,
a planner name and overrides of `PlannerConfig` fields), reference rows, the table layout and the
paper's reported values. `load_suite` checks it before anything runs; every error names the file,
the key and what is allowed. `expand` turns it into `Cell`s (baseline x env x seed, plus one cell
per reference policy and env), each with a key that hashes everything that determines its result.

Tier defaults live in `suites/tiers.yaml` (next to the suite files); see the comment at its top for
the resolution order.
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from hdbench.errors import ConfigError
from hdbench.planners import available as available_planners
from hdbench.planners.config import PlannerConfig

TIER_NAMES = ("smoke", "cpu", "paper")
REFERENCE_POLICIES = ("expert", "random", "straight")
REFERENCE_LABELS = {"expert": "Expert", "random": "Random", "straight": "Straight-to-goal"}
FIGURE_KINDS = ("budget", "plans", "param")
# Planners whose `horizon` is a window of `horizon // K` jumps; everything else is flat.
_FLAT_PLANNERS = frozenset({"diffuser"})


class EnvSpec(BaseModel):
    """An environment a suite may name: which maze, which dataset, how goals are drawn."""

    model_config = ConfigDict(frozen=True)

    name: str
    maze: str
    dataset: str
    goals: Literal["fixed", "random"]
    title: str


def _maze_envs() -> dict[str, EnvSpec]:
    # Multi2D is Maze2D with a random goal per episode: same dataset, same trained models.
    envs = {}
    for maze, title in (("umaze", "U-Maze"), ("medium", "Medium"), ("large", "Large")):
        envs[f"maze2d-{maze}"] = EnvSpec(
            name=f"maze2d-{maze}",
            maze=maze,
            dataset=f"maze2d-{maze}",
            goals="fixed",
            title=f"Maze2D {title}",
        )
        envs[f"multi2d-{maze}"] = EnvSpec(
            name=f"multi2d-{maze}",
            maze=maze,
            dataset=f"maze2d-{maze}",
            goals="random",
            title=f"Multi2D {title}",
        )
    return envs


ENVS: dict[str, EnvSpec] = _maze_envs()
MAZES = tuple(sorted({e.maze for e in ENVS.values()}))


def planner_family(planner: str) -> str:
    """`flat` (Diffuser) or `hierarchical` (SD, SD-DA, HD, HD-DA): selects tier defaults."""
    return "flat" if planner in _FLAT_PLANNERS else "hierarchical"


# --------------------------------------------------------------------------------------------
# Schema


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PaperValue(_Strict):
    """A value the paper reports: mean and, where given, standard error."""

    mean: float
    se: float | None = None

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
                raise ValueError(f"cannot read {value!r}; write '113.9 ± 3.1' or 113.9")
            return {"mean": float(m[1]), "se": float(m[2]) if m[2] else None}
        return value


class Baseline(_Strict):
    """One column of the table: a planner and its overrides of the tier defaults.

    An override value may be a mapping from env or maze name to a value, for hyperparameters
    that differ per maze (e.g. `horizon: {umaze: 126, medium: 252, large: 385}`).
    """

    label: str = Field(min_length=1)
    planner: str
    overrides: dict[str, Any] = Field(default_factory=dict)

    @field_validator("planner")
    @classmethod
    def _known_planner(cls, name: str) -> str:
        if name not in available_planners():
            raise ValueError(
                f"unknown planner {name!r}; allowed: {', '.join(available_planners())}"
            )
        return name

    @field_validator("overrides")
    @classmethod
    def _known_fields(cls, overrides: dict[str, Any]) -> dict[str, Any]:
        allowed = sorted(set(PlannerConfig.model_fields) - {"planner", "seed"})
        for key, value in overrides.items():
            if key not in allowed:
                raise ValueError(f"unknown override {key!r}; allowed: {', '.join(allowed)}")
            if isinstance(value, dict):
                bad = [k for k in value if k not in ENVS and k not in MAZES]
                if bad:
                    raise ValueError(
                        f"override {key!r} is keyed by {bad}; allowed keys: env names "
                        f"({', '.join(ENVS)}) or mazes ({', '.join(MAZES)})"
                    )
        return overrides


class Row(_Strict):
    """One table row: an env, or several envs averaged (Table 3's Maze2D / Multi2D rows)."""

    id: str
    label: str | None = None
    envs: list[str] = Field(min_length=1)


class Figure(_Strict):
    """A figure to render: `budget` (score vs updates), `plans` (saved plans over the maze) or
    `param` (score vs a config field such as `kernel_size` or `K`, one line per planner)."""

    kind: Literal["budget", "plans", "param"]
    field: str | None = None
    # param figures: the baselines along the x axis; other planner columns become flat lines.
    labels: list[str] | None = None

    @model_validator(mode="after")
    def _field_for_param(self) -> Figure:
        if self.kind == "param" and self.field not in PlannerConfig.model_fields:
            raise ValueError(
                f"a param figure needs `field`, one of: {', '.join(PlannerConfig.model_fields)}"
            )
        return self


class Claim(_Strict):
    """The paper claims `better` scores higher than `worse` (column labels)."""

    better: str
    worse: str


class Floor(_Strict):
    """A sanity floor, not a paper claim: each of `labels` on each of `rows` must score at least
    `min` (normalised), or above the column `above` (e.g. the no-planning Straight-to-goal row)."""

    rows: list[str] = Field(min_length=1)
    labels: list[str] = Field(min_length=1)
    min: float | None = None
    above: str | None = None

    @model_validator(mode="after")
    def _one_kind(self) -> Floor:
        if (self.min is None) == (self.above is None):
            raise ValueError("a floor sets exactly one of `min` (a score) or `above` (a column)")
        return self


class Suite(_Strict):
    """A suite file, validated. `tiers` is not part of the file: `load_suite` attaches it."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    tier: Literal["smoke", "cpu", "paper"]
    envs: list[str] = Field(min_length=1)
    seeds: list[int] = Field(default=[0], min_length=1)
    baselines: list[Baseline] = Field(default_factory=list)
    references: list[Literal["expert", "random", "straight"]] = Field(default_factory=list)
    episodes: int | None = Field(None, ge=1)
    eval_checkpoints: list[float] | None = None
    eval_seed: int = 0
    dataset_seed: int = 0
    dataset_steps: int | None = Field(None, ge=1)
    save_plans: int | None = Field(None, ge=0)
    rows: list[Row] | None = None
    paper: dict[str, dict[str, PaperValue]] = Field(default_factory=dict)
    paper_source: str = ""
    claims: list[Claim] = Field(default_factory=list)
    floors: list[Floor] = Field(default_factory=list)
    figures: list[Figure] = Field(default_factory=lambda: [Figure(kind="budget")])
    sweep: SweepSpec | None = None
    # Findings written by people (what a defect hunt found, what differs from the paper and
    # why); rendered verbatim under "Notes". Numbers belong in results, not here.
    notes: list[str] = Field(default_factory=list)

    @field_validator("envs")
    @classmethod
    def _known_envs(cls, envs: list[str]) -> list[str]:
        for env in envs:
            if env not in ENVS:
                raise ValueError(f"unknown env {env!r}; allowed: {', '.join(ENVS)}")
        return envs

    @field_validator("eval_checkpoints")
    @classmethod
    def _fractions(cls, fractions: list[float] | None) -> list[float] | None:
        if fractions is not None and not all(0 < f <= 1 for f in fractions):
            raise ValueError("eval_checkpoints are fractions of train_steps in (0, 1]")
        return fractions

    @model_validator(mode="after")
    def _consistent(self) -> Suite:
        labels = [b.label for b in self.baselines] + [REFERENCE_LABELS[r] for r in self.references]
        dupes = {x for x in labels if labels.count(x) > 1}
        if dupes:
            raise ValueError(f"duplicate baseline labels {sorted(dupes)}")
        row_ids = [r.id for r in self.table_rows()]
        for row in self.rows or []:
            for env in row.envs:
                if env not in self.envs:
                    raise ValueError(f"row {row.id!r} names env {env!r}; allowed: {self.envs}")
        for row_id, values in self.paper.items():
            if row_id not in row_ids:
                raise ValueError(f"paper row {row_id!r} is not a table row; allowed: {row_ids}")
            for label in values:
                if label not in labels:
                    raise ValueError(f"paper[{row_id!r}] names column {label!r}; allowed: {labels}")
        for fig in self.figures:
            for label in fig.labels or []:
                if label not in labels:
                    raise ValueError(
                        f"figure {fig.kind!r} names column {label!r}; allowed: {labels}"
                    )
        if self.sweep is not None:
            if self.sweep.baseline not in [b.label for b in self.baselines]:
                raise ValueError(
                    f"sweep.baseline {self.sweep.baseline!r}; allowed: "
                    f"{[b.label for b in self.baselines]}"
                )
            if self.sweep.env not in self.envs:
                raise ValueError(f"sweep.env {self.sweep.env!r}; allowed: {self.envs}")
        for claim in self.claims:
            for label in (claim.better, claim.worse):
                if label not in labels:
                    raise ValueError(f"claim names column {label!r}; allowed: {labels}")
        for floor in self.floors:
            for row_id in floor.rows:
                if row_id not in row_ids:
                    raise ValueError(f"floor names row {row_id!r}; allowed: {row_ids}")
            for label in floor.labels + ([floor.above] if floor.above else []):
                if label not in labels:
                    raise ValueError(f"floor names column {label!r}; allowed: {labels}")
        return self

    def table_rows(self) -> list[Row]:
        """The declared rows, or one row per env."""
        if self.rows:
            return list(self.rows)
        return [Row(id=env, label=ENVS[env].title, envs=[env]) for env in self.envs]

    def columns(self) -> list[str]:
        """Column labels in table order: baselines, then reference rows."""
        return [b.label for b in self.baselines] + [REFERENCE_LABELS[r] for r in self.references]


class SweepSpec(_Strict):
    """An Optuna search over categorical choices of config fields for one baseline and env."""

    baseline: str
    env: str
    space: dict[str, list[int | float | str]]
    trials: int = Field(8, ge=1)
    seed: int = 0

    @field_validator("space")
    @classmethod
    def _fields(cls, space: dict[str, list]) -> dict[str, list]:
        for key, choices in space.items():
            if key not in PlannerConfig.model_fields:
                raise ValueError(
                    f"unknown sweep field {key!r}; allowed: {', '.join(PlannerConfig.model_fields)}"
                )
            if not choices:
                raise ValueError(f"sweep field {key!r} needs at least one choice")
        return space


Suite.model_rebuild()


class TierSpec(_Strict):
    """One tier in `tiers.yaml`."""

    description: str = ""
    dataset_tier: Literal["smoke", "cpu", "paper"]
    episodes: int = Field(ge=1)
    eval_checkpoints: list[float] = Field(min_length=1)
    save_plans: int = Field(0, ge=0)
    planner: dict[str, Any] = Field(default_factory=dict)
    family: dict[Literal["flat", "hierarchical"], dict[str, Any]] = Field(default_factory=dict)
    mazes: dict[str, dict[Literal["flat", "hierarchical"], dict[str, Any]]] = Field(
        default_factory=dict
    )


class TierFile(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    smoke: TierSpec
    cpu: TierSpec
    paper: TierSpec


# --------------------------------------------------------------------------------------------
# Cells


class DatasetSpec(_Strict):
    """What `hdbench.data.generate.generate_dataset` is called with."""

    name: str
    tier: str
    seed: int
    steps: int | None = None


class Cell(_Strict):
    """One unit of work: a baseline (or reference policy) on one env with one training seed.

    `eval_steps` are the training updates at which the planner is evaluated (the budget curve);
    the last one is the full budget and gives the table's number.
    """

    suite: str
    tier: str
    label: str
    kind: Literal["planner", "reference"]
    planner: str
    env: str
    seed: int
    config: PlannerConfig | None
    dataset: DatasetSpec
    episodes: int
    eval_seed: int
    eval_steps: tuple[int, ...]
    save_plans: int

    @property
    def key(self) -> str:
        """Hash of everything that determines this cell's results (not the suite's name)."""
        blob = self.model_dump(mode="json", exclude={"suite"})
        return hashlib.sha256(json.dumps(blob, sort_keys=True).encode()).hexdigest()[:16]

    @property
    def env_spec(self) -> EnvSpec:
        return ENVS[self.env]

    @property
    def group(self) -> tuple[str, str]:
        """(label, env): one MLflow parent run per group, one nested run per seed."""
        return (self.label, self.env)


# --------------------------------------------------------------------------------------------
# Loading


def _format_validation(err: ValidationError, path: Path) -> str:
    lines = []
    for e in err.errors():
        loc = ".".join(str(p) for p in e["loc"])
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        elif e["type"] == "literal_error":
            msg = f"{msg} (got {e.get('input')!r})"
        lines.append(f"{path}: {loc}: {msg}" if loc else f"{path}: {msg}")
    if any(e["type"] == "extra_forbidden" and len(e["loc"]) == 1 for e in err.errors()):
        allowed = ", ".join(k for k in Suite.model_fields)
        lines.append(f"{path}: allowed top-level keys: {allowed}")
    return "\n".join(lines)


def _read_yaml(path: Path) -> dict:
    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such suite file") from None
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: not valid YAML: {err}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of keys at the top level")
    return data


def resolve_suite_path(name_or_path: str | Path, suites_dir: Path | None = None) -> Path:
    """`demo`, `demo.yaml`, `suites/demo.yaml` or any path -> the suite file's path."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") and path.exists():
        return path
    base = suites_dir or project_root() / "suites"
    for candidate in (base / f"{path.name}.yaml", base / path.name):
        if candidate.is_file():
            return candidate
    known = sorted(p.stem for p in base.glob("*.yaml") if p.stem != "tiers")
    raise ConfigError(f"no suite {str(name_or_path)!r}; known suites in {base}: {', '.join(known)}")


def load_tiers(path: Path) -> TierFile:
    """Read and validate `tiers.yaml`; each tier's defaults must be valid PlannerConfig fields."""
    try:
        tiers = TierFile.model_validate(_read_yaml(path))
    except ValidationError as err:
        raise ConfigError(_format_validation(err, path)) from None
    for name in TIER_NAMES:
        spec: TierSpec = getattr(tiers, name)
        layers = [("planner", spec.planner)]
        layers += [(f"family.{f}", v) for f, v in spec.family.items()]
        layers += [(f"mazes.{m}.{f}", v) for m, fam in spec.mazes.items() for f, v in fam.items()]
        for where, values in layers:
            unknown = sorted(set(values) - set(PlannerConfig.model_fields))
            if unknown:
                raise ConfigError(
                    f"{path}: {name}.{where}: unknown keys {unknown}; allowed: "
                    f"{', '.join(PlannerConfig.model_fields)}"
                )
    return tiers


class LoadedSuite(BaseModel):
    """A validated suite together with its file and the tier table it resolves against."""

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)

    suite: Suite
    path: Path
    tiers: TierFile

    @property
    def tier(self) -> TierSpec:
        return getattr(self.tiers, self.suite.tier)

    @property
    def name(self) -> str:
        return self.suite.name


def load_suite(name_or_path: str | Path, tiers_path: Path | None = None) -> LoadedSuite:
    """Read, validate and check a suite file; resolving every cell's config is part of the check,
    so a K that does not fit the horizon fails here, before anything runs."""
    path = resolve_suite_path(name_or_path)
    raw = _read_yaml(path)
    try:
        suite = Suite.model_validate(raw)
    except ValidationError as err:
        raise ConfigError(_format_validation(err, path)) from None
    tiers = load_tiers(tiers_path or _find_tiers(path))
    loaded = LoadedSuite(suite=suite, path=path, tiers=tiers)
    expand(loaded)  # raises ConfigError naming the baseline and key
    return loaded


def _find_tiers(suite_path: Path) -> Path:
    # Suites beside their own tiers.yaml (tests, forks) use it; otherwise the project's.
    local = suite_path.parent / "tiers.yaml"
    return local if local.is_file() else project_root() / "suites" / "tiers.yaml"


def project_root() -> Path:
    """The checkout this package runs from (where `suites/`, `results/`, `mlflow.db` live)."""
    here = Path(__file__).resolve().parent.parent
    if (here / "pyproject.toml").is_file():
        return here
    return Path.cwd()


# --------------------------------------------------------------------------------------------
# Resolution and expansion


def _pick(value: Any, env: EnvSpec) -> Any:
    """A per-env/per-maze override mapping -> this env's value (env name wins over maze)."""
    if not isinstance(value, dict):
        return value
    if env.name in value:
        return value[env.name]
    if env.maze in value:
        return value[env.maze]
    return _MISSING


_MISSING = object()


def resolve_config(loaded: LoadedSuite, baseline: Baseline, env: str, seed: int) -> PlannerConfig:
    """Tier defaults + the baseline's overrides for one env and seed -> a validated config."""
    spec = ENVS[env]
    tier = loaded.tier
    family = planner_family(baseline.planner)
    values: dict[str, Any] = {}
    values.update(tier.planner)
    values.update(tier.family.get(family, {}))
    values.update(tier.mazes.get(spec.maze, {}).get(family, {}))
    for key, value in baseline.overrides.items():
        picked = _pick(value, spec)
        if picked is not _MISSING:
            values[key] = picked
    values.update(planner=baseline.planner, seed=seed)
    where = f"{loaded.path}: baselines[{baseline.label}]"
    try:
        config = PlannerConfig.model_validate(values)
    except ValidationError as err:
        msgs = "; ".join(
            f"key {'.'.join(map(str, e['loc']))}: {e['msg']} (got {e.get('input')!r})"
            for e in err.errors()
        )
        raise ConfigError(f"{where} on {env}: {msgs}") from None
    if family == "hierarchical":
        if config.horizon % config.K or config.horizon // config.K < 2:
            fits = [k for k in range(1, config.horizon // 2 + 1) if config.horizon % k == 0]
            raise ConfigError(
                f"{where} on {env}: K={config.K} does not fit horizon={config.horizon} (the "
                f"horizon must be a multiple of K with at least 2 jumps); K values that fit: "
                f"{fits}, or override `horizon` (per maze, e.g. horizon: {{umaze: ...}})"
            )
    return config


def eval_steps(train_steps: int, fractions: list[float]) -> tuple[int, ...]:
    """Fractions of the budget -> update counts, each on a checkpoint (the planner reloads it)."""
    steps = sorted({max(1, round(f * train_steps)) for f in fractions} | {train_steps})
    return tuple(steps)


def expand(loaded: LoadedSuite) -> list[Cell]:
    """Every cell of the suite, in run order: per env, planners (by baseline, seed) first so that
    shared models are trained once, then reference policies (one cell per env, seed 0)."""
    suite, tier = loaded.suite, loaded.tier
    fractions = suite.eval_checkpoints or tier.eval_checkpoints
    cells: list[Cell] = []
    for env in suite.envs:
        dataset = DatasetSpec(
            name=ENVS[env].dataset,
            tier=tier.dataset_tier,
            seed=suite.dataset_seed,
            steps=suite.dataset_steps,
        )
        common = dict(
            suite=suite.name,
            tier=suite.tier,
            env=env,
            dataset=dataset,
            episodes=suite.episodes or tier.episodes,
            eval_seed=suite.eval_seed,
        )
        for baseline in suite.baselines:
            for seed in suite.seeds:
                config = resolve_config(loaded, baseline, env, seed)
                steps = eval_steps(config.train_steps, fractions)
                cells.append(
                    Cell(
                        label=baseline.label,
                        kind="planner",
                        planner=baseline.planner,
                        seed=seed,
                        config=config,
                        eval_steps=steps,
                        save_plans=suite.save_plans
                        if suite.save_plans is not None
                        else tier.save_plans,
                        **common,
                    )
                )
        for ref in suite.references:
            cells.append(
                Cell(
                    label=REFERENCE_LABELS[ref],
                    kind="reference",
                    planner=ref,
                    seed=0,
                    config=None,
                    eval_steps=(0,),
                    save_plans=0,
                    **common,
                )
            )
    return cells


def budget_summary(cells: list[Cell]) -> str:
    """A one-line budget for captions: updates and T per planner label (from resolved configs)."""
    parts: dict[str, set[str]] = {}
    for c in cells:
        if c.config is None:
            continue
        parts.setdefault(c.label, set()).add(
            f"{c.config.train_steps:,} updates, T={c.config.n_diffusion_steps}"
        )
    return "; ".join(f"{label}: {' / '.join(sorted(v))}" for label, v in parts.items())
