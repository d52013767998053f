"""`hdbench estimate SUITE`: the table and total before anything trains, and `total_hours` for
`hdbench run` to print the same total (and ask past `RUN_CONFIRM_HOURS`)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from hdbench.estimate import paper
from hdbench.estimate.table import CellCost, Timings, cost_table, totals
from hdbench.estimate.work import cell_work, finished_keys, with_tier

# Past this many hours on this machine `hdbench run` asks for --yes when interactive: more
# than a working day is where a wrong tier or a missing --only costs a day, not a coffee.
RUN_CONFIRM_HOURS = 8.0


def _cells(loaded, only, seeds, envs):
    """The cells `hdbench run` would visit with the same filters (Runner.cells' rules)."""
    from hdbench.runner import Runner
    from hdbench.tracking import Tracker

    runner = Runner(loaded, only=only, seeds=seeds, envs=envs, tracker=Tracker(enabled=False))
    # At the precision the run would train each cell at (a bf16 recipe at fp32 on a CPU that
    # emulates bf16), so its timing and its finished state are those of the cell that runs.
    return [runner.at_precision(cell) for cell in runner.cells()]


def costs(
    loaded,
    *,
    tier: str | None = None,
    only: list[str] | None = None,
    seeds: list[int] | None = None,
    envs: list[str] | None = None,
    results_dir: Path | None = None,
    ignore_finished: bool = False,
    device: str = "cpu",
    updates: int | None = None,
    timings: Timings | None = None,
    echo=None,
) -> tuple[list[CellCost], Timings, list]:
    """`estimate`'s cost table and timings, and for the same unfinished cells the learner runs
    their missing data need (`data.data_costs`)."""
    from hdbench.estimate.data import data_costs
    from hdbench.estimate.timing import DEFAULT_UPDATES, measure

    loaded = with_tier(loaded, tier)
    cells = _cells(loaded, only, seeds, envs)
    done = set() if ignore_finished else finished_keys(loaded, cells, results_dir)
    works = [cell_work(c, c.key in done, refused(c, device)) for c in cells]
    if timings is None:
        timings = (
            Timings()
            if device is None
            else measure(cells, works, updates=updates or DEFAULT_UPDATES, device=device, echo=echo)
        )
    return cost_table(works, timings), timings, data_costs(cells, done)


def estimate(loaded, **kwargs) -> tuple[list[CellCost], Timings]:
    """The suite's (at `tier`) cost table and the timings behind it; keywords as `costs`'s.
    `timings` given: nothing is timed (device None: only the paper's GPU column)."""
    rows, timings, _ = costs(loaded, **kwargs)
    return rows, timings


def refused(cell, device: str | None) -> str:
    """Why `hdbench run` refuses `cell` before training on `device` ('' when it does not): a
    bf16 recipe on a CPU that emulates bf16 (Runner._check_precision; --slow-bf16 runs it)."""
    if cell.config is None or not cell.config.bf16 or not str(device or "cpu").startswith("cpu"):
        return ""
    from hdbench.models.precision import native_bf16

    if native_bf16("cpu") is not False:
        return ""
    return "refused: bf16 emulated on this CPU (run --slow-bf16: ~10x fp32)"


def total_hours(loaded, **kwargs) -> float:
    """The hours `hdbench run` with the same filters would take on this machine (training and
    evaluation of the unfinished cells, shared models once, and the learner runs their missing
    data need); keywords as `estimate`'s."""
    from hdbench.estimate.data import data_hours

    rows, _, data = costs(loaded, **kwargs)
    return totals(rows)["hours"] + data_hours(data)


def _h(x: float | None) -> str:
    return "n/a" if x is None else f"{x:.2f}" if x < 100 else f"{x:,.0f}"


def render(name: str, tier: str, rows: list[CellCost], device: str | None) -> str:
    """The table as markdown, its total, and how the GPU column is derived."""
    here = f"{device} here" if device else "here (not timed)"
    lines = [
        f"# {name} at tier {tier}: hours {here} and at the paper's GPU rates",
        "",
        f"| cell | updates | train h ({device or '-'}) | eval h | paper GPU train h "
        "| paper GPU eval h | status |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        c = r.cell
        names = "+".join(m.name for m in c.models if m.name not in r.shared) or "-"
        if r.shared:
            names += f"; {'+'.join(r.shared)} shared"
        lines.append(
            f"| {c.label} / {c.env} / seed {c.seed} ({names}) | {r.updates:,} | {_h(r.train_h)} "
            f"| {_h(r.eval_h)} | {_h(r.gpu_train_h)} | {_h(r.gpu_eval_h)} | {r.status} |"
        )
    t = totals(rows)
    n_done = sum(r.status == "finished" for r in rows)
    lines += [
        "",
        f"Total: {int(t['updates']):,} updates; {_h(t['hours'])} h {here} "
        f"(train {_h(t['train_h'])}, eval {_h(t['eval_h'])}); {_h(t['gpu_hours'])} GPU-hours "
        f"at the paper's rates (train {_h(t['gpu_train_h'])}, eval {_h(t['gpu_eval_h'])}); "
        f"{n_done} of {len(rows)} cells finished (counted 0).",
        "Shared models (same component key) are counted once, in the first cell that trains "
        "them; reference policies are not timed; J's training is not counted.",
        paper.MAPPING,
    ]
    return "\n".join(lines)


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register `estimate` on a CLI's subparsers; its handler is `main`."""
    parser = subparsers.add_parser(
        "estimate",
        help="per cell and in total: updates, training and evaluation hours, before a run",
        description="What a suite will cost before it runs: per cell, the updates still to "
        "train and the hours of training and evaluation on this machine (from a few timed "
        "updates and plans of each model shape), beside the hours at the paper's Table 6 GPU "
        "rates. Finished cells cost 0; models shared between cells are counted once.",
    )
    configure(parser)
    parser.set_defaults(func=main)
    return parser


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("suite", help="suite name or path")
    parser.add_argument("--tier", default=None, help="smoke | cpu | paper (default: the suite's)")
    parser.add_argument(
        "--device",
        default="cpu",
        help="where to time (cpu, cuda); 'none': only the paper's GPU column",
    )
    parser.add_argument("--only", nargs="+", default=None, help="baseline labels")
    parser.add_argument("--seeds", nargs="+", type=int, default=None)
    parser.add_argument("--envs", nargs="+", default=None)
    parser.add_argument("--updates", type=int, default=None, help="timed updates per shape")
    parser.add_argument(
        "--threads",
        type=int,
        default=int(os.environ.get("HDBENCH_THREADS", "0")) or None,
        help="torch threads to time with (default: $HDBENCH_THREADS, else torch's; as `run`)",
    )
    parser.add_argument("--results-dir", type=Path, default=None)
    parser.add_argument(
        "--ignore-finished", action="store_true", help="cost finished cells as if not run"
    )
    parser.add_argument(
        "--save",
        action="store_true",
        help="also write the unfinished cells' costs into results/<suite>/estimate.csv, which "
        "the suite's report shows beside each cell it lacks, with the command that computes it",
    )


def main(args: argparse.Namespace) -> int:
    """Print the estimate of `args.suite`; 0 on success, 2 on a bad suite or tier."""
    from hdbench.errors import HdbenchError
    from hdbench.suites import load_suite

    # The Trainer's progress bars would interleave with the table; tqdm reads this on import.
    os.environ.setdefault("TQDM_DISABLE", "1")
    device = None if str(args.device).lower() == "none" else args.device
    try:
        loaded = load_suite(args.suite, missing_data_ok=True)
        if device and device.startswith("cuda"):
            import torch

            if not torch.cuda.is_available():
                print("no CUDA device here: only the paper's GPU column", file=sys.stderr)
                device = None
        if args.threads:
            import torch

            torch.set_num_threads(args.threads)
        rows, _, data = costs(
            loaded,
            tier=args.tier,
            only=args.only,
            seeds=args.seeds,
            envs=args.envs,
            results_dir=args.results_dir,
            ignore_finished=args.ignore_finished,
            device=device,
            updates=args.updates,
            echo=lambda line: print(line, file=sys.stderr),
        )
    except HdbenchError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(render(loaded.name, args.tier or loaded.suite.tier, rows, device))
    if data:
        from hdbench.estimate.data import data_hours
        from hdbench.estimate.data import render as render_data

        print("\n".join(render_data(data)))
        print(f"Data total: {data_hours(data):.2f} h here, before the cells above.")
    if device == "cpu" and hasattr(os, "getloadavg"):
        import torch

        print(
            f"(timed with {torch.get_num_threads()} torch threads, 1-minute load "
            f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores: a busy machine inflates them)"
        )
    if args.save:
        if args.tier not in (None, loaded.suite.tier) or args.ignore_finished:
            print("error: --save keeps the suite's own tier and finished cells", file=sys.stderr)
            return 2
        import torch

        from hdbench.estimate.saved import save, suite_arg
        from hdbench.paths import suite_folder

        where = Path(args.results_dir or suite_folder("results", loaded.name))
        path = save(rows, where, suite_arg(loaded.path), device or "none", torch.get_num_threads())
        print(f"estimate: {path}")
    return 0
