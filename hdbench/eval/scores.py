"""Normalised scores, aggregates with bootstrap intervals, and D4RL-style reference scores."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import stats

from hdbench.envs.maze2d import MAZES, MazeSpec

# Reference episodes use seeds REF_SEED + i, and the same chunking, so they are reproducible.
REF_SEED = 1_000_000
REF_EPISODES = 100
REF_MAX_ENVS = 50
TASKS = ("maze2d", "multi2d")


def normalized_score(ret: float | np.ndarray, ref_min: float, ref_max: float) -> float | np.ndarray:
    """D4RL's normalisation: 100 * (R - min) / (max - min)."""
    return 100.0 * (np.asarray(ret, dtype=np.float64) - ref_min) / (ref_max - ref_min)


@dataclass
class Aggregate:
    """Mean, standard error and a bootstrap 95% interval over episodes (or seeds)."""

    n: int
    mean: float
    sem: float
    ci_low: float
    ci_high: float

    def to_dict(self) -> dict:
        return asdict(self)

    def __str__(self) -> str:
        return (
            f"{self.mean:.1f} ± {self.sem:.1f} [{self.ci_low:.1f}, {self.ci_high:.1f}] (n={self.n})"
        )


def aggregate(values: np.ndarray, *, seed: int = 0, n_resamples: int = 9999) -> Aggregate:
    """values: (n,) -> Aggregate. The interval is scipy's BCa bootstrap of the mean."""
    x = np.asarray(values, dtype=np.float64).ravel()
    n = len(x)
    if n == 0:
        nan = float("nan")
        return Aggregate(0, nan, nan, nan, nan)
    mean = float(x.mean())
    if n == 1 or np.all(x == x[0]):
        # The bootstrap is degenerate (scipy warns and returns NaN); the interval is the point.
        return Aggregate(n, mean, 0.0 if n > 1 else float("nan"), mean, mean)
    sem = float(x.std(ddof=1) / math.sqrt(n))
    res = stats.bootstrap(
        (x,),
        np.mean,
        confidence_level=0.95,
        n_resamples=n_resamples,
        method="BCa",
        random_state=np.random.default_rng(seed),
    )
    return Aggregate(
        n, mean, sem, float(res.confidence_interval.low), float(res.confidence_interval.high)
    )


def summarize(records: list, *, seed: int = 0) -> dict:
    """EpisodeRecords -> {"n", "score": Aggregate, "return": Aggregate, "reached": fraction,
    "first_at_goal": median first step at the goal among episodes that reached it (or -1)}."""
    reached = [r.first_at_goal for r in records if r.reached_goal]
    return {
        "n": len(records),
        "score": aggregate(np.array([r.score for r in records]), seed=seed),
        "return": aggregate(np.array([r.ret for r in records]), seed=seed),
        "reached": float(np.mean([r.reached_goal for r in records])) if records else float("nan"),
        "first_at_goal": float(np.median(reached)) if reached else -1.0,
    }


@dataclass
class ReferenceScores:
    """ref_min (uniform random) and ref_max (noise-free expert) mean returns per task."""

    maze: str
    maze2d_min: float
    maze2d_max: float
    multi2d_min: float
    multi2d_max: float
    n_episodes: int = REF_EPISODES
    seed: int = REF_SEED
    expert_noise_std: float = 0.0
    source: str = "hdbench"

    def for_task(self, task: str) -> tuple[float, float]:
        """`maze2d` or `multi2d` -> (ref_min, ref_max)."""
        if task not in TASKS:
            raise ValueError(f"task must be one of {TASKS}, got {task!r}")
        return getattr(self, f"{task}_min"), getattr(self, f"{task}_max")

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> ReferenceScores:
        return cls(**d)


def compute_reference_scores(spec: MazeSpec, n_episodes: int = REF_EPISODES) -> ReferenceScores:
    """D4RL's recipe: mean return of the noise-free expert (ref_max) and of uniform random
    actions (ref_min) over `n_episodes` full episodes from the reset state, fixed seeds, for
    Maze2D (fixed goal) and Multi2D (random goal)."""
    from hdbench.envs.maze2d import MazeBatch
    from hdbench.eval.rollout import ExpertPolicy, RandomPolicy, rollout

    out: dict[str, float] = {}
    batch = MazeBatch(spec, min(n_episodes, REF_MAX_ENVS))
    for task in TASKS:
        batch.multi_goal = task == "multi2d"
        for kind, policy in (("max", ExpertPolicy(spec)), ("min", RandomPolicy(seed=REF_SEED))):
            recs = rollout(
                policy,
                spec,
                n_episodes,
                seed=REF_SEED,
                multi_goal=batch.multi_goal,
                mode="closed",
                batch=batch,
            )
            out[f"{task}_{kind}"] = float(np.mean([r.ret for r in recs]))
    batch.close()
    return ReferenceScores(maze=spec.name, n_episodes=n_episodes, **out)


def reference_table(refs: dict[str, ReferenceScores]) -> str:
    """Ours beside D4RL's maze2d v1 values, as text."""
    lines = [
        "Reference returns (mean over episodes; min = uniform random, max = noise-free expert).",
        "D4RL v1 columns: not comparable (different coordinates and goal threshold, 0.5 vs 0.45).",
        f"{'maze':<8}{'steps':>6}{'maze2d min':>12}{'maze2d max':>12}"
        f"{'multi2d min':>13}{'multi2d max':>13}{'D4RL min':>10}{'D4RL max':>10}",
    ]
    for name, r in refs.items():
        spec = MAZES[name]
        lines.append(
            f"{name:<8}{spec.max_steps:>6}{r.maze2d_min:>12.2f}{r.maze2d_max:>12.2f}"
            f"{r.multi2d_min:>13.2f}{r.multi2d_max:>13.2f}"
            f"{spec.d4rl_ref[0]:>10.2f}{spec.d4rl_ref[1]:>10.2f}"
        )
    return "\n".join(lines)
