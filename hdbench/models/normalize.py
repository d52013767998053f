"""Per-dimension normalisers, fitted on data and saved with the model (plain tensors)."""

from __future__ import annotations

import numpy as np
import torch


class Normalizer:
    """Base: `normalize`/`unnormalize` work on numpy or torch arrays of shape (..., dim)."""

    kind = "base"

    def __init__(self, a: np.ndarray, b: np.ndarray):
        self.a = np.asarray(a, dtype=np.float32)
        self.b = np.asarray(b, dtype=np.float32)

    def _ab(self, x):
        if isinstance(x, torch.Tensor):
            return torch.as_tensor(self.a, device=x.device), torch.as_tensor(
                self.b, device=x.device
            )
        return self.a, self.b

    def state_dict(self) -> dict:
        return {"kind": self.kind, "a": torch.from_numpy(self.a), "b": torch.from_numpy(self.b)}

    @staticmethod
    def from_state_dict(state: dict) -> Normalizer:
        cls = {"limits": LimitsNormalizer, "gaussian": GaussianNormalizer}[state["kind"]]
        return cls(state["a"].numpy(), state["b"].numpy())


class LimitsNormalizer(Normalizer):
    """Maps each dimension's [min, max] over the data to [-1, 1]; a = min, b = max."""

    kind = "limits"

    @classmethod
    def fit(cls, data: np.ndarray) -> LimitsNormalizer:
        """data: (n, dim)."""
        lo, hi = data.min(axis=0), data.max(axis=0)
        # A constant dimension would divide by zero; widen it to unit range.
        hi = np.where(hi - lo < 1e-6, lo + 1.0, hi)
        return cls(lo, hi)

    def normalize(self, x):
        lo, hi = self._ab(x)
        return 2 * (x - lo) / (hi - lo) - 1

    def unnormalize(self, x):
        lo, hi = self._ab(x)
        return (x + 1) / 2 * (hi - lo) + lo


class GaussianNormalizer(Normalizer):
    """Zero mean, unit variance per dimension; a = mean, b = std."""

    kind = "gaussian"

    @classmethod
    def fit(cls, data: np.ndarray) -> GaussianNormalizer:
        return cls(data.mean(axis=0), np.maximum(data.std(axis=0), 1e-6))

    def normalize(self, x):
        mean, std = self._ab(x)
        return (x - mean) / std

    def unnormalize(self, x):
        mean, std = self._ab(x)
        return x * std + mean


def fit_normalizer(kind: str, data: np.ndarray) -> Normalizer:
    """kind: 'limits' | 'gaussian'; data: (n, dim)."""
    classes = {"limits": LimitsNormalizer, "gaussian": GaussianNormalizer}
    if kind not in classes:
        raise ValueError(f"unknown normalizer {kind!r}; allowed: {sorted(classes)}")
    return classes[kind].fit(data)
