"""The base of every suite-file model: unknown keys refused, values frozen, numbers finite."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class Strict(BaseModel):
    # No inf or nan anywhere: a suite's numbers are budgets, thresholds and paper values.
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)
