"""Rebuild the paper's Table 6 (wall-clock, HD vs Diffuser on Maze2D U / M / L) on this machine.

For each maze, hdbench's own planners are built with the paper's shapes (Appendix, "Wall-clock
time H value"): Diffuser H 128 / 256 / 384 with T 64 / 256 / 256; HD's high level spans 120 / 255 /
390 steps with K = 15 (8 / 17 / 26 subgoals, same T as Diffuser), its low level 16 steps with the
official HD code's T = 128. Then it measures

  training  seconds per 100 updates of each component, through the real training path
            (`Planner.fit` -> `Component.fit` -> `Trainer`: batch gather, normalisation, autocast,
            backward, Adam, EMA) on a tiny synthetic episode. The Trainer leaves its first 5
            updates out of the timing (warm-up); `--train-updates` more are timed.
  planning  seconds per `plan` call for one start/goal (open loop: Diffuser's whole H-step plan;
            HD's subgoals plus all low-level segments in one batch) with random-init weights,
            via `planner.plan_timing`, after one warm-up call; median of `--repeats` calls.

The paper measured on one NVIDIA RTX 8000 GPU; its numbers are read from the paper's tex and
printed in columns labelled "paper". The paper trains HD's two levels in parallel; we train them
one after another and print each level and their sum.

Usage:
  .venv/bin/python bench/wallclock.py                          # U/M/L, paper shapes (~2-4 min)
  .venv/bin/python bench/wallclock.py --mazes umaze --repeats 1 --train-updates 1   # quick check
  .venv/bin/python bench/wallclock.py --T 32 --low-T 32 --bf16  # a cheaper CPU recipe
Flags: --mazes, --repeats, --train-updates, --T (every model), --low-T (HD low level only),
--low-dim-mults, --grad-accumulate (paper recipe: 2), --bf16, --sample-steps (DDIM), --threads,
--device, --paper.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

# The Trainer's progress bars would interleave with the table; tqdm reads this at import time.
os.environ.setdefault("TQDM_DISABLE", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402

from hdbench.data.minari_io import Episode  # noqa: E402
from hdbench.families.maze.controllers import goal_observation  # noqa: E402
from hdbench.families.maze.env import get_maze  # noqa: E402
from hdbench.models.normalize import LimitsNormalizer  # noqa: E402
from hdbench.planners import build  # noqa: E402
from hdbench.planners.config import PlannerConfig  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
PAPER_NAME = "hierarchical-diffuser-iclr2024.tex"
PAPER_CANDIDATES = [
    REPO / "shared" / "paper" / PAPER_NAME,
    REPO.parent / "shared" / "paper" / PAPER_NAME,
    Path("/work/shared/paper") / PAPER_NAME,
]
MAZE_LABELS = {"umaze": "U-Maze", "medium": "Medium", "large": "Large"}
# Paper shapes. Diffuser: (H, T) from jannerm/diffuser config/maze2d.py. HD: high-level span in
# dense steps (Appendix "Wall-clock time H value"), high T as Diffuser's.
SHAPES = {
    "umaze": {"diffuser": (128, 64), "hd": (120, 64)},
    "medium": {"diffuser": (256, 256), "hd": (255, 256)},
    "large": {"diffuser": (384, 256), "hd": (390, 256)},
}
K = 15
OBS_DIM, ACT_DIM = 4, 2
MAX_SPEED = 5.23  # PointMaze clips |v| at about this (the generated data's range)


# ---- the paper's numbers ---------------------------------------------------------------------
@dataclass
class PaperRow:
    train: dict[str, float]  # maze -> s / 100 updates
    plan: dict[str, float]  # maze -> s / plan


def read_paper_table6(path: Path | None) -> dict[str, PaperRow] | None:
    """{'HD': PaperRow, 'Diffuser': PaperRow} from the tex's wall-clock table, or None."""
    candidates = [path] if path else PAPER_CANDIDATES
    tex_path = next((p for p in candidates if p is not None and p.is_file()), None)
    if tex_path is None:
        return None
    tex = tex_path.read_text(encoding="utf-8", errors="replace")
    label = tex.find(r"\label{wall-clock}")
    begin = tex.rfind(r"\begin{tabular}", 0, label)
    end = tex.find(r"\end{tabular}", begin)
    if label < 0 or begin < 0 or end < 0:
        return None
    rows: dict[str, PaperRow] = {}
    for line in tex[begin:end].splitlines():
        cells = [c.strip() for c in line.replace(r"\\", "").split("&")]
        name = cells[0]
        if name not in ("HD", "Diffuser") or len(cells) < 9:
            continue
        # A cell may be "\multicolumn{1}{r}{\textbf{8.0}}": its value is the last number in it.
        values = [float(re.findall(r"\d+(?:\.\d+)?", c)[-1]) for c in cells[1:9]]
        mazes = ("umaze", "medium", "large")  # then MuJoCo (Hopper), not rebuilt here
        rows[name] = PaperRow(
            train=dict(zip(mazes, values[0:3], strict=True)),
            plan=dict(zip(mazes, values[4:7], strict=True)),
        )
    return rows if {"HD", "Diffuser"} <= rows.keys() else None


