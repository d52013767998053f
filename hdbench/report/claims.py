"""Claims: for each table row and each claim `better > worse`, the difference of mean scores, its
bootstrap 95% interval (scipy), and a verdict.

Verdicts: `reproduced` when the interval lies above 0 (ours agrees with the paper's direction),
`not reproduced` when it lies below 0 (the opposite ordering), `inconclusive` when it contains 0,
`missing` when a side has no finished results. A claim whose interval rests on fewer than the
suite's `min_episodes` episodes per env on a side (`MIN_EPISODES`, 20, by default) is
`inconclusive` whatever its interval, with the reason beside it (`episodes_rule`). A verdict
is about the ordering only: the Markdown says `ordering reproduced`, shows the paper's
difference beside ours, and flags a claim whose side scores far below the paper's own value
(`FAR_BELOW`, `level_flag`), since an ordering seen at a small fraction of the paper's level
says little about the paper's.

Paired by episode. Every column of a row is evaluated on the same episodes (the same env seeds,
so the same starts and goals), so the interval comes from the per-episode differences
better - worse, resampled within each env: what the two columns share (a hard start, a far goal;
for SD and HD also the high level's samples) cancels instead of widening the interval. Episodes
pair on (training seed, env seed) when both columns have the same training seeds, and on the env
seed alone when one column has a single one (a reference policy, or a partial run). Where the
episodes do not pair, episodes are resampled independently within each (column, env) sample.
Either way a multi-env row's statistic is the difference of the means of per-env means, exactly
as in the table; the unpaired interval is kept beside the paired one for comparison.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

from hdbench.report.tables import score_table
from hdbench.suites import LoadedSuite, Suite

CONFIDENCE = 0.95
N_RESAMPLES = 9999
VERDICTS = ["reproduced", "not reproduced", "inconclusive", "missing"]
# A side whose mean score is under this fraction of the paper's value for that column on that
# row is flagged beside the verdict: an ordering seen where a planner sits far below the paper's
# level says little about the paper's ordering. The one definition (hdbench.demo uses it too).
FAR_BELOW = 0.5
LEVEL_RULE = (
    f"a side whose mean score is under {FAR_BELOW:.0%} of the paper's value for that column on "
    "that row (where the paper has one) is flagged `far below the paper's level`"
)


def episodes_rule(minimum: int) -> str:
    """The minimum-episodes rule as a report states it."""
    return (
        f"a verdict needs at least {minimum} episodes per env on each side (the paired "
        "differences the interval resamples, pooled over training seeds; where the episodes do "
        "not pair, each side's own): a percentile bootstrap over fewer undercovers, so a claim "
        f"on fewer reads `inconclusive: too few episodes (n < {minimum})` whatever its interval "
        "(the suite's `min_episodes`)"
    )


def samples(
    final: pd.DataFrame, label: str, envs: list[str], value: str = "score"
) -> list[np.ndarray] | None:
    """Per-env arrays of `label`'s final `value` (an episode column), or None when an env has
    none (or no row has the column)."""
    if value not in final.columns:
        return None
    out = []
    for env in envs:
        x = final.loc[(final["label"] == label) & (final["env"] == env), value].dropna()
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


PAIR_ON = ("seed", "eval_episode_seed")


def _pair_env(b: pd.DataFrame, w: pd.DataFrame, value: str = "score") -> np.ndarray | None:
    """Per-episode differences b - w of one env's final `value`, or None if they do not
    pair."""
    # Rates (`reached`) are booleans: differences need numbers.
    b = b[b[value].notna()].astype({value: float})
    w = w[w[value].notna()].astype({value: float})
    if set(b["seed"]) == set(w["seed"]):
        keys = list(PAIR_ON)
    elif b["seed"].nunique() == 1 or w["seed"].nunique() == 1:
        keys = ["eval_episode_seed"]
    else:
        return None
    # Every episode of both sides must find its partner (or the mean would change), and at
    # most one side may repeat a key (a single-seed side is matched to each of the other's).
    if set(b[keys].itertuples(index=False)) != set(w[keys].itertuples(index=False)):
        return None
    if b.duplicated(keys).any() and w.duplicated(keys).any():
        return None
    merged = b[keys + [value]].merge(w[keys + [value]], on=keys, suffixes=("_b", "_w"))
    return (merged[f"{value}_b"] - merged[f"{value}_w"]).to_numpy(dtype=float)


def paired_differences(
    final: pd.DataFrame, better: str, worse: str, envs: list[str], value: str = "score"
) -> list[np.ndarray] | None:
    """Per env, the per-episode differences better - worse of `value` (see the module
    docstring), or None when a side has no results or the episodes do not pair."""
    if "eval_episode_seed" not in final.columns or value not in final.columns:
        return None
    out = []
    for env in envs:
        at = final["env"] == env
        b = final[at & (final["label"] == better)]
        w = final[at & (final["label"] == worse)]
        if b.empty or w.empty:
            return None
        d = _pair_env(b, w, value)
        if d is None or len(d) == 0:
            return None
        out.append(d)
    return out


def mean_of_means_ci(per_env: list[np.ndarray], seed: int = 0) -> tuple[float, float, float]:
    """per_env: arrays -> (mean of per-env means, CI low, CI high), each env resampled alone."""

    def statistic(*xs: np.ndarray, axis: int = -1) -> np.ndarray:
        return np.mean([np.mean(x, axis=axis) for x in xs], axis=0)

    return bootstrap_ci(per_env, statistic, seed)


def compare(
    final: pd.DataFrame,
    better: str,
    worse: str,
    envs: list[str],
    seed: int = 0,
    value: str = "score",
    lower_is_better: bool = False,
) -> dict[str, float | bool]:
    """better - worse of `value` on a row's envs (worse - better with `lower_is_better`, so a
    positive difference always favours `better`): `difference`, `ci_low`, `ci_high` (paired
    where the episodes pair, `paired` says), and the unpaired interval `unpaired_low`,
    `unpaired_high`. NaN throughout when a side has no results."""
    if lower_is_better:
        better, worse = worse, better
    b, w = samples(final, better, envs, value), samples(final, worse, envs, value)
    out: dict[str, float | bool] = dict.fromkeys(
        ("difference", "ci_low", "ci_high", "unpaired_low", "unpaired_high"), math.nan
    )
    out["paired"] = False
    out["episodes"] = 0
    if b is None or w is None:
        return out
    diff, low, high = difference_ci(b, w, seed)
    out.update(difference=diff, ci_low=low, ci_high=high, unpaired_low=low, unpaired_high=high)
    # The fewest episodes one env's resampling draws from: the smaller side's where the
    # episodes do not pair, the paired differences' where they do.
    out["episodes"] = min(min(len(x), len(y)) for x, y in zip(b, w, strict=True))
    pairs = paired_differences(final, better, worse, envs, value)
    if pairs is not None:
        _, plow, phigh = mean_of_means_ci(pairs, seed)
        out.update(ci_low=plow, ci_high=phigh, paired=True, episodes=min(len(d) for d in pairs))
    return out


def verdict(low: float, high: float) -> str:
    if math.isnan(low) or math.isnan(high):
        return "inconclusive"
    if low > 0:
        return "reproduced"
    if high < 0:
        return "not reproduced"
    return "inconclusive"


def far_below(ours: float, paper: float) -> bool:
    """Whether a mean score sits under `FAR_BELOW` of the paper's (False where either is
    missing, or the paper's is not positive: a fraction of it would mean nothing)."""
    if math.isnan(ours) or math.isnan(paper) or paper <= 0:
        return False
    return ours < FAR_BELOW * paper


