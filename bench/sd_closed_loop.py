"""Why does the closed-loop SD (sparse states + actions, re-planned every step, first action
executed) fail on Maze2D? Two candidate causes, each switched off in turn on the trained model:

- `fresh noise`: the cell's protocol (each step's plan draws new noise).
- `fixed noise`: every step's plan uses the same initial noise (re-seeded before each call), so
  consecutive plans cannot disagree because of sampling noise alone.
- `shrinking goal`: the goal is pinned at point max(1, n-1 - t // K) and every later point, so
  the goal's arrival time stays fixed in episode time instead of receding by one plan length at
  every step.

Also prints how well the model's first action matches the dataset's action on dataset states
(cosine, behaviour-cloning fidelity), so a failure in the maze is not read as a broken action
channel. Run: `.venv/bin/python bench/sd_closed_loop.py [--env maze2d-umaze] [--episodes 20]`.
Needs sd_variants' trained `SD closed loop` model; prints a Markdown table. Not a test.
"""

from __future__ import annotations

import argparse

import numpy as np
import torch

from hdbench import families, planners
from hdbench.runner import default_model_root
from hdbench.suites import expand, load_suite


def _first_action_cosine(planner, episodes: list, rng: np.random.Generator, n: int) -> float:
    """Median cosine between the sampled first action and the dataset's, from n dataset states
    with a goal 150 steps later in the same episode."""
    obs, act, goal = [], [], []
    for i in rng.integers(0, len(episodes), n):
        e = episodes[i]
        t = rng.integers(0, len(e.actions) - 200)
        obs.append(e.observations[t])
        act.append(e.actions[t])
        g = np.zeros(e.observations.shape[1])
        g[:2] = e.observations[t + 150][:2]
        goal.append(g)
    obs, act, goal = map(np.asarray, (obs, act, goal))
    planner.reseed(0)
    a = planner.plan_actions(obs, goal)[:, 0]
    cos = np.sum(a * act, 1) / (np.linalg.norm(a, axis=1) * np.linalg.norm(act, axis=1) + 1e-9)
    return float(np.median(cos))


def _rollout(planner, maze, n_episodes: int, max_steps: int, variant: str) -> tuple[float, float]:
    """-> (share of episodes ever within 0.5 of the goal, mean steps within 0.5)."""
    from hdbench.families.maze.controllers import goal_observation
    from hdbench.families.maze.env import MazeBatch

    batch = MazeBatch(maze, n_episodes, multi_goal=False)
    obs, goals = batch.reset(np.arange(n_episodes))
    goal_obs = goal_observation(goals).astype(np.float32)
    n, K, od = planner.n_points, planner.config.K, planner.obs_dim
    planner.reseed(0)
    reached = np.zeros(n_episodes, dtype=bool)
    inside = np.zeros(n_episodes)
    for t in range(max_steps):
        if variant == "fixed noise":
            planner.reseed(0)
        if variant == "shrinking goal":
            j = max(1, (n - 1) - t // K)
            pins = {0: obs.astype(np.float32), **{i: goal_obs for i in range(j, n)}}
            x = planner.sample_best(planner.components["high"], pins)
            action = x[:, 0, od : od + planner.act_dim]
        else:
            action = planner.act(obs, goal_obs)
        active = np.ones(n_episodes, dtype=bool)
        obs, _, _ = batch.step(np.clip(action, batch.action_low, batch.action_high), active)
        near = np.linalg.norm(obs[:, :2] - goals, axis=1) < 0.5
        reached |= near
        inside += near
    return float(reached.mean()), float(inside.mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="sd_variants")
    parser.add_argument("--label", default="SD closed loop")
    parser.add_argument("--env", default="maze2d-umaze")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    from hdbench.families.maze.env import get_maze

    cell = next(
        c for c in expand(load_suite(args.suite)) if c.label == args.label and c.env == args.env
    )
    family = families.create(cell.family)
    info = family.dataset(cell.dataset, progress=False)
    planner = planners.build(cell.config, info.obs_dim, info.act_dim)
    step = planner.load(default_model_root(), info.data_key, cell.eval_steps[-1])
    maze = get_maze(family.envs()[cell.env].options["maze"])
    cos = _first_action_cosine(planner, family.episodes(info), np.random.default_rng(0), 64)
    print(
        f"{args.label} on {args.env} ({step:,} updates): median cosine of the first action with "
        f"the dataset's on 64 dataset states: {cos:.2f}\n"
    )
    print(f"| variant | episodes reaching the goal (of {args.episodes}) | mean steps within 0.5 |")
    print("|---|---|---|")
    for variant in ("fresh noise", "fixed noise", "shrinking goal"):
        rate, inside = _rollout(planner, maze, args.episodes, maze.max_steps, variant)
        print(f"| {variant} | {rate * args.episodes:.0f} | {inside:.1f} |", flush=True)


if __name__ == "__main__":
    main()
