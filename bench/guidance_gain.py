"""Does value guidance raise J on real data? For each planner cell of a locomotion suite whose
models are trained (under runs/models), sample one plan (the first level's) from real dataset
states with and without guidance, same sampling noise, and print J of both.

Run: `.venv/bin/python bench/guidance_gain.py [--suite gym_hopper_medium] [--starts 32]`.
Prints a Markdown table. Not a test: it needs the suite's trained models.
"""

from __future__ import annotations

import argparse

import numpy as np
import torch

from hdbench import families, planners
from hdbench.runner import default_model_root
from hdbench.suites import expand, load_suite


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="gym_hopper_medium")
    parser.add_argument("--starts", type=int, default=32)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    loaded = load_suite(args.suite)
    print(f"{args.suite}: J (return units) of one plan per start, {args.starts} dataset states\n")
    print("| baseline | env | component | J unguided | J guided | guided - unguided | % higher |")
    print("|---|---|---|---|---|---|---|")
    for cell in expand(loaded):
        if cell.kind != "planner" or not cell.config.guide_scale:
            continue
        family = families.create(cell.family)
        info = family.dataset(cell.dataset, progress=False)
        episodes = family.episodes(info)
        rng = np.random.default_rng(0)
        picks = rng.integers(len(episodes), size=args.starts)
        starts = np.stack(
            [episodes[i].observations[rng.integers(len(episodes[i]))] for i in picks]
        ).astype(np.float32)
        scores = {}
        for scale in (0.0, cell.config.guide_scale):
            config = cell.config.model_copy(update={"guide_scale": scale, "n_samples": 1})
            planner = planners.build(config, info.obs_dim, info.act_dim)
            planner.load(default_model_root(), info.data_key)
            planner.reseed()
            name = next(iter(planner.components))  # dense (Diffuser) or high (the others)
            component = planner.components[name]
            x = component.sample(
                {0: starts}, len(starts), planner.generator, planner.guidance_for(component)
            )
            scores[scale] = component.score(x)
        gain = scores[cell.config.guide_scale] - scores[0.0]
        print(
            f"| {cell.label} | {cell.env} | {name} | {scores[0.0].mean():.2f} | "
            f"{scores[cell.config.guide_scale].mean():.2f} | {gain.mean():+.3f} | "
            f"{100 * np.mean(gain > 0):.0f}% |"
        )


if __name__ == "__main__":
    main()
