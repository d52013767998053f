"""hdbench's own maze reference scores: D4RL's recipe (mean return of the noise-free expert and of
uniform random actions over fixed-seed episodes) with the env's reward (0.45 radius), for Maze2D
(fixed goal) and Multi2D (random goal). They normalise the secondary score (`score_own`); the
primary score uses D4RL's published values (`MazeSpec.d4rl_ref`; a user maze without them has
no primary score). A user maze's are measured on its own map, like the D4RL mazes'."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from hdbench.families.base import EvalSpec
from hdbench.families.maze.controllers import ExpertPolicy, RandomPolicy
from hdbench.families.maze.env import MazeBatch, MazeSpec, get_maze
from hdbench.families.maze.rollout import rollout

# Reference episodes use seeds REF_SEED + i, and the same chunking, so they are reproducible.
REF_SEED = 1_000_000
REF_EPISODES = 100
REF_MAX_ENVS = 50
TASKS = ("maze2d", "multi2d")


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
                protocol=EvalSpec(mode="closed"),
                batch=batch,
            )
            out[f"{task}_{kind}"] = float(np.mean([r["return_own"] for r in recs]))
    batch.close()
    return ReferenceScores(maze=spec.name, n_episodes=n_episodes, **out)


def reference_table(refs: dict[str, ReferenceScores]) -> str:
    """Ours beside D4RL's maze2d v1 values (`-` for a maze without them), as text."""
    width = max([8] + [len(name) + 2 for name in refs])
    lines = [
        "hdbench's reference returns (mean over episodes; min = uniform random, max = noise-free "
        "expert; the env's 0.45 goal radius): the own-scale score's normalisers.",
        "D4RL v1 columns: D4RL's published values (0.5 radius), the primary score's normalisers.",
        f"{'maze':<{width}}{'steps':>6}{'maze2d min':>12}{'maze2d max':>12}"
        f"{'multi2d min':>13}{'multi2d max':>13}{'D4RL min':>10}{'D4RL max':>10}",
    ]
    for name, r in refs.items():
        spec = get_maze(name)
        # A user maze without D4RL reference returns has no D4RL-scale score.
        d4rl = (
            f"{spec.d4rl_ref[0]:>10.2f}{spec.d4rl_ref[1]:>10.2f}"
            if spec.d4rl_ref is not None
            else f"{'-':>10}{'-':>10}"
        )
        lines.append(
            f"{name:<{width}}{spec.max_steps:>6}{r.maze2d_min:>12.2f}{r.maze2d_max:>12.2f}"
            f"{r.multi2d_min:>13.2f}{r.multi2d_max:>13.2f}{d4rl}"
        )
    return "\n".join(lines)
