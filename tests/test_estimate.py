"""`hdbench estimate`: the pure cost table (shared models once, finished cells 0), tiers, the
paper's GPU rates. How far the timed estimate is from what committed cells recorded is a
timing, so bench/estimate_vs_records.py prints it instead of a test asserting it."""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

import pytest

from hdbench.estimate import CellWork, ModelUse, Timings, cost_table, estimate, main, totals
from hdbench.suites import load_suite

ROOT = Path(__file__).resolve().parent.parent


def _cell(key, label, models, *, finished=False, steps=1000, plans=1) -> CellWork:
    return CellWork(
        key=key,
        label=label,
        env="maze2d-umaze",
        seed=0,
        kind="planner",
        train_steps=steps,
        checkpoints=4,
        episodes=10,
        plans=plans,
        models=tuple(ModelUse(name, k, f"shape-{name}", 8.0) for name, k in models),
        plan_shape=f"plan-{label}",
        paper_plan_s=1.0,
        finished=finished,
    )


TIMINGS = Timings(
    s_per_update={"shape-high": 0.36, "shape-low": 0.18, "shape-dense": 0.72},
    s_per_episode_plan={"plan-SD": 0.09, "plan-HD": 0.18, "plan-Diffuser": 0.36},
)


def test_a_shared_model_is_counted_once_and_a_finished_cell_as_zero() -> None:
    cells = [
        _cell("a", "Diffuser", [("dense", "D")], finished=True),
        _cell("b", "SD", [("high", "H")]),
        _cell("c", "HD", [("high", "H"), ("low", "L")]),
    ]
    rows = cost_table(cells, TIMINGS)
    assert [r.status for r in rows] == ["finished", "to run", "to run"]
    assert rows[0].updates == 0 and rows[0].hours == 0 and rows[0].gpu_hours == 0
    # SD trains the high level; HD trains only its low level, the high one is SD's.
    assert rows[1].updates == 1000 and rows[2].updates == 1000
    assert rows[2].shared == ("high",)
    assert rows[1].train_h == pytest.approx(1000 * 0.36 / 3600)
    assert rows[2].train_h == pytest.approx(1000 * 0.18 / 3600)
    # Evaluation: episodes x checkpoints x plans per episode x seconds per plan.
    assert rows[2].eval_h == pytest.approx(10 * 4 * 1 * 0.18 / 3600)
    assert totals(rows)["updates"] == 2000
    # The paper's GPU: 8 s per 100 updates per model, 1 s per plan.
    assert rows[2].gpu_train_h == pytest.approx(1000 / 100 * 8.0 / 3600)
    assert rows[2].gpu_eval_h == pytest.approx(40 / 3600)


def test_a_longer_budget_pays_only_past_what_finished_cells_trained() -> None:
    cells = [
        _cell("a", "HD", [("high", "H"), ("low", "L")], finished=True, steps=8000),
        _cell("b", "HD", [("high", "H"), ("low", "L")], steps=32000),
        _cell("c", "SD", [("high", "H")], steps=16000, plans=30),
    ]
    rows = cost_table(cells, TIMINGS)
    assert rows[1].updates == 2 * (32000 - 8000)
    assert rows[2].updates == 0 and rows[2].train_h == 0
    assert rows[2].eval_h == pytest.approx(10 * 4 * 30 * 0.09 / 3600)


def test_an_untimed_shape_is_unknown_not_free() -> None:
    rows = cost_table([_cell("a", "Diffuser", [("dense", "D")])], Timings())
    assert rows[0].train_h is None and rows[0].eval_h is None
    assert rows[0].gpu_train_h == pytest.approx(1000 / 100 * 8.0 / 3600)


# Cached: each estimate builds the suite's 54 untrained planners (~5-8 s here), and the tests
# below only read the rows.
@functools.cache
def _table1_rows(tier: str) -> tuple:
    rows, _ = estimate(load_suite("table1_maze2d"), tier=tier, device=None, ignore_finished=True)
    return tuple(rows)


def _updates(tier: str) -> float:
    return totals(list(_table1_rows(tier)))["updates"]


