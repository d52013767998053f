"""The resolved configuration of one planner: every number that determines its weights or plans.

A suite file's tier defaults plus a baseline's overrides resolve into one `PlannerConfig`.
`train_key()` hashes only the fields that determine the trained weights, so evaluations that differ
(Maze2D vs Multi2D goals, SD alone vs HD's high level, episode counts) share one trained model.
"""

from __future__ import annotations

import hashlib
import json

from pydantic import BaseModel, ConfigDict, Field

# Fields that change how a trained model is used, not what it learns.
_PLAN_ONLY_FIELDS = frozenset(
    {
        "guide_scale",
        "n_guide_steps",
        "t_stopgrad",
        "scale_grad_by_std",
        "replan_every",
        "sd_waypoint_mode",
    }
)


class PlannerConfig(BaseModel):
    """One planner's hyperparameters. Horizons count environment steps.

    For Diffuser `horizon` is the dense window length H. For SD / SD-DA / HD / HD-DA `horizon` is
    the span of the training window in dense steps (the official code's convention: 120 / 255 / 390
    for the mazes) and the high level sees `horizon // K` points s_0, s_K, ...; the low level of HD
    sees K + 1 dense steps.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    planner: str = "diffuser"
    horizon: int = Field(128, ge=2)
    K: int = Field(15, ge=1)
    kernel_size: int = Field(5, ge=3)
    dim: int = Field(32, ge=8)
    dim_mults: tuple[int, ...] = (1, 4, 8)
    n_diffusion_steps: int = Field(64, ge=1)
    # HD's low level has its own T (official code: 128; here 32 cost nothing from 4k updates).
    low_n_diffusion_steps: int = Field(32, ge=1)
    low_dim_mults: tuple[int, ...] = (1, 2, 4)
    predict_epsilon: bool = False
    clip_denoised: bool = True
    action_weight: float = 1.0
    loss_discount: float = 1.0
    normalizer: str = "limits"
    train_steps: int = Field(2000, ge=1)
    batch_size: int = Field(32, ge=1)
    lr: float = Field(2e-4, gt=0)
    grad_accumulate: int = Field(1, ge=1)
    ema_decay: float = Field(0.995, ge=0, le=1)
    ema_start: int = Field(2000, ge=0)
    ema_every: int = Field(10, ge=1)
    checkpoint_every: int = Field(1000, ge=1)
    bf16: bool = False
    seed: int = 0
    # Value guidance (locomotion and kitchen); 0 disables it.
    guide_scale: float = 0.0
    n_guide_steps: int = Field(2, ge=1)
    t_stopgrad: int = Field(2, ge=0)
    scale_grad_by_std: bool = True
    value_train_steps: int = Field(0, ge=0)
    discount: float = Field(0.99, gt=0, le=1)
    # Closed loop: re-plan every n environment steps.
    replan_every: int = Field(1, ge=1)
    # Mazes pin the plan's last state to the goal; reward tasks pin only the start and guide.
    goal_conditioned: bool = True
    # SD / the high level also diffuses the action at each jump (needed for SD's closed loop).
    sparse_actions: bool = False
    # Standalone SD in a maze: how the controller advances along subgoals.
    sd_waypoint_mode: str = "every_k"

    def train_key(self, data_key: str) -> str:
        """Hash of what determines the trained weights: data, model, budget, seed."""
        fields = {k: v for k, v in self.model_dump().items() if k not in _PLAN_ONLY_FIELDS}
        blob = json.dumps({"data": data_key, **fields}, sort_keys=True, default=list)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]
