"""Training windows that never cross a break in a trajectory, by index arithmetic on a flat buffer.

Episodes are laid end to end: obs[t] is paired with act[t] (the final observation of each
episode, which has no action, is dropped, as in Diffuser's buffer). A window is identified by its
start index alone; `window_starts` lists every start whose span stays inside one episode, and the
gathers below build batches from a few starts, so no window is ever materialised in bulk.

Terminations (`FlatData.from_episodes(..., terminal_pad=P)`): after each terminated episode P
absorbing steps are laid in the buffer: its terminal observation (the state it fell into)
repeated, zero actions, zero rewards. Windows still start only on real steps but may run into
that padding, so a plan learns that nothing follows a fall; a truncated (timeout) episode gets no
padding and no window past its end, since what followed it is unknown. P = 0 is the plain layout.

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
    """obs: (N, obs_dim), act: (N, act_dim), rew: (N,); episode e's real steps are
    [ep_start[e], ep_start[e] + ep_len[e]), followed by ep_pad[e] absorbing steps (terminal_pad
    for a terminated episode, else 0); `ep_end[t]` is the exclusive end of t's episode, padding
    included, and `real[t]` says whether step t is a real one."""

    obs: np.ndarray
    act: np.ndarray
    rew: np.ndarray
    ep_start: np.ndarray
    ep_len: np.ndarray
    ep_id: np.ndarray = field(repr=False)
    ep_end: np.ndarray = field(repr=False)
    ep_terminated: np.ndarray | None = field(default=None, repr=False)
    ep_pad: np.ndarray | None = field(default=None, repr=False)
    terminal_pad: int = 0
    real: np.ndarray = field(init=False, repr=False)
    _distinct: np.ndarray = field(init=False, repr=False)
    _returns: dict[tuple[float, float], np.ndarray] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        n_ep = len(self.ep_start)
        if self.ep_terminated is None:
            self.ep_terminated = np.zeros(n_ep, dtype=bool)
        if self.ep_pad is None:
            self.ep_pad = np.zeros(n_ep, dtype=np.int64)
        offset = np.arange(len(self.obs), dtype=np.int64) - self.ep_start[self.ep_id]
        length = self.ep_len[self.ep_id]
        self.real = offset < length
        # Real steps plus the first absorbing step of each padded episode: every distinct row.
        self._distinct = np.flatnonzero(offset < length + (self.ep_pad > 0)[self.ep_id])

    @classmethod
    def from_episodes(cls, episodes: list[Episode], terminal_pad: int = 0) -> FlatData:
        """Lay `episodes` end to end; `terminal_pad` absorbing steps after each terminated one."""
        if terminal_pad < 0:
            raise ValueError(f"terminal_pad must be >= 0, got {terminal_pad}")
        terminated = np.array([bool(getattr(e, "terminated", False)) for e in episodes])
        lens = np.array([len(e) for e in episodes], dtype=np.int64)
        pads = np.where(terminated, terminal_pad, 0).astype(np.int64)
        sizes = lens + pads
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
        ep_id = np.repeat(np.arange(len(episodes)), sizes)
        obs, act, rew = [], [], []
        for e, pad in zip(episodes, pads, strict=True):
            n = len(e)
            obs.append(e.observations[:n])
            act.append(e.actions)
            rew.append(e.rewards)
            if pad:
                # Absorbing: the state it fell into, held still, no action, no reward.
                obs.append(np.repeat(e.observations[n : n + 1], pad, axis=0))
                act.append(np.zeros((pad, e.actions.shape[-1]), dtype=np.float32))
                rew.append(np.zeros(pad, dtype=np.float32))
        return cls(
            obs=np.concatenate(obs).astype(np.float32),
            act=np.concatenate(act).astype(np.float32),
            rew=np.concatenate(rew).astype(np.float32),
            ep_start=starts,
            ep_len=lens,
            ep_id=ep_id,
            ep_end=(starts + sizes)[ep_id],
            ep_terminated=terminated,
            ep_pad=pads,
            terminal_pad=int(terminal_pad),
        )

    def __len__(self) -> int:
        return len(self.obs)

    def distinct_rows(self) -> np.ndarray:
        """(M,) int64: every real step and the first absorbing step of each padded episode, so
        statistics (normalisers) see the terminal state and a zero action once, not P times."""
        return self._distinct

    def returns_to_go(self, discount: float, termination_penalty: float = 0.0) -> np.ndarray:
        """(N,) discounted return from each step to the end of its episode, 0 on absorbing steps
        (cached per discount and penalty).

        `termination_penalty` is added to the reward of a terminated episode's last real step
        before discounting (Diffuser's ValueDataset uses -100), so every return leading into a
        fall carries it, discounted by the steps until the fall.
        """
        cache = (float(discount), float(termination_penalty))
        if cache not in self._returns:
            g = np.zeros(len(self), dtype=np.float64)
            for s, n, term in zip(self.ep_start, self.ep_len, self.ep_terminated, strict=True):
                r = self.rew[s : s + n].astype(np.float64)
                if term and n:
                    r[-1] += termination_penalty
                g[s : s + n] = lfilter([1.0], [1.0, -discount], r[::-1])[::-1]
            self._returns[cache] = g
        return self._returns[cache]


def sparse_span(n_points: int, K: int) -> int:
    """Steps of states a sparse window covers: (n_points - 1) * K + 1."""
    return (n_points - 1) * K + 1


def window_starts(flat: FlatData, span: int) -> np.ndarray:
    """(M,) int64: every real step t with [t, t + span) inside one episode (its absorbing
    padding included), ascending."""
    if span < 1:
        raise ValueError(f"span must be >= 1, got {span}")
    t = np.arange(len(flat), dtype=np.int64)
    return t[flat.real & (t + span <= flat.ep_end)]


def holdout_starts(flat: FlatData, span: int, fraction: float) -> tuple[np.ndarray, np.ndarray]:
    """The window starts of `span` steps split by time: (training starts, held-out starts).

    Each episode's last `fraction` of real steps is held out (cut at ep_start + round((1 -
    fraction) * ep_len)): training windows lie wholly before the cut, held-out ones start at or
    after it (and may run into the episode's absorbing padding); windows across the cut are
    used by neither. So no held-out step is ever trained on, unlike J's split by window start
    (`Component.value_split`). The maze data is 4 long streams, so every stream gives both.
    """
    starts = window_starts(flat, span)
    if not fraction:
        return starts, starts[:0]
    ep = flat.ep_id[starts]
    cut = flat.ep_start[ep] + np.round((1.0 - fraction) * flat.ep_len[ep]).astype(np.int64)
    return starts[starts + span <= cut], starts[starts >= cut]


def _check(flat: FlatData, starts: np.ndarray, span: int) -> np.ndarray:
    starts = np.asarray(starts, dtype=np.int64)
    if np.any(starts + span > flat.ep_end[starts]):
        raise ValueError(f"a window of span {span} would cross an episode end")
    if not np.all(flat.real[starts]):
        raise ValueError("a window must start on a real step, not on absorbing padding")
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
    (zero-padded, as the absorbing padding's actions are).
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
    flat: FlatData,
    starts: np.ndarray,
    discount: float,
    span: int | None = None,
    termination_penalty: float = 0.0,
) -> np.ndarray:
    """starts: (B,) -> (B,) value targets.

    `span=None`: the return from t to the end of the trajectory (Diffuser's ValueDataset; use it
    for the sparse kinds, whose points stand for every dense reward between them). `span=H`:
    sum_{j<H} discount^j r_{t+j}, the return inside a dense window. Either way a terminated
    episode's last reward carries `termination_penalty` (`FlatData.returns_to_go`).
    """
    starts = np.asarray(starts, dtype=np.int64)
    g = flat.returns_to_go(discount, termination_penalty)
    if span is None:
        return g[starts]
    starts = _check(flat, starts, span)
    after = starts + span
    tail = np.where(after < flat.ep_end[starts], g[np.minimum(after, len(flat) - 1)], 0.0)
    return g[starts] - discount**span * tail