# ---- inputs ----------------------------------------------------------------------------------
def synthetic_episode(maze: str, length: int, seed: int = 0) -> Episode:
    """One random-walk episode inside the maze's bounds (content is irrelevant for timing)."""
    spec = get_maze(maze)
    rng = np.random.default_rng(seed)
    half = np.array([spec.cols / 2, spec.rows / 2])
    pos = np.clip(np.cumsum(rng.normal(0, 0.05, (length + 1, 2)), axis=0), -half, half)
    vel = rng.uniform(-MAX_SPEED, MAX_SPEED, (length + 1, 2))
    return Episode(
        observations=np.concatenate([pos, vel], axis=1).astype(np.float32),
        actions=rng.uniform(-1, 1, (length, ACT_DIM)).astype(np.float32),
        rewards=np.zeros(length, dtype=np.float32),
    )


def start_and_goal(maze: str) -> tuple[np.ndarray, np.ndarray]:
    """(1, 4) start at rest in the free cell farthest from D4RL's goal cell; (1, 4) goal at rest."""
    spec = get_maze(maze)
    cells = spec.free_cells
    far = cells[np.abs(cells - np.asarray(spec.goal_cell)).sum(axis=1).argmax()]
    start = np.zeros((1, OBS_DIM), dtype=np.float32)
    start[0, :2] = spec.cell_to_xy(far)
    return start, goal_observation(spec.cell_to_xy(np.asarray(spec.goal_cell))[None])


def maze_normalizer(maze: str, feature_dim: int) -> LimitsNormalizer:
    """Limits for [x, y, vx, vy, actions...] of a maze (what `fit` would find on its data)."""
    spec = get_maze(maze)
    obs_hi = np.array([spec.cols / 2, spec.rows / 2, MAX_SPEED, MAX_SPEED], dtype=np.float32)
    n_act = feature_dim - OBS_DIM
    hi = np.concatenate([obs_hi, np.ones(n_act, dtype=np.float32)])
    return LimitsNormalizer(-hi, hi)


# ---- measurements ----------------------------------------------------------------------------
def planner_config(args, maze: str, kind: str, train_steps: int) -> PlannerConfig:
    horizon, T = SHAPES[maze][kind]
    if args.T is not None:
        T = args.T
    low_T = args.low_T if args.low_T is not None else (args.T if args.T is not None else 128)
    return PlannerConfig(
        planner=kind,
        horizon=horizon,
        K=K,
        n_diffusion_steps=T,
        low_n_diffusion_steps=low_T,
        dim=32,
        dim_mults=(1, 4, 8),
        low_dim_mults=tuple(args.low_dim_mults),
        kernel_size=5,
        batch_size=32,
        grad_accumulate=args.grad_accumulate,
        train_steps=train_steps,
        checkpoint_every=10**9,
        bf16=args.bf16,
        sample_steps=args.sample_steps,
    )


WARMUP_UPDATES = 5  # hdbench.models.trainer.Trainer leaves its first 5 updates out of timing


