"""Window index arithmetic on synthetic episodes whose observations encode their flat index."""

from __future__ import annotations

import numpy as np
import pytest

from hdbench.data.minari_io import Episode
from hdbench.data.windows import (
    FlatData,
    dense,
    discounted_return,
    sparse,
    sparse_dense_actions,
    sparse_span,
    window_starts,
)


def _episode(offset: int, T: int, ep: int) -> Episode:
    t = np.arange(offset, offset + T + 1, dtype=np.float32)
    obs = np.stack([t, np.full_like(t, ep), np.zeros_like(t), np.zeros_like(t)], axis=1)
    act = np.stack([t[:-1], -t[:-1]], axis=1)
    return Episode(obs, act, np.ones(T, dtype=np.float32))


@pytest.fixture
def flat() -> FlatData:
    # Two episodes of 10 and 7 steps: flat indices 0..9 and 10..16.
    return FlatData.from_episodes([_episode(0, 10, 0), _episode(10, 7, 1)])


def test_flat_layout(flat: FlatData) -> None:
    assert len(flat) == 17
    np.testing.assert_array_equal(flat.obs[:, 0], np.arange(17))
    np.testing.assert_array_equal(flat.act[:, 0], np.arange(17))
    np.testing.assert_array_equal(flat.ep_end, [10] * 10 + [17] * 7)


def test_window_starts_exact(flat: FlatData) -> None:
    np.testing.assert_array_equal(window_starts(flat, 4), [0, 1, 2, 3, 4, 5, 6, 10, 11, 12, 13])
    np.testing.assert_array_equal(window_starts(flat, 8), [0, 1, 2])
    assert len(window_starts(flat, 11)) == 0


@pytest.mark.parametrize(("n_points", "K"), [(2, 1), (4, 1), (3, 3), (2, 9), (2, 10)])
def test_every_window_start_yields_a_window_inside_one_episode(n_points: int, K: int) -> None:
    # A 3-step episode between two longer ones: windows longer than it must skip it.
    flat = FlatData.from_episodes([_episode(0, 10, 0), _episode(10, 3, 1), _episode(13, 7, 2)])
    span = sparse_span(n_points, K)
    starts = window_starts(flat, span)
    # Both gathers accept every start (they raise on a window that crosses an episode end).
    obs, _ = dense(flat, starts, span)
    points = sparse(flat, starts, n_points, K)
    # The episode id (obs[..., 1]) is constant over each window; the steps are consecutive.
    assert np.all(obs[:, :, 1] == obs[:, :1, 1])
    np.testing.assert_array_equal(obs[:, :, 0], starts[:, None] + np.arange(span))
    np.testing.assert_array_equal(points, obs[:, ::K])
    for ep in range(3):
        own = starts[obs[:, 0, 1] == ep]
        end = flat.ep_start[ep] + flat.ep_len[ep]
        if flat.ep_len[ep] < span:
            assert len(own) == 0
            continue
        # The last window ends on the episode's last step; the next start would cross the end.
        assert own.max() + span == end
        past = own.max() + 1
        assert past not in starts
        with pytest.raises(ValueError):
            dense(flat, np.array([past]), span)
        with pytest.raises(ValueError):
            sparse(flat, np.array([past]), n_points, K)


def test_dense_exact(flat: FlatData) -> None:
    obs, act = dense(flat, np.array([2, 11]), 4)
    np.testing.assert_array_equal(obs[:, :, 0], [[2, 3, 4, 5], [11, 12, 13, 14]])
    np.testing.assert_array_equal(act[:, :, 1], -obs[:, :, 0])
    with pytest.raises(ValueError):
        dense(flat, np.array([7]), 4)  # 7..10 crosses into the second episode


def test_sparse_exact(flat: FlatData) -> None:
    assert sparse_span(3, 3) == 7
    np.testing.assert_array_equal(window_starts(flat, sparse_span(3, 3)), [0, 1, 2, 3, 10])
    obs, act = sparse(flat, np.array([1, 10]), 3, 3, with_actions=True)
    np.testing.assert_array_equal(obs[:, :, 0], [[1, 4, 7], [10, 13, 16]])
    np.testing.assert_array_equal(act[:, :, 0], [[1, 4, 7], [10, 13, 16]])


def test_sparse_dense_actions_exact(flat: FlatData) -> None:
    feats = sparse_dense_actions(flat, np.array([1, 10]), 3, 3)
    assert feats.shape == (2, 3, 4 + 3 * 2)
    np.testing.assert_array_equal(feats[:, :, 0], [[1, 4, 7], [10, 13, 16]])
    acts_x = feats[:, :, 4::2]  # the x component of each of the K actions
    np.testing.assert_array_equal(acts_x[0], [[1, 2, 3], [4, 5, 6], [7, 8, 9]])
    # The last jump of the second window runs past index 16 (the episode's last action): the
    # actions after it are zeros, not the next episode's or wrapped-around data.
    np.testing.assert_array_equal(acts_x[1], [[10, 11, 12], [13, 14, 15], [16, 0, 0]])
    np.testing.assert_array_equal(feats[1, 2, 4:], [16, -16, 0, 0, 0, 0])
    # Inside the episode nothing is padded.
    assert np.all(feats[0, :, 4:] != 0)


def test_low_level_windows_may_end_on_an_episode_end(flat: FlatData) -> None:
    # HD's low level: K + 1 = 4 dense steps, one jump with both ends.
    obs, act = dense(flat, np.array([6, 13]), 4)
    np.testing.assert_array_equal(obs[:, :, 0], [[6, 7, 8, 9], [13, 14, 15, 16]])
    assert act.shape == (2, 4, 2)


def test_discounted_return(flat: FlatData) -> None:
    np.testing.assert_allclose(discounted_return(flat, np.array([0, 10]), 0.5, span=3), [1.75] * 2)
    # To the episode end: start 7 has 3 rewards left, start 15 has 2.
    np.testing.assert_allclose(discounted_return(flat, np.array([7, 15]), 0.5), [1.75, 1.5])


@pytest.mark.parametrize(
    ("span", "K"), [(120, 15), (255, 15), (390, 15)], ids=["umaze", "medium", "large"]
)
def test_paper_hd_horizons(span: int, K: int) -> None:
    flat = FlatData.from_episodes([_episode(0, 1000, 0), _episode(1000, 500, 1)])
    n_points = span // K
    batch = window_starts(flat, sparse_span(n_points, K))[[0, -1]]
    assert sparse(flat, batch, n_points, K).shape == (2, n_points, 4)
    assert sparse_dense_actions(flat, batch, n_points, K).shape == (2, n_points, 4 + K * 2)
    assert dense(flat, batch, K + 1)[0].shape == (2, K + 1, 4)


@pytest.mark.parametrize("H", [128, 256, 384])
def test_paper_diffuser_horizons(H: int) -> None:
    flat = FlatData.from_episodes([_episode(0, 1000, 0), _episode(1000, 500, 1)])
    starts = window_starts(flat, H)
    assert len(starts) == (1000 - H + 1) + (500 - H + 1)
    obs, _ = dense(flat, starts[-3:], H)
    # No window mixes the two episodes.
    assert np.all(obs[:, :, 1] == obs[:, :1, 1])
