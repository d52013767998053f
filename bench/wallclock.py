"""Rebuild the paper's Table 6 (wall-clock, HD vs Diffuser) on this machine, per tier's recipe.

The planners are hdbench's own, built from `suites/tiers.yaml` (`--tier paper`: the official
shapes: Diffuser H 128 / 256 / 384 with T 64 / 256 / 256, HD's high level over 120 / 255 / 390
steps with K 15 and the same T, its low level on 16 steps with T 128; Hopper H 32, T 20, K 4.
`--tier cpu`: the recipe this machine trains, e.g. T 64 and an HD low level with T 32). Then:

  training  seconds per 100 updates of each component through the real training path
            (`Planner.fit` -> `Component.fit` -> `Trainer`: batch gather, normalisation, autocast,
            backward, Adam, EMA) on a synthetic episode; the Trainer leaves its first 5 updates
            out (warm-up), `--train-updates` more are timed. With `--parallel-levels` HD's two
            levels train at once, one process each with half the threads, and HD's wall-clock
            is the slower level's; without it they train in turn and it is their sum.
  planning  seconds per plan for one start (and goal) with random-init weights, median of
            `--repeats` rounds after a warm-up call; in each round every planner and sampler
            plans once, so a slow spell of the machine falls on all alike. On the mazes the
            open-loop plan (Diffuser's whole H steps; HD's subgoals plus all low-level segments
            in one batch), on Hopper one closed-loop plan (`plan_actions`, the tier's samples
            per plan and guidance).

Each run prints a table and writes a results file (`--out`, default
results/table6_wallclock/<tier>[-parallel][-<N>threads].json) that
`hdbench report table6_wallclock` renders beside the paper's values
(hdbench/report/paper/table6_wallclock.yaml) and the scores each recipe reaches.

Usage:
  .venv/bin/python bench/wallclock.py --tier paper --parallel-levels   # the paper's shapes
  .venv/bin/python bench/wallclock.py --tier cpu --parallel-levels --sample-steps 0 16 8
  .venv/bin/python bench/wallclock.py --tier paper --envs umaze --repeats 1 --train-updates 1
Flags: --tier, --envs, --repeats, --train-updates, --threads, --parallel-levels,
--sample-steps (0 = DDPM, N = DDIM over N steps, N/M = with HD's low level over M; several),
--set KEY=VALUE (a PlannerConfig field for both planners), --hd-set KEY=VALUE (HD only),
--device, --out, --no-train, --no-plan.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shlex
import statistics
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

# The Trainer's progress bars would interleave with the table; tqdm reads this at import time.
os.environ.setdefault("TQDM_DISABLE", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402
import yaml  # noqa: E402

from hdbench.data.minari_io import Episode  # noqa: E402
from hdbench.families.maze.controllers import goal_observation  # noqa: E402
from hdbench.families.maze.env import get_maze  # noqa: E402
from hdbench.machine import machine_info  # noqa: E402
from hdbench.models.normalize import LimitsNormalizer  # noqa: E402
from hdbench.planners import build  # noqa: E402
from hdbench.planners.config import PlannerConfig  # noqa: E402
from hdbench.report.wallclock import sampler_label  # noqa: E402
from hdbench.runner.precision import RECIPE, Precision, effective_precision  # noqa: E402
from hdbench.suites.tiers import load_tiers  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
LABELS = {"umaze": "U-Maze", "medium": "Medium", "large": "Large", "hopper": "Hopper"}
# env -> (family, tier group, obs_dim, act_dim). Hopper is the paper's Hopper-Medium-Expert.
ENVS = {
    "umaze": ("maze2d", "umaze", 4, 2),
    "medium": ("maze2d", "medium", 4, 2),
    "large": ("maze2d", "large", 4, 2),
    "hopper": ("locomotion", "hopper-medium-expert", 11, 3),
}
PLANNERS = {"Diffuser": ("diffuser", "flat"), "HD": ("hd", "hierarchical")}
MAX_SPEED = 5.23  # PointMaze clips |v| at about this (the generated data's range)
WARMUP_UPDATES = 5  # hdbench.models.trainer.Trainer leaves its first 5 updates out of timing


# ---- recipes ---------------------------------------------------------------------------------
def recipe(
    args,
    env: str,
    label: str,
    train_steps: int,
    sampler: tuple[int | None, int | None] = (None, None),
) -> tuple[PlannerConfig, Precision]:
    """(the tier's config for (env, planner) as `tiers.yaml` resolves it for a suite, with the
    run's overrides, a short training budget and no checkpoints; the precision it trains at
    and why). `sampler` = (DDIM steps, HD's low-level DDIM steps), None: DDPM over all T as
    trained (the low level: as the first)."""
    family, group, _, _ = ENVS[env]
    planner, structure = PLANNERS[label]
    tier = getattr(load_tiers(REPO / "suites" / "tiers.yaml"), args.tier)
    values: dict = {}
    for layer in tier.planner_layers(family, group, structure):
        values.update(layer)
    values.update(args.set)
    if label == "HD":
        values.update(args.hd_set)
    values.update(
        planner=planner,
        train_steps=train_steps,
        checkpoint_every=10**9,
        value_train_steps=values.get("value_train_steps", 0) and 1,
        ema_tracked=[],
        ema_every=1,
        sample_steps=sampler[0],
        low_sample_steps=sampler[1] if planner == "hd" else None,
    )
    # Timed at the precision a run would train it at (`hdbench run --precision`, default auto:
    # fp32 where bf16 is not native), not the emulated bf16 no run trains with.
    precision = effective_precision(bool(values.get("bf16", False)), args.precision, args.device)
    values["bf16"] = precision.bf16
    config = PlannerConfig.model_validate(values)
    return config, precision


# ---- inputs ----------------------------------------------------------------------------------
def synthetic_episode(env: str, length: int, seed: int = 0) -> Episode:
    """One random episode (inside the maze's bounds for mazes); content is irrelevant for
    timing."""
    _, _, obs_dim, act_dim = ENVS[env]
    rng = np.random.default_rng(seed)
    obs = rng.normal(0, 1, (length + 1, obs_dim))
    if ENVS[env][0] == "maze2d":
        spec = get_maze(env)
        half = np.array([spec.cols / 2, spec.rows / 2])
        pos = np.clip(np.cumsum(rng.normal(0, 0.05, (length + 1, 2)), axis=0), -half, half)
        obs = np.concatenate([pos, rng.uniform(-MAX_SPEED, MAX_SPEED, (length + 1, 2))], axis=1)
    return Episode(
        observations=obs.astype(np.float32),
        actions=rng.uniform(-1, 1, (length, act_dim)).astype(np.float32),
        rewards=rng.uniform(0, 1, length).astype(np.float32),
    )


def start_and_goal(env: str) -> tuple[np.ndarray, np.ndarray | None]:
    """Mazes: (1, 4) start at rest in the free cell farthest from D4RL's goal cell and (1, 4)
    goal at rest; Hopper: (1, 11) observation, no goal."""
    _, _, obs_dim, _ = ENVS[env]
    if ENVS[env][0] != "maze2d":
        return np.zeros((1, obs_dim), dtype=np.float32), None
    spec = get_maze(env)
    cells = spec.free_cells
    far = cells[np.abs(cells - np.asarray(spec.goal_cell)).sum(axis=1).argmax()]
    start = np.zeros((1, obs_dim), dtype=np.float32)
    start[0, :2] = spec.cell_to_xy(far)
    return start, goal_observation(spec.cell_to_xy(np.asarray(spec.goal_cell))[None])


def unit_normalizer(env: str, feature_dim: int) -> LimitsNormalizer:
    """Limits a fit would find on the data: the maze's bounds, +-1 for actions, +-3 else."""
    _, _, obs_dim, _ = ENVS[env]
    hi = np.full(feature_dim, 3.0, dtype=np.float32)
    hi[obs_dim:] = 1.0
    if ENVS[env][0] == "maze2d":
        spec = get_maze(env)
        hi[:obs_dim] = [spec.cols / 2, spec.rows / 2, MAX_SPEED, MAX_SPEED]
    return LimitsNormalizer(-hi, hi)


# ---- measurements ----------------------------------------------------------------------------
def time_training(args, env: str, label: str) -> tuple[dict[str, float], str]:
    """(component name -> seconds per 100 updates, measured by hdbench's own Trainer; the
    precision it trained at and why, e.g. "fp32 (policy: no native bf16 on cpu)")."""
    config, precision = recipe(args, env, label, WARMUP_UPDATES + args.train_updates)
    config = config.model_copy(update={"value_train_steps": 0, "guide_scale": 0.0})
    _, _, obs_dim, act_dim = ENVS[env]
    planner = build(config, obs_dim=obs_dim, act_dim=act_dim, device=args.device)
    span = max(c.spec.span for c in planner.components.values())
    episode = synthetic_episode(env, span + 64)
    parallel = args.parallel_levels and len(planner.components) > 1
    with tempfile.TemporaryDirectory(prefix="hdbench-wallclock-") as root:
        report = planner.fit([episode], Path(root), parallel=parallel)
    rates = {name: r["sec_per_100_updates"] for name, r in report.components.items()}
    why = "" if precision.reason == RECIPE else f" ({precision.reason})"
    return rates, precision.name + why


def model_fields(label: str) -> list[str]:
    """The config fields that decide a planner's trained networks (so the report can attach
    the score of a model with exactly this shape)."""
    fields = ["horizon", "dim", "dim_mults", "kernel_size", "n_diffusion_steps"]
    return fields + (["K", "low_dim_mults", "low_n_diffusion_steps"] if label == "HD" else [])


def planning_setup(args, env: str, label: str, sampler: tuple[int | None, int | None]):
    """(a plan call for one start, component shapes) with random-init weights."""
    config, _ = recipe(args, env, label, 1, sampler)
    _, _, obs_dim, act_dim = ENVS[env]
    planner = build(config, obs_dim=obs_dim, act_dim=act_dim, device=args.device)
    shapes = {}
    for name, component in planner.components.items():
        component.normalizer = unit_normalizer(env, component.spec.feature_dim)
        component.diffusion.eval()
        if config.guide_scale:
            # Guided sampling and ranking by J, as the tier plans (random-init J).
            component.value_net = component.value.build().eval()
        s = component.spec
        steps = component.sample_steps or s.n_diffusion_steps
        sampler = f"DDIM {steps}" if component.sample_steps else f"DDPM {steps}"
        shapes[name] = f"{s.length}x{s.feature_dim} {sampler}"
    if config.n_samples > 1:
        shapes = {k: f"{v}, {config.n_samples} samples" for k, v in shapes.items()}
    if "low" in planner.components:
        n_segments = planner.components["high"].spec.length - 1
        shapes["low"] += f" ({n_segments} segments in one batch)"
    start, goal = start_and_goal(env)
    model = {k: getattr(config, k) for k in model_fields(label)}
    if ENVS[env][0] == "maze2d":
        return (lambda: planner.plan(start, goal)), shapes, model
    return (lambda: planner.plan_actions(start, None)), shapes, model


def time_planning(args, env: str) -> list[dict]:
    """Median seconds per plan of every (planner, sampler) on `env`. The calls take turns, one
    of each per round, so a slow spell of a shared machine falls on all of them alike and
    the ratios between them hold even when absolute seconds drift."""
    setups = {}
    for label in PLANNERS:
        for sampler in args.sample_steps:
            if sampler[0] and recipe(args, env, label, 1)[0].guide_scale:
                continue  # guided sampling is DDPM only (PlannerConfig)
            if label != "HD" and sampler[1] is not None:
                continue  # a low-level setting: Diffuser's row is the plain DDIM one
            setups[(label, sampler)] = planning_setup(args, env, label, sampler)
    seconds: dict[tuple, list[float]] = {key: [] for key in setups}
    for call, _, _ in setups.values():
        call()  # warm-up
    for _ in range(args.repeats):
        for key, (call, _, _) in setups.items():
            tick = time.perf_counter()
            call()
            seconds[key].append(time.perf_counter() - tick)
    return [
        {
            "env": env,
            "planner": label,
            "sample_steps": sampler[0],
            "low_sample_steps": sampler[1],
            "plan_s": statistics.median(seconds[(label, sampler)]),
            "plan_s_all": [round(x, 4) for x in seconds[(label, sampler)]],
            "shapes": setups[(label, sampler)][1],
            "model": setups[(label, sampler)][2],
        }
        for label, sampler in setups
    ]


def machine() -> dict[str, Any]:
    """What the timings ran on (`hdbench.machine.machine_info`); without native bf16 a bf16
    recipe's rows time torch's emulation."""
    return machine_info()


# ---- output ----------------------------------------------------------------------------------
def _f(x: float | None, digits: int = 2) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def _ratio(a: float | None, b: float | None) -> str:
    if a is None or b is None or not (np.isfinite(a) and np.isfinite(b)) or b <= 0:
        return "n/a"
    return f"{a / b:.1f}x"


def hd_train_wall(train: dict[str, float], parallel: bool) -> float:
    """HD's training wall-clock per 100 updates: the slower level when they train at once,
    their sum in turn."""
    return max(train.values()) if parallel else sum(train.values())


def variant_name(args) -> str:
    """The results file's name: the tier, then what differs from its recipe."""
    parts = [args.tier]
    if args.parallel_levels:
        parts.append("parallel")
    if args.threads != 2:
        parts.append(f"{args.threads}threads")
    parts += [f"{k}{v}".replace(" ", "") for k, v in sorted(args.set.items())]
    parts += [f"hd-{k}{v}".replace(" ", "") for k, v in sorted(args.hd_set.items())]
    if args.device != "cpu":
        parts.append(args.device)
    if args.precision != "auto":
        parts.append(args.precision)
    # A file name: list values lose their brackets ("dim_mults[1, 2, 4]" -> "dim_mults1-2-4").
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", "-".join(parts).replace("[", "")).strip("-")


def _parse_sampler(text: str) -> tuple[int | None, int | None]:
    """'0' -> DDPM (None, None); '16' -> (16, None); '16/4' -> (16, 4)."""
    try:
        steps = [int(x) for x in text.split("/")]
    except ValueError:
        steps = []
    if not 1 <= len(steps) <= 2 or min(steps) < 0 or (len(steps) == 2 and not all(steps)):
        raise argparse.ArgumentTypeError(f"--sample-steps wants 0, N or N/M, got {text!r}")
    if steps[0] == 0:
        return None, None
    return steps[0], steps[1] if len(steps) == 2 else None


def _parse_set(text: str) -> tuple[str, object]:
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"--set wants KEY=VALUE, got {text!r}")
    key, value = text.split("=", 1)
    if key not in PlannerConfig.model_fields:
        raise argparse.ArgumentTypeError(f"--set: {key!r} is not a PlannerConfig field")
    return key, yaml.safe_load(value)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        description="Rebuild the paper's Table 6 (wall-clock, HD vs Diffuser) here.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=__doc__,
    )
    parser.add_argument("--tier", choices=["paper", "cpu", "smoke"], default="paper")
    parser.add_argument("--envs", nargs="+", choices=list(ENVS), default=list(ENVS))
    parser.add_argument(
        "--repeats", type=int, default=5, help="timed rounds of plan calls (median)"
    )
    parser.add_argument(
        "--train-updates", type=int, default=5, help="timed updates per component after warm-up"
    )
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument(
        "--parallel-levels",
        action="store_true",
        help="train HD's two levels at once, one process each with half the threads",
    )
    parser.add_argument(
        "--sample-steps",
        type=_parse_sampler,
        nargs="+",
        default=[(None, None)],
        metavar="N[/M]",
        help="samplers to time planning with: 0 = DDPM over all T (as trained), N = DDIM over "
        "N timesteps for both planners, N/M = the same with HD's low level over M (default: 0)",
    )
    parser.add_argument(
        "--set",
        type=_parse_set,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a PlannerConfig field for both planners (repeatable)",
    )
    parser.add_argument(
        "--hd-set",
        type=_parse_set,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a PlannerConfig field for HD only, e.g. dim_mults=[1,2,4] (its high level)",
    )
    parser.add_argument("--device", default="cpu")
    parser.add_argument(
        "--precision",
        choices=["auto", "fp32", "bf16"],
        default="auto",
        help="as `hdbench run --precision`: auto trains a bf16 recipe at bf16 only where the "
        "device has native bf16 (else fp32, which a run would use); fp32 / bf16 force one",
    )
    parser.add_argument("--no-train", action="store_true", help="skip the training timings")
    parser.add_argument("--no-plan", action="store_true", help="skip the planning timings")
    parser.add_argument("--out", type=Path, default=None, help="results file (JSON)")
    parser.add_argument(
        "--wait-load",
        type=float,
        default=None,
        metavar="LOAD",
        help="wait (up to 15 min) until the 1-minute load average is under LOAD before timing; "
        "the load the run began at is recorded either way",
    )
    args = parser.parse_args(argv)
    args.set, args.hd_set = dict(args.set), dict(args.hd_set)
    if args.repeats < 1 or args.train_updates < 1:
        parser.error("--repeats and --train-updates must be >= 1")
    out = args.out or REPO / "results" / "table6_wallclock" / f"{variant_name(args)}.json"
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)

    load_before = wait_for_load(args.wait_load)
    started = datetime.now(timezone.utc)
    train_rows, plan_rows = [], []
    t_start = time.perf_counter()
    for env in args.envs:
        for label in [] if args.no_train else PLANNERS:
            rates, precision = time_training(args, env, label)
            train_rows.append(
                {"env": env, "planner": label, "s_per_100_updates": rates, "precision": precision}
            )
        if not args.no_plan:
            plan_rows += time_planning(args, env)
        print(f"[{time.perf_counter() - t_start:6.1f}s] {env} done", file=sys.stderr)
    result = {
        "command": "python bench/wallclock.py " + shlex.join(argv or sys.argv[1:]),
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "started": started.isoformat(timespec="seconds"),
        "elapsed_s": round(time.perf_counter() - t_start, 1),
        "tier": args.tier,
        "variant": variant_name(args),
        "device": args.device,
        "machine": machine(),
        "load_before": round(load_before, 2),
        "train_updates_timed": args.train_updates,
        "plan_repeats": args.repeats,
        "parallel_levels": bool(args.parallel_levels),
        "precision": args.precision,
        "overrides": args.set,
        "hd_overrides": args.hd_set,
        "train": train_rows,
        "plan": plan_rows,
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1) + "\n")
    print_tables(result)
    print(f"\nWritten {out} ({time.perf_counter() - t_start:.0f} s).")


