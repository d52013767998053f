"""The env-family seam: a new family plugs in with one module and one registry line; closed loop
and real Minari ids are reachable from a suite file; the maze family behind the real runner."""

from __future__ import annotations

import pandas as pd
import pytest

from hdbench import families
from hdbench.errors import ConfigError
from hdbench.report.render import render_report
from hdbench.results import load_episodes
from hdbench.suites import expand, load_suite
from tests.fixtures.fakes import quiet_runner

LINE_SUITE = """\
name: line
tier: smoke
envs: [line-1d]
episodes: 4
eval_checkpoints: [1.0]
save_plans: 2
baselines:
  - label: Diffuser
    planner: diffuser
    overrides: {horizon: 8, dim: 8, dim_mults: [1, 2], n_diffusion_steps: 4, train_steps: 6,
                checkpoint_every: 3, batch_size: 4, ema_start: 0, ema_every: 1}
references: [still]
figures: [{kind: budget}, {kind: plans}]
"""


@pytest.mark.slow
def test_a_new_family_is_one_module_and_one_registry_line(tmp_path, monkeypatch):
    # The one registry line; everything else is tests/fixtures/fake_family.py.
    monkeypatch.setitem(families._REGISTRY, "line", "tests.fixtures.fake_family:LineFamily")
    suite = tmp_path / "line.yaml"
    suite.write_text(LINE_SUITE)
    loaded = load_suite(suite)
    cells = expand(loaded)
    assert [(c.family, c.kind) for c in cells] == [("line", "planner"), ("line", "reference")]
    # The family's default protocol reaches the cell (its episode length).
    assert cells[0].evaluation.max_steps == 30
    runner = quiet_runner(loaded, tmp_path)
    summary = runner.run()  # the real Diffuser, trained on the family's 2-d observations
    assert len(summary.finished) == 2 and not summary.failed
    assert runner.family("line").closed  # released when the run ends
    eps = load_episodes(tmp_path / "results")
    assert set(eps["family"]) == {"line"} and "reached" in eps
    readme = render_report(suite, results_dir=tmp_path / "results", out_dir=tmp_path / "report")
    text = readme.read_text()
    assert "Line 1D" in text and "Stand still" in text and "Goal reached" in text
    assert (tmp_path / "report" / "plans_line-1d.png").is_file()


def test_an_unknown_reference_names_the_family_and_what_is_allowed(tmp_path, monkeypatch):
    monkeypatch.setitem(families._REGISTRY, "line", "tests.fixtures.fake_family:LineFamily")
    suite = tmp_path / "line.yaml"
    suite.write_text(LINE_SUITE.replace("references: [still]", "references: [expert]"))
    with pytest.raises(ConfigError) as err:
        load_suite(suite)
    assert all(s in str(err.value) for s in (str(suite), "'expert'", "line", "still"))


def test_eval_resolves_family_then_tier_then_suite_then_baseline(tmp_path):
    suite = tmp_path / "s.yaml"
    suite.write_text(
        "name: s\ntier: smoke\nenvs: [maze2d-umaze]\neval: {mode: closed, replan_every: 4}\n"
        "baselines:\n  - {label: HD, planner: hd}\n"
        "  - {label: SD, planner: sd, eval: {replan_every: 15, max_steps: 100}}\n"
        "references: [expert]\n"
    )
    by = {c.label: c.evaluation for c in expand(load_suite(suite))}
    assert (by["HD"].mode, by["HD"].replan_every, by["HD"].max_steps) == ("closed", 4, None)
    assert (by["SD"].mode, by["SD"].replan_every, by["SD"].max_steps) == ("closed", 15, 100)
    # Reference controllers always act every step.
    assert (by["Expert"].mode, by["Expert"].replan_every) == ("closed", 1)
    # Without a suite `eval`, the tier's maze setting (open loop) applies.
    plain = tmp_path / "p.yaml"
    plain.write_text(suite.read_text().replace("eval: {mode: closed, replan_every: 4}\n", ""))
    assert expand(load_suite(plain))[0].evaluation.mode == "open"


def test_a_missing_minari_id_fails_at_validation_with_the_offline_message(tmp_path):
    suite = tmp_path / "d.yaml"
    suite.write_text(
        "name: d\ntier: smoke\nenvs: [maze2d-umaze]\ndataset: D4RL/pointmaze/umaze-v2\n"
        "baselines:\n  - {label: HD, planner: hd}\n"
    )
    with pytest.raises(ConfigError) as err:
        load_suite(suite)
    msg = str(err.value)
    assert str(suite) in msg and "maze2d-umaze" in msg
    assert "minari download D4RL/pointmaze/umaze-v2" in msg
    assert "hdbench data generate maze2d-umaze" in msg


@pytest.mark.slow
def test_closed_loop_hd_on_umaze_through_the_real_runner(tmp_path, monkeypatch):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    suite = tmp_path / "closed.yaml"
    suite.write_text(
        "name: closed\ntier: smoke\nenvs: [maze2d-umaze]\nepisodes: 3\neval_checkpoints: [1.0]\n"
        "dataset_steps: 3000\nsave_plans: 0\n"
        "eval: {mode: closed, replan_every: 1, max_steps: 40}\n"
        "baselines:\n  - {label: HD, planner: hd, overrides: {train_steps: 10, "
        "checkpoint_every: 5}}\n"
    )
    loaded = load_suite(suite)
    runner = quiet_runner(loaded, tmp_path)
    calls = []
    real_build = runner.planner_factory

    def counting_factory(config, obs_dim, act_dim):
        planner = real_build(config, obs_dim, act_dim)
        act = planner.act

        def counted(obs, goals):
            calls.append(len(obs))
            return act(obs, goals)

        planner.act = counted
        return planner

    runner.planner_factory = counting_factory
    summary = runner.run()
    assert len(summary.finished) == 1, runner.store.record(expand(loaded)[0].key)
    # Closed loop: one batched `act` call per env step for all 3 episodes, none for `plan`.
    assert calls == [3] * 40
    eps = pd.read_csv(tmp_path / "results" / "episodes.csv")
    assert len(eps) == 3 and (eps["length"] == 40).all()
