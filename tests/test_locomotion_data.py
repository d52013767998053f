"""Locomotion datasets: a tiny SAC run (600 steps, checkpoints every 200, killed once at 200 and
resumed) feeds a tiny dataset per level, written as local Minari datasets under tmp paths."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hdbench.data.minari_io import load_episodes, local_dataset_path, read_local_metadata
from hdbench.errors import ConfigError, HdbenchError
from hdbench.families.locomotion import datasets, sac
from hdbench.families.locomotion.envs import ENVS, LEVELS, dims, make_env, split_name
from hdbench.families.locomotion.sac import CurveRow, closest_to_third
from tests.fixtures.killed_learner import train_killed_at

SAC_RUN, EVERY, KILL_AT, STEPS = 600, 200, 200, 300


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The smoke tier shrunk to a 600-step SAC run; SAC runs and datasets under tmp paths. The
    run is killed after its checkpoint at 200 steps, then resumed by the first generation."""
    root = tmp_path_factory.mktemp("loco")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MINARI_DATASETS_PATH", str(root / "minari"))
        mp.setattr(sac, "runs_dir", lambda: root / "sac")
        mp.setitem(sac.SAC_STEPS, "smoke", {env: SAC_RUN for env in ENVS})
        mp.setitem(sac.CHECKPOINT_EVERY, "smoke", EVERY)
        train_killed_at(mp, KILL_AT, lambda: sac.train_sac("hopper", "smoke", 0, progress=False))
        run_dir = root / "sac" / sac.run_name("hopper", "smoke", 0)
        before = sac.read_curve(run_dir)
        ids = {
            lvl: datasets.generate_dataset(
                f"hopper-{lvl}",
                tier="smoke",
                steps=None if lvl == "medium-replay" else STEPS,
                progress=False,
            )
            for lvl in LEVELS
        }
        yield {"root": root, "run_dir": run_dir, "before_resume": before, "ids": ids, "mp": mp}


@pytest.mark.slow
def test_killed_sac_run_resumes_from_its_last_checkpoint(tiny) -> None:
    assert [r.steps for r in tiny["before_resume"]] == [200]
    run = sac.train_sac("hopper", "smoke", 0, progress=False)  # done: loaded, not trained
    assert run.path == tiny["run_dir"] and run.steps == SAC_RUN
    assert run.resumed_at == [KILL_AT] and run.resets_at == []  # from 200, exactly
    assert [r.steps for r in run.curve] == [200, 400, 600]
    assert run.curve[:1] == tiny["before_resume"]  # rows before the kill kept as they were
    assert sorted(p.name for p in run.path.glob("policy_*.npz")) == [
        "policy_200.npz",
        "policy_400.npz",
        "policy_600.npz",
    ]
    assert [p.name for p in run.path.glob("ckpt-*")] == ["ckpt-600"]
    # The kill changed nothing: the same run uninterrupted has the same curve, the same
    # snapshots and the same replayed stream (the kill fell mid-episode: no episode ends there).
    straight = sac.train_sac("hopper", "smoke", 0, progress=False, root=tiny["root"] / "straight")
    assert straight.resumed_at == []
    assert [r[:3] for r in run.curve] == [r[:3] for r in straight.curve]
    for steps in (400, 600):
        ours, theirs = run.snapshot(steps).state_dict(), straight.snapshot(steps).state_dict()
        assert all(np.array_equal(ours[k], theirs[k]) for k in theirs), steps
    episodes, expected = run.replay_until(SAC_RUN), straight.replay_until(SAC_RUN)
    ends = np.cumsum([len(e) for e in episodes])
    assert ends[-1] == SAC_RUN and KILL_AT not in ends
    assert len(episodes) == len(expected)
    for e, x in zip(episodes, expected, strict=True):
        assert np.array_equal(e.observations, x.observations)
        assert np.array_equal(e.actions, x.actions) and np.array_equal(e.rewards, x.rewards)
        assert (e.terminated, e.truncated) == (x.terminated, x.truncated)
        assert e.observations.shape == (len(e) + 1, dims("hopper")[0])
        assert e.terminated != e.truncated
    # A snapshot is the actor itself: its deterministic action is what the curve evaluated.
    policy = run.snapshot(run.medium_step)
    obs = make_env("hopper").reset(seed=0)[0]
    assert np.all(np.abs(policy.act(obs)) <= 1.0)
    rng = np.random.default_rng(0)
    assert not np.allclose(policy.act(obs, rng), policy.act(obs))


