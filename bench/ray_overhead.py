"""Wall time of a 4-cell smoke suite (Diffuser and HD on U-Maze, 2 seeds, 100 updates) run by the
local executor and by the Ray executor (a local Ray instance started and stopped for the run),
and whether both give the same episodes. Uses temporary folders; touches nothing in the project.

Usage: .venv/bin/python bench/ray_overhead.py
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

SUITE = """\
name: ray4
tier: smoke
envs: [maze2d-umaze]
seeds: [0, 1]
episodes: 10
eval_checkpoints: [1.0]
dataset_steps: 3000
baselines:
  - {label: Diffuser, planner: diffuser, overrides: {train_steps: 100, checkpoint_every: 50}}
  - {label: HD, planner: hd, overrides: {train_steps: 100, checkpoint_every: 50}}
"""


def main() -> None:
    root = Path(tempfile.mkdtemp(prefix="hdbench-ray-"))
    os.environ["MINARI_DATASETS_PATH"] = str(root / "minari")
    import pandas as pd
    import torch

    from hdbench.executors import make_executor
    from hdbench.families.maze.datasets import generate_dataset
    from hdbench.runner import Runner
    from hdbench.suites import load_suite
    from hdbench.tracking import Tracker

    generate_dataset("maze2d-umaze", tier="smoke", steps=3000, progress=False)  # shared, once
    (root / "ray4.yaml").write_text(SUITE)
    loaded = load_suite(root / "ray4.yaml")
    torch.set_num_threads(1)

    def runner(name: str) -> Runner:
        return Runner(
            loaded,
            results_dir=root / name / "results",
            model_root=root / name / "models",
            tracker=Tracker(enabled=False),
            progress=False,
            echo=lambda msg: None,
        )

    rows = []
    for name, executor in (
        ("local", make_executor("local")),
        (
            "ray (cold: cluster start and worker imports included)",
            make_executor("ray", cpus_per_cell=1, echo=lambda msg: None),
        ),
    ):
        t0 = time.perf_counter()
        summary = executor.run(runner(name.split()[0]))
        rows.append((name, time.perf_counter() - t0, len(summary.finished)))

    def episodes(name: str) -> pd.DataFrame:
        df = pd.read_csv(root / name / "results" / "episodes.csv")
        return df.sort_values(["cell_key", "updates", "episode"]).reset_index(drop=True)

    print("| executor | wall s | cells finished |")
    print("|---|---|---|")
    for name, seconds, finished in rows:
        print(f"| {name} | {seconds:.1f} | {finished} |")
    print(f"\nepisodes equal: {episodes('local').equals(episodes('ray'))}")


if __name__ == "__main__":
    main()
