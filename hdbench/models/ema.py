"""Exponential moving average of weights, with Diffuser's start step and update period."""

from __future__ import annotations

import copy

import torch
from torch import nn


class EMA:
    """Keeps `shadow`, a copy of `model` whose weights trail it.

    Before `start_step` the shadow is a plain copy; afterwards, every `every` steps,
    shadow = decay * shadow + (1 - decay) * model.
    """

    def __init__(
        self, model: nn.Module, decay: float = 0.995, start_step: int = 2000, every: int = 10
    ):
        self.decay = decay
        self.start_step = start_step
        self.every = every
        self.shadow = copy.deepcopy(model).eval()
        for p in self.shadow.parameters():
            p.requires_grad_(False)

    @torch.no_grad()
    def step(self, model: nn.Module, step: int) -> None:
        """Call after optimizer step number `step` (counting from 0)."""
        if step % self.every:
            return
        if step < self.start_step:
            self.shadow.load_state_dict(model.state_dict())
            return
        for s, p in zip(self.shadow.parameters(), model.parameters(), strict=True):
            s.lerp_(p.detach(), 1.0 - self.decay)
        for s, b in zip(self.shadow.buffers(), model.buffers(), strict=True):
            s.copy_(b)