def time_training(args, maze: str, kind: str) -> dict[str, float]:
    """Component name -> seconds per 100 updates, measured by hdbench's own Trainer."""
    config = planner_config(args, maze, kind, WARMUP_UPDATES + args.train_updates)
    planner = build(config, obs_dim=OBS_DIM, act_dim=ACT_DIM, device=args.device)
    span = max(c.spec.span for c in planner.components.values())
    episode = synthetic_episode(maze, span + 64)
    with tempfile.TemporaryDirectory(prefix="hdbench-wallclock-") as root:
        report = planner.fit([episode], Path(root))
    return {name: r["sec_per_100_updates"] for name, r in report.components.items()}


def time_planning(args, maze: str, kind: str) -> tuple[float, dict[str, str]]:
    """(median seconds per plan for one start/goal, component shapes) with random-init weights."""
    config = planner_config(args, maze, kind, 1)
    planner = build(config, obs_dim=OBS_DIM, act_dim=ACT_DIM, device=args.device)
    shapes = {}
    for name, component in planner.components.items():
        component.normalizer = maze_normalizer(maze, component.spec.feature_dim)
        component.diffusion.eval()
        s = component.spec
        shapes[name] = f"{s.length}x{s.feature_dim} T{s.n_diffusion_steps}"
    if "high" in planner.components and "low" in planner.components:
        n_segments = planner.components["high"].spec.length - 1
        shapes["low"] += f" ({n_segments} segments in one batch)"
    starts, goals = start_and_goal(maze)
    timings = planner.plan_timing(starts, goals, batch_sizes=(1,) * args.repeats)
    return statistics.median(t.seconds for t in timings), shapes


# ---- report ----------------------------------------------------------------------------------
def _f(x: float | None, digits: int = 2) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{digits}f}"


