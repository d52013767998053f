"""Sweeps that prune: each checkpoint's score goes to Optuna as soon as it is evaluated, a trial
below the median stops training there, and its cell stays unfinished for every later run.

All with the fakes (no torch training): the fake planner logs each fit to `updates_log.txt` in
its model folder, so a test sees how far each model was trained and in how many fits.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import optuna
import pandas as pd
import pytest

from hdbench.errors import ConfigError
from hdbench.results import load_cell_records, load_episodes
from hdbench.runner import Runner, RunOptions
from hdbench.suites import Cell, expand, load_suite
from hdbench.sweep import _trial_suite, repeated_trial, run_sweep, study_name, untried
from hdbench.tracking import Tracker
from tests.fixtures.fakes import FakeBackend, fake_factory, fake_key, quiet_runner
from tests.fixtures.mlflow_store import store_uri

FIXTURES = Path(__file__).parent / "fixtures"
# K = 8 scores far below the others, so the median pruner has a clear loser.
PENALTY = {8: 50.0}


class KScoredBackend(FakeBackend):
    """The fake family with scores that depend on the planner's K."""

    def evaluate(self, policy, env, info, episodes, seed, spec) -> list[dict]:
        rows = super().evaluate(policy, env, info, episodes, seed, spec)
        config = getattr(getattr(policy, "policy", policy), "config", None)
        penalty = PENALTY.get(config.K, 0.0) if config is not None else 0.0
        return [{**row, "score": row["score"] - penalty} for row in rows]


def _sweep_suite(tmp_path: Path, extra: str = "") -> Path:
    suite = tmp_path / "sw.yaml"
    suite.write_text(
        (FIXTURES / "fake_suite.yaml").read_text()
        + "sweep:\n  baseline: HD\n  env: maze2d-umaze\n  space: {K: [8, 10, 12, 15]}\n"
        + "  trials: 4\n"
        + extra
    )
    return suite


def _sweep(
    tmp_path: Path,
    suite: Path,
    order: list[int],
    *,
    db: str = "optuna.db",
    results: Path | None = None,
    trials: int | None = None,
    reeval: bool = False,
) -> optuna.Study:
    """Run the sweep with its trials' K in `order` (enqueued in the study it resumes) and
    `trials` trials (default: one per K), into `results` (default tmp_path / "results")."""
    loaded = load_suite(suite)
    storage = f"sqlite:///{tmp_path / db}"
    study = optuna.create_study(
        study_name=study_name(loaded), storage=storage, direction="maximize", load_if_exists=True
    )
    for k in order:
        study.enqueue_trial({"K": k})
    return run_sweep(
        loaded,
        trials=len(order) if trials is None else trials,
        storage=storage,
        tracker=Tracker(enabled=False),
        families={"maze2d": KScoredBackend()},
        planner_factory=fake_factory,
        results_dir=results or tmp_path / "results",
        model_root=tmp_path / "models",
        progress=False,
        options=RunOptions(reeval=reeval),
    )


def _model_dir(tmp_path: Path, cell: Cell) -> Path:
    """The fake model folder of a planner cell (FakeBackend's data key: dataset id @ hash)."""
    assert cell.config is not None
    data_key = f"fake/{cell.dataset.name}-{cell.dataset.tier}@abc123"
    return tmp_path / "models" / fake_key(cell.config, data_key)


def _fits(tmp_path: Path, cell: Cell) -> list[tuple[int, int]]:
    """(resumed from, trained to) of every fit of the cell's model."""
    log = _model_dir(tmp_path, cell) / "updates_log.txt"
    if not log.exists():
        return []
    return [tuple(int(x) for x in line.split()) for line in log.read_text().splitlines()]


def _cell(suite: Path, k: int) -> Cell:
    return expand(_trial_suite(load_suite(suite), {"K": k}))[0]


