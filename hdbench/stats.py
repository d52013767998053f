"""The one mean / standard-error helper, for tables, plots, metrics and logs."""

from __future__ import annotations

import math

import numpy as np
from scipy import stats


def mean_se(values) -> tuple[float, float]:
    """values: (n,) -> (mean, standard error of the mean); NaN where undefined (n = 0, or the
    s.e. for n = 1)."""
    x = np.asarray(values, dtype=float).ravel()
    if len(x) == 0:
        return math.nan, math.nan
    se = float(stats.sem(x)) if len(x) > 1 else math.nan
    return float(x.mean()), se
