"""Time to score: the first checkpoint whose pooled mean reaches a stated score, its training
seconds from the components' measured rates, `not within budget`, and the suite key's checks."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest
import yaml

from hdbench.errors import ConfigError
from hdbench.report import time_to_score as tts
from hdbench.report.render import render_report
from hdbench.report.tables import Selection
from hdbench.suites import load_suite
from tests.fixtures.fakes import run_fake_suite_once

FIXTURES = Path(__file__).parent / "fixtures"
ENV = "maze2d-umaze"


def _suite(tmp_path: Path, figures: list) -> Path:
    """The fake suite (Diffuser and HD on the U-Maze pair) with other `figures`."""
    raw = yaml.safe_load((FIXTURES / "fake_suite.yaml").read_text())
    raw["figures"] = figures
    path = tmp_path / "fake.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


def _episodes(label: str, scores: dict[int, dict[int, list[float]]]) -> pd.DataFrame:
    """scores: updates -> training seed -> episode scores; rows as episodes.csv holds them."""
    rows = [
        {"label": label, "kind": "planner", "env": ENV, "seed": seed, "updates": u, "score": x}
        for u, by_seed in scores.items()
        for seed, xs in by_seed.items()
        for x in xs
    ]
    return pd.DataFrame(rows)


def _record(label: str, seed: int, rates: dict[str, float]) -> dict:
    """A flattened finished planner cell record with each component's s / 100 updates."""
    rec = {"key": f"{label}{seed}", "kind": "planner", "label": label, "env": ENV, "seed": seed}
    rec["train_keys"] = json.dumps({comp: f"{label}-{comp}" for comp in rates})
    for comp, rate in rates.items():
        rec[f"train.{comp}.updates"] = 4000.0
        rec[f"train.{comp}.sec_per_100_updates"] = rate
    return rec


@pytest.fixture
def frames(tmp_path):
    """Diffuser: seed 0 alone reaches 100 at 1k, the pooled mean only at 2k (exactly 100).
    HD: reaches 100 at 1k and never 120 (best 110 at 2k); its rates differ per seed."""
    loaded = load_suite(_suite(tmp_path, [{"kind": "time_to_score", "score": [100, 120]}]))
    eps = pd.concat(
        [
            _episodes(
                "Diffuser",
                {
                    1000: {0: [110, 110], 1: [80, 80]},
                    2000: {0: [105, 105], 1: [95, 95]},
                    4000: {0: [130, 130], 1: [115, 115]},
                },
            ),
            _episodes(
                "HD",
                {
                    1000: {0: [101, 101], 1: [101, 101]},
                    2000: {0: [110, 110], 1: [110, 110]},
                    4000: {0: [104, 104], 1: [106, 106]},
                },
            ),
        ],
        ignore_index=True,
    )
    records = pd.DataFrame(
        [
            _record("Diffuser", 0, {"dense": 20.0}),
            _record("Diffuser", 1, {"dense": 20.0}),
            _record("HD", 0, {"high": 10.0, "low": 4.0}),
            _record("HD", 1, {"high": 12.0, "low": 6.0}),
        ]
    )
    sel = Selection(cells=[], episodes=eps, final=eps[eps.updates == 4000], records=records)
    return loaded, sel


def _row(table: pd.DataFrame, threshold: float, planner: str) -> pd.Series:
    hit = table[(table.threshold == threshold) & (table.planner == planner)]
    assert len(hit) == 1
    return hit.iloc[0]


def test_first_checkpoint_reaching_the_pooled_mean(frames):
    loaded, sel = frames
    table = tts.time_to_score_table(loaded, sel, [100, 120])
    # Seed 0 alone is at 110 at 1k; pooled with seed 1 (80) it is 95, and 100 comes at 2k.
    diffuser = _row(table, 100, "Diffuser")
    assert diffuser.reached and diffuser.updates == 2000 and diffuser.n_seeds == 2
    assert math.isclose(diffuser.score_mean, 100.0)  # equal to the threshold counts
    assert _row(table, 120, "Diffuser").updates == 4000
    assert _row(table, 100, "HD").updates == 1000


def test_seconds_are_updates_times_the_summed_component_rates(frames):
    loaded, sel = frames
    table = tts.time_to_score_table(loaded, sel, [100, 120])
    # Diffuser: 2,000 updates x 20 s / 100 updates; 4,000 x 20 / 100.
    assert math.isclose(_row(table, 100, "Diffuser").train_seconds, 400.0)
    assert math.isclose(_row(table, 120, "Diffuser").train_seconds, 800.0)
    # HD: both levels, each the mean over seeds: high (10 + 12) / 2 + low (4 + 6) / 2 = 16.
    hd = _row(table, 100, "HD")
    assert math.isclose(hd.sec_per_100_updates, 16.0)
    assert math.isclose(hd.train_seconds, 1000 * 16.0 / 100)
    assert hd.components == "high 11 + low 5"


