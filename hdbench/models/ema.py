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
        shadow, live = self._tensors(model)
        if step < self.start_step:
            torch._foreach_copy_(shadow, live)
            return
        n = len(self._params)
        torch._foreach_lerp_(shadow[:n], live[:n], 1.0 - self.decay)
        if len(shadow) > n:  # buffers (the U-Net has none; a model with them copies them)
            torch._foreach_copy_(shadow[n:], live[n:])

    def _tensors(self, model: nn.Module) -> tuple[list[torch.Tensor], list[torch.Tensor]]:
        """The shadow's and `model`'s parameters then buffers, listed once per model: walking
        the modules and loading a state dict at every step cost small models (HD's levels) a
        fifth of each update (measured: 24 ms of ~95 with four averages kept)."""
        if getattr(self, "_model_id", None) != id(model):
            self._params = [p.detach() for p in model.parameters()]
            live = self._params + [b for b in model.buffers()]
            shadow = list(self.shadow.parameters()) + list(self.shadow.buffers())
            if len(shadow) != len(live) or any(
                a.shape != b.shape for a, b in zip(shadow, live, strict=True)
            ):
                raise ValueError("EMA: the model's parameters do not match the shadow's")
            self._lists = (shadow, live)
            self._model_id = id(model)
        return self._lists
