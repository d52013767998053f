"""Maze specs, the waypoint expert, generation, Minari round trips, stitching, missing ids."""

from __future__ import annotations

import json
import sys
import warnings

import numpy as np
import pytest

from hdbench.data.minari_io import (
    Episode,
    dataset_info,
    load_episodes,
    local_dataset_path,
    stitch,
)
from hdbench.errors import DatasetNotFoundError, HdbenchError
from hdbench.families.base import DatasetSpec
from hdbench.families.common.waypoints import WaypointExpert, bfs_distances, next_cell_table
from hdbench.families.maze.datasets import (
    collect,
    content_hash,
    dataset_id_for,
    generate_dataset,
    reference_scores,
)
from hdbench.families.maze.env import MAZES, make_env
from hdbench.families.maze.family import MazeFamily


@pytest.fixture(autouse=True)
def _tmp_minari(tmp_path, monkeypatch):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))


@pytest.mark.parametrize("name", ["umaze", "medium", "large"])
def test_cell_xy_matches_env(name: str) -> None:
    spec = MAZES[name]
    env = make_env(spec)
    for r, c in spec.free_cells:
        np.testing.assert_allclose(
            spec.cell_to_xy(np.array([r, c])), env.maze.cell_rowcol_to_xy([r, c])
        )
        np.testing.assert_array_equal(spec.xy_to_cell(spec.cell_to_xy(np.array([r, c]))), [r, c])
    assert spec.maze_map == tuple(tuple(row) for row in env.maze.maze_map)
    assert np.asarray(spec.maze_map)[spec.goal_cell] == 0


def test_shortest_path_table_umaze() -> None:
    spec = MAZES["umaze"]
    dist = bfs_distances(spec, (1, 1))
    # The U: (1,1) (1,2) (1,3) (2,3) (3,3) (3,2) (3,1).
    assert dist[3, 1] == 6 and dist[2, 3] == 3 and dist[1, 1] == 0
    table = next_cell_table(spec)
    np.testing.assert_array_equal(table[1, 1, 3, 1], [3, 2])
    np.testing.assert_array_equal(table[1, 1, 2, 3], [1, 3])
    np.testing.assert_array_equal(table[1, 1, 1, 1], [1, 1])


def test_expert_action_formula() -> None:
    spec = MAZES["umaze"]
    expert = WaypointExpert(spec)
    goal = spec.cell_to_xy(np.array([[1, 1]]))
    at_goal_cell = np.array([[goal[0, 0] + 0.02, goal[0, 1], 0.1, 0.0]])
    # In the goal cell the waypoint is the goal: 10 * (-0.02) - 1 * 0.1 = -0.3.
    np.testing.assert_allclose(expert(at_goal_cell, goal), [[-0.3, 0.0]])
    noisy = WaypointExpert(spec, noise_std=0.5)
    a = noisy(np.repeat(at_goal_cell, 1000, 0), np.repeat(goal, 1000, 0), np.random.default_rng(0))
    assert 0.3 < a[:, 1].std() < 0.6 and np.all(np.abs(a) <= 1)


@pytest.mark.slow
def test_collect_is_deterministic_and_continuous() -> None:
    spec = MAZES["umaze"]
    a = collect(spec, 2000, seed=3, n_streams=2, progress=False)
    b = collect(spec, 2000, seed=3, n_streams=2, progress=False)
    c = collect(spec, 2000, seed=4, n_streams=2, progress=False)
    assert content_hash(a) == content_hash(b) != content_hash(c)
    s = a[0]
    assert s["observation"].shape == (1001, 4) and s["actions"].shape == (1000, 2)
    # One physical trajectory: consecutive positions are a step apart, never a reset jump.
    step = np.linalg.norm(np.diff(s["observation"][:, :2], axis=0), axis=1)
    assert step.max() < 0.6
    # The goal is re-drawn on arrival, so one long episode holds several goals.
    assert len(np.unique(s["desired_goal"], axis=0)) >= 3


@pytest.mark.slow
def test_generate_round_trip(tmp_path) -> None:
    ds = generate_dataset("maze2d-umaze", tier="smoke", steps=2000, progress=False, ref_episodes=4)
    assert ds == dataset_id_for("maze2d-umaze", "smoke", 0, 2000)
    eps = load_episodes(ds)
    assert [len(e) for e in eps] == [500] * 4
    assert eps[0].observations.shape == (501, 4) and eps[0].goals.shape == (501, 2)
    assert eps[0].observations.dtype == np.float32
    info = dataset_info(ds)
    assert "2000" in info and "content_sha256" in info and "reference_scores" in info
    refs = reference_scores(ds)
    assert refs.n_episodes == 4 and refs.maze2d_max > refs.maze2d_min

    meta_path = local_dataset_path(ds) / "data" / "metadata.json"
    before = meta_path.stat().st_mtime_ns
    assert generate_dataset("maze2d-umaze", "smoke", steps=2000, ref_episodes=4) == ds
    assert meta_path.stat().st_mtime_ns == before  # found, not regenerated

    meta = json.loads(meta_path.read_text())
    meta["hdbench"]["noise_std"] = 0.1
    meta_path.write_text(json.dumps(meta))
    with pytest.raises(HdbenchError, match="other settings"):
        generate_dataset("maze2d-umaze", "smoke", steps=2000, ref_episodes=4)
    meta["hdbench"]["complete"] = False
    meta_path.write_text(json.dumps(meta))
    with pytest.raises(HdbenchError, match="incomplete"):
        load_episodes(ds)