@pytest.mark.slow  # ~15 s here: two loads of the suite, 108 untrained planners built
def test_the_paper_tier_trains_more_updates_than_the_cpu_tier() -> None:
    assert _updates("paper") > 100 * _updates("cpu") > 0


def test_the_gpu_column_at_the_paper_tier_is_in_the_papers_ballpark() -> None:
    rows = _table1_rows("paper")
    diffuser = {r.cell.env: r for r in rows if r.cell.label == "Diffuser" and r.cell.seed == 0}
    # Table 6: 132.7 / 119.7 s per 100 updates -> ~740 / ~660 GPU-hours at 2M updates.
    for env in ("maze2d-medium", "maze2d-large"):
        assert diffuser[env].updates == 2_000_000
        assert 500 < diffuser[env].gpu_train_h < 1000
    # Multi2D evaluates the Maze2D models: it trains nothing.
    assert diffuser["multi2d-medium"].updates == 0


def _args(**given) -> argparse.Namespace:
    values = dict(
        suite="table1_maze2d",
        tier=None,
        device="none",
        only=["Diffuser"],
        seeds=[0],
        envs=["maze2d-umaze"],
        updates=None,
        threads=None,
        results_dir=None,
        ignore_finished=False,
        save=False,
    )
    return argparse.Namespace(**{**values, **given})


def test_an_unknown_tier_is_refused(capsys) -> None:
    assert main(_args(tier="huge")) == 2
    assert "--tier 'huge'" in capsys.readouterr().err


def test_a_finished_suite_costs_nothing_and_says_so(capsys) -> None:
    args = _args()
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "| finished |" in out and "Total: 0 updates" in out


def test_run_at_a_terminal_asks_past_the_threshold(monkeypatch, capsys) -> None:
    import argparse
    import io
    from types import SimpleNamespace

    import hdbench.estimate as est
    from hdbench.cli import run as cli_run
    from hdbench.runner.options import RunOptions

    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    loaded = SimpleNamespace(name="s")
    hours = {"value": est.RUN_CONFIRM_HOURS * 2}
    monkeypatch.setattr(est, "total_hours", lambda loaded, **kw: hours["value"])
    args = argparse.Namespace(yes=False)
    monkeypatch.setattr("sys.stdin", Tty("n\n"))
    assert cli_run._confirmed(loaded, RunOptions(), args) is False
    monkeypatch.setattr("sys.stdin", Tty("y\n"))
    assert cli_run._confirmed(loaded, RunOptions(), args) is True
    assert "estimated 16.0 hours here" in capsys.readouterr().out
    hours["value"] = 1.0  # below the threshold: printed, not asked (stdin is empty)
    monkeypatch.setattr("sys.stdin", Tty(""))
    assert cli_run._confirmed(loaded, RunOptions(), args) is True
    # --yes, or no terminal (scripts, CI): neither the estimate nor the question.
    monkeypatch.setattr(est, "total_hours", lambda loaded, **kw: 1 / 0)
    assert cli_run._confirmed(loaded, RunOptions(), argparse.Namespace(yes=True)) is True
    monkeypatch.setattr("sys.stdin", io.StringIO("n\n"))
    assert cli_run._confirmed(loaded, RunOptions(), args) is True


@pytest.mark.parametrize("tier", ["cpu", "paper"])
def test_a_guided_suite_is_estimated(tier, capsys) -> None:
    # Table 2's Gym planners guide with a return model J: the timing shape keeps one J update,
    # since a guide scale without a J is refused.
    from hdbench.cli import main

    argv = ["estimate", "table2_gym", "--tier", tier, "--device", "none", "--ignore-finished"]
    assert main(argv) == 0
    total = [line for line in capsys.readouterr().out.splitlines() if line.startswith("Total")]
    assert len(total) == 1 and "GPU-hours" in total[0] and " 0.00 GPU-hours" not in total[0]


