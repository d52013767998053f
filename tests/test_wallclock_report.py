"""The Table 6 report: HD's training wall-clock (max of levels at once, sum in turn), the
ratios, the paper's values and the scores each recipe reaches, from results files alone."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from hdbench.report import wallclock


def _run(tmp: Path, name: str, parallel: bool, tier: str = "cpu", **machine: bool | None) -> None:
    folder = tmp / "results" / wallclock.NAME
    folder.mkdir(parents=True, exist_ok=True)
    result = {
        "command": f"python bench/wallclock.py --tier {tier}",
        "date": "2026-12-13T00:00:00+00:00",
        "tier": tier,
        "variant": name,
        "device": "cpu",
        "machine": {"cpu": "Test CPU", "cores": 2, "torch": "x", "threads": 2, **machine},
        "load_before": 0.1,
        "parallel_levels": parallel,
        "train": [
            {"env": "large", "planner": "Diffuser", "s_per_100_updates": {"dense": 60.0}},
            {"env": "large", "planner": "HD", "s_per_100_updates": {"high": 10.0, "low": 5.0}},
        ],
        "plan": [
            {"env": "large", "planner": "Diffuser", "sample_steps": None, "plan_s": 0.6,
             "shapes": {"dense": "384x6 DDPM 64"}},
            {"env": "large", "planner": "HD", "sample_steps": None, "plan_s": 0.5,
             "shapes": {"high": "26x4 DDPM 64", "low": "16x6 DDPM 32"}},
            {"env": "large", "planner": "Diffuser", "sample_steps": 16, "plan_s": 0.2,
             "shapes": {"dense": "384x6 DDIM 16"}},
            {"env": "large", "planner": "HD", "sample_steps": 16, "plan_s": 0.15,
             "shapes": {"high": "26x4 DDIM 16", "low": "16x6 DDIM 16"},
             "model": {"dim_mults": [1, 4, 8], "horizon": 390}},
            {"env": "large", "planner": "HD", "sample_steps": 16, "low_sample_steps": 4,
             "plan_s": 0.1, "shapes": {"high": "26x4 DDIM 16", "low": "16x6 DDIM 4"}},
        ],
    }  # fmt: skip
    (folder / f"{name}.json").write_text(json.dumps(result))


def _latency_results(tmp: Path, suite: str = wallclock.SCORE_SUITE, shift: float = 0.0) -> None:
    """Two finished HD DDIM 16 cells on Large: the timed network (scores 100 and 110, plus
    `shift`) and one with a smaller high level (score 50)."""
    root = tmp / "results" / suite
    root.mkdir(parents=True)
    cells, eps = [], []
    timed = [100.0 + shift, 110.0 + shift]
    for key, mults, scores in (("k2", "[1, 2, 4]", [50.0]), ("k1", "[1, 4, 8]", timed)):
        cell = {"key": key, "status": "finished", "kind": "planner", "tier": "cpu"}
        cell.update(env="maze2d-large", planner="hd", label=f"HD {key}", cfg_sample_steps=16)
        cells.append({**cell, "cfg_dim_mults": mults, "cfg_horizon": 390})
        eps.append(pd.DataFrame({"cell_key": key, "updates": 8000, "score": scores}))
    eps.append(pd.DataFrame({"cell_key": "k1", "updates": [4000], "score": [0.0]}))
    pd.DataFrame(cells).to_csv(root / "cells.csv", index=False)
    pd.concat(eps).to_csv(root / "episodes.csv", index=False)


def test_hd_wall_clock_is_the_slower_level_at_once_and_the_sum_in_turn(tmp_path) -> None:
    _run(tmp_path, "a-cpu-parallel", parallel=True)
    _run(tmp_path, "b-cpu", parallel=False)
    readme = wallclock.render(tmp_path / "results", tmp_path / "out", tmp_path / "suites")
    train = pd.read_csv(tmp_path / "out" / "train.csv")
    at_once, in_turn = train.iloc[0], train.iloc[1]
    assert at_once["HD"] == 10.0 and at_once["Diffuser / HD"] == pytest.approx(6.0)
    assert in_turn["HD"] == 15.0 and in_turn["Diffuser / HD"] == pytest.approx(4.0)
    # The paper's Large row, from the packaged data file.
    assert at_once["paper Diffuser"] == 119.7 and at_once["paper HD"] == 8.6
    text = readme.read_text()
    assert "Test CPU" in text and "python bench/wallclock.py --tier cpu" in text


def test_plan_rows_compare_same_sampler_and_diffuser_as_trained(tmp_path) -> None:
    _run(tmp_path, "cpu-parallel", parallel=True)
    _latency_results(tmp_path)
    wallclock.render(tmp_path / "results", tmp_path / "out", tmp_path / "suites")
    plan = pd.read_csv(tmp_path / "out" / "plan.csv").set_index("sampler")
    assert plan.loc["DDIM 16", "Diffuser / HD"] == pytest.approx(0.2 / 0.15)
    assert plan.loc["DDIM 16", "Diffuser DDPM / HD"] == pytest.approx(0.6 / 0.15)
    # Fewer low-level steps: compared with Diffuser's DDIM 16 (it has no low level).
    assert plan.loc["DDIM 16, low 4", "Diffuser / HD"] == pytest.approx(0.2 / 0.1)
    # Scores: the cell with the timed network only, its final checkpoint's episodes (mean 105,
    # s.e. 5); absent cells say so.
    assert plan.loc["DDIM 16", "HD score"] == "105.0 ± 5.0"
    assert plan.loc["DDPM", "HD score"] == "not evaluated"
    # No 32k suite results here: the 32k column says so rather than repeating the 8k score.
    assert plan.loc["DDIM 16", "HD score 32k"] == "not evaluated"
    # The paper measured DDPM only: no paper seconds beside a DDIM row.
    assert pd.isna(plan.loc["DDIM 16", "paper HD s"]) and plan.loc["DDPM", "paper HD s"] == 3.3


def test_the_machine_column_says_whether_the_cpu_has_native_bf16(tmp_path) -> None:
    # Without it a bf16 recipe's rows time torch's emulation; runs from before the field say
    # nothing of it.
    _run(tmp_path, "a-cpu", parallel=False, native_bf16=False)
    _run(tmp_path, "b-cpu", parallel=False, native_bf16=True)
    _run(tmp_path, "c-cpu", parallel=False)
    text = wallclock.render(tmp_path / "results", tmp_path / "out", tmp_path / "suites").read_text()
    rows = {line.split(" | ")[0]: line for line in text.splitlines() if "Test CPU" in line}
    assert "Test CPU, native bf16: no (2 cores)" in rows["| a-cpu"]
    assert "Test CPU, native bf16: yes (2 cores)" in rows["| b-cpu"]
    assert "| Test CPU (2 cores)" in rows["| c-cpu"]


def test_no_results_is_a_clear_error(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match="bench/wallclock.py"):
        wallclock.render(tmp_path / "results", tmp_path / "out", tmp_path / "suites")


def test_the_32k_column_reads_the_longer_trained_suite(tmp_path) -> None:
    _run(tmp_path, "cpu-parallel", parallel=True)
    _latency_results(tmp_path)
    _latency_results(tmp_path, wallclock.SCORE_SUITE_32K, shift=20.0)
    wallclock.render(tmp_path / "results", tmp_path / "out", tmp_path / "suites")
    plan = pd.read_csv(tmp_path / "out" / "plan.csv").set_index("sampler")
    assert plan.loc["DDIM 16", "HD score"] == "105.0 ± 5.0"
    assert plan.loc["DDIM 16", "HD score 32k"] == "125.0 ± 5.0"


def test_paper_tier_cost_is_the_tiers_budget_at_the_papers_rates():
    from hdbench.paths import project_root
    from hdbench.suites.tiers import load_tiers

    paper = {
        "train_s_per_100_updates": {
            "Diffuser": {"umaze": 20.0, "medium": 30.0, "large": 40.0, "hopper": 36.0},
            "HD": {"umaze": 10.0, "medium": 10.0, "large": 10.0, "hopper": 18.0},
        },
        "plan_s": {
            "Diffuser": {"umaze": 1.0, "medium": 2.0, "large": 3.0, "hopper": 1.8},
            "HD": {"umaze": 0.5, "medium": 0.5, "large": 0.5, "hopper": 0.9},
        },
    }
    cost = wallclock.paper_tier_cost(paper, load_tiers(project_root() / "suites" / "tiers.yaml"))
    assert len(cost) == 8
    hopper = cost[(cost.env == "Hopper") & (cost.planner == "Diffuser")].iloc[0]
    # The locomotion paper tier: 1M updates, re-planning at every one of 1000 steps, 15 episodes.
    assert hopper["updates"] == 1_000_000 and hopper["plans per episode"] == 1000
    assert hopper["GPU-hours to train"] == pytest.approx(1e6 / 100 * 36.0 / 3600)
    assert hopper["GPU-hours per cell's evaluation (at most)"] == pytest.approx(
        1.8 * 1000 * hopper["episodes per cell"] / 3600
    )
    umaze = cost[(cost.env == "U-Maze") & (cost.planner == "HD")].iloc[0]
    # Maze2D plans open loop: one plan per episode.
    assert umaze["plans per episode"] == 1 and umaze["updates"] == 2_000_000


def _summary(text: str) -> list[str]:
    """The README's Summary lines, up to the next section."""
    section = text.split("## Summary", 1)[1].split("\n## ", 1)[0]
    return [line for line in section.splitlines() if line]