@pytest.mark.slow
def test_a_trial_below_the_median_is_pruned_at_its_first_checkpoint(tmp_path):
    suite = _sweep_suite(tmp_path)
    study = _sweep(tmp_path, suite, [15, 12, 10, 8])
    by_k = {t.params["K"]: t for t in study.trials}
    assert study.metric_names == ["score_mean"]
    # Three startup trials complete, with their whole curve reported step by step...
    for k in (15, 12, 10):
        assert by_k[k].state.name == "COMPLETE", k
        assert sorted(by_k[k].intermediate_values) == [20, 40]
        assert by_k[k].value == by_k[k].intermediate_values[40]
        # ...trained in two stages, one per evaluation checkpoint.
        assert _fits(tmp_path, _cell(suite, k)) == [(0, 20), (20, 40)]
    # K = 8 scores 50 below them at 20 updates: pruned there, never trained past it.
    pruned = by_k[8]
    assert pruned.state.name == "PRUNED"
    assert list(pruned.intermediate_values) == [20]
    assert pruned.user_attrs["pruned_at"] == 20
    cell = _cell(suite, 8)
    assert _fits(tmp_path, cell) == [(0, 20)]
    folder = _model_dir(tmp_path, cell)
    assert json.loads((folder / "latest.json").read_text())["step"] == 20
    assert not (folder / "ema_00000040.json").exists()


@pytest.mark.slow
def test_a_pruned_cell_is_never_reused_as_finished(tmp_path):
    suite = _sweep_suite(tmp_path)
    _sweep(tmp_path, suite, [15, 12, 10, 8])
    cell = _cell(suite, 8)
    results = tmp_path / "results"
    record = json.loads((results / "cells" / f"{cell.key}.json").read_text())
    assert (record["status"], record["pruned_at"]) == ("pruned", 20)
    # No episodes stored: nothing reads the pruned cell's partial curve as a result.
    assert not (results / "episodes" / f"{cell.key}.csv").exists()
    assert cell.key not in set(load_episodes(results)["cell_key"])

    # A plain run of the same trial suite computes the cell, resuming its model at 20 updates.
    runner = quiet_runner(
        _trial_suite(load_suite(suite), {"K": 8}),
        tmp_path,
        fake=True,
        results_dir=results,
        families={"maze2d": KScoredBackend()},
        echo=lambda _: None,
    )
    summary = runner.run()
    assert summary.finished == [cell.key] and not summary.skipped
    assert runner.store.record(cell.key)["status"] == "finished"
    assert sorted(set(runner.store.episodes(cell.key)["updates"])) == [20, 40]
    assert _fits(tmp_path, cell) == [(0, 20), (20, 40)]


@pytest.mark.slow
def test_a_pruned_trial_has_its_mlflow_run_with_the_curve_so_far(tmp_path):
    import mlflow

    suite = _sweep_suite(tmp_path)
    loaded = load_suite(suite)
    storage = f"sqlite:///{tmp_path / 'optuna.db'}"
    study = optuna.create_study(
        study_name=study_name(loaded), storage=storage, direction="maximize"
    )
    for k in (15, 12, 10, 8):
        study.enqueue_trial({"K": k})
    uri = store_uri(tmp_path)
    run_sweep(
        loaded,
        trials=4,
        storage=storage,
        tracker=Tracker(uri),
        families={"maze2d": KScoredBackend()},
        planner_factory=fake_factory,
        results_dir=tmp_path / "results",
        model_root=tmp_path / "models",
        progress=False,
    )
    client = mlflow.MlflowClient(uri)
    exp = client.get_experiment_by_name("fake-sweep")
    runs = {
        r.data.params["K"]: r
        for r in client.search_runs([exp.experiment_id], "tags.`hdbench.role` = 'trial'")
    }
    assert sorted(runs) == ["10", "12", "15", "8"]
    pruned = runs["8"]
    assert pruned.info.status == "KILLED"
    assert pruned.data.tags["hdbench.trial_state"] == "PRUNED"
    assert pruned.data.tags["hdbench.pruned_at"] == "20"
    assert [m.step for m in client.get_metric_history(pruned.info.run_id, "score_mean")] == [20]
    assert "final_score" not in pruned.data.metrics
    # Its cell's run stopped there too, and says so.
    cell_run = client.get_run(pruned.data.tags["hdbench.cell_run_id"])
    assert cell_run.info.status == "KILLED" and cell_run.data.tags["hdbench.pruned_at"] == "20"
    done = runs["15"]
    assert done.info.status == "FINISHED"
    assert sorted(m.step for m in client.get_metric_history(done.info.run_id, "score_mean")) == [
        20,
        40,
    ]
    assert done.data.metrics["final_score"] == done.data.metrics["score_mean"]