@pytest.mark.slow
def test_guided_planners_are_timed() -> None:
    # The Gym smoke planners sample with J's gradient: their plans must be timed (a random J),
    # not left unknown, and each trained model must have a training time.
    from hdbench.estimate import estimate
    from hdbench.suites import load_suite

    rows, _ = estimate(load_suite(ROOT / "suites" / "smoke_locomotion.yaml"), ignore_finished=True)
    # BC is no diffusion planner: nothing of it is timed (its row says unknown, not free).
    planners = [r for r in rows if r.status == "to run" and r.cell.label != "BC"]
    assert {r.cell.label for r in planners} == {"Diffuser", "SD", "SD-DA", "HD", "HD-DA"}
    assert planners and all(r.eval_h is not None and r.eval_h > 0 for r in planners)
    assert all(r.train_h is not None for r in planners if r.updates > 0)


def test_a_saved_estimate_keeps_unfinished_cells_and_the_report_shows_them(tmp_path) -> None:
    from types import SimpleNamespace

    from hdbench.estimate.saved import save
    from hdbench.report.sections import missing_costs
    from hdbench.results import load_estimate

    cells = [
        _cell("a", "Diffuser", [("dense", "D")], finished=True),
        _cell("b", "SD", [("high", "H")]),
        _cell("c", "HD", [("high", "H"), ("low", "L")]),
    ]
    save(cost_table(cells, TIMINGS), tmp_path, "suites/x.yaml", "cpu", 1)
    est = load_estimate(tmp_path)
    assert list(est["label"]) == ["SD", "HD"]  # the finished cell costs nothing: left out
    assert (
        est["command"][0] == "hdbench run suites/x.yaml --only 'SD' --envs maze2d-umaze --seeds 0"
    )
    # The report matches its unfinished cells by baseline, env and seed (not key: a bf16
    # recipe is estimated under the key of the precision it runs at).
    hd = SimpleNamespace(label="HD", env="maze2d-umaze", seed=0)
    other = SimpleNamespace(label="HD", env="maze2d-umaze", seed=1)
    lines = missing_costs([hd, other], est)
    row = next(line for line in lines if line.startswith("| HD / maze2d-umaze / seed 0"))
    hours = 1000 * 0.18 / 3600 + 10 * 4 * 0.18 / 3600
    assert f"| {hours:,.1f} |" in row and "--only 'HD'" in row
    assert "| HD / maze2d-umaze / seed 1 | not estimated | - | - | - |" in lines
    assert missing_costs([hd], load_estimate(tmp_path / "none")) == []
    assert "measured" in lines[0] and "1-minute load" in lines[0]
    # `--device none` times nothing: the caption says so instead of a machine and a load.
    untimed = missing_costs([hd], est.assign(device="none"))[0]
    assert "--device none" in untimed and "nothing was timed here" in untimed
    assert "measured" not in untimed and "load" not in untimed


def test_save_refuses_another_tier(capsys, tmp_path) -> None:
    code = main(_args(tier="paper", save=True, device="none", results_dir=tmp_path))
    assert code == 2 and "--save keeps the suite's own tier" in capsys.readouterr().err
    assert not (tmp_path / "estimate.csv").exists()


def test_a_suite_with_only_an_estimate_gets_a_report_of_its_costs(tmp_path) -> None:
    from hdbench.cli import main as cli_main
    from hdbench.estimate.saved import save

    loaded = load_suite("table1_antmaze")
    cells = [c for c in _cells_of(loaded) if c.label == "HD"]
    rows = cost_table(cells, Timings(s_per_update={"shape-high": 0.36, "shape-low": 0.18}))
    results, out = tmp_path / "results", tmp_path / "report"
    assert cli_main(["report", "table1_antmaze", "--results-dir", str(results), "--out",
                     str(out), "--no-mlflow"]) == 2  # fmt: skip  # nothing yet: refused
    save(rows, results, "suites/table1_antmaze.yaml", "cpu", 1)
    assert cli_main(["report", "table1_antmaze", "--results-dir", str(results), "--out",
                     str(out), "--no-mlflow"]) == 0  # fmt: skip
    text = (out / "README.md").read_text()
    assert "0 of 9 cells finished" in text and "What computing them costs" in text
    assert "`hdbench run suites/table1_antmaze.yaml --only 'HD' --envs antmaze-umaze" in text