def _ratio(a: float | None, b: float | None) -> str:
    if a is None or b is None or not (np.isfinite(a) and np.isfinite(b)) or b <= 0:
        return "n/a"
    return f"{a / b:.1f}x"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        description="Rebuild the paper's Table 6 (wall-clock, HD vs Diffuser) here.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=__doc__,
    )
    parser.add_argument("--mazes", nargs="+", choices=list(SHAPES), default=list(SHAPES))
    parser.add_argument("--repeats", type=int, default=3, help="timed plan calls (median)")
    parser.add_argument(
        "--train-updates", type=int, default=5, help="timed updates per component after warm-up"
    )
    parser.add_argument("--T", type=int, default=None, help="diffusion steps for every model")
    parser.add_argument(
        "--low-T",
        type=int,
        default=None,
        help="HD low level's T (default: --T if given, else 128 as in the official HD code)",
    )
    parser.add_argument(
        "--low-dim-mults",
        type=lambda s: [int(m) for m in s.split(",")],
        default=[1, 4, 8],
        help="HD low level's U-Net, e.g. 1,2,4 (default 1,4,8 as the official HD code)",
    )
    parser.add_argument(
        "--grad-accumulate", type=int, default=2, help="batches per update (paper recipe: 2)"
    )
    parser.add_argument("--bf16", action="store_true", help="bf16 autocast in training")
    parser.add_argument(
        "--sample-steps",
        type=int,
        default=None,
        help="plan with DDIM over this many timesteps (default: DDPM over all T)",
    )
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--no-train", action="store_true", help="skip the training timings")
    parser.add_argument("--no-plan", action="store_true", help="skip the planning timings")
    parser.add_argument("--paper", type=Path, default=None, help="path to the paper's .tex")
    args = parser.parse_args(argv)
    if args.repeats < 1 or args.train_updates < 1:
        parser.error("--repeats and --train-updates must be >= 1")
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)

    paper = read_paper_table6(args.paper)
    load_before = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    train: dict[str, dict[str, dict[str, float]]] = {}
    plan: dict[str, dict[str, float]] = {}
    shapes: dict[str, dict[str, dict[str, str]]] = {}
    t_start = time.perf_counter()
    for maze in args.mazes:
        train[maze], plan[maze], shapes[maze] = {}, {}, {}
        for kind in ("diffuser", "hd"):
            if not args.no_train:
                train[maze][kind] = time_training(args, maze, kind)
            if not args.no_plan:
                plan[maze][kind], shapes[maze][kind] = time_planning(args, maze, kind)
            print(f"[{time.perf_counter() - t_start:6.1f}s] {maze} {kind} done", file=sys.stderr)

    device = args.device if args.device != "cpu" else f"cpu, {args.threads} threads"
    print(
        f"# Table 6 rebuilt: hdbench planners on {device}, torch {torch.__version__}"
        f"{', bf16 autocast' if args.bf16 else ', fp32'}"
    )
    cores = os.cpu_count() or 1
    if load_before >= 0.5:
        print(
            f"(warning: load average {load_before:.1f} on {cores} cores before the run: other "
            "jobs were running, so CPU timings are inflated, small models the most)"
        )
    if args.bf16 and args.device != "cpu":
        print("(note: hdbench's Trainer autocasts on 'cpu' only, so --bf16 has no effect here)")
    print()
    print(
        f"Training: batch 32 x {args.grad_accumulate} accumulated per update, "
        f"{args.train_updates} timed updates after {WARMUP_UPDATES} warm-up. "
        f"Planning: one start/goal, random-init weights, median of {args.repeats} after a warm-up"
        + (f", DDIM over {args.sample_steps} steps." if args.sample_steps else ", DDPM.")
    )
    if paper is None:
        print("Paper values: not found (pass --paper PATH to the tex); shown as n/a.")
    else:
        print("Columns marked *paper* are the paper's Table 6 (one NVIDIA RTX 8000 GPU).")
    print()

    def paper_value(row: str, table: str, maze: str) -> float | None:
        return None if paper is None else getattr(paper[row], table)[maze]

    if not args.no_train:
        print("## Training: seconds per 100 updates")
        print()
        print(
            "| maze | Diffuser | HD high | HD low | HD high+low | Diffuser / HD "
            "| *paper* Diffuser | *paper* HD | *paper* Diffuser / HD |"
        )
        print("|---|---|---|---|---|---|---|---|---|")
        for maze in args.mazes:
            d = train[maze]["diffuser"]["dense"]
            hi, lo = train[maze]["hd"]["high"], train[maze]["hd"]["low"]
            hd = hi + lo
            pd_, ph = paper_value("Diffuser", "train", maze), paper_value("HD", "train", maze)
            print(
                f"| {MAZE_LABELS[maze]} | {_f(d, 1)} | {_f(hi, 1)} | {_f(lo, 1)} | {_f(hd, 1)} "
                f"| {_ratio(d, hd)} | {_f(pd_, 1)} | {_f(ph, 1)} | {_ratio(pd_, ph)} |"
            )
        print()
        print(
            "HD high+low: the levels trained one after another (the paper trains them in "
            "parallel, where max(high, low) is the comparable figure)."
        )
        print()
    if not args.no_plan:
        print("## Planning: seconds per plan (batch 1)")
        print()
        print(
            "| maze | Diffuser | HD | Diffuser / HD | *paper* Diffuser | *paper* HD "
            "| *paper* Diffuser / HD | shapes (points x features, T) |"
        )
        print("|---|---|---|---|---|---|---|---|")
        for maze in args.mazes:
            d, h = plan[maze]["diffuser"], plan[maze]["hd"]
            pd_, ph = paper_value("Diffuser", "plan", maze), paper_value("HD", "plan", maze)
            s = shapes[maze]
            hd_shapes = f"HD high {s['hd']['high']}, low {s['hd']['low']}"
            shape_text = f"Diffuser {s['diffuser']['dense']}; {hd_shapes}"
            print(
                f"| {MAZE_LABELS[maze]} | {_f(d)} | {_f(h)} | {_ratio(d, h)} | {_f(pd_, 1)} "
                f"| {_f(ph, 1)} | {_ratio(pd_, ph)} | {shape_text} |"
            )
        print()
    print(f"Total {time.perf_counter() - t_start:.0f} s.")


if __name__ == "__main__":
    main()