@pytest.mark.slow
def test_a_cached_trial_reports_its_curve_and_counts_for_the_median(tmp_path):
    # A new study over finished cells (another storage, same results): its trials find their
    # cells done, train nothing, and still report their curves, so they are the startup
    # trials K = 8 is compared with.
    suite = _sweep_suite(tmp_path)
    _sweep(tmp_path, suite, [15, 12, 10])
    study = _sweep(tmp_path, suite, [15, 12, 10, 8], db="again.db")
    assert [t.state.name for t in study.trials] == ["COMPLETE"] * 3 + ["PRUNED"]
    assert all(sorted(t.intermediate_values) == [20, 40] for t in study.trials[:3])
    assert _fits(tmp_path, _cell(suite, 15)) == [(0, 20), (20, 40)]


@pytest.mark.slow
def test_a_repeated_choice_reuses_its_trial_and_is_not_counted(tmp_path, capsys):
    suite = tmp_path / "sw.yaml"
    suite.write_text(
        (FIXTURES / "fake_suite.yaml").read_text()
        + "sweep:\n  baseline: HD\n  env: maze2d-umaze\n  space: {K: [8, 10, 12, 15, 7]}\n"
    )
    # Five new choices asked for; two proposals repeat earlier ones (K = 7 does not fit).
    study = _sweep(tmp_path, suite, [15, 15, 12, 10, 8, 8, 7], trials=5)
    states = [t.state.name for t in study.trials]
    assert states == ["COMPLETE"] * 4 + ["PRUNED"] * 3
    repeat, pruned_repeat = study.trials[1], study.trials[5]
    assert repeat.user_attrs["repeat_of"] == 0 and repeat.value == study.trials[0].value
    # A repeat reports no curve (the medians are over distinct choices) and trains nothing.
    assert not repeat.intermediate_values and not pruned_repeat.intermediate_values
    assert _fits(tmp_path, _cell(suite, 15)) == [(0, 20), (20, 40)]
    assert pruned_repeat.user_attrs["repeat_of"] == 4
    assert pruned_repeat.user_attrs["pruned_at"] == 20
    assert _fits(tmp_path, _cell(suite, 8)) == [(0, 20)]
    assert repeated_trial(study.trials, 9, {"K": 12}).number == 2
    # Every choice is tried: a further sweep stops instead of proposing repeats.
    assert untried(study, {"K": [8, 10, 12, 15, 7]}) == 0
    assert len(_sweep(tmp_path, suite, [], trials=3).trials) == 7
    assert "every choice of the space was tried; stopping" in capsys.readouterr().out


@pytest.mark.slow
def test_no_pruner_trains_plain_cells_and_still_reports_curves(tmp_path):
    suite = _sweep_suite(tmp_path, "  pruner: none\n")
    study = _sweep(tmp_path, suite, [15, 12, 10, 8])
    assert [t.state.name for t in study.trials] == ["COMPLETE"] * 4
    assert all(sorted(t.intermediate_values) == [20, 40] for t in study.trials)
    # One fit to the full budget, as a plain run does.
    assert _fits(tmp_path, _cell(suite, 8)) == [(0, 40)]


def test_the_pruner_settings_are_checked(tmp_path):
    with pytest.raises(ConfigError, match="pruner"):
        load_suite(_sweep_suite(tmp_path, "  pruner: hyperband\n"))
    spec = load_suite(_sweep_suite(tmp_path)).suite.sweep
    assert (spec.pruner, spec.prune_startup_trials, spec.prune_warmup) == ("median", 3, 0.25)


@pytest.mark.slow
def test_no_trial_is_pruned_before_its_warmup_or_at_its_full_budget(tmp_path):
    # Half the budget is the first checkpoint: a warm-up of 0.6 keeps K = 8 from being judged
    # there, and at the full budget it has nothing left to save, so it completes.
    suite = _sweep_suite(tmp_path, "  prune_warmup: 0.6\n")
    study = _sweep(tmp_path, suite, [15, 12, 10, 8])
    last = study.trials[-1]
    assert last.state.name == "COMPLETE" and sorted(last.intermediate_values) == [20, 40]
    assert last.value < min(t.value for t in study.trials[:3])
    assert _fits(tmp_path, _cell(suite, 8)) == [(0, 20), (20, 40)]


