"""Claims: for each table row and each claim `better > worse`, the difference of mean scores, its
bootstrap 95% interval (scipy), and a verdict.

Verdicts: `reproduced` when the interval lies above 0 (ours agrees with the paper's direction),
`not reproduced` when it lies below 0 (the opposite ordering), `inconclusive` when it contains 0,
`missing` when a side has no finished results. Episodes are resampled independently within each
(column, env) sample (pooled over training seeds), so a multi-env row's statistic is the
difference of the means of per-env means, exactly as in the table.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pandas as pd
from scipy import stats

from hdbench.suites import LoadedSuite

CONFIDENCE = 0.95
N_RESAMPLES = 9999
VERDICTS = ["reproduced", "not reproduced", "inconclusive", "missing"]


def samples(final: pd.DataFrame, label: str, envs: list[str]) -> list[np.ndarray] | None:
    """Per-env arrays of `label`'s final scores, or None when an env has none."""
    out = []
    for env in envs:
        x = final.loc[(final["label"] == label) & (final["env"] == env), "score"]
        if x.empty:
            return None
        out.append(x.to_numpy(dtype=float))
    return out


def bootstrap_ci(
    samples: list[np.ndarray], statistic: Callable[..., np.ndarray], seed: int = 0
) -> tuple[float, float, float]:
    """(statistic, CI low, CI high) over independent episode samples; `statistic(*samples,
    axis=-1)` must be vectorised. NaN bounds when a sample has one episode, a zero-width interval
    when no sample has any spread (the bootstrap is degenerate there)."""
    value = float(statistic(*samples))
    if any(len(s) < 2 for s in samples):
        return value, math.nan, math.nan
    if all(np.all(s == s[0]) for s in samples):
        return value, value, value
    res = stats.bootstrap(
        tuple(samples),
        statistic,
        vectorized=True,
        paired=False,
        confidence_level=CONFIDENCE,
        n_resamples=N_RESAMPLES,
        method="percentile",
        random_state=np.random.default_rng(seed),
    )
    return value, float(res.confidence_interval.low), float(res.confidence_interval.high)


def difference_ci(
    better: list[np.ndarray], worse: list[np.ndarray], seed: int = 0
) -> tuple[float, float, float]:
    """better, worse: per-env score arrays -> (difference, CI low, CI high) of
    mean_env(mean(better_env)) - mean_env(mean(worse_env))."""
    k = len(better)

    def statistic(*samples: np.ndarray, axis: int = -1) -> np.ndarray:
        b = np.mean([np.mean(s, axis=axis) for s in samples[:k]], axis=0)
        w = np.mean([np.mean(s, axis=axis) for s in samples[k:]], axis=0)
        return b - w

    return bootstrap_ci([*better, *worse], statistic, seed)


def verdict(low: float, high: float) -> str:
    if math.isnan(low) or math.isnan(high):
        return "inconclusive"
    if low > 0:
        return "reproduced"
    if high < 0:
        return "not reproduced"
    return "inconclusive"


def claims_table(loaded: LoadedSuite, final: pd.DataFrame) -> pd.DataFrame:
    """One row per (table row, claim): ours and the paper's difference, CI, verdict."""
    suite = loaded.suite
    out = []
    for row in suite.table_rows():
        for claim in suite.claims:
            b = samples(final, claim.better, row.envs)
            w = samples(final, claim.worse, row.envs)
            paper = suite.paper.get(row.id, {})
            pb, pw = paper.get(claim.better), paper.get(claim.worse)
            paper_diff = pb.mean - pw.mean if pb and pw else math.nan
            if b is None or w is None:
                diff = low = high = math.nan
                v = "missing"
            else:
                diff, low, high = difference_ci(b, w)
                v = verdict(low, high)
            out.append(
                {
                    "row": row.id,
                    "row_label": row.label or row.id,
                    "claim": f"{claim.better} > {claim.worse}",
                    "better": claim.better,
                    "worse": claim.worse,
                    "difference": diff,
                    "ci_low": low,
                    "ci_high": high,
                    "paper_difference": paper_diff,
                    "verdict": v,
                }
            )
    return pd.DataFrame(out)


def to_markdown(claims: pd.DataFrame) -> str:
    """The claims as a Markdown table."""
    if claims.empty:
        return "_No claims declared in the suite._"
    lines = [
        "| Row | Claim | Ours: difference [95% CI] | Paper: difference | Verdict |",
        "|---|---|---|---|---|",
    ]
    for _, r in claims.iterrows():
        if r["verdict"] == "missing":
            ours = "–"
        elif math.isnan(r["ci_low"]):
            ours = f"{r['difference']:+.1f} [n/a]"
        else:
            ours = f"{r['difference']:+.1f} [{r['ci_low']:+.1f}, {r['ci_high']:+.1f}]"
        paper = "–" if math.isnan(r["paper_difference"]) else f"{r['paper_difference']:+.1f}"
        lines.append(f"| {r['row_label']} | {r['claim']} | {ours} | {paper} | {r['verdict']} |")
    return "\n".join(lines)


def verdict_counts(table: pd.DataFrame, order: list[str]) -> dict[str, int]:
    """How many rows of a claims or floors table carry each verdict in `order`, zeros kept."""
    counts = table["verdict"].value_counts() if not table.empty else {}
    return {v: int(counts[v]) if v in counts else 0 for v in order}


def summary(claims: pd.DataFrame) -> str:
    """`3 reproduced, 1 inconclusive, ...` over all claims (verdicts that occur)."""
    counts = verdict_counts(claims, VERDICTS)
    return ", ".join(f"{n} {v}" for v, n in counts.items() if n) or "no claims"