def _ep(obs: np.ndarray) -> Episode:
    T = len(obs) - 1
    return Episode(
        obs.astype(np.float32),
        np.zeros((T, 2), np.float32),
        np.zeros(T, np.float32),
        obs[:, :2].astype(np.float32),
    )


def test_stitch_joins_continuations_never_resets() -> None:
    rng = np.random.default_rng(0)
    stream = rng.normal(size=(31, 4))
    a, b, c = _ep(stream[:11]), _ep(stream[10:21]), _ep(stream[20:31])
    # A reset starts elsewhere; the episode after it continues the reset one.
    reset = _ep(rng.normal(size=(8, 4)))
    after = _ep(np.concatenate([reset.observations[-1:], rng.normal(size=(3, 4))]))
    # Same position as c's end but at rest: a reset to the same spot, not a continuation.
    same_spot = c.observations[-1:].copy()
    same_spot[:, 2:] = 0.0
    again = _ep(np.concatenate([same_spot, rng.normal(size=(2, 4))]))
    out = stitch([a, b, c, reset, after])
    assert [len(e) for e in out] == [30, 10]
    assert [len(e) for e in stitch([a, b, c, again])] == [30, 2]
    np.testing.assert_allclose(out[0].observations, stream, atol=1e-6)
    assert out[0].goals.shape == (31, 2) and out[0].actions.shape == (30, 2)


def test_minari_cut_stream_is_stitched_on_load() -> None:
    """Minari's pointmaze layout: one stream cut into short episodes at goal changes."""
    import gymnasium as gym
    import minari
    from minari.data_collector import EpisodeBuffer

    spec = MAZES["umaze"]
    s = collect(spec, 600, seed=0, n_streams=1, progress=False)[0]
    cuts = [0, 150, 300, 450, 600]
    bufs = []
    for i, (lo, hi) in enumerate(zip(cuts[:-1], cuts[1:], strict=True)):
        bufs.append(
            EpisodeBuffer(
                id=i,
                observations={
                    k: s[k][lo : hi + 1] for k in ("observation", "achieved_goal", "desired_goal")
                },
                actions=s["actions"][lo:hi],
                rewards=s["rewards"][lo:hi],
                terminations=np.zeros(hi - lo, bool),
                truncations=np.arange(hi - lo) == hi - lo - 1,
            )
        )
    make_env(spec)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        minari.create_dataset_from_buffers(
            "test/pointmaze/umaze-v0", bufs, env=gym.spec(spec.env_id)
        )
    assert len(load_episodes("test/pointmaze/umaze-v0", stitched=False)) == 4
    (ep,) = load_episodes("test/pointmaze/umaze-v0")
    assert len(ep) == 600
    np.testing.assert_allclose(ep.observations, s["observation"], atol=1e-6)
    np.testing.assert_allclose(ep.actions, s["actions"])


def test_missing_id_fails_fast_with_one_message(capsys, monkeypatch, tmp_path) -> None:
    from hdbench.cli import main
    from hdbench.families.maze import datasets

    # Fast means: the local path is checked first and nothing else happens. With minari
    # unimportable (a download or a load would need it) and generation refused, the missing
    # id must still come back as the one-message DatasetNotFoundError, and leave no folder.
    monkeypatch.setitem(sys.modules, "minari", None)

    def no_generation(*args, **kwargs):
        raise AssertionError("a missing id must not generate data")

    monkeypatch.setattr(datasets, "generate_dataset", no_generation)
    with pytest.raises(DatasetNotFoundError) as err:
        MazeFamily().check_dataset(
            DatasetSpec(name="maze2d-umaze", tier="cpu", minari_id="D4RL/pointmaze/umaze-v2")
        )
    msg = str(err.value)
    assert "minari download D4RL/pointmaze/umaze-v2" in msg
    assert "hdbench data generate maze2d-umaze" in msg
    assert main(["data", "info", "D4RL/pointmaze/large-v2"]) == 2
    assert not (tmp_path / "minari").exists()
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 1 and "minari download" in captured.err
    with pytest.raises(DatasetNotFoundError, match="--tier cpu --seed 2") as err:
        reference_scores(dataset_id_for("maze2d-medium", "cpu", 2))
    # hdbench's own ids exist nowhere to download: the message names only generation.
    assert "minari download" not in str(err.value)
    assert main(["data", "refs", "--tier", "smoke"]) == 2
    captured = capsys.readouterr().err
    assert "hdbench data generate maze2d-umaze --tier smoke --seed 0" in captured
    assert "minari download" not in captured