# --- the runner's paths -----------------------------------------------------------------------

# The fake suite run by the runner without a callback, as before the callback existed: digests of
# its episodes and of its records' key fields (timings, dates and the commit left out). If the
# fakes change on purpose, print the new digests with _digests and update these (the fake model
# key hashes every PlannerConfig field, so a new field changes PLAIN_RECORDS: low_sample_steps did,
# then val_fraction, then guide_target; cell keys left out the label).
PLAIN_EPISODES = "f502356d7870e43537d13bc071ab0ab7d7dce8915d7bac2b804420ddb0bf9303"
PLAIN_RECORDS = "8e6c7a6fbd4c39c133677dcf0a009bf94c1d3feed76699264ba4217dd8b96788"
EPISODE_FIELDS = ["cell_key", "label", "env", "seed", "updates", "episode", "return", "score"]
RECORD_FIELDS = ("key", "status", "error", "eval_steps", "train_keys", "train_report")


def _run_fake_suite(tmp_path: Path, on_evaluated=None) -> Runner:
    runner = quiet_runner(
        load_suite(FIXTURES / "fake_suite.yaml"),
        tmp_path,
        fake=True,
        echo=lambda _: None,
        on_evaluated=on_evaluated,
    )
    summary = runner.run()
    assert len(summary.finished) == 12 and not summary.failed and not summary.pruned
    return runner


def _digests(root: Path) -> tuple[str, str]:
    eps = load_episodes(root).sort_values(["cell_key", "updates", "episode"], kind="stable")
    eps_digest = hashlib.sha256(eps[[*EPISODE_FIELDS, "reached"]].to_csv(index=False).encode())
    records = sorted(load_cell_records(root), key=lambda r: r["key"])
    fields = [{k: r.get(k) for k in RECORD_FIELDS} for r in records]
    rec_digest = hashlib.sha256(json.dumps(fields, sort_keys=True).encode())
    return eps_digest.hexdigest(), rec_digest.hexdigest()


@pytest.mark.slow
def test_the_plain_path_is_unchanged(tmp_path):
    runner = _run_fake_suite(tmp_path)
    assert _digests(runner.store.root) == (PLAIN_EPISODES, PLAIN_RECORDS)
    # Trained in one fit to the full budget; the second env's cell (same dataset) finds it done.
    cell = next(c for c in runner.cells() if c.kind == "planner")
    assert _fits(tmp_path, cell) == [(0, 40), (40, 40)]


@pytest.mark.slow
def test_staged_training_gives_the_plain_results(tmp_path):
    """With a callback that never stops, every cell trains in stages and is evaluated at each
    checkpoint as soon as training reaches it; the results are the plain path's."""
    calls: list[tuple[str, int, int, int | None]] = []

    def on_evaluated(cell: Cell, updates: int, episodes: pd.DataFrame) -> bool:
        trained = None
        if cell.config is not None:
            state = _model_dir(tmp_path, cell) / "latest.json"
            trained = json.loads(state.read_text())["step"]
        calls.append((cell.key, updates, len(episodes), trained))
        assert set(episodes["updates"]) == {updates}
        return False

    runner = _run_fake_suite(tmp_path, on_evaluated)
    assert _digests(runner.store.root) == (PLAIN_EPISODES, PLAIN_RECORDS)
    cells = runner.cells()
    expected = [(c.key, step, c.episodes) for c in cells for step in c.eval_steps]
    assert [c[:3] for c in calls] == expected
    # A model is never trained past the checkpoint being judged, except where it is shared
    # with a cell that already trained it further (the second env's cells reuse the first's).
    first_env = {c.key for c in cells if c.env == cells[0].env and c.kind == "planner"}
    assert all(trained == updates for key, updates, _, trained in calls if key in first_env)
    # A fit per stage; the second env's cell finds each stage done (no update twice).
    planner = next(c for c in cells if c.kind == "planner")
    assert _fits(tmp_path, planner) == [(0, 20), (20, 40), (40, 20), (40, 40)]