def level_flag(scores: pd.DataFrame, row: str, labels: Iterable[str]) -> str:
    """`far below the paper's level (HD 9.5 vs the paper's 99.3; ...)` for the `labels` whose mean
    score on `row` is far below the paper's (`far_below`), '' where none is. `scores`: a score
    table (`tables.score_table`, or a report's table.csv): row, column, mean, paper_mean."""
    low = []
    for label in labels:
        hit = scores[(scores["row"] == row) & (scores["column"] == label)]
        if hit.empty:
            continue
        ours, paper = float(hit.iloc[0]["mean"]), float(hit.iloc[0]["paper_mean"])
        if far_below(ours, paper):
            low.append(f"{label} {ours:.1f} vs the paper's {paper:.1f}")
    return f"far below the paper's level ({'; '.join(low)})" if low else ""


def verdict_text(verdict: str, reason: Any = "") -> str:
    """The Markdown's words for a verdict: the interval speaks of the ordering, not its size;
    `reason` (a claims table's `verdict_reason`: NaN or '' where none) says why an interval did
    not decide it."""
    if verdict in ("reproduced", "not reproduced"):
        return f"ordering {verdict}"
    return f"{verdict}: {reason}" if isinstance(reason, str) and reason else verdict


def too_few(episodes: int, minimum: int) -> str:
    """The verdict's reason when a claim rests on fewer than `minimum` episodes, else ''."""
    return f"too few episodes (n = {episodes} < {minimum})" if episodes < minimum else ""


