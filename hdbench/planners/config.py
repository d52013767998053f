"""The resolved configuration of one planner: every number that determines its weights or plans.

A suite file's tier defaults plus a baseline's overrides resolve into one `PlannerConfig`; what a
trained model's identity is made of is decided per component (`ComponentSpec.key`), so Maze2D and
Multi2D, or SD alone and HD's high level, share one trained model. How a planner is evaluated
(open or closed loop, re-planning interval) is not a planner field: it is the cell's `EvalSpec`.
"""

from __future__ import annotations

import functools
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    StrictBool,
    TypeAdapter,
    ValidationError,
)
from pydantic_core import PydanticCustomError

from hdbench.errors import ConfigError, short

# The temporal U-Net's limits (hdbench.models.unet): GroupNorm groups and the largest kernel.
GROUPS = 8
MAX_KERNEL = 63


def _not_a_bool(value: Any) -> Any:
    # YAML reads yes / no / on / off as booleans, and pydantic would take them as 1 / 0.
    if isinstance(value, bool):
        raise PydanticCustomError(
            "not_a_number", "a number, not a boolean (YAML reads yes / no / on / off as such)"
        )
    return value


# Numbers as user files write them: a YAML boolean is refused instead of read as 1 or 0; a float
# field still takes an integer (`lr: 1`), and an integer field an integral float (`2000.0`).
Int = Annotated[int, BeforeValidator(_not_a_bool)]
Float = Annotated[float, BeforeValidator(_not_a_bool)]
# A boolean is true or false, not 1 or "yes".
Bool = StrictBool
# The normalisers hdbench.models.normalize.fit_normalizer knows.
Normalizer = Literal["limits", "gaussian"]