def _cli_sweeps_with_fakes(monkeypatch, tmp_path: Path) -> list[dict]:
    """Make `hdbench sweep` run its trials on the fakes under `tmp_path`; -> the keyword
    arguments of each run_sweep call the command makes, as they arrive."""
    import hdbench.sweep

    calls: list[dict] = []
    real = hdbench.sweep.run_sweep

    def with_fakes(loaded, **kwargs):
        calls.append(kwargs)
        return real(
            loaded,
            **kwargs,
            families={"maze2d": KScoredBackend()},
            planner_factory=fake_factory,
            results_dir=tmp_path / "results",
            model_root=tmp_path / "models",
            progress=False,
        )

    monkeypatch.setattr(hdbench.sweep, "run_sweep", with_fakes)
    return calls


@pytest.mark.slow
def test_the_sweep_command_prints_the_study_and_how_to_browse_it(tmp_path, monkeypatch, capsys):
    from hdbench.cli import main

    _cli_sweeps_with_fakes(monkeypatch, tmp_path)
    storage = f"sqlite:///{tmp_path / 'optuna.db'}"
    suite = _sweep_suite(tmp_path)
    assert main(["sweep", str(suite), "--storage", storage, "--no-mlflow", "--trials", "2"]) == 0
    out = capsys.readouterr().out
    assert f"Optuna study 'fake-sweep' in {storage} (objective score_mean" in out
    assert f"optuna-dashboard {storage}" in out
    assert "best of 2 completed trials (0 pruned)" in out
    study = optuna.load_study(study_name="fake-sweep", storage=storage)
    assert study.metric_names == ["score_mean"] and len(study.trials) == 2


@pytest.mark.slow
def test_the_study_is_exported_to_results_and_rendered_in_the_report(tmp_path):
    """trials.csv and trial_curves.csv hold every trial (a pruned one's curve too, though its
    cell stores no episodes), and the suite's report renders the sweep from them alone."""
    from hdbench.report.render import render_report
    from hdbench.results import SWEEP_CURVES_FILE, SWEEP_TRIALS_FILE

    suite = tmp_path / "sw.yaml"
    suite.write_text(
        (FIXTURES / "fake_suite.yaml").read_text()
        + "sweep:\n  baseline: HD\n  env: maze2d-umaze\n  space: {K: [8, 10, 12, 15, 7]}\n"
    )
    folder = tmp_path / "results" / "fake-sweep"
    # The second trial repeats the first's choice: it reuses that result, training nothing.
    study = _sweep(tmp_path, suite, [15, 15, 12, 10, 8, 7], results=folder, trials=5)
    trials = pd.read_csv(folder / SWEEP_TRIALS_FILE)
    assert list(trials["K"]) == [15, 15, 12, 10, 8, 7]
    assert list(trials["state"]) == ["COMPLETE"] * 4 + ["PRUNED"] * 2
    assert list(trials["repeat_of"].fillna(-1)) == [-1, 0, -1, -1, -1, -1]
    trials = trials.set_index("K")
    assert trials.loc[8, "pruned_at"] == 20 and pd.isna(trials.loc[7, "pruned_at"])
    assert "K" in trials.loc[7, "pruned_because"]
    curves = pd.read_csv(folder / SWEEP_CURVES_FILE)
    by_trial = curves.groupby("trial")["updates"].apply(list).to_dict()
    assert by_trial == {0: [20, 40], 2: [20, 40], 3: [20, 40], 4: [20]}
    best = study.best_trial

    (tmp_path / "results" / "fake").mkdir()  # the suite itself has not run: only its sweep
    readme = render_report(suite, results_dir=tmp_path / "results" / "fake", out_dir=tmp_path / "r")
    text = readme.read_text()
    assert "## Sweep" in text
    assert "- Trials: 5: 3 completed, 1 pruned at a checkpoint, 1 could not run" in text
    assert "0 failed; besides them, 1 proposal repeated a tried choice" in text
    assert f"- Best trial: #{best.number} (K = {best.params['K']}), score " in text
    # Three distinct configs ran 40 updates, the pruned one 20, of the 4 x 40 without pruning.
    assert "- Updates trained: 140 of the 160 that the distinct configs which ran" in text
    assert "pruned at 20 updates" in text
    table = pd.read_csv(tmp_path / "r" / "sweep_trials.csv")
    assert len(table) == 5 and (tmp_path / "r" / "sweep_curves.png").is_file()
    # A study exported while a worker still runs a trial says so.
    running = pd.read_csv(folder / SWEEP_TRIALS_FILE)
    running.loc[len(running)] = {"trial": 6, "state": "RUNNING", "K": 12, "cell_key": "x"}
    running.to_csv(folder / SWEEP_TRIALS_FILE, index=False)
    readme = render_report(suite, results_dir=tmp_path / "results" / "fake", out_dir=tmp_path / "r")
    assert "0 failed, 1 still running when exported; besides them" in readme.read_text()


