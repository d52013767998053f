"""Return model training: J(x_t, t) regresses the (normalised) return of the clean trajectory."""

from __future__ import annotations

import torch
from torch import nn

from hdbench.models.conditioning import Conditioning
from hdbench.models.diffusion import GaussianDiffusion


def value_loss(
    value_net: nn.Module,
    diffusion: GaussianDiffusion,
    x0: torch.Tensor,
    target: torch.Tensor,
    cond: Conditioning | None = None,
) -> torch.Tensor:
    """MSE of J on noisy inputs: x0: (batch, horizon, dim), target: (batch,) returns.

    The noise comes from the planner's own schedule, so J is accurate on the x_t it will be
    asked to score during guided sampling.
    """
    t = torch.randint(0, diffusion.n_timesteps, (x0.shape[0],), device=x0.device)
    x_noisy = diffusion.q_sample(x0, t, torch.randn_like(x0))
    if cond is not None:
        x_noisy = cond.apply(x_noisy)
    return ((value_net(x_noisy, t).float() - target) ** 2).mean()