def test_summary_lists_each_env_with_ours_and_the_papers_speed_up(tmp_path) -> None:
    _run(tmp_path, "a-cpu-parallel", parallel=True)
    _run(tmp_path, "b-paper", parallel=True, tier="paper")
    text = wallclock.render(tmp_path / "results", tmp_path / "out", tmp_path / "suites").read_text()
    lines = [line for line in _summary(text) if line.startswith("- **")]
    # One line per env the runs timed (here Large only), training and planning both.
    assert lines == [
        "- **Large**: training ours 6.0x over 2 runs (6.0x with the paper's recipe), the "
        "paper's 13.9x; planning ours 1.2x over 2 runs (1.2x with the paper's recipe), the "
        "paper's 3.0x."
    ]
    speed = pd.read_csv(tmp_path / "out" / "speedup.csv")
    assert set(speed["phase"]) == {"training", "planning"} and set(speed["env"]) == {"Large"}
    assert (tmp_path / "out" / "speedup.png").stat().st_size > 0
    assert "![Diffuser / HD, ours per run vs the paper's](speedup.png)" in text


def test_summary_names_every_maze_timed(tmp_path) -> None:
    speed = pd.DataFrame(
        {
            "phase": ["training", "planning", "planning", "training"],
            "env": ["U-Maze", "U-Maze", "Medium", "Large"],
            "run": ["r"] * 4,
            "ours": [2.0, 0.5, 1.0, 3.0],
            "paper": [3.3, 1.4, 3.2, 13.9],
        }
    )
    runs = [{"variant": "r", "tier": "cpu"}]
    lines = wallclock.summary_lines(speed, runs)
    assert [line.split("**")[1] for line in lines] == ["U-Maze", "Medium", "Large"]
    assert lines[0] == (
        "- **U-Maze**: training ours 2.0x over 1 run, the paper's 3.3x; planning ours 0.5x over "
        "1 run, the paper's 1.4x."
    )