@pytest.mark.slow
def test_a_killed_trial_is_retried_with_its_choices_and_resumes_its_models(tmp_path, monkeypatch):
    """A trial whose process died (its heartbeat went silent) is failed when the sweep next
    starts a trial, and a copy with the same K runs: its cell resumes from the checkpoint the
    killed trial left, training nothing twice."""
    import time

    import hdbench.sweep
    from hdbench.results import SWEEP_TRIALS_FILE
    from hdbench.sweep import open_storage

    monkeypatch.setattr(hdbench.sweep, "HEARTBEAT_S", 1)
    monkeypatch.setattr(hdbench.sweep, "GRACE_S", 1)
    suite = _sweep_suite(tmp_path)
    loaded = load_suite(suite)
    cell = _cell(suite, 12)
    # The killed trial's cell trained to its first checkpoint (20 of 40 updates), then died.
    quiet_runner(
        _trial_suite(loaded, {"K": 12}),
        tmp_path,
        fake=True,
        families={"maze2d": KScoredBackend()},
        on_evaluated=lambda c, updates, eps: updates >= 20,
    ).run()
    assert _fits(tmp_path, cell) == [(0, 20)]
    storage = f"sqlite:///{tmp_path / 'optuna.db'}"
    study = optuna.create_study(
        study_name=study_name(loaded), storage=open_storage(storage), direction="maximize"
    )
    study.enqueue_trial({"K": 12})
    killed = study.ask({"K": optuna.distributions.CategoricalDistribution([8, 10, 12, 15])})
    assert killed.params == {"K": 12}
    study._storage.record_heartbeat(killed._trial_id)
    time.sleep(2.5)
    _sweep(tmp_path, suite, [], trials=1)
    trials = pd.read_csv(tmp_path / "results" / SWEEP_TRIALS_FILE)
    assert list(trials["state"]) == ["FAIL", "COMPLETE"]
    assert trials.loc[1, "retry_of"] == 0 and list(trials["K"]) == [12, 12]
    # The retry resumed the killed trial's models at 20 updates and trained only the rest.
    fits = _fits(tmp_path, cell)
    assert fits[0] == (0, 20) and all(start >= 20 for start, _ in fits[1:])
    assert fits[-1][1] == 40 and sum(end - start for start, end in fits) == 40
    # The report says so, and where the model store had not kept them, that it began at 0.
    from hdbench.report.sweep import trials_table

    notes = trials_table(loaded, tmp_path / "results")["note"]
    assert list(notes) == [
        "failed or killed; re-run as #1",
        "re-runs killed #0, resuming its models at 20 updates",
    ]
    record = json.loads((tmp_path / "results" / "cells" / f"{cell.key}.json").read_text())
    for report in record["train_report"].values():
        report["resumed_from"] = 0
    (tmp_path / "results" / "cells" / f"{cell.key}.json").write_text(json.dumps(record))
    notes = trials_table(loaded, tmp_path / "results")["note"]
    assert notes[1] == "re-runs killed #0, training from 0 (no checkpoint of it was kept)"


@pytest.mark.slow
def test_trials_are_scored_on_validation_episodes_never_the_reported_ones(tmp_path):
    suite = _sweep_suite(tmp_path)
    loaded = load_suite(suite)
    reported = {c.eval_seed for c in expand(loaded)}
    trial = _cell(suite, 10)
    assert reported == {0} and trial.eval_seed == 1_000_000
    # A sweep seed whose episodes overlap the reported ones (6 per cell from seed 0) stops
    # before its first trial, naming the file and key.
    clash = _sweep_suite(tmp_path, "  eval_seed: 3\n")
    with pytest.raises(ConfigError, match=r"sw\.yaml: key sweep\.eval_seed: 3 .* overlap"):
        _sweep(tmp_path, clash, [10])
    assert _cell(_sweep_suite(tmp_path, "  eval_seed: 6\n"), 10).eval_seed == 6


