"""Env steps per second of locomotion data generation: uniform random actions and actions sampled
from a SAC-shaped policy ([256, 256] ReLU actor, random weights: the cost does not depend on them),
per env, through the same collection code as the datasets. Optionally SAC training steps/s.

Run: `.venv/bin/python bench/datagen.py [--steps 3000] [--sac-steps 0] [--threads 1]`. Prints a
Markdown table. Not a test.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from hdbench.families.locomotion.datasets import collect
from hdbench.families.locomotion.envs import ENVS, dims
from hdbench.families.locomotion.sac import SacPolicy


def _policy(env: str, hidden: int = 256) -> SacPolicy:
    """A SAC actor of the cpu tier's shape with random weights: obs -> 256 -> 256 -> act."""
    obs_dim, act_dim = dims(env)
    rng = np.random.default_rng(0)

    def layer(n_out: int, n_in: int) -> tuple[np.ndarray, np.ndarray]:
        w = rng.normal(0, 1 / np.sqrt(n_in), (n_out, n_in)).astype(np.float32)
        return w, np.zeros(n_out, np.float32)

    return SacPolicy(
        layers=[layer(hidden, obs_dim), layer(hidden, hidden)],
        mu=layer(act_dim, hidden),
        log_std=layer(act_dim, hidden),
        low=-np.ones(act_dim, np.float32),
        high=np.ones(act_dim, np.float32),
    )


def _rate(fn, steps: int) -> float:
    tick = time.perf_counter()
    fn()
    return steps / (time.perf_counter() - tick)


def _sac_rate(env: str, steps: int) -> float:
    """SAC (SB3 defaults, as the cpu tier) env steps/s once learning has started."""
    from stable_baselines3 import SAC

    from hdbench.families.locomotion.envs import make_env

    model = SAC("MlpPolicy", make_env(env), seed=0, device="cpu", buffer_size=steps + 200)
    model.learn(200)  # past learning_starts (100): every later step is one update
    return _rate(lambda: model.learn(steps, reset_num_timesteps=False), steps)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="env steps per measurement")
    parser.add_argument("--sac-steps", type=int, default=0, help="SAC steps to time (0: skip)")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (SAC only)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    head = "| env | random actions (steps/s) | SAC policy, sampled (steps/s) |"
    rule = "|---|---:|---:|"
    if args.sac_steps:
        head += " SAC training (steps/s) |"
        rule += "---:|"
    print(head)
    print(rule)
    for env in ENVS:
        rand = _rate(lambda e=env: collect(e, args.steps, None, 0, "random"), args.steps)
        pol = _policy(env)
        sampled = _rate(lambda e=env, p=pol: collect(e, args.steps, p, 0, "medium"), args.steps)
        row = f"| {env} | {rand:,.0f} | {sampled:,.0f} |"
        if args.sac_steps:
            row += f" {_sac_rate(env, args.sac_steps):,.0f} |"
        print(row, flush=True)


if __name__ == "__main__":
    main()
