"""Training windows that never cross a break in a trajectory, by index arithmetic on a flat buffer.

Episodes are laid end to end: obs[t] is paired with act[t] (the final observation of each
episode, which has no action, is dropped, as in Diffuser's buffer). A window is identified by its
start index alone; `window_starts` lists every start whose span stays inside one episode, and the
gathers below build batches from a few starts, so no window is ever materialised in bulk.

Kinds (K = jump, n = number of points):
- dense: H consecutive steps (Diffuser).
- sparse: states s_t, s_{t+K}, ..., s_{t+(n-1)K}; span (n-1)K + 1 (SD / HD high level).
- sparse_dense_actions: the sparse states with the K actions of each jump on the feature axis,
  [s_{t+iK}, a_{t+iK}, ..., a_{t+iK+K-1}]; span nK for the actions, zero-padded past the episode
  (SD-DA / HD-DA).

HD's low level trains on dense windows of K + 1 steps (one jump, both ends).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.signal import lfilter

from hdbench.data.minari_io import Episode


@dataclass
class FlatData:
    """obs: (N, obs_dim), act: (N, act_dim), rew: (N,); episode e covers
    [ep_start[e], ep_start[e] + ep_len[e]); `ep_end[t]` is the exclusive end of t's episode."""

    obs: np.ndarray
    act: np.ndarray
    rew: np.ndarray
    ep_start: np.ndarray
    ep_len: np.ndarray
    ep_id: np.ndarray = field(repr=False)
    ep_end: np.ndarray = field(repr=False)
    _returns: dict[float, np.ndarray] = field(default_factory=dict, repr=False)

    @classmethod
    def from_episodes(cls, episodes: list[Episode]) -> FlatData:
        lens = np.array([len(e) for e in episodes], dtype=np.int64)
        starts = np.concatenate([[0], np.cumsum(lens)[:-1]]).astype(np.int64)
        ep_id = np.repeat(np.arange(len(episodes)), lens)
        return cls(
            obs=np.concatenate([e.observations[: len(e)] for e in episodes]).astype(np.float32),
            act=np.concatenate([e.actions for e in episodes]).astype(np.float32),
            rew=np.concatenate([e.rewards for e in episodes]).astype(np.float32),
            ep_start=starts,
            ep_len=lens,
            ep_id=ep_id,
            ep_end=(starts + lens)[ep_id],
        )

    def __len__(self) -> int:
        return len(self.obs)

    def returns_to_go(self, discount: float) -> np.ndarray:
        """(N,) discounted return from each step to the end of its episode (cached per
        discount)."""
        if discount not in self._returns:
            g = np.empty(len(self), dtype=np.float64)
            for s, n in zip(self.ep_start, self.ep_len, strict=True):
                r = self.rew[s : s + n].astype(np.float64)[::-1]
                g[s : s + n] = lfilter([1.0], [1.0, -discount], r)[::-1]
            self._returns[discount] = g
        return self._returns[discount]


def sparse_span(n_points: int, K: int) -> int:
    """Steps of states a sparse window covers: (n_points - 1) * K + 1."""
    return (n_points - 1) * K + 1


def window_starts(flat: FlatData, span: int) -> np.ndarray:
    """(M,) int64: every start t with [t, t + span) inside one episode, ascending."""
    if span < 1:
        raise ValueError(f"span must be >= 1, got {span}")
    t = np.arange(len(flat), dtype=np.int64)
    return t[t + span <= flat.ep_end]


def _check(flat: FlatData, starts: np.ndarray, span: int) -> np.ndarray:
    starts = np.asarray(starts, dtype=np.int64)
    if np.any(starts + span > flat.ep_end[starts]):
        raise ValueError(f"a window of span {span} would cross an episode end")
    return starts


def dense(flat: FlatData, starts: np.ndarray, H: int) -> tuple[np.ndarray, np.ndarray]:
    """starts: (B,) -> obs (B, H, obs_dim), act (B, H, act_dim)."""
    starts = _check(flat, starts, H)
    idx = starts[:, None] + np.arange(H)
    return flat.obs[idx], flat.act[idx]


def sparse(
    flat: FlatData, starts: np.ndarray, n_points: int, K: int, *, with_actions: bool = False
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """starts: (B,) -> obs (B, n_points, obs_dim) at t, t + K, ..., t + (n_points - 1) K.

    `with_actions=True` also returns the action taken at each of those states, (B, n_points,
    act_dim)."""
    starts = _check(flat, starts, sparse_span(n_points, K))
    idx = starts[:, None] + K * np.arange(n_points)
    if with_actions:
        return flat.obs[idx], flat.act[idx]
    return flat.obs[idx]


def sparse_dense_actions(flat: FlatData, starts: np.ndarray, n_points: int, K: int) -> np.ndarray:
    """starts: (B,) -> (B, n_points, obs_dim + K * act_dim): point i is
    [s_{t+iK}, a_{t+iK}, ..., a_{t+iK+K-1}], actions past the episode end zero.

    The states need span (n_points - 1) K + 1; the last point's actions may run past the end
    (zero-padded).
    """
    starts = _check(flat, starts, sparse_span(n_points, K))
    state_idx = starts[:, None] + K * np.arange(n_points)
    act_idx = state_idx[:, :, None] + np.arange(K)
    valid = act_idx < flat.ep_end[starts][:, None, None]
    acts = flat.act[np.where(valid, act_idx, 0)] * valid[..., None]
    b = len(starts)
    feats = np.concatenate([flat.obs[state_idx], acts.reshape(b, n_points, -1)], axis=-1)
    return feats


def discounted_return(
    flat: FlatData, starts: np.ndarray, discount: float, span: int | None = None
) -> np.ndarray:
    """starts: (B,) -> (B,) value targets.

    `span=None`: the return from t to the end of the trajectory (Diffuser's ValueDataset; use it
    for the sparse kinds, whose points stand for every dense reward between them). `span=H`:
    sum_{j<H} discount^j r_{t+j}, the return inside a dense window.
    """
    starts = np.asarray(starts, dtype=np.int64)
    g = flat.returns_to_go(discount)
    if span is None:
        return g[starts]
    starts = _check(flat, starts, span)
    after = starts + span
    tail = np.where(after < flat.ep_end[starts], g[np.minimum(after, len(flat) - 1)], 0.0)
    return g[starts] - discount**span * tail
