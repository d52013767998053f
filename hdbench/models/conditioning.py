"""Inpainting conditions: which entries of a trajectory are pinned, and to what.

One type serves Diffuser's start/goal, SD's start/goal and HD's pinned segment endpoints. It is
applied by the diffusion model in training, after every reverse step and after every guide step.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class Conditioning:
    """mask: (batch or 1, horizon, transition_dim) bool; values: broadcastable to the same shape."""

    mask: torch.Tensor
    values: torch.Tensor

    def apply(self, x: torch.Tensor) -> torch.Tensor:
        """x: (batch, horizon, transition_dim) -> x with the pinned entries overwritten."""
        return torch.where(self.mask, self.values.to(x.dtype), x)

    @staticmethod
    def at_steps(
        batch: int,
        horizon: int,
        transition_dim: int,
        steps: Sequence[int],
        values: Sequence[torch.Tensor],
        dims: slice,
    ) -> Conditioning:
        """Pin `x[:, step, dims] = value` for each (step, value); value: (batch, dims width).

        Negative steps count from the end (-1 is the last point of the horizon).
        """
        device = values[0].device if values else None
        mask = torch.zeros(1, horizon, transition_dim, dtype=torch.bool, device=device)
        full = torch.zeros(batch, horizon, transition_dim, device=device)
        for step, value in zip(steps, values, strict=True):
            mask[:, step, dims] = True
            full[:, step, dims] = value
        return Conditioning(mask=mask, values=full)
