"""Value guidance, in one place: the return model J, its loss, and the guided reverse step.

Guidance touches three layers (a network, its training objective, a change to the sampler's
posterior mean) and one convention that links them: J regresses z-scored returns, so the
gradient must be rescaled by the return std for `guide_scale` to mean what it means in Diffuser,
whose J predicts raw returns. Keeping all of it here keeps that convention in a single module,
and keeps the U-Net (`unet`) and the sampler (`diffusion`) free of it.

Shapes: trajectories x: (batch, horizon, transition_dim), normalised; diffusion steps t: (batch,).
Import order: `diffusion` imports this module; J's loss needs only the forward-noising half of
a sampler (`NoiseSchedule`), declared here, so this module never imports `diffusion`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import torch
from torch import nn

from hdbench.models.conditioning import Conditioning
from hdbench.models.unet import ResidualTemporalBlock, _Encoder


class NoiseSchedule(Protocol):
    """What J's loss reads of a sampler (`GaussianDiffusion` is one): its number of diffusion
    steps and its forward noising x0 -> x_t (all (batch, horizon, dim); t: (batch,))."""

    n_timesteps: int

    def q_sample(self, x0: torch.Tensor, t: torch.Tensor, noise: torch.Tensor) -> torch.Tensor: ...


class ValueNet(_Encoder):
    """Return model J(x_t, t): the U-Net's down path, pooled, to one scalar per trajectory.

    x: (batch, horizon, transition_dim), t: (batch,) -> (batch,).
    """

    def __init__(
        self,
        transition_dim: int,
        dim: int = 32,
        dim_mults: tuple[int, ...] = (1, 2, 4, 8),
        kernel_size: int = 5,
    ):
        super().__init__(transition_dim, dim, dim_mults, kernel_size)
        mid = self.mid_dim
        self.mid = ResidualTemporalBlock(mid, mid, dim, kernel_size)
        self.head = nn.Sequential(nn.Linear(mid + dim, mid // 2), nn.Mish(), nn.Linear(mid // 2, 1))

    def forward(self, x: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        h, t_emb, _ = self.encode(x, t)
        h = self.mid(h, t_emb).mean(dim=-1)
        return self.head(torch.cat((h, t_emb), dim=-1)).squeeze(-1)


def value_loss(
    value_net: Callable[[torch.Tensor, torch.Tensor], torch.Tensor],
    diffusion: NoiseSchedule,
    x0: torch.Tensor,
    target: torch.Tensor,
    cond: Conditioning | None = None,
    generator: torch.Generator | None = None,
    reduce: bool = True,
) -> torch.Tensor:
    """MSE of J on noisy inputs: x0: (batch, horizon, dim), target: (batch,) returns -> scalar
    (with `reduce` false: (batch,), each window's squared error).

    The noise comes from the planner's own schedule (`diffusion.q_sample`), so J is accurate on
    the x_t it will be asked to score during guided sampling. `generator` draws t and the noise
    (validation, reproducibly); None draws them from torch's global generator (training).
    """
    if generator is None:
        t = torch.randint(0, diffusion.n_timesteps, (x0.shape[0],), device=x0.device)
        noise = torch.randn_like(x0)
    else:
        shape = (x0.shape[0],)
        t = torch.randint(0, diffusion.n_timesteps, shape, device=x0.device, generator=generator)
        noise = torch.randn(x0.shape, device=x0.device, dtype=x0.dtype, generator=generator)
    x_noisy = diffusion.q_sample(x0, t, noise)
    if cond is not None:
        x_noisy = cond.apply(x_noisy)
    errors = (value_net(x_noisy, t).float() - target) ** 2
    return errors.mean() if reduce else errors


@dataclass(frozen=True)
class Guidance:
    """Value guidance: y~ = y + scale * sigma_t^2 * grad J(y, t), `n_steps` times, where y is
    the posterior mean mu (`target` "mean") or the noisy sample x_t (`target` "x_t").

    `value_fn(x, t) -> (batch,)` is a return model; gradients are zeroed for t < t_stopgrad.
    Without `scale_grad_by_std` the raw gradient is used (no sigma_t^2 factor).
    """

    value_fn: Callable[[torch.Tensor, torch.Tensor], torch.Tensor]
    scale: float = 0.1
    n_steps: int = 2
    t_stopgrad: int = 2
    scale_grad_by_std: bool = True
    # `mean`: the sampler moves each step's posterior mean; `x_t`: it moves x_t before denoising
    # (the same update, `apply`, on the other tensor; see PlannerConfig.guide_target).
    target: str = "mean"

    def apply(
        self, mean: torch.Tensor, t: torch.Tensor, variance: torch.Tensor, cond: Conditioning
    ) -> torch.Tensor:
        """Guide `mean` (a posterior mean or x_t): (batch, horizon, dim), t: (batch,), variance:
        sigma_t^2 as (batch, 1, 1) -> the guided tensor, same shape, with `cond` re-applied
        after each step."""
        active = (t >= self.t_stopgrad).float().reshape(-1, 1, 1)
        for _ in range(self.n_steps):
            with torch.enable_grad():
                probe = mean.detach().requires_grad_(True)
                grad = torch.autograd.grad(self.value_fn(probe, t).sum(), probe)[0]
            if self.scale_grad_by_std:
                grad = variance * grad
            mean = cond.apply(mean + self.scale * active * grad)
        return mean


def return_guidance(
    value_net: nn.Module | None,
    return_std: float,
    *,
    guide_scale: float,
    n_guide_steps: int,
    t_stopgrad: int,
    scale_grad_by_std: bool,
    target: str = "mean",
) -> Guidance | None:
    """The Guidance of a planner config's fields with a trained return model, or None.

    None when `guide_scale` is 0 or there is no return model. J regresses z-scored returns
    ((return - mean) / `return_std`); its output is multiplied back by `return_std` so the
    gradient is in return units and `guide_scale` means what it means in Diffuser (whose J
    predicts raw returns).
    """
    if not guide_scale or value_net is None:
        return None

    def value_fn(x: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        return value_net(x, t) * return_std

    return Guidance(
        value_fn,
        scale=guide_scale,
        n_steps=n_guide_steps,
        t_stopgrad=t_stopgrad,
        scale_grad_by_std=scale_grad_by_std,
        target=target,
    )
