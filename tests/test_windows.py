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


# ---- terminations -------------------------------------------------------------------------------


def _ended(offset: int, T: int, ep: int, terminated: bool) -> Episode:
    e = _episode(offset, T, ep)
    e.terminated = terminated
    return e


@pytest.fixture
def fell() -> list[Episode]:
    # Episode 0 (10 steps) fell: observations[10] is the state it fell into. Episode 1 (7 steps)
    # was cut by a timeout.
    return [_ended(0, 10, 0, True), _ended(10, 7, 1, False)]


def test_no_padding_is_the_plain_layout(fell: list[Episode]) -> None:
    plain = FlatData.from_episodes([_episode(0, 10, 0), _episode(10, 7, 1)])
    flagged = FlatData.from_episodes(fell, terminal_pad=0)
    for name in ("obs", "act", "rew", "ep_start", "ep_len", "ep_end"):
        np.testing.assert_array_equal(getattr(flagged, name), getattr(plain, name))
    assert flagged.real.all()
    for span in (1, 4, 8, 11):
        np.testing.assert_array_equal(window_starts(flagged, span), window_starts(plain, span))


def test_windows_of_a_terminated_episode_run_into_absorbing_padding(fell: list[Episode]) -> None:
    flat = FlatData.from_episodes(fell, terminal_pad=4)
    assert len(flat) == 10 + 4 + 7
    np.testing.assert_array_equal(flat.real, [True] * 10 + [False] * 4 + [True] * 7)
    starts = window_starts(flat, 5)
    # Every real step of the fallen episode starts a window (the last one runs 4 steps past its
    # end); padding never starts one; the timed-out episode keeps only windows inside it.
    np.testing.assert_array_equal(starts, list(range(10)) + [14, 15, 16])
    obs, act = dense(flat, np.array([8, 9]), 5)
    terminal = fell[0].observations[10]
    np.testing.assert_array_equal(obs[1, 0], fell[0].observations[9])
    np.testing.assert_array_equal(obs[1, 1:], np.broadcast_to(terminal, (4, 4)))
    np.testing.assert_array_equal(obs[0, 2:], np.broadcast_to(terminal, (3, 4)))
    np.testing.assert_array_equal(act[1, 1:], 0)
    np.testing.assert_array_equal(act[0, :2], fell[0].actions[8:10])
    np.testing.assert_array_equal(flat.rew[10:14], 0)
    # Sparse points past the end hold the terminal state; the padding's actions are zero.
    points = sparse(flat, np.array([9]), 3, 2)
    np.testing.assert_array_equal(points[0, 1:], np.broadcast_to(terminal, (2, 4)))
    feats = sparse_dense_actions(flat, np.array([7]), 3, 2)
    np.testing.assert_array_equal(feats[0, 1, 4:], [*fell[0].actions[9], 0, 0])
    with pytest.raises(ValueError, match="real step"):
        dense(flat, np.array([10]), 2)
    with pytest.raises(ValueError):
        dense(flat, np.array([9]), 6)  # past the padding too


def test_no_window_of_a_truncated_episode_crosses_its_end(fell: list[Episode]) -> None:
    flat = FlatData.from_episodes(fell, terminal_pad=6)
    for span in (1, 3, 7, 8):
        starts = window_starts(flat, span)
        own = starts[flat.ep_id[starts] == 1]
        end = flat.ep_start[1] + flat.ep_len[1]
        assert np.all(own + span <= end)
        if len(own):
            assert own.max() + span == end
    with pytest.raises(ValueError):
        dense(flat, np.array([end - 2]), 3)


def test_distinct_rows_hold_each_state_once(fell: list[Episode]) -> None:
    flat = FlatData.from_episodes(fell, terminal_pad=4)
    rows = flat.distinct_rows()
    # The 17 real steps and one absorbing row (the terminal state, a zero action).
    assert len(rows) == 18
    np.testing.assert_array_equal(flat.obs[rows][10], fell[0].observations[10])
    np.testing.assert_array_equal(flat.act[rows][10], 0)


def test_termination_penalty_enters_the_returns(fell: list[Episode]) -> None:
    flat = FlatData.from_episodes(fell, terminal_pad=4)
    g = flat.returns_to_go(0.5, termination_penalty=-100.0)
    # Rewards are 1 each: from step 8 of the fallen episode, 1 + 0.5 (1 - 100).
    np.testing.assert_allclose(g[8], 1 + 0.5 * (1 - 100))
    np.testing.assert_allclose(g[9], 1 - 100)
    np.testing.assert_array_equal(g[10:14], 0)
    # The timed-out episode carries no penalty: 1 + 0.5 + 0.25 from two steps before its end.
    np.testing.assert_allclose(g[14 + 4], 1.75)
    # Inside a window: the 3-step return from step 8 sees the fall and then the padding.
    np.testing.assert_allclose(
        discounted_return(flat, np.array([8]), 0.5, span=3, termination_penalty=-100.0),
        [1 + 0.5 * (1 - 100)],
    )
    # Without a penalty the returns are the plain ones.
    np.testing.assert_allclose(flat.returns_to_go(0.5)[9], 1.0)


def test_stitch_never_continues_a_termination() -> None:
    from hdbench.data.minari_io import stitch

    a, b, c = _episode(0, 5, 0), _episode(5, 5, 0), _episode(10, 5, 0)
    # a -> b -> c continue each other (each starts where the previous ended).
    joined = stitch([a, b, c])
    assert len(joined) == 1 and not joined[0].terminated
    b.terminated = True
    parts = stitch([a, b, c])
    assert [len(p) for p in parts] == [10, 5]
    assert [p.terminated for p in parts] == [True, False]
    c.terminated = True
    assert [p.terminated for p in stitch([a, b, c])] == [True, True]


def test_minari_terminations_flag_the_episode() -> None:
    from types import SimpleNamespace

    from hdbench.data.minari_io import _to_episode

    def ep(terminations: list[bool]) -> SimpleNamespace:
        n = len(terminations)
        return SimpleNamespace(
            observations=np.zeros((n + 1, 3)),
            actions=np.zeros((n, 2)),
            rewards=np.zeros(n),
            terminations=np.array(terminations),
        )

    assert _to_episode(ep([False, False, True])).terminated
    assert not _to_episode(ep([False, False, False])).terminated
