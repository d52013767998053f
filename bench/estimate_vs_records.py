"""How far `hdbench estimate` is from what committed cells recorded: SD and HD on U-Maze, seed 1
of table1_maze2d (trained from scratch with one torch thread; their records hold the training
and evaluation seconds), estimated now on this machine from 20 timed updates.

Run: `.venv/bin/python bench/estimate_vs_records.py [--updates 20]`. Prints a Markdown table.
Not a test: both sides are timings (the records were made beside other jobs, the estimate on
the machine as it is now), so their ratio moves with the load; read it with the load it prints.
"""

from __future__ import annotations

import argparse
import json
import os

import torch

from hdbench.estimate import estimate, totals
from hdbench.paths import project_root
from hdbench.suites import load_suite


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=20)
    args = parser.parse_args()
    torch.set_num_threads(1)
    loaded = load_suite("table1_maze2d")
    picked = dict(only=["SD", "HD"], seeds=[1], envs=["maze2d-umaze"])
    load_before = os.getloadavg()[0]
    rows, _ = estimate(loaded, ignore_finished=True, updates=args.updates, **picked)
    root = project_root() / "results" / loaded.name / "cells"
    recorded = 0.0
    for row in rows:
        record = json.loads((root / f"{row.cell.key}.json").read_text())
        recorded += record["train_seconds"] + record["eval_seconds"]
    estimated_h, recorded_h = totals(rows)["hours"], recorded / 3600
    print(f"1-minute load before timing: {load_before:.2f} on {os.cpu_count()} cores\n")
    print("| cells | estimated h (now) | recorded h | estimated / recorded |")
    print("|---|---|---|---|")
    print(
        f"| SD, HD / maze2d-umaze / seed 1 | {estimated_h:.3f} | {recorded_h:.3f} | "
        f"{estimated_h / recorded_h:.2f} |"
    )


if __name__ == "__main__":
    main()