def covers(suite: Suite, labels: Iterable[str], envs: Iterable[str]) -> bool:
    """Whether every baseline of `labels` is run on every env of `envs`: a baseline whose `envs:`
    leaves one out never has a cell there, so a claim on that row is not waiting for results,
    it does not exist (labels that are no baseline, e.g. references, count as covering)."""
    limits = {b.label: b.envs for b in suite.baselines}
    return all(limits.get(label) is None or set(envs) <= set(limits[label]) for label in labels)


def claims_table(loaded: LoadedSuite, final: pd.DataFrame) -> pd.DataFrame:
    """One row per (table row, claim): ours and the paper's difference, CI, verdict, and
    `level` (`level_flag` of its two sides; '' where neither is far below the paper)."""
    suite = loaded.suite
    scores = score_table(loaded, final) if "score" in final.columns else pd.DataFrame()
    out = []
    for row in suite.table_rows():
        for claim in suite.claims:
            if claim.rows is not None and row.id not in claim.rows:
                continue
            if not covers(suite, (claim.better, claim.worse), row.envs):
                continue
            c = compare(
                final,
                claim.better,
                claim.worse,
                row.envs,
                value=claim.metric,
                lower_is_better=claim.lower_is_better,
            )
            paper_row = claim.paper_row or row.id
            pb = suite.paper_value(paper_row, claim.better)
            pw = suite.paper_value(paper_row, claim.worse)
            sign = -1.0 if claim.lower_is_better else 1.0
            paper_diff = sign * (pb.mean - pw.mean) if pb and pw else math.nan
            missing = math.isnan(float(c["difference"]))
            reason = "" if missing else too_few(int(c["episodes"]), suite.min_episodes)
            decided = verdict(c["ci_low"], c["ci_high"]) if not reason else "inconclusive"
            out.append(
                {
                    "row": row.id,
                    "row_label": row.label or row.id,
                    "claim": claim_text(claim),
                    "better": claim.better,
                    "worse": claim.worse,
                    "difference": c["difference"],
                    "ci_low": c["ci_low"],
                    "ci_high": c["ci_high"],
                    "paired": c["paired"],
                    "unpaired_ci_low": c["unpaired_low"],
                    "unpaired_ci_high": c["unpaired_high"],
                    "paper_difference": paper_diff,
                    "verdict": "missing" if missing else decided,
                    "level": level_flag(scores, row.id, (claim.better, claim.worse))
                    if not scores.empty
                    else "",
                    "metric": claim.metric,
                    "episodes": int(c["episodes"]),
                    "verdict_reason": reason,
                }
            )
    table = pd.DataFrame(out)
    # Suites whose claims all compare scores keep the columns they always had, and so do those
    # whose every claim has its episodes (the reports of before the rule, re-rendered the same).
    if not table.empty and (table["metric"] == "score").all():
        table = table.drop(columns="metric")
    if not table.empty and not (table["verdict_reason"] != "").any():
        table = table.drop(columns=["episodes", "verdict_reason"])
    return table


def too_few_count(table: pd.DataFrame) -> int:
    """How many claims of a claims table the minimum-episodes rule made inconclusive."""
    if table.empty or "verdict_reason" not in table.columns:
        return 0
    return int(table["verdict_reason"].map(lambda r: isinstance(r, str) and r != "").sum())


def claims_along_budget(loaded: LoadedSuite, episodes: pd.DataFrame) -> pd.DataFrame:
    """`claims_table` at every evaluation checkpoint (an `updates` column), from the episodes of
    all checkpoints: a claim appears at each checkpoint where both its sides were evaluated on
    all of the row's envs (no `missing` rows)."""
    if episodes.empty:
        return pd.DataFrame()
    out = []
    for step in sorted(int(u) for u in episodes["updates"].unique()):
        table = claims_table(loaded, episodes[episodes["updates"] == step])
        if table.empty:
            continue
        table = table[table["verdict"] != "missing"]
        out.append(table.assign(updates=step))
    return pd.concat(out, ignore_index=True) if out else pd.DataFrame()


