"""Committed results stay valid: every stored cell is a current cell (a rerun recomputes none),
the committed reports re-render unchanged from `results/`, and the key migration moves a cell
stored under an old key without losing anything."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from hdbench.migrate import legacy_key_v1, legacy_key_v2, migrate
from hdbench.paths import project_root
from hdbench.report.precision import stand_in_keys
from hdbench.report.render import render_report
from hdbench.results import ResultStore, load_cell_records
from hdbench.suites import expand, load_suite
from tests.fixtures.fakes import FakeBackend, quiet_runner

# Re-renders every committed report and re-reads every committed cell: `make test-fast` leaves
# these out.
pytestmark = pytest.mark.slow

ROOT = project_root()
# Results a run writes but git ignores (the demo's) are not committed results.
IGNORED = {
    line.strip().strip("/").removeprefix("results/")
    for line in (ROOT / ".gitignore").read_text().splitlines()
    if line.strip().startswith("/results/")
}
COMMITTED = sorted(
    p.name
    for p in (ROOT / "results").iterdir()
    if (ROOT / "suites" / f"{p.name}.yaml").is_file() and p.name not in IGNORED
)


@pytest.mark.parametrize("suite", COMMITTED)
def test_every_committed_cell_is_a_current_cell(suite):
    cells = expand(load_suite(suite))
    records = load_cell_records(ROOT / "results" / suite)
    # A bf16 recipe computed at fp32 (the precision policy, on a CPU without native bf16) is
    # stored under its twin's key, which is just as current: the report reads it for the recipe,
    # by the same rule (stand_in_keys).
    finished = {r["key"]: r.get("precision_reason") for r in records if r["status"] == "finished"}
    keys = {c.key for c in cells} | set(stand_in_keys(cells, finished))
    stored = {r["key"] for r in records}
    # A suite none of whose cells has run may hold only its saved estimate (estimate --save).
    only_estimate = not stored and (ROOT / "results" / suite / "estimate.csv").is_file()
    assert (stored or only_estimate) and stored <= keys


# Every committed report of a suite, its results committed or not: a suite that cannot run here
# (table2_kitchen: its Minari datasets are not downloadable offline) renders its "not run" report
# from the suite file alone, and that report must not drift either.
REPORTED = sorted(
    p.name
    for p in (ROOT / "reports").iterdir()
    if p.is_dir() and (ROOT / "suites" / f"{p.name}.yaml").is_file() and p.name not in IGNORED
)


@pytest.mark.parametrize("suite", REPORTED)
def test_committed_reports_re_render_unchanged(suite, tmp_path):
    readme = render_report(suite, out_dir=tmp_path)
    committed = ROOT / "reports" / suite
    for name in ("table.csv", "claims.csv", "floors.csv", "table.tex", "time_to_score.csv"):
        if (committed / name).is_file():
            assert (tmp_path / name).read_text() == (committed / name).read_text(), name
    assert readme.read_text() == (committed / "README.md").read_text()


def _stored_episodes(key: str, cell, **columns) -> pd.DataFrame:
    """Two episode rows of `cell` as an older schema stored them under `key` (plus `columns`)."""
    return pd.DataFrame(
        {
            "cell_key": key,
            "suite": "fake",
            "label": cell.label,
            "kind": "planner",
            "planner": cell.planner,
            **columns,
            "env": cell.env,
            "seed": cell.seed,
            "tier": "smoke",
            "updates": [20, 40],
            "episode": 0,
            "return": 1.0,
            "score": 2.0,
        }
    )


def test_migration_moves_a_v1_cell_and_a_rerun_recomputes_nothing(tmp_path, monkeypatch):
    from hdbench.families.maze.family import MazeFamily

    # The mechanism, for cells scored as v1 scored them (mazes before D4RL's scale).
    monkeypatch.setattr(MazeFamily, "scoring", "")
    fixtures = ROOT / "tests" / "fixtures"
    loaded = load_suite(fixtures / "fake_suite.yaml")
    cell = next(c for c in expand(loaded) if c.kind == "planner")
    old = legacy_key_v1(cell)
    assert old is not None and old != cell.key
    # A cell as v1 stored it: under its old key, no `family` column.
    store = ResultStore(tmp_path / "results")
    store.write_record({"key": old, "status": "finished", "label": cell.label, "error": ""})
    eps = _stored_episodes(old, cell)
    (store.root / "episodes").mkdir(parents=True)
    eps.to_csv(store.root / "episodes" / f"{old}.csv", index=False)
    store.save_plans(old, 40, np.zeros((1, 4)), np.zeros((1, 4)), np.zeros((1, 3, 4)))

    assert migrate(loaded, store) == [(old, cell.key)]
    record = store.record(cell.key)
    assert record["previous_key"] == old and record["family"] == "maze2d"
    assert record["eval"] == {"mode": "open", "replan_every": 1, "max_steps": None}
    moved = store.episodes(cell.key)
    assert set(moved["cell_key"]) == {cell.key} and set(moved["family"]) == {"maze2d"}
    assert list(store.plans(cell.key)) == [40]
    assert store.record(old) is None and store.episodes(old) is None
    assert migrate(loaded, store) == []  # idempotent

    backend = FakeBackend()
    runner = quiet_runner(
        loaded,
        tmp_path,
        fake=True,
        results_dir=store.root,
        families={"maze2d": backend},
        only=[cell.label],
        seeds=[cell.seed],
    )
    summary = runner.run()
    assert cell.key in summary.skipped and cell.key not in summary.finished


def test_migration_moves_a_label_keyed_cell_to_its_label_free_key(tmp_path):
    # v2 keys held the baseline's label; a stored v2 cell keeps its files and its label.
    loaded = load_suite(ROOT / "tests" / "fixtures" / "fake_suite.yaml")
    cell = next(c for c in expand(loaded) if c.kind == "planner")
    old = legacy_key_v2(cell)
    assert old != cell.key
    store = ResultStore(tmp_path / "results")
    store.write_record({"key": old, "status": "finished", "label": cell.label, "error": ""})
    store.write_episodes(old, _stored_episodes(old, cell, family=cell.family))
    assert migrate(loaded, store) == [(old, cell.key)]
    assert store.record(cell.key)["previous_key"] == old
    assert store.record(cell.key)["label"] == cell.label
    assert list(store.episodes(cell.key)["score"]) == [2.0, 2.0]
    assert store.record(old) is None and migrate(loaded, store) == []


def test_a_cell_scored_on_d4rls_scale_has_no_v1_key():
    # v1 results are on hdbench's own scale: they must never be renamed to a D4RL-scored key.
    cell = next(c for c in expand(load_suite(ROOT / "tests" / "fixtures" / "fake_suite.yaml")))
    assert cell.scoring == "d4rl-v1" and legacy_key_v1(cell) is None


def test_a_closed_loop_cell_has_no_v1_key(tmp_path, monkeypatch):
    from hdbench.families.maze.family import MazeFamily

    monkeypatch.setattr(MazeFamily, "scoring", "")
    suite = tmp_path / "c.yaml"
    suite.write_text(
        "name: c\ntier: smoke\nenvs: [maze2d-umaze]\neval: {mode: closed}\n"
        "baselines:\n  - {label: HD, planner: hd}\n"
    )
    assert legacy_key_v1(expand(load_suite(suite))[0]) is None


def test_committed_wallclock_report_re_renders_unchanged(tmp_path):
    # Table 6 is rendered from the benchmark's results files, not from a suite's cells.
    from hdbench.report import wallclock

    committed = ROOT / "reports" / wallclock.NAME
    if not committed.is_dir():
        pytest.skip("no committed Table 6 report")
    readme = wallclock.render(out_dir=tmp_path)
    for name in ("README.md", "train.csv", "plan.csv"):
        assert (tmp_path / name).read_text() == (committed / name).read_text(), name
    assert readme.name == "README.md"


SELECT_SUITES = sorted(
    p.stem
    for p in (ROOT / "suites").glob("*.yaml")
    if p.stem != "tiers"
    and any(f.kind == "select" for f in load_suite(p, missing_data_ok=True).suite.figures)
)


@pytest.mark.parametrize("suite", SELECT_SUITES)
def test_reporting_suites_hold_exactly_the_committed_choices(suite):
    """The suites in a select figure's `used_by` set its field per env to exactly the values
    chosen from the committed validation results (none before a choice exists)."""
    from hdbench.report import selection, tables
    from hdbench.results import load_cells, load_episodes

    loaded = load_suite(suite)
    spec = selection.figure_spec(loaded)
    assert spec.used_by, f"{suite}: name the suites that report with the choices (`used_by`)"
    results = ROOT / "results" / suite
    sel = tables.select(loaded, load_cells(results), load_episodes(results))
    users = [load_suite(name) for name in spec.used_by]
    assert selection.mismatches(loaded, selection.choices_table(loaded, sel), users) == []


def test_the_guide_effect_suites_chosen_cells_are_table2s():
    """gym_guide_effect's `<planner> (chosen)` baselines hold table2_gym's guide scales on its
    envs (those a baseline's `envs` limits it to), so its chosen cells are Table 2's own (the same
    keys) and the test reads them."""
    effect, table2 = load_suite("gym_guide_effect").suite, load_suite("table2_gym").suite
    reported = {b.label: b for b in table2.baselines}
    chosen = [b for b in effect.baselines if b.label.endswith(" (chosen)")]
    assert chosen
    for b in chosen:
        theirs = reported[b.label.removesuffix(" (chosen)")].overrides.get("guide_scale") or {}
        want = {env: theirs.get(env) for env in b.envs or effect.envs}
        assert b.overrides["guide_scale"] == want, b.label