@pytest.mark.slow
def test_levels_load_with_terminations_and_truncations_apart(tiny) -> None:
    import minari

    run = sac.load_run(tiny["run_dir"])
    for level, dataset_id in tiny["ids"].items():
        block = read_local_metadata(dataset_id)["hdbench"]
        episodes = load_episodes(dataset_id, stitched=False)
        assert len(episodes) == block["episodes"]
        assert sum(len(e) for e in episodes) == block["steps"]
        expected = run.medium_step if level == "medium-replay" else STEPS
        assert block["steps"] == expected, level
        assert block["own_final_return"] == run.final_return
        assert block["own_random_return"] == run.random_return
        assert (block["d4rl_ref_min"], block["d4rl_ref_max"]) == (-20.272305, 3234.3)
        stored = list(minari.load_dataset(dataset_id).iterate_episodes())
        n_term = 0
        for ep in stored:
            term, trunc = np.asarray(ep.terminations), np.asarray(ep.truncations)
            # Exactly one flag, on the last step: a fall, or the limit / a cut.
            assert not term[:-1].any() and not trunc[:-1].any()
            assert term[-1] != trunc[-1]
            n_term += int(term[-1])
        assert n_term == block["terminated_episodes"]
        if level == "medium-replay":
            # SAC's own stream up to the snapshot: the last episode is cut there unless it
            # fell on that very step.
            replayed = run.replay_until(run.medium_step)
            assert [len(ep.rewards) for ep in stored] == [len(e) for e in replayed]
            assert bool(np.asarray(stored[-1].terminations)[-1]) == replayed[-1].terminated
        else:
            assert np.asarray(stored[-1].truncations)[-1], "the transition budget cuts the last one"
        assert episodes[0].observations.shape[1] == 11 and episodes[0].actions.shape[1] == 3
    # Hopper with random actions falls within a few dozen steps.
    assert read_local_metadata(tiny["ids"]["random"])["hdbench"]["terminated_episodes"] > 5


@pytest.mark.slow
def test_provenance_names_the_snapshots_and_medium_expert_is_both_halves(tiny) -> None:
    run = sac.load_run(tiny["run_dir"])
    block = {lvl: read_local_metadata(i)["hdbench"] for lvl, i in tiny["ids"].items()}
    assert block["random"]["sac_snapshot_step"] is None
    assert block["medium"]["sac_snapshot_step"] == run.medium_step
    assert block["medium-replay"]["sac_snapshot_step"] == run.medium_step
    assert block["expert"]["sac_snapshot_step"] == SAC_RUN
    assert block["expert"]["policy_return"] == run.final_return
    assert block["medium-expert"]["sac_snapshot_step"] == [run.medium_step, SAC_RUN]
    assert block["medium"]["requested_steps"] == STEPS
    assert block["medium-replay"]["requested_steps"] is None
    for b in block.values():
        assert b["complete"] and b["sac_steps"] == SAC_RUN and b["gym_id"] == "Hopper-v5"
        assert len(b["content_sha256"]) == 64 and b["steps_per_second"] > 0
    # medium-expert's halves are the medium and expert datasets of half its size.
    half = STEPS // 2
    med = datasets.collect("hopper", half, run.snapshot(run.medium_step), 0, "medium")
    exp = datasets.collect("hopper", half, run.snapshot(SAC_RUN), 0, "expert")
    both = load_episodes(tiny["ids"]["medium-expert"], stitched=False)
    want = [*med, *exp]
    assert len(both) == len(want)
    for got, ref in zip(both, want, strict=True):
        np.testing.assert_allclose(got.observations, ref.observations, rtol=1e-6)


@pytest.mark.slow
def test_same_seed_same_content_and_other_settings_refused(tiny, tmp_path) -> None:
    mp = tiny["mp"]
    dataset_id = tiny["ids"]["medium"]
    first = read_local_metadata(dataset_id)["hdbench"]["content_sha256"]
    mp.setenv("MINARI_DATASETS_PATH", str(tmp_path / "again"))
    try:
        again = datasets.generate_dataset("hopper-medium", "smoke", steps=STEPS, progress=False)
        assert again == dataset_id
        assert read_local_metadata(again)["hdbench"]["content_sha256"] == first
        # Another seed draws other resets and action noise (from the same snapshot here).
        policy = sac.load_run(tiny["run_dir"]).snapshot(SAC_RUN)
        hashes = [
            datasets.content_hash(datasets.collect("hopper", STEPS, policy, s, "medium"))
            for s in (0, 0, 1)
        ]
        assert hashes[0] == hashes[1] != hashes[2]
    finally:
        mp.setenv("MINARI_DATASETS_PATH", str(tiny["root"] / "minari"))
    meta_path = local_dataset_path(dataset_id) / "data" / "metadata.json"
    stored = meta_path.read_bytes()
    with pytest.MonkeyPatch.context() as other_sac:
        other_sac.setitem(sac.SAC_STEPS, "smoke", {env: 2 * SAC_RUN for env in ENVS})
        with pytest.raises(HdbenchError, match="other settings"):
            datasets.generate_dataset("hopper-medium", "smoke", steps=STEPS, progress=False)
    assert meta_path.read_bytes() == stored
    assert json.loads(stored)["hdbench"]["complete"]