@pytest.mark.slow
def test_reevaluating_a_finished_sweep_never_prunes_a_finished_trial(tmp_path):
    """Every trial finished without a pruner; the same trials re-evaluated under the median
    pruner report their curves, and K = 8's (below the median) stays finished."""
    plain = _sweep_suite(tmp_path, "  pruner: none\n")
    _sweep(tmp_path, plain, [15, 12, 10, 8])
    suite = _sweep_suite(tmp_path)
    study = _sweep(tmp_path, suite, [15, 12, 10, 8], db="again.db", reeval=True)
    store_records = {r["key"]: r for r in load_cell_records(tmp_path / "results")}
    cell = _cell(suite, 8)
    assert store_records[cell.key]["status"] == "finished"
    assert "reevaluated" in store_records[cell.key]
    assert [t.state.name for t in study.trials] == ["COMPLETE"] * 4


@pytest.mark.slow
def test_local_workers_of_one_study_propose_from_their_own_seeds(tmp_path, monkeypatch, capsys):
    from hdbench.cli import main
    from hdbench.sweep import worker_seed

    calls = _cli_sweeps_with_fakes(monkeypatch, tmp_path)
    storage = f"sqlite:///{tmp_path / 'optuna.db'}"
    suite = _sweep_suite(tmp_path)
    base = ["sweep", str(suite), "--storage", storage, "--no-mlflow", "--trials", "1"]
    for worker in ([], ["--worker", "0"], ["--worker", "1"]):
        assert main(base + worker) == 0
    loaded = load_suite(suite)
    # One process alone keeps the suite's seed; each worker of a shared study has its own.
    seeds = [kwargs["sampler_seed"] for kwargs in calls]
    assert seeds == [None, worker_seed(loaded, 0), worker_seed(loaded, 1)]
    assert len({loaded.suite.sweep.seed, *seeds[1:]}) == 3
    # The three processes added their trials to the one study.
    assert len(optuna.load_study(study_name="fake-sweep", storage=storage).trials) == 3
    capsys.readouterr()
    for bad in (["--worker", "-1"], ["--worker", "0", "--executor", "ray"]):
        assert main(base + bad) == 2
        assert "hdbench: error: --worker" in capsys.readouterr().err