def test_caveat_beside_the_ratios_reads_the_recorded_load(tmp_path) -> None:
    runs = [
        {"machine": {"cores": 2}, "load_before": 1.35, "date": "2026-12-13T18:59:00+00:00"},
        {"machine": {"cores": 2}, "load_before": 2.09, "date": "2026-12-13T19:03:24+00:00"},
    ]
    caveat = wallclock.load_caveat(runs)
    assert caveat.startswith("Caveat: measured on a 2-core machine shared with other jobs")
    assert "load of 1.35-2.09 on 2 cores" in caveat and "within 4.4 minutes" in caveat
    assert "likely overlapped" in caveat
    # Far apart and idle: neither shared nor overlapping is claimed.
    apart = [
        {**runs[0], "load_before": 0.1},
        {**runs[1], "load_before": 0.2, "date": "2026-12-14T19:03:24+00:00"},
    ]
    quiet = wallclock.load_caveat(apart)
    assert "shared" not in quiet and "overlapped" not in quiet and "0.10-0.20" in quiet
    # No load recorded: said so.
    none = wallclock.load_caveat([{"machine": {"cores": 2}, "date": runs[0]["date"]}])
    assert "no run recorded the load it began at" in none
    # Rendered beside the ratios: in the Summary and above the training and planning tables.
    _run(tmp_path, "a-cpu-parallel", parallel=True)
    text = wallclock.render(tmp_path / "results", tmp_path / "out", tmp_path / "suites").read_text()
    line = wallclock.load_caveat(wallclock.load_runs(tmp_path / "results" / wallclock.NAME))
    assert text.count(line) == 3 and line in "\n".join(_summary(text))


def test_caveat_reads_recorded_start_and_length_for_overlap() -> None:
    def run(start: str, elapsed: float) -> dict:
        return {
            "machine": {"cores": 2},
            "load_before": 0.2,
            "started": start,
            "elapsed_s": elapsed,
            "date": start,
        }

    # Back to back, 3 minutes each, 4 minutes apart: finished close together, yet never at once.
    apart = [run("2026-12-24T03:00:00+00:00", 180), run("2026-12-24T03:04:00+00:00", 180)]
    caveat = wallclock.load_caveat(apart)
    assert "none overlapped" in caveat and "likely overlapped" not in caveat
    # The second starts before the first ends.
    both = [apart[0], run("2026-12-24T03:02:00+00:00", 180)]
    assert "1 pair of runs overlapped" in wallclock.load_caveat(both)
    # One run without a recorded length: back to the finish-time rule.
    old = [apart[0], {k: v for k, v in apart[1].items() if k != "elapsed_s"}]
    assert "likely overlapped" in wallclock.load_caveat(old)
