"""Precision as a policy: which of fp32 and bf16 a planner cell trains at, and why.

`--precision auto` (the default) trains a bf16 recipe at bf16 where the device computes it
natively (a CUDA GPU that supports it, a CPU with AVX512-BF16 / AMX) and at fp32 elsewhere, where
torch would emulate bf16 at ~10x fp32's cost (hdbench.models.precision); `--slow-bf16` keeps the
recipe's bf16 anyway, as before the policy. `fp32` / `bf16` force one. A cell computed at a
precision other than its recipe's is a cell of its own (hdbench.suites.precision.with_bf16), so
two precisions of one recipe never overwrite each other; a recipe whose own key already has a
finished record stays finished wherever it is read (the runner checks that before asking here).
"""

from __future__ import annotations

from dataclasses import dataclass

from hdbench.models.precision import native_bf16

RECIPE = "recipe"
FORCED = "forced"


@dataclass(frozen=True)
class Precision:
    """What a cell trains at (`bf16`) and why (`reason`: "recipe", "forced" or
    "policy: no native bf16 on <device>")."""

    bf16: bool
    reason: str = RECIPE

    @property
    def name(self) -> str:
        return "bf16" if self.bf16 else "fp32"


def effective_precision(
    recipe_bf16: bool, choice: str, device: str, *, slow_bf16: bool = False
) -> Precision:
    """The precision a recipe asking `recipe_bf16` trains at under `--precision choice` on
    `device` (see the module docstring)."""
    if choice in ("fp32", "bf16"):
        forced = choice == "bf16"
        return Precision(forced, RECIPE if forced == recipe_bf16 else FORCED)
    # Unknown (None: flags unreadable) keeps the recipe, as the runner always has.
    if recipe_bf16 and not slow_bf16 and native_bf16(device) is False:
        return Precision(False, f"policy: no native bf16 on {device}")
    return Precision(recipe_bf16)
