"""Why does the closed-loop SD (sparse states + actions, re-planned every step, first action
executed) fail on Maze2D? Two candidate causes, each switched off in turn on the trained model:

- `fresh noise`: the cell's protocol (each step's plan draws new noise).
- `fixed noise`: every step's plan uses the same initial noise (re-seeded before each call), so
  consecutive plans cannot disagree because of sampling noise alone.
- `shrinking goal`: the goal is pinned at point max(1, n-1 - t // K) and every later point, so
  the goal's arrival time stays fixed in episode time instead of receding by one plan length at
  every step.
- `own states, closed loop`: the same model re-planned every step, but its planned *actions* are
  dropped and Diffuser's maze controller steers at the plan's own next state (the waypoint one
  step along s_0 -> s_K, as the waypoint SD follows its subgoals). If the action channel is what
  fails, this reaches goals where `fresh noise` does not.
- `own states, open loop`: one plan per episode, its states followed like the waypoint SD's:
  separates per-step re-planning from the action channel.
- `own states, re-plan every K`: its states followed for one jump (K steps), then a new plan
  from where the agent is: re-planning, but never before the plan's first subgoal is due.
- `own states, shrinking goal`: re-planned every step and its next state followed, with the goal
  pinned as in `shrinking goal`: whether the receding goal is what defeats per-step re-planning.

`mean speed` (the point mass's mean |velocity| over the episode) tells an agent that stalls from
one that moves the wrong way.

Also prints how well the model's first action matches the dataset's action on dataset states
(cosine, behaviour-cloning fidelity), so a failure in the maze is not read as a broken action
channel. Run: `.venv/bin/python bench/sd_closed_loop.py [--env maze2d-umaze] [--episodes 20]`.
Needs sd_variants' trained `SD closed loop` model; prints a Markdown table. Not a test.
"""

from __future__ import annotations

import argparse
import csv
import shlex
import sys
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import torch

from hdbench import families, planners
from hdbench.runner import default_model_root
from hdbench.suites import expand, load_suite

VARIANTS = (
    "fresh noise",
    "fixed noise",
    "shrinking goal",
    "own states, closed loop",
    "own states, open loop",
    "own states, re-plan every K",
    "own states, shrinking goal",
)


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


def _rollout(
    planner, maze, n_episodes: int, max_steps: int, variant: str
) -> tuple[float, float, float]:
    """-> (share of episodes ever within 0.5 of the goal, mean steps within 0.5, mean speed)."""
    from hdbench.families.maze.controllers import follow_plan, goal_observation
    from hdbench.families.maze.env import MazeBatch
    from hdbench.planners.sparse import expand_subgoals

    batch = MazeBatch(maze, n_episodes, multi_goal=False)
    obs, goals = batch.reset(np.arange(n_episodes))
    goal_obs = goal_observation(goals).astype(np.float32)
    n, K, od = planner.n_points, planner.config.K, planner.obs_dim
    planner.reseed(0)
    reached = np.zeros(n_episodes, dtype=bool)
    inside = np.zeros(n_episodes)
    speed = 0.0
    waypoints, t0 = None, 0
    for t in range(max_steps):
        if variant == "fixed noise":
            planner.reseed(0)
        if variant == "shrinking goal":
            j = max(1, (n - 1) - t // K)
            pins = {0: obs.astype(np.float32), **{i: goal_obs for i in range(j, n)}}
            x = planner.sample_best(planner.components["high"], pins)
            action = x[:, 0, od : od + planner.act_dim]
        elif variant.startswith("own states"):
            every = {"own states, closed loop": 1, "own states, re-plan every K": K}.get(variant)
            if variant == "own states, shrinking goal":
                j = max(1, (n - 1) - t // K)
                pins = {0: obs.astype(np.float32), **{i: goal_obs for i in range(j, n)}}
                x = planner.sample_best(planner.components["high"], pins)
                waypoints, t0 = expand_subgoals(x[..., :od], K), t
            elif waypoints is None or (every is not None and (t - t0) % every == 0):
                states = planner.sample_high(obs.astype(np.float32), goal_obs)[..., :od]
                waypoints, t0 = expand_subgoals(states, K), t
            k = min(t - t0 + 1, waypoints.shape[1] - 1)
            target = waypoints[:, k] if k < waypoints.shape[1] - 1 else goal_obs
            action = follow_plan(obs, target)
        else:
            action = planner.act(obs, goal_obs)
        active = np.ones(n_episodes, dtype=bool)
        obs, _, _ = batch.step(np.clip(action, batch.action_low, batch.action_high), active)
        near = np.linalg.norm(obs[:, :2] - goals, axis=1) < 0.5
        reached |= near
        inside += near
        speed += float(np.linalg.norm(obs[:, 2:4], axis=1).mean()) / max_steps
    return float(reached.mean()), float(inside.mean()), speed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="sd_variants")
    parser.add_argument("--label", default="SD closed loop")
    parser.add_argument("--env", default="maze2d-umaze")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    parser.add_argument(
        "--csv",
        type=Path,
        default=None,
        help="also append one row per variant here (a results file the suite's notes cite)",
    )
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
        f"the dataset's on 64 dataset states: {cos:.2f}\n",
        flush=True,
    )
    print(
        f"| variant | episodes reaching the goal (of {args.episodes}) | mean steps within 0.5 "
        "| mean speed |"
    )
    print("|---|---|---|---|")
    command = "python bench/sd_closed_loop.py " + shlex.join(sys.argv[1:])
    for variant in args.variants:
        rate, inside, speed = _rollout(planner, maze, args.episodes, maze.max_steps, variant)
        row = f"| {variant} | {rate * args.episodes:.0f} | {inside:.1f} | {speed:.2f} |"
        print(row, flush=True)
        if args.csv is not None:
            _append(
                args.csv,
                {
                    "env": args.env,
                    "label": args.label,
                    "updates": step,
                    "variant": variant,
                    "episodes": args.episodes,
                    "reached": round(rate * args.episodes),
                    "mean_steps_within_0.5": round(inside, 2),
                    "mean_speed": round(speed, 3),
                    "first_action_cosine": round(cos, 3),
                    "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                    "command": command,
                },
            )


def _append(path: Path, row: dict) -> None:
    new = not path.exists()
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(row))
        if new:
            writer.writeheader()
        writer.writerow(row)


if __name__ == "__main__":
    main()