@pytest.mark.slow
def test_sac_run_with_other_settings_is_refused(tiny) -> None:
    with pytest.MonkeyPatch.context() as mp:
        mp.setitem(sac.EVAL_EPISODES, "smoke", 3)
        with pytest.raises(HdbenchError, match="other settings"):
            sac.train_sac("hopper", "smoke", 0, progress=False)


def test_medium_step_is_the_snapshot_closest_to_a_third_of_the_final_return() -> None:
    curve = [
        CurveRow(5_000, 50.0, 1.0, 10.0),
        CurveRow(10_000, 900.0, 1.0, 20.0),
        CurveRow(15_000, 1100.0, 1.0, 30.0),
        CurveRow(20_000, 3000.0, 1.0, 40.0),
    ]
    assert closest_to_third(curve, 3000.0) == 10_000  # |900 - 1000| < |1100 - 1000|
    assert closest_to_third(curve, 3300.0) == 15_000
    tie = [CurveRow(1, 90.0, 0, 0), CurveRow(2, 110.0, 0, 0)]
    assert closest_to_third(tie, 300.0) == 1  # the earlier snapshot on a tie
    with pytest.raises(HdbenchError):
        closest_to_third([], 1.0)


@pytest.mark.slow
def test_names_ids_hints_and_foreign_datasets(tiny) -> None:
    assert split_name("hopper-medium-replay") == ("hopper", "medium-replay")
    with pytest.raises(ConfigError, match="halfcheetah-medium-expert"):
        split_name("ant-medium")
    with pytest.raises(ConfigError):
        datasets.generate_dataset("hopper-medium", tier="huge")
    assert datasets.tier_steps("walker2d-medium-expert", "cpu") == 200_000
    assert datasets.dataset_id_for("hopper-medium", "cpu") == "hdbench/hopper-medium-cpu-s0-v0"
    assert datasets.dataset_id_for("hopper-random", "cpu", 2, 500) == (
        "hdbench/hopper-random-cpu-n500-s2-v0"
    )
    assert datasets.generate_hint(tiny["ids"]["medium"]) == (
        f"hdbench data generate hopper-medium --tier smoke --seed 0 --steps {STEPS}"
    )
    assert datasets.generate_hint("mujoco/walker2d/expert-v0") == (
        "hdbench data generate walker2d-expert"
    )
    assert datasets.env_of("mujoco/x", {"env_spec": json.dumps({"id": "HalfCheetah-v5"})}) == (
        "halfcheetah"
    )
    assert datasets.own_references(tiny["ids"]["random"]) == (
        sac.load_run(tiny["run_dir"]).random_return,
        sac.load_run(tiny["run_dir"]).final_return,
    )
    text = datasets.describe("smoke", 0)
    assert "hopper" in text and "walker2d" in text and "not generated" in text


def test_foreign_minari_dataset_references(tmp_path, monkeypatch) -> None:
    """A Minari dataset hdbench did not make: its own ref scores, its env from the metadata."""
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))
    data = Path(tmp_path) / "mujoco" / "hopper" / "medium-v0" / "data"
    data.mkdir(parents=True)
    meta = {
        "env_spec": json.dumps({"id": "Hopper-v5"}),
        "ref_min_score": -1.0,
        "ref_max_score": 9.0,
    }
    (data / "metadata.json").write_text(json.dumps(meta))
    assert datasets.own_references("mujoco/hopper/medium-v0") == (-1.0, 9.0)
    assert datasets.env_of("mujoco/hopper/medium-v0", meta) == "hopper"
    assert (
        datasets.generate_hint("mujoco/hopper/medium-v0") == "hdbench data generate hopper-medium"
    )