def _cells_of(loaded) -> list[CellWork]:
    import dataclasses

    from hdbench.suites.cells import expand

    return [
        dataclasses.replace(
            _cell(c.key, c.label, [("high", f"H{c.env}"), ("low", f"L{c.env}")]), env=c.env
        )  # fmt: skip
        for c in expand(loaded)
        if c.kind == "planner"
    ]


def test_missing_locomotion_data_costs_its_learner_steps_once_per_run(monkeypatch, tmp_path):
    """A committed medium level costs the cut run up to its pick (less what a partial run here
    has trained, at that run's own rate); expert the whole run; data here or a finished run
    cost nothing; medium and medium-replay share one cut run, counted once."""
    from types import SimpleNamespace

    import pandas as pd

    from hdbench.estimate.data import data_costs, data_hours
    from hdbench.families.base import DatasetSpec
    from hdbench.families.locomotion import data_cost, datasets, rebuild, sac

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    monkeypatch.setattr(sac, "runs_dir", lambda: tmp_path / "sac")
    table = tmp_path / "table.csv"
    ids = {
        lvl: datasets.dataset_id_for(f"hopper-{lvl}", "cpu", learner="crossq")
        for lvl in ("medium", "medium-replay")
    }
    pd.DataFrame(
        [
            {
                "dataset_id": i,
                "content_hash": "0" * 16,
                "sac_final_return": "3000",
                "medium_candidates": "35000 1110/1059; 40000 918/1139*",
            }
            for i in ids.values()
        ]
    ).to_csv(table, index=False)
    monkeypatch.setattr(rebuild, "committed_table", lambda tier, seed: table)

    def spec(level):
        return DatasetSpec(name=f"hopper-{level}", tier="cpu", learner="crossq")

    medium = data_cost.data_cost(spec("medium"))
    assert (medium.run, medium.steps) == ("crossq-hopper-cpu-n40000-s0", 40_000)
    assert medium.rate == data_cost.SECONDS_PER_STEP["crossq"]
    expert = data_cost.data_cost(spec("expert"))
    assert (expert.run, expert.steps) == (
        "crossq-hopper-cpu-s0",
        sac.default_steps("hopper", "cpu", "crossq"),
    )
    assert data_cost.data_cost(spec("random")) is None
    assert (
        data_cost.data_cost(
            DatasetSpec(name="hopper-medium", tier="cpu", minari_id="mujoco/hopper/medium-v0")
        )
        is None
    )

    # Part of the cut run is here: the rest, at its own rate.
    cut = tmp_path / "sac" / "crossq-hopper-cpu-n40000-s0"
    cut.mkdir(parents=True)
    sac._write_curve(cut, [sac.CurveRow(10_000, 300.0, 1.0, 200.0)])
    medium = data_cost.data_cost(spec("medium"))
    assert (medium.steps, medium.rate) == (30_000, 0.02)

    cells = [
        SimpleNamespace(key=f"k{i}", family="locomotion", dataset=spec(level))
        for i, level in enumerate(["medium", "medium-replay", "medium", "expert"])
    ]
    costs = data_costs(cells, done={"k3"})
    assert [(c.run, made) for c, made in costs] == [(medium.run, list(ids.values()))]
    assert data_hours(costs) == pytest.approx(30_000 * 0.02 / 3600)

    # The dataset here: nothing to make.
    here = ids["medium"]
    monkeypatch.setattr(data_cost, "read_local_metadata", lambda i: {} if i == here else None)
    assert data_cost.data_cost(spec("medium")) is None
    assert data_cost.data_cost(spec("medium-replay")) is not None

    # A finished whole run: the level is only collected (minutes), not counted.
    whole = tmp_path / "sac" / "crossq-hopper-cpu-s0"
    whole.mkdir()
    (whole / "done.json").write_text("{}")
    assert data_cost.data_cost(spec("expert")) is None
