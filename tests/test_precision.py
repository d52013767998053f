"""Precision as a policy (`--precision auto|fp32|bf16`): a bf16 recipe trains at fp32 where the
device has no native bf16, as a cell of its own (the fp32 recipe's key); forcing bf16 there is
refused before training; a recipe already finished at bf16 stays finished."""

from __future__ import annotations

from pathlib import Path

import pytest

import hdbench.runner.precision
import hdbench.runner.training
from hdbench.errors import ConfigError
from hdbench.report.precision import precision_line
from hdbench.results import load_cell_records
from hdbench.runner.options import RunOptions
from hdbench.runner.precision import effective_precision
from hdbench.suites import expand, load_suite
from hdbench.suites.precision import with_bf16
from tests.fixtures.fakes import quiet_runner

FIXTURES = Path(__file__).parent / "fixtures"


def _suite(path: Path, bf16: bool) -> Path:
    """The fake suite, its Diffuser baseline with `bf16: true` where `bf16`."""
    text = (FIXTURES / "fake_suite.yaml").read_text()
    anchor = "checkpoint_every: 10}}\n  - {label: HD"
    assert anchor in text
    extra = ", bf16: true" if bf16 else ""
    path.write_text(text.replace(anchor, f"checkpoint_every: 10{extra}}}}}\n  - {{label: HD"))
    return path


def _runner(tmp_path: Path, suite: Path, **options):
    return quiet_runner(load_suite(suite), tmp_path, fake=True, only=["Diffuser"], **options)


@pytest.fixture
def no_native_bf16(monkeypatch):
    """This CPU as an AVX2-only one, whatever the test machine has."""
    for module in (hdbench.runner.precision, hdbench.runner.training):
        monkeypatch.setattr(module, "native_bf16", lambda device: False)


def test_the_policy_in_words() -> None:
    assert effective_precision(True, "auto", "cpu").name in ("bf16", "fp32")
    assert effective_precision(False, "auto", "cpu").reason == "recipe"
    assert effective_precision(True, "fp32", "cpu").reason == "forced"
    assert effective_precision(False, "bf16", "cpu").bf16
    assert effective_precision(True, "bf16", "cpu").reason == "recipe"
    with pytest.raises(ConfigError, match="--precision 'fp16'"):
        RunOptions(precision="fp16")


def test_a_bf16_recipe_trains_at_fp32_here_under_its_fp32_key(tmp_path, no_native_bf16):
    bf16_suite = _suite(tmp_path / "bf16.yaml", bf16=True)
    fp32_suite = _suite(tmp_path / "fp32.yaml", bf16=False)
    recipe = [c for c in expand(load_suite(bf16_suite)) if c.label == "Diffuser"]
    fp32 = {(c.env, c.seed): c.key for c in expand(load_suite(fp32_suite)) if c.label == "Diffuser"}
    # The fp32 substitute of a bf16 recipe is the fp32 recipe's cell.
    assert all(with_bf16(c, False).key == fp32[c.env, c.seed] for c in recipe)
    assert all(c.key != fp32[c.env, c.seed] for c in recipe)

    summary = _runner(tmp_path, bf16_suite).run()
    assert len(summary.finished) == len(recipe) and not summary.failed
    records = load_cell_records(tmp_path / "results")
    assert {r["key"] for r in records} == set(fp32.values())
    assert all(r["precision"] == "fp32" for r in records)
    assert all(r["precision_reason"] == "policy: no native bf16 on cpu" for r in records)
    assert all(r["config"]["bf16"] is False for r in records)
    # Run again: the substitutes are finished, nothing is computed.
    again = _runner(tmp_path, bf16_suite).run()
    assert len(again.skipped) == len(recipe) and not again.finished
    # The report reads them for the recipe's cells, and its caption says at what precision.
    sel = _selection(bf16_suite, tmp_path / "results")
    assert not [c for c in sel.missing if c.label == "Diffuser"] and sel.stale.empty
    assert set(sel.final["cell_key"]) == set(fp32.values())
    from hdbench.report.index import _finished

    assert _finished(tmp_path / "results", recipe) == len(recipe)  # the index counts them too
    line = precision_line(sel.records)
    assert line.startswith("precision: Diffuser at fp32 (policy: no native bf16 on cpu, 4 cells)")


def test_bf16_forced_on_this_cpu_is_refused_before_training(tmp_path, no_native_bf16):
    summary = _runner(tmp_path, _suite(tmp_path / "s.yaml", bf16=False), precision="bf16").run()
    assert summary.failed and not summary.finished
    records = load_cell_records(tmp_path / "results")
    assert all(r["status"] == "failed" and "train_report" not in r for r in records)
    assert all("--precision bf16" in r["error"] and "--slow-bf16" in r["error"] for r in records)
    assert all(r["precision"] == "bf16" and r["precision_reason"] == "forced" for r in records)


def test_a_finished_bf16_recipe_stays_finished_under_auto(tmp_path, no_native_bf16):
    suite = _suite(tmp_path / "bf16.yaml", bf16=True)
    first = _runner(tmp_path, suite, slow_bf16=True).run()  # the recipe at bf16, emulated
    assert first.finished and not first.failed
    records = load_cell_records(tmp_path / "results")
    assert all(r["precision"] == "bf16" and r["precision_reason"] == "recipe" for r in records)
    again = _runner(tmp_path, suite).run()
    assert sorted(again.skipped) == sorted(first.finished) and not again.finished
    assert len(load_cell_records(tmp_path / "results")) == len(records)
    # Every cell as its recipe says: the report has no precision line.
    assert precision_line(_selection(suite, tmp_path / "results").records) == ""


def _selection(suite: Path, results: Path):
    from hdbench.report.tables import select
    from hdbench.results import load_cells, load_episodes

    return select(load_suite(suite), load_cells(results), load_episodes(results))