def test_the_dataset_table_merges_this_machines_rows_and_keeps_the_others(tmp_path):
    # One machine holds some datasets; a regenerated one can differ under the same id.
    from hdbench.data.level_table import merge_rows

    path = tmp_path / "table.csv"
    path.write_text(
        "env,dataset_id,data_return\n"
        "hopper,hdbench/hopper-medium-cpu-s0-v0,468.71\n"
        "walker2d,hdbench/walker2d-medium-cpu-s0-v0,513.9\n"
        "halfcheetah,hdbench/halfcheetah-medium-cpu-s0-v0,392.85\n"
    )
    rows = [
        {
            "env": "hopper",
            "dataset_id": "hdbench/hopper-medium-cpu-s0-v0",
            "data_return": 286.29,
            "content_hash": "c1b1",
        },
        {
            "env": "walker2d",
            "dataset_id": "hdbench/walker2d-medium-cpu-s0-v0",
            "data_return": 513.9,
            "content_hash": "w1",
        },
    ]
    table, lines = merge_rows(path, rows)
    assert list(table["dataset_id"]) == [
        "hdbench/halfcheetah-medium-cpu-s0-v0",
        "hdbench/hopper-medium-cpu-s0-v0",
        "hdbench/walker2d-medium-cpu-s0-v0",
    ]
    assert list(table["data_return"]) == ["392.85", "286.29", "513.9"]
    assert lines == [
        "replaced hdbench/hopper-medium-cpu-s0-v0: other values (data_return; the file's row "
        "had no content hash)",
        "kept hdbench/halfcheetah-medium-cpu-s0-v0: not on this machine (the file's row stands)",
    ]
    table.to_csv(path, index=False)
    rows[0]["content_hash"] = "c2c2"
    _, lines = merge_rows(path, rows)
    assert "replaced hdbench/hopper-medium-cpu-s0-v0: other contents (c1b1 -> c2c2)" in lines
    assert not any("walker2d" in line for line in lines)


def test_a_column_the_family_adds_sits_where_its_rows_put_it(tmp_path):
    from hdbench.data.level_table import merge_rows

    path = tmp_path / "table.csv"
    path.write_text("env,dataset_id,data_score_d4rl,content_hash\nhopper,old,9.4,h0\n")
    rows = [
        {
            "env": "hopper",
            "dataset_id": "new",
            "data_score_d4rl": 40.0,
            "d4rl_data_score": 44,
            "content_hash": "h1",
            "learner": "crossq",
        }
    ]
    table, _ = merge_rows(path, rows)
    assert list(table.columns) == list(rows[0])
    assert table.set_index("dataset_id").loc["old", "d4rl_data_score"] == ""  # the row predates it
    assert table.set_index("dataset_id").loc["new", "d4rl_data_score"] == "44"


def test_a_kept_row_gets_the_learner_and_d4rls_score_its_row_predates(tmp_path):
    from hdbench.data.level_table import merge_rows
    from hdbench.families.locomotion.datasets import level_row_fill

    path = tmp_path / "table.csv"
    path.write_text(
        "env,level,dataset_id,data_score_d4rl,content_hash\n"
        "hopper,medium,hdbench/hopper-medium-cpu-s0-v0,9.4,h0\n"
        "walker2d,random,hdbench/walker2d-random-cpu-s0-v0,0.0,w0\n"
    )
    new = {
        "env": "hopper",
        "level": "expert",
        "dataset_id": "hdbench/hopper-expert-cpu-crossq-s0-v0",
        "data_score_d4rl": 100.0,
        "d4rl_data_score": 108,
        "content_hash": "h1",
        "learner": "crossq",
    }
    table, _ = merge_rows(path, [new], level_row_fill)
    rows = table.set_index("dataset_id")
    assert rows.loc["hdbench/hopper-medium-cpu-s0-v0", "learner"] == "sac"
    assert rows.loc["hdbench/hopper-medium-cpu-s0-v0", "d4rl_data_score"] == "44"
    assert rows.loc["hdbench/walker2d-random-cpu-s0-v0", "d4rl_data_score"] == ""  # D4RL has none
    assert rows.loc["hdbench/hopper-medium-cpu-s0-v0", "data_score_d4rl"] == "9.4"  # its own stands
    assert level_row_fill(
        {"dataset_id": new["dataset_id"], "env": "hopper", "level": "expert"}
    ) == {"learner": "crossq", "d4rl_data_score": 108, "medium_candidates": ""}