def wait_for_load(below: float | None, timeout_s: float = 900.0) -> float:
    """The 1-minute load average, after waiting (polling every 5 s, at most `timeout_s`) for it
    to fall under `below` when given; NaN where the OS has no load average."""
    if not hasattr(os, "getloadavg"):
        return float("nan")
    deadline = time.monotonic() + timeout_s
    # The reading compared is the one returned, rounded as the run records it.
    load = round(os.getloadavg()[0], 2)
    while below is not None and load >= below and time.monotonic() < deadline:
        time.sleep(5)
        load = round(os.getloadavg()[0], 2)
    if below is not None and load >= below:
        print(f"(load {load:.2f} still >= {below} after {timeout_s:.0f} s; timing anyway)")
    return load


def print_tables(result: dict) -> None:
    m = result["machine"]
    print(
        f"# Table 6 rebuilt, tier {result['tier']} ({result['variant']}): {m['cpu']}, "
        f"{m['threads']} threads, torch {m['torch']}"
    )
    if result["load_before"] >= 0.5:
        print(
            f"(warning: load average {result['load_before']:.1f} on {m['cores']} cores before "
            "the run: other jobs were running, so CPU timings are inflated)"
        )
    emulated = [r for r in result["train"] if r.get("precision", "").startswith("bf16")]
    if result["device"] == "cpu" and m.get("native_bf16") is False and emulated:
        print(
            "(warning: this CPU has no native bf16 and --precision bf16 kept it: those rows "
            "time torch's emulation, ~10x fp32; see hdbench.models.precision)"
        )
    if result["train"]:
        parallel = result["parallel_levels"]
        train = {(r["env"], r["planner"]): r["s_per_100_updates"] for r in result["train"]}
        how = "at once (max)" if parallel else "in turn (sum)"
        print("\n## Training: seconds per 100 updates\n")
        print(f"| env | Diffuser | HD high | HD low | HD levels {how} | Diffuser / HD |")
        print("|---|---|---|---|---|---|")
        for env in dict.fromkeys(r["env"] for r in result["train"]):
            d, hd = train[(env, "Diffuser")]["dense"], train[(env, "HD")]
            wall = hd_train_wall(hd, parallel)
            print(
                f"| {LABELS[env]} | {_f(d, 1)} | {_f(hd['high'], 1)} | {_f(hd['low'], 1)} "
                f"| {_f(wall, 1)} | {_ratio(d, wall)} |"
            )
    if result["plan"]:
        plan = {
            (r["env"], r["planner"], (r["sample_steps"], r.get("low_sample_steps"))): r
            for r in result["plan"]
        }
        print("\n## Planning: seconds per plan (batch 1)\n")
        print("| env | sampler | Diffuser | HD | Diffuser / HD | shapes |")
        print("|---|---|---|---|---|---|")
        for env, label, sampler in plan:
            if label != "HD":
                continue
            d, h = plan.get((env, "Diffuser", (sampler[0], None))), plan[(env, label, sampler)]
            if d is None:
                continue
            shapes = "; ".join(
                f"{r['planner']} {name} {text}"
                for r in (d, h)
                for name, text in r["shapes"].items()
            )
            print(
                f"| {LABELS[env]} | {sampler_label(*sampler)} | {_f(d['plan_s'])} "
                f"| {_f(h['plan_s'])} | {_ratio(d['plan_s'], h['plan_s'])} | {shapes} |"
            )


if __name__ == "__main__":
    main()
