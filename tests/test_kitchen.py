"""The kitchen family: D4RL's scoring in FrankaKitchen-v1 (25 per task), the real Minari ids
refused at validation with the offline message (and shown as such in the Table 2 report), and
the synthetic smoke data through the whole path (train, closed-loop HD-DA, scored rows)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from hdbench.errors import ConfigError
from hdbench.families.base import DatasetInfo, EvalSpec
from tests.fixtures.fakes import quiet_runner

SMOKE_SUITE = """\
name: kitchen_smoke
tier: smoke
envs: [kitchen-mixed]
baselines:
  - {label: HD-DA, planner: hd_da}
references: [random]
"""


class _ZeroPlanner:
    """Plans 4 zero actions per observation (the arm holds still)."""

    def plan_actions(self, obs: np.ndarray, goals: None) -> np.ndarray:
        assert obs.shape[1:] == (59,)
        return np.zeros((len(obs), 4, 9))


class _TasksDoneAtReset(gym.Wrapper):
    """Puts the joints of `tasks` at their goals right after each reset."""

    def __init__(self, env: gym.Env, tasks: list[str]) -> None:
        super().__init__(env)
        self.tasks = tasks

    def reset(self, **kwargs):
        from gymnasium_robotics.envs.franka_kitchen.kitchen_env import (
            OBS_ELEMENT_GOALS,
            OBS_ELEMENT_INDICES,
        )

        out = self.env.reset(**kwargs)
        for task in self.tasks:
            self.env.unwrapped.data.qpos[OBS_ELEMENT_INDICES[task]] = OBS_ELEMENT_GOALS[task]
        return out


@pytest.mark.parametrize("done, score", [([], 0.0), (["microwave", "kettle"], 50.0), (None, 100.0)])
def test_the_score_is_25_per_task_completed(monkeypatch, done, score) -> None:
    from hdbench.families.kitchen import envs
    from hdbench.families.kitchen.family import KitchenFamily

    tasks = list(envs.TASKS["kitchen-mixed"]) if done is None else done
    real = envs.make_env
    monkeypatch.setattr(envs, "make_env", lambda env: _TasksDoneAtReset(real(env), tasks))
    info = DatasetInfo("unused", "unused", envs.OBS_DIM, envs.ACT_DIM)
    spec = EvalSpec(mode="closed", replan_every=4, max_steps=5)
    rows = KitchenFamily().evaluate(_ZeroPlanner(), "kitchen-mixed", info, 2, 0, spec)
    for row in rows:
        # Each task is rewarded once (D4RL's removal of completed tasks), so return = tasks.
        assert row["tasks"] == len(tasks) and row["return"] == len(tasks)
        assert row["score"] == pytest.approx(score)
        # All four done ends the episode at once (D4RL's termination on completion).
        assert row["all_tasks"] == (len(tasks) == 4)
        assert row["length"] == (1 if len(tasks) == 4 else 5)
        assert "score_own" not in row and "terminated" not in row


def test_the_eval_env_is_d4rls_four_task_kitchen() -> None:
    from hdbench.families.kitchen.envs import TASKS, flat_obs, make_env

    assert set(TASKS["kitchen-partial"]) == {"microwave", "kettle", "light switch", "slide cabinet"}
    assert set(TASKS["kitchen-mixed"]) == {"microwave", "kettle", "bottom burner", "light switch"}
    env = make_env("kitchen-partial")
    try:
        assert env.spec.max_episode_steps == 280
        obs, info = env.reset(seed=0)
        assert set(info["tasks_to_complete"]) == set(TASKS["kitchen-partial"])
        assert set(obs["desired_goal"]) == set(TASKS["kitchen-partial"])
        assert flat_obs(obs).shape == (59,) and env.action_space.shape == (9,)
    finally:
        env.close()


def test_a_suite_naming_the_real_minari_id_fails_at_validation(tmp_path, monkeypatch) -> None:
    from hdbench.suites import load_suite

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    suite = tmp_path / "k.yaml"
    suite.write_text(
        "name: k\ntier: cpu\nenvs: [kitchen-partial]\ndataset: D4RL/kitchen/partial-v2\n"
        "baselines:\n  - {label: HD-DA, planner: hd_da}\n"
    )
    with pytest.raises(ConfigError) as err:
        load_suite(suite)
    msg = str(err.value)
    assert str(suite) in msg and "kitchen-partial" in msg and "'D4RL/kitchen/partial-v2'" in msg
    assert "minari download D4RL/kitchen/partial-v2" in msg and "cannot be generated" in msg
    # Without `dataset:` a cpu-tier suite has no data either: it says which id to name.
    suite.write_text(suite.read_text().replace("dataset: D4RL/kitchen/partial-v2\n", ""))
    with pytest.raises(ConfigError) as err:
        load_suite(suite)
    assert "D4RL/kitchen/partial-v2" in str(err.value) and "tier 'cpu'" in str(err.value)


def test_the_table2_report_says_the_rows_need_the_minari_dataset(tmp_path, monkeypatch) -> None:
    from hdbench.cli import main

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    # Through the CLI, as a user renders it (the command itself must not refuse the suite).
    argv = ["report", "table2_kitchen", "--no-mlflow", "--results-dir", str(tmp_path / "results")]
    assert main([*argv, "--out", str(tmp_path / "report")]) == 0
    readme = tmp_path / "report" / "README.md"
    table = readme.read_text().split("## Table")[1].split("## Claims")[0]
    rows = [line for line in table.splitlines() if line.startswith(("| Kitchen", "| Average"))]
    assert len(rows) == 3
    for line in rows:
        assert line.count("needs the Minari dataset") == 2  # Diffuser and HD-DA, not the paper's
    assert "| 73.3 ± 1.4 |" in rows[0] and "| 71.7 ± 2.7 |" in rows[1]
    assert "minari download D4RL/kitchen/mixed-v2" in readme.read_text()
    assert "needs the Minari dataset" in (tmp_path / "report" / "table.tex").read_text()


@pytest.mark.slow
def test_the_synthetic_data_is_in_minaris_kitchen_format(tmp_path, monkeypatch) -> None:
    import minari

    from hdbench.data.minari_io import env_id, read_local_metadata
    from hdbench.families.base import DatasetSpec
    from hdbench.families.kitchen.family import KitchenFamily

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    family = KitchenFamily()
    info = family.dataset(DatasetSpec(name="kitchen-partial", tier="smoke"), progress=False)
    assert (info.obs_dim, info.act_dim) == (59, 9)
    assert info.dataset_id == "hdbench/kitchen-partial-synthetic-smoke-s0-v0"
    assert env_id(read_local_metadata(info.dataset_id)) == "FrankaKitchen-v1"
    raw = next(minari.load_dataset(info.dataset_id).iterate_episodes())
    assert set(raw.observations) == {"observation", "achieved_goal", "desired_goal"}
    assert set(raw.observations["desired_goal"]) == {
        "microwave",
        "kettle",
        "light switch",
        "slide cabinet",
    }
    episodes = family.episodes(info)
    assert len(episodes) == 4 and sum(len(e) for e in episodes) == 160
    assert episodes[0].observations.shape == (41, 59) and episodes[0].actions.shape == (40, 9)
    assert episodes[0].goals is None and not episodes[0].terminated
    # Generated once: asking again finds it.
    again = family.dataset(DatasetSpec(name="kitchen-partial", tier="smoke"), progress=False)
    assert again.data_key == info.data_key


@pytest.mark.slow
def test_the_smoke_path_trains_and_scores_closed_loop_hd_da(tmp_path, monkeypatch) -> None:
    """Synthetic data -> HD-DA (both levels and J, a few updates) -> closed-loop episodes in
    FrankaKitchen-v1 -> rows scored 25 x tasks -> report."""
    from hdbench.report.render import render_report
    from hdbench.results import load_episodes
    from hdbench.suites import expand, load_suite

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    suite = tmp_path / "kitchen_smoke.yaml"
    suite.write_text(SMOKE_SUITE)
    loaded = load_suite(suite)
    cells = expand(loaded)
    spec = cells[0].evaluation
    assert (spec.mode, spec.replan_every, spec.max_steps) == ("closed", 4, 8)
    runner = quiet_runner(loaded, tmp_path)
    summary = runner.run()
    assert len(summary.finished) == len(cells) == 2 and not summary.failed
    eps = load_episodes(tmp_path / "results")
    assert set(eps["family"]) == {"kitchen"} and len(eps) == 2 * cells[0].episodes
    assert ((eps["length"] >= 1) & (eps["length"] <= 8)).all()
    assert np.allclose(eps["score"], 25.0 * eps["tasks"]) and np.isfinite(eps["score"]).all()
    planner = eps[eps["label"] == "HD-DA"]
    assert (planner["plan_calls"] >= np.ceil(planner["length"] / 4)).all()
    record = runner.store.record(next(c.key for c in cells if c.kind == "planner"))
    assert record["dataset_id"] == "hdbench/kitchen-mixed-synthetic-smoke-s0-v0"
    readme = render_report(suite, results_dir=tmp_path / "results", out_dir=tmp_path / "report")
    text = readme.read_text()
    assert "Kitchen Mixed" in text and "D4RL's kitchen score" in text
    assert "needs the Minari dataset" not in text