def test_not_within_budget_gives_the_best_mean_and_where(frames):
    loaded, sel = frames
    table = tts.time_to_score_table(loaded, sel, [100, 120])
    hd = _row(table, 120, "HD")
    assert not hd.reached and math.isnan(hd.train_seconds)
    assert hd.best_mean == 110.0 and hd.best_updates == 2000 and hd.budget_updates == 4000
    text = tts.to_markdown(loaded, table)
    line = next(x for x in text.splitlines() if "| HD |" in x)
    assert "not within budget (best 110.0 at 2,000 updates)" in line
    assert "1,000 updates: 160 s" in line


def test_an_unmeasured_level_leaves_the_seconds_unknown(frames):
    loaded, sel = frames
    records = sel.records.copy()
    records.loc[records.label == "HD", "train.low.sec_per_100_updates"] = math.nan
    sel = Selection(cells=[], episodes=sel.episodes, final=sel.final, records=records)
    hd = _row(tts.time_to_score_table(loaded, sel, [100]), 100, "HD")
    # Not the high level's seconds alone: that would understate HD's cost.
    assert hd.reached and math.isnan(hd.train_seconds)


@pytest.fixture(scope="module")
def fake_results(tmp_path_factory):
    """Results of the fake suite as the runner writes them (fake planner, no training)."""
    return run_fake_suite_once(tmp_path_factory.mktemp("fake"))[1]


@pytest.mark.slow
def test_report_renders_the_section_and_csv_only_when_asked(fake_results, tmp_path):
    out = tmp_path / "report"
    asked = _suite(tmp_path, [{"kind": "budget"}, {"kind": "time_to_score", "score": 5}])
    text = render_report(asked, results_dir=fake_results, out_dir=out).read_text()
    assert "## Time to score" in text and "score ≥ 5" in text and "`time_to_score.csv`" in text
    csv = pd.read_csv(out / "time_to_score.csv")
    assert set(csv.planner) == {"Diffuser", "HD"} and set(csv.threshold) == {5.0}
    assert set(csv.env) == {"maze2d-umaze", "multi2d-umaze"}  # planner rows only
    plain = _suite(tmp_path, [{"kind": "budget"}])
    text = render_report(plain, results_dir=fake_results, out_dir=out).read_text()
    assert "## Time to score" not in text and not (out / "time_to_score.csv").exists()


@pytest.mark.parametrize(
    ("figure", "expected"),
    [
        ({"kind": "time_to_score"}, ["figures.0", "needs `score`", "score: [100, 120]"]),
        ({"kind": "time_to_score", "score": []}, ["figures.0", "needs `score`"]),
        ({"kind": "time_to_score", "score": "high"}, ["figures.0.score.0", "valid number"]),
        ({"kind": "time_to_score", "score": float("nan")}, ["figures.0", "score", "finite"]),
        ({"kind": "time_to_score", "score": [float("inf")]}, ["figures.0", "score", "finite"]),
        ({"kind": "time_to_score", "score": True}, ["figures.0.score", "are numbers"]),
        ({"kind": "time_to_score", "score": [100, 100]}, ["figures.0", "threshold twice"]),
        ({"kind": "budget", "score": 100}, ["figures.0", "`score` is a key of time_to_score"]),
        ({"kind": "time_to_score", "score": 100, "labels": ["HD"]}, ["figures.0", "`labels`"]),
        ({"kind": "time_to_scor", "score": 100}, ["figures.0.kind", "'time_to_score'"]),
    ],
)
def test_bad_time_to_score_config_names_the_key(tmp_path, figure, expected):
    path = _suite(tmp_path, [figure])
    with pytest.raises(ConfigError) as info:
        load_suite(path)
    msg = str(info.value)
    assert str(path) in msg
    for fragment in expected:
        assert fragment in msg, (fragment, msg)


def test_one_or_more_thresholds_in_the_files_order(tmp_path):
    figures = [
        {"kind": "time_to_score", "score": 120},
        {"kind": "budget"},
        {"kind": "time_to_score", "score": [100, 120]},
    ]
    assert tts.thresholds(load_suite(_suite(tmp_path, figures))) == [120.0, 100.0]