def budget_markdown(along: pd.DataFrame) -> str:
    """One line per (row, claim), one `difference [95% CI] verdict` column per checkpoint."""
    steps = sorted(along["updates"].unique())
    head = "| Row | Claim | " + " | ".join(f"{s:,}" for s in steps) + " |"
    lines = [head, "|---|---|" + "---|" * len(steps)]
    for (_, label, claim), group in along.groupby(["row", "row_label", "claim"], sort=False):
        by_step = {int(r["updates"]): r for _, r in group.iterrows()}
        cells = []
        for step in steps:
            r = by_step.get(int(step))
            if r is None:
                cells.append("–")
                continue
            num = _num(r["difference"], r.get("metric"))
            if math.isnan(r["ci_low"]):
                cells.append(f"{num} [n/a]")
                continue
            low, high = _num(r["ci_low"], r.get("metric")), _num(r["ci_high"], r.get("metric"))
            words = verdict_text(r["verdict"], r.get("verdict_reason"))
            cells.append(f"{num} [{low}, {high}] {words}")
        lines.append(f"| {label} | {claim} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def claim_text(claim: Any) -> str:
    """`HD > Diffuser` for a score claim; other metrics name themselves, e.g. `HD > Diffuser
    (plan_mse, lower is better)`."""
    text = f"{claim.better} > {claim.worse}"
    if claim.metric == "score" and not claim.lower_is_better:
        return text
    return text + f" ({claim.metric}{', lower is better' if claim.lower_is_better else ''})"


def _num(value: float, metric: Any) -> str:
    # Scores read to one decimal, as ever; other metrics need three below 100 (rates, cosines)
    # and one above (summed squared deviations).
    if metric in ("score", None) or metric != metric or abs(value) >= 100:
        return f"{value:+.1f}"
    return f"{value:+.3f}"


def to_markdown(claims: pd.DataFrame) -> str:
    """The claims as a Markdown table: our difference beside the paper's, the verdict on the
    ordering, the level flag, then how the interval was formed."""
    if claims.empty:
        return "_No claims declared in the suite._"
    lines = [
        "| Row | Claim | Ours: difference [95% CI] | Paper: difference | Verdict | Level "
        "| Paired | Unpaired CI (for comparison) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for _, r in claims.iterrows():
        unpaired = "–"
        metric = r.get("metric")

        def num(x: float, metric: Any = metric) -> str:
            return _num(x, metric)

        if r["verdict"] == "missing":
            ours = "–"
        elif math.isnan(r["ci_low"]):
            ours = f"{num(r['difference'])} [n/a]"
        else:
            ours = f"{num(r['difference'])} [{num(r['ci_low'])}, {num(r['ci_high'])}]"
            if not math.isnan(r["unpaired_ci_low"]):
                unpaired = f"[{num(r['unpaired_ci_low'])}, {num(r['unpaired_ci_high'])}]"
        paired = "–" if r["verdict"] == "missing" else ("yes" if r["paired"] else "no")
        paper = "–" if math.isnan(r["paper_difference"]) else num(r["paper_difference"])
        # A table read back from claims.csv has NaN where the flag was ''.
        level = r.get("level")
        level = level if isinstance(level, str) else ""
        lines.append(
            f"| {r['row_label']} | {r['claim']} | {ours} | {paper} "
            f"| {verdict_text(r['verdict'], r.get('verdict_reason'))} "
            f"| {level} | {paired} | {unpaired} |"
        )
    return "\n".join(lines)


def verdict_counts(table: pd.DataFrame, order: list[str]) -> dict[str, int]:
    """How many rows of a claims or floors table carry each verdict in `order`, zeros kept."""
    counts = table["verdict"].value_counts() if not table.empty else {}
    return {v: int(counts[v]) if v in counts else 0 for v in order}


def summary(claims: pd.DataFrame) -> str:
    """`3 reproduced, 1 inconclusive, ...` over all claims (verdicts that occur)."""
    counts = verdict_counts(claims, VERDICTS)
    return ", ".join(f"{n} {v}" for v, n in counts.items() if n) or "no claims"