class PlannerConfig(BaseModel):
    """One planner's hyperparameters. Horizons count environment steps.

    For Diffuser `horizon` is the dense window length H. For SD / SD-DA / HD / HD-DA `horizon` is
    the span of the training window in dense steps (the official code's convention: 120 / 255 / 390
    for the mazes) and the high level sees `horizon // K` points s_0, s_K, ...; the low level of HD
    sees K + 1 dense steps.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    planner: str = "diffuser"
    horizon: Int = Field(128, ge=2)
    K: Int = Field(15, ge=1)
    kernel_size: Int = Field(5, ge=3)
    dim: Int = Field(32, ge=8)
    dim_mults: tuple[Int, ...] = (1, 4, 8)
    n_diffusion_steps: Int = Field(64, ge=1)
    # HD's low level has its own T (official code: 128; here 32 cost nothing from 4k updates).
    low_n_diffusion_steps: Int = Field(32, ge=1)
    low_dim_mults: tuple[Int, ...] = (1, 2, 4)
    predict_epsilon: Bool = False
    clip_denoised: Bool = True
    action_weight: Float = Field(1.0, ge=0)
    loss_discount: Float = Field(1.0, gt=0)
    normalizer: Normalizer = "limits"
    train_steps: Int = Field(2000, ge=1)
    batch_size: Int = Field(32, ge=1)
    lr: Float = Field(2e-4, gt=0)
    grad_accumulate: Int = Field(1, ge=1)
    ema_decay: Float = Field(0.995, ge=0, le=1)
    ema_start: Int = Field(2000, ge=0)
    ema_every: Int = Field(10, ge=1)
    # Weight averages one training run keeps, [decay, every] each (empty: only the one above).
    # (ema_decay, ema_every) picks the average that plans; configs that differ only in that pick
    # share their trained models, so comparing averages costs evaluations, not training.
    ema_tracked: tuple[tuple[Float, Int], ...] = ()
    checkpoint_every: Int = Field(1000, ge=1)
    bf16: Bool = False
    seed: Int = Field(0, ge=0)
    # Value guidance (locomotion and kitchen); 0 disables it.
    guide_scale: Float = Field(0.0, ge=0)
    n_guide_steps: Int = Field(2, ge=1)
    t_stopgrad: Int = Field(2, ge=0)
    scale_grad_by_std: Bool = True
    # What the guidance step moves: `mean`, the posterior mean mu(x_t) (classifier guidance, J's
    # gradient taken at mu), or `x_t`, the noisy sample before it is denoised (jannerm/diffuser's
    # n_step_guided_p_sample: J's gradient at x_t, the input J was trained on; the mean then
    # comes from the moved x_t).
    guide_target: Literal["mean", "x_t"] = "mean"
    value_train_steps: Int = Field(0, ge=0)
    discount: Float = Field(0.99, gt=0, le=1)
    # Added to a terminated episode's last reward in J's targets (Diffuser: -100 on MuJoCo).
    termination_penalty: Float = 0.0
    # Fraction of J's window starts held out to measure its validation loss (Table 4); 0 = none.
    value_val_fraction: Float = Field(0.0, ge=0, lt=1)
    # Fraction of every training episode's steps (its last ones) held out from the diffusion
    # models, which report their loss on windows there (the OOD appendix holds out 10%); 0 =
    # none.
    val_fraction: Float = Field(0.0, ge=0, lt=1)
    # Windows of a terminated episode may run past its end into absorbing padding (the terminal
    # state repeated, zero actions and rewards); truncated episodes never do.
    terminal_padding: Bool = False
    # Plans sampled per observation; with a trained J the best-scoring one is kept (Diffuser's
    # policy), without one the first.
    n_samples: Int = Field(1, ge=1)
    # Mazes pin the plan's last state to the goal; reward tasks pin only the start and guide.
    goal_conditioned: Bool = True
    # SD / the high level also diffuses the action at each jump (needed for SD's closed loop).
    sparse_actions: Bool = False
    # Plan with deterministic DDIM over this many of the training timesteps (each component's T
    # caps it); None samples DDPM over all T, as trained. Sampling only: models are shared.
    sample_steps: Int | None = Field(None, ge=1)
    # HD's low level only: DDIM over this many of its timesteps (None: as `sample_steps`).
    low_sample_steps: Int | None = Field(None, ge=1)


def validate_config(config: PlannerConfig, hierarchical: bool) -> None:
    """Every constraint between fields, checked once, before anything is built or trained.

    `hierarchical` (SD, SD-DA, HD, HD-DA) means `horizon` is a window of `horizon // K` jumps, so
    it must be a multiple of K with at least 2 jumps. Raises ConfigError naming the key and what
    is allowed; the caller prefixes the file and baseline.
    """
    if config.kernel_size % 2 == 0 or not 3 <= config.kernel_size <= MAX_KERNEL:
        raise ConfigError(
            f"key kernel_size: {config.kernel_size}; allowed: odd sizes from 3 to {MAX_KERNEL} "
            "(an odd kernel keeps the horizon through the temporal U-Net's convolutions)"
        )
    for key in ("dim_mults", "low_dim_mults"):
        mults = getattr(config, key)
        if not mults or any(m < 1 for m in mults):
            raise ConfigError(f"key {key}: {list(mults)}; allowed: one or more integers >= 1")
    if config.dim % GROUPS:
        raise ConfigError(
            f"key dim: {config.dim}; allowed: multiples of {GROUPS} (every block's GroupNorm has "
            f"{GROUPS} groups)"
        )
    if config.ema_tracked:
        tracked = [(float(d), int(e)) for d, e in config.ema_tracked]
        bad = [list(t) for t in tracked if not (0 <= t[0] <= 1 and t[1] >= 1)]
        if bad or len(set(tracked)) != len(tracked):
            raise ConfigError(
                f"key ema_tracked: {short([list(t) for t in tracked])}; allowed: distinct "
                "[decay, every] pairs with 0 <= decay <= 1 and every >= 1"
            )
        if (float(config.ema_decay), int(config.ema_every)) not in tracked:
            raise ConfigError(
                f"keys ema_decay / ema_every: [{config.ema_decay}, {config.ema_every}] is not "
                f"among ema_tracked {short([list(t) for t in tracked])}; allowed: one of them"
            )
    if config.n_samples < 1:
        raise ConfigError(f"key n_samples: {config.n_samples}; allowed: integers >= 1")
    if config.low_sample_steps is not None and config.sample_steps is None:
        raise ConfigError(
            f"key low_sample_steps: {config.low_sample_steps} without sample_steps; allowed: "
            "set sample_steps too (DDIM for the high level), or leave low_sample_steps unset"
        )
    if config.sample_steps is not None and config.guide_scale:
        raise ConfigError(
            f"key sample_steps: {config.sample_steps} with guide_scale {config.guide_scale}; "
            "value guidance needs DDPM sampling here (leave sample_steps unset)"
        )
    if config.guide_scale and not config.value_train_steps:
        # (Guidance with goal_conditioned true is allowed: unusual, not contradictory.)
        raise ConfigError(
            f"keys guide_scale / value_train_steps: guide_scale {config.guide_scale} with "
            "value_train_steps 0; guidance needs a trained return model (set value_train_steps "
            "> 0, or guide_scale 0)"
        )
    if hierarchical and (config.horizon % config.K or config.horizon // config.K < 2):
        fits = [k for k in range(1, config.horizon // 2 + 1) if config.horizon % k == 0]
        raise ConfigError(
            f"K={config.K} does not fit horizon={config.horizon} (the horizon must be a multiple "
            f"of K with at least 2 jumps); K values that fit: {fits}, or override `horizon` (per "
            "env group, e.g. horizon: {umaze: ...})"
        )


@functools.cache
def _field_adapter(key: str) -> TypeAdapter:
    info = PlannerConfig.model_fields[key]
    return TypeAdapter(Annotated[info.annotation, info], config=ConfigDict(allow_inf_nan=False))


def field_problem(key: str, value: Any) -> str | None:
    """Why `value` cannot be the PlannerConfig field `key` (what is allowed), or None: checks a
    single override or tier value where it is written, before any config is resolved."""
    try:
        _field_adapter(key).validate_python(value)
    except ValidationError as err:
        e = err.errors()[0]
        msg = e["msg"].removeprefix("Value error, ")
        return f"{msg} (got {short(value)})"
    return None