@pytest.mark.slow
def test_a_sweep_without_its_study_database_continues_the_committed_trials(tmp_path, capsys):
    """A fresh clone has results/<suite>-sweep/trials.csv but no optuna.db: the sweep restores
    the study from the tables (numbers, choices, states, values, curves, attributes), retries a
    trial that was running at export, and its next export keeps every committed row."""
    from hdbench.results import SWEEP_CURVES_FILE, SWEEP_TRIALS_FILE
    from hdbench.study_tables import check_matches, restore_study, trials_frame

    suite = _sweep_suite(tmp_path)
    folder = tmp_path / "results"
    _sweep(tmp_path, suite, [15, 15, 12, 10, 8], trials=4, results=folder)
    committed = pd.read_csv(folder / SWEEP_TRIALS_FILE)
    assert list(committed["state"]) == ["COMPLETE"] * 4 + ["PRUNED"]
    # Trial 3's process was killed after an export that caught it running (a session ended).
    committed.loc[3, ["state", "value"]] = ["RUNNING", None]
    committed.to_csv(folder / SWEEP_TRIALS_FILE, index=False)
    # A trial queued at export stays queued (restored into a study of its own here).
    queued = committed.copy()
    queued.loc[5] = {"trial": 5, "state": "WAITING", "K": 12}
    (tmp_path / "queued").mkdir()
    queued.to_csv(tmp_path / "queued" / SWEEP_TRIALS_FILE, index=False)
    waiting = optuna.create_study(direction="maximize")
    assert restore_study(waiting, {"K": [8, 10, 12, 15]}, tmp_path / "queued") == 6
    assert [t.state.name for t in waiting.trials][3:] == ["FAIL", "PRUNED", "WAITING", "WAITING"]
    assert waiting.trials[5].params == {"K": 12} and waiting.trials[6].params == {"K": 10}
    curves = pd.read_csv(folder / SWEEP_CURVES_FILE)

    study = _sweep(tmp_path, suite, [], db="fresh.db", trials=1, results=folder)
    assert "restored 5 from" in capsys.readouterr().out
    after = pd.read_csv(folder / SWEEP_TRIALS_FILE)
    keep = ["trial", "K", "value", "pruned_at", "cell_key", "repeat_of"]
    pd.testing.assert_frame_equal(after.loc[:4, keep], committed[keep])
    assert list(after["state"]) == ["COMPLETE"] * 3 + ["FAIL", "PRUNED", "COMPLETE"]
    # The retry re-ran trial 3's choice (its cell had finished: nothing was trained again).
    assert after.loc[5, "retry_of"] == 3 and after.loc[5, "K"] == 10
    assert _fits(tmp_path, _cell(suite, 10)) == [(0, 20), (20, 40)]
    # The committed curves are the study's again, the retry's beside them.
    restored_curves = pd.read_csv(folder / SWEEP_CURVES_FILE)
    pd.testing.assert_frame_equal(restored_curves[restored_curves["trial"] < 5], curves)
    assert set(restored_curves["trial"]) == {0, 2, 3, 4, 5}
    assert study.best_value == after["value"].max()
    # The sampler knows every choice was tried: the next sweep proposes nothing new.
    assert untried(study, {"K": [8, 10, 12, 15]}) == 0

    # A storage holding another study (fewer trials, or other choices) is refused: exporting it
    # would overwrite the committed rows.
    for db, k, n, says in (("fewer.db", 15, 1, "6 trials, but"), ("other.db", 8, 6, "{'K': 15}")):
        other = optuna.create_study(
            study_name="fake-sweep", storage=f"sqlite:///{tmp_path / db}", direction="maximize"
        )
        for _ in range(n):
            other.enqueue_trial({"K": k})
            other.ask({"K": optuna.distributions.CategoricalDistribution([8, 10, 12, 15])})
        with pytest.raises(ConfigError, match="trials.csv: .*comes from another study") as err:
            _sweep(tmp_path, suite, [], db=db, trials=1, results=folder)
        assert says in str(err.value)
    assert len(pd.read_csv(folder / SWEEP_TRIALS_FILE)) == 6
    # The study the file came from, with a trial still queued when it was exported, is its own.
    check_matches(waiting, {"K": [8, 10, 12, 15]}, tmp_path / "queued")

    # Restoring needs the space it ran in, and an empty study.
    empty = optuna.create_study(direction="maximize")
    with pytest.raises(ConfigError, match=r"trials.csv: trial 4 has K = 8, not among"):
        restore_study(empty, {"K": [10, 12, 15]}, folder)
    assert restore_study(empty, {"K": [8, 10, 12, 15]}, tmp_path / "nothing") == 0
    with pytest.raises(ValueError, match="needs an empty study"):
        restore_study(study, {"K": [8, 10, 12, 15]}, folder)
    assert len(trials_frame(study, {"K": [8]})) == 6
    # A file that is not a study's export names what it lacks.
    (tmp_path / "bad").mkdir()
    committed.drop(columns="state").to_csv(tmp_path / "bad" / SWEEP_TRIALS_FILE, index=False)
    with pytest.raises(ConfigError, match=r"trials.csv: no column \['state'\]"):
        restore_study(empty, {"K": [8, 10, 12, 15]}, tmp_path / "bad")


def test_a_restored_trial_keeps_a_key_that_reads_as_a_number(tmp_path):
    # "58e6069550587289" is a cell key pandas would read as a float (inf): the restored trial
    # must still name its cell.
    from hdbench.results import SWEEP_TRIALS_FILE
    from hdbench.study_tables import restore_study

    key = "58e6069550587289"
    row = {"trial": 0, "state": "COMPLETE", "K": 8, "value": 1.0, "cell_key": key}
    pd.DataFrame([row]).to_csv(tmp_path / SWEEP_TRIALS_FILE, index=False)
    study = optuna.create_study(direction="maximize")
    assert restore_study(study, {"K": [8, 10]}, tmp_path) == 1
    assert study.trials[0].user_attrs["cell_key"] == key
