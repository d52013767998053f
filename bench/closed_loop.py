"""Closed-loop planning cost on Gym-MuJoCo (the paper's Table 6, MuJoCo column): seconds per
policy call and per env step for Diffuser and HD-DA at H 32, guided, at the paper tier's
settings (64 samples, re-plan every step) and the cpu tier's (8 samples, 4 actions per plan).

The networks have the tiers' shapes (Hopper: obs 11, act 3; dim 32, dim_mults (1, 2, 4, 8),
T 20; HD-DA K 4 over 8 points, low level on 5 steps); their weights come from a few updates on
random episodes, since the cost does not depend on them.

Run: `.venv/bin/python bench/closed_loop.py [--episodes 1 10] [--repeats 3] [--threads 1]`.
Prints a Markdown table (median of the repeats). Not a test.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from hdbench import planners
from hdbench.data.minari_io import Episode
from hdbench.planners.config import PlannerConfig

OBS, ACT = 11, 3
COMMON = dict(
    horizon=32,
    n_diffusion_steps=20,
    low_n_diffusion_steps=20,
    dim=32,
    dim_mults=(1, 2, 4, 8),
    low_dim_mults=(1, 2),
    K=4,
    normalizer="gaussian",
    clip_denoised=False,
    goal_conditioned=False,
    guide_scale=0.1,
    value_train_steps=2,
    train_steps=2,
    checkpoint_every=2,
    batch_size=4,
    ema_start=0,
    ema_every=1,
)
# setting -> (n_samples, actions executed per plan)
SETTINGS = {"paper (64 samples, every step)": (64, 1), "cpu (8 samples, 4 actions)": (8, 4)}


def _episodes(n: int = 4, length: int = 60) -> list[Episode]:
    rng = np.random.default_rng(0)
    return [
        Episode(
            rng.normal(size=(length + 1, OBS)).astype(np.float32),
            rng.uniform(-1, 1, (length, ACT)).astype(np.float32),
            rng.normal(size=length).astype(np.float32),
        )
        for _ in range(n)
    ]


def _planner(name: str, n_samples: int, root: Path):
    planner = planners.build(PlannerConfig(planner=name, n_samples=n_samples, **COMMON), OBS, ACT)
    planner.fit(_episodes(), root)
    return planner


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, nargs="+", default=[1, 10])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    print(f"torch threads {args.threads}; median of {args.repeats} calls after a warm-up call\n")
    print("| planner | setting | episodes per call | s per call | s per env step |")
    print("|---|---|---|---|---|")
    rng = np.random.default_rng(1)
    with tempfile.TemporaryDirectory() as tmp:
        for setting, (n_samples, every) in SETTINGS.items():
            for name in ("diffuser", "hd_da"):
                planner = _planner(name, n_samples, Path(tmp) / f"{name}-{n_samples}")
                for n in args.episodes:
                    obs = rng.normal(size=(n, OBS)).astype(np.float32)
                    planner.plan_actions(obs, None)  # warm-up
                    times = []
                    for _ in range(args.repeats):
                        tick = time.perf_counter()
                        planner.plan_actions(obs, None)
                        times.append(time.perf_counter() - tick)
                    call = statistics.median(times)
                    label = "Diffuser" if name == "diffuser" else "HD-DA"
                    print(f"| {label} | {setting} | {n} | {call:.3f} | {call / every:.3f} |")


if __name__ == "__main__":
    main()
