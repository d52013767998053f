"""Reward tasks in closed loop: value-guided sampling, ranking by J, executed actions, J's targets
and validation loss, on tiny synthetic episodes (some ending in a termination)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from torch import nn

from hdbench import planners
from hdbench.data import windows
from hdbench.data.minari_io import Episode
from hdbench.errors import ConfigError
from hdbench.planners.base import component_spec
from hdbench.planners.components import DENSE, SPARSE, SPARSE_DA, Component
from hdbench.planners.config import PlannerConfig

OBS, ACT = 3, 2
TINY = dict(
    dim=8,
    dim_mults=(1, 2),
    low_dim_mults=(1, 2),
    n_diffusion_steps=4,
    low_n_diffusion_steps=4,
    train_steps=24,
    value_train_steps=24,
    batch_size=8,
    checkpoint_every=12,
    ema_start=0,
    ema_every=1,
    normalizer="gaussian",
    goal_conditioned=False,
    guide_scale=0.1,
    n_samples=4,
    terminal_padding=True,
    termination_penalty=-100.0,
    value_val_fraction=0.1,
)
# Diffuser: H 8. The hierarchy: 8 steps of K 2 (4 points), low level on 3 steps.
SHAPE = {"diffuser": dict(horizon=8), "hier": dict(horizon=8, K=2)}
# What plan_actions executes per plan: L = H, 1, K, K, K.
ACTIONS = {"diffuser": 8, "sd": 1, "sd_da": 2, "hd": 2, "hd_da": 2}


def _config(name: str, **extra) -> PlannerConfig:
    shape = SHAPE["diffuser" if name == "diffuser" else "hier"]
    sd_actions = {"sparse_actions": True} if name == "sd" else {}
    return PlannerConfig(planner=name, **{**shape, **sd_actions, **TINY, **extra})


@pytest.fixture(scope="module")
def episodes() -> list[Episode]:
    """12 episodes of 20-30 steps; the reward is the first action coordinate; every other
    episode ends in a termination."""
    rng = np.random.default_rng(0)
    out = []
    for i in range(12):
        T = int(rng.integers(20, 31))
        act = rng.uniform(-1, 1, (T, ACT)).astype(np.float32)
        obs = np.zeros((T + 1, OBS), dtype=np.float32)
        for t in range(T):
            step = 0.1 * np.array([act[t, 0], act[t, 1], act[t, 0] * act[t, 1]])
            obs[t + 1] = obs[t] + step
        out.append(Episode(obs, act, act[:, 0].copy(), terminated=i % 2 == 0))
    return out


class ActionSum(nn.Module):
    """A return model to trust: J(x, t) = the sum of some feature columns over the window
    (normalised units), x: (batch, length, feature_dim) -> (batch,)."""

    def __init__(self, columns: list[int]):
        super().__init__()
        self.columns = columns

    def forward(self, x: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        return x[..., self.columns].sum(dim=(1, 2))


def _first_action_columns(component: Component) -> list[int]:
    """Feature columns of every action's first coordinate (SD-DA carries K actions a point)."""
    s = component.spec
    per_point = s.K if s.kind == SPARSE_DA else 1
    return [s.obs_dim + k * s.act_dim for k in range(per_point)]


def _trust(component: Component) -> None:
    component.value_net = ActionSum(_first_action_columns(component))
    component.value_scale = (0.0, 1.0)


def _starts(n: int) -> np.ndarray:
    return np.random.default_rng(1).normal(0, 0.2, (n, OBS)).astype(np.float32)


@pytest.fixture(scope="module")
def trained(episodes, tmp_path_factory) -> dict:
    """Each planner trained once (a few dozen updates of the diffusion models and of J)."""
    root = tmp_path_factory.mktemp("models")
    out = {}
    for name in ACTIONS:
        planner = planners.build(_config(name), OBS, ACT)
        report = planner.fit(episodes, root, data_key="loco-test")
        out[name] = (planner, report)
    return out | {"_root": root}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(ACTIONS))
def test_every_planner_trains_and_plans_actions(name: str, trained) -> None:
    planner, report = trained[name]
    for part, component in planner.components.items():
        assert report.components[part]["updates"] == 24
        assert report.components[part]["value_updates"] == 24
        assert component.value_net is not None
        assert np.isfinite(report.components[part]["value_val_loss"])
    starts = _starts(3)
    planner.reseed()
    seq = planner.plan_actions(starts, None)
    assert seq.shape == (3, ACTIONS[name], ACT) and np.isfinite(seq).all()
    planner.reseed()
    first = planner.act(starts, None)
    assert first.shape == (3, ACT)
    # act is the first action of the same plan (same noise after a reseed).
    np.testing.assert_array_equal(first, seq[:, 0])
    assert np.isfinite(planner.plan(starts, None)).all()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["diffuser", "hd_da"])
def test_a_saved_random_state_draws_the_same_plans_again(name: str, trained) -> None:
    """What a killed rollout resumes with (get_state / set_state): the noise it would draw."""
    planner, _ = trained[name]
    planner.reseed()
    planner.plan_actions(_starts(2), None)  # the noise has moved on from the seed
    state = planner.get_state()
    first = planner.plan_actions(_starts(2), None)
    assert not np.array_equal(planner.plan_actions(_starts(2), None), first)
    planner.set_state(state)
    np.testing.assert_array_equal(planner.plan_actions(_starts(2), None), first)


@pytest.mark.slow
def test_sd_over_states_has_no_actions_to_execute(trained) -> None:
    planner, _ = trained["sd"]
    states_only = planners.build(_config("sd", sparse_actions=False), OBS, ACT)
    with pytest.raises(ConfigError, match="sparse_actions"):
        states_only.plan_actions(_starts(1), None)
    assert planner.plan_actions(_starts(1), None).shape == (1, 1, ACT)


def _guided_vs_plain(planner, component: Component, pins: dict) -> tuple[np.ndarray, np.ndarray]:
    """J's scores of (guided, unguided) samples from the same pins and the same noise."""
    scores = []
    for scale in (1.0, 0.0):
        planner.config = planner.config.model_copy(
            update={"guide_scale": scale, "n_samples": 1, "t_stopgrad": 0}
        )
        planner.reseed()
        scores.append(component.score(planner.sample_best(component, pins)))
    return scores[0], scores[1]


@pytest.fixture(scope="module")
def eps_trained(episodes, tmp_path_factory) -> dict:
    """The planners again, predicting epsilon: an x0-predicting denoiser this little trained
    all but ignores its input at the last steps (its x0 is the final sample), which would wash
    out any shift of the mean; predicting epsilon passes x_t through, so guidance shows."""
    root = tmp_path_factory.mktemp("eps")
    out = {}
    for name in ACTIONS:
        planner = planners.build(_config(name, predict_epsilon=True, value_train_steps=2), OBS, ACT)
        planner.fit(episodes, root, data_key="loco-test")
        out[name] = planner
    return out


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "part"),
    [("diffuser", "dense"), ("sd", "high"), ("sd_da", "high"), ("hd", "low"), ("hd_da", "high")],
)
def test_guided_plans_score_higher_than_unguided(name: str, part: str, eps_trained) -> None:
    planner = eps_trained[name]
    component = planner.components[part]
    _trust(component)
    starts = _starts(16)
    pins = {0: starts}
    if part == "low":
        # A segment pinned at both ends, as HD samples it.
        pins[planner.config.K] = starts + np.float32(0.05)
    guided, plain = _guided_vs_plain(planner, component, pins)
    # Paired by noise: guidance moves (nearly) every sample uphill, through the action
    # features (SD-DA's K actions a point, the low level's pinned segments included).
    assert guided.mean() > plain.mean() + 0.5
    assert (guided > plain).mean() >= 0.9


def _recording(monkeypatch, component: Component) -> list[tuple[dict, np.ndarray]]:
    calls: list[tuple[dict, np.ndarray]] = []
    sample = component.sample

    def record(pins, batch, generator, guidance=None):
        x = sample(pins, batch, generator, guidance)
        calls.append(({k: v.copy() for k, v in pins.items()}, x))
        return x

    monkeypatch.setattr(component, "sample", record)
    return calls


@pytest.mark.slow
def test_the_kept_plan_is_the_one_j_ranks_first(trained, monkeypatch) -> None:
    planner, _ = trained["diffuser"]
    dense = planner.components["dense"]
    calls = _recording(monkeypatch, dense)
    starts = _starts(5)
    seq = planner.plan_actions(starts, None)
    ((pins, candidates),) = calls
    assert candidates.shape == (5 * 4, 8, OBS + ACT)
    # Each start is repeated n_samples times, candidates j of start i in row 4 i + j.
    np.testing.assert_array_equal(pins[0], np.repeat(starts, 4, axis=0))
    scores = dense.score(candidates).reshape(5, 4)
    assert np.ptp(scores, axis=1).min() > 0, "the ranking must have something to pick"
    best = candidates.reshape(5, 4, 8, -1)[np.arange(5), scores.argmax(axis=1)]
    np.testing.assert_array_equal(seq, best[..., OBS:])
    # Without a J the first candidate is kept.
    monkeypatch.setattr(dense, "value_net", None)
    calls.clear()
    seq = planner.plan_actions(starts, None)
    ((_, candidates),) = calls
    np.testing.assert_array_equal(seq, candidates[::4, :, OBS:])


@pytest.mark.slow
@pytest.mark.parametrize("name", ["hd", "hd_da"])
def test_hd_ranks_subgoals_then_the_first_segment(name: str, trained, monkeypatch) -> None:
    planner, _ = trained[name]
    high, low = planner.components["high"], planner.components["low"]
    high_calls, low_calls = _recording(monkeypatch, high), _recording(monkeypatch, low)
    starts = _starts(3)
    seq = planner.plan_actions(starts, None)
    ((_, subgoal_candidates),) = high_calls
    ((low_pins, segments),) = low_calls
    best_high = high.score(subgoal_candidates).reshape(3, 4).argmax(axis=1)
    kept = subgoal_candidates.reshape(3, 4, *subgoal_candidates.shape[1:])[np.arange(3), best_high]
    K = planner.config.K
    # Only the first segment, s_0 -> g_1 of the kept subgoals, n_samples candidates each.
    assert segments.shape == (3 * 4, K + 1, OBS + ACT)
    np.testing.assert_array_equal(low_pins[0], np.repeat(starts, 4, axis=0))
    np.testing.assert_array_equal(low_pins[K], np.repeat(kept[:, 1, :OBS], 4, axis=0))
    best_low = low.score(segments).reshape(3, 4).argmax(axis=1)
    chosen = segments.reshape(3, 4, K + 1, -1)[np.arange(3), best_low]
    np.testing.assert_array_equal(seq, chosen[:, :K, OBS:])


def test_termination_penalty_enters_the_value_targets_exactly() -> None:
    # One fallen episode (rewards 1, 2, 3) and one timed out (rewards 1, 1).
    fell = Episode(
        np.arange(4, dtype=np.float32)[:, None].repeat(OBS, 1),
        np.ones((3, ACT), np.float32),
        np.array([1, 2, 3], np.float32),
        terminated=True,
    )
    timeout = Episode(np.zeros((3, OBS), np.float32), np.ones((2, ACT), np.float32), np.ones(2))
    config = PlannerConfig(horizon=2, discount=0.5, termination_penalty=-100.0, value_train_steps=1)
    flat = windows.FlatData.from_episodes([fell, timeout], terminal_pad=2)
    trajectory = Component(component_spec(config, DENSE, 2, 1, OBS, ACT, True), "dense")
    _, g = trajectory.gather(flat, np.array([0, 1, 2, 5]))
    np.testing.assert_allclose(g, [1 + 0.5 * 2 + 0.25 * (3 - 100), 2 + 0.5 * (3 - 100), -97, 1.5])
    window = Component(component_spec(config, DENSE, 2, 1, OBS, ACT, True, low_level=True), "low")
    _, g = window.gather(flat, np.array([0, 1, 2]))
    # Two rewards each; the last real step's window runs into the zero-reward padding.
    np.testing.assert_allclose(g, [1 + 0.5 * 2, 2 + 0.5 * (3 - 100), 3 - 100])


@pytest.mark.slow
def test_value_validation_loss_is_reported_stored_and_reread(episodes, tmp_path: Path) -> None:
    logged: dict[str, float] = {}

    def log(name: str, value: float, step: int) -> None:
        logged[name] = value

    config = _config("diffuser")
    planner = planners.build(config, OBS, ACT)
    first = planner.fit(episodes, tmp_path, log=log, data_key="k").components["dense"]
    loss = first["value_val_loss"]
    assert np.isfinite(loss) and loss > 0
    assert logged["dense/value_val_loss"] == loss
    folder = tmp_path / planner.component_keys("k")["dense"]
    assert (folder / "value" / "val_loss.json").is_file()
    # A second fit finds everything trained, trains nothing and reports the stored number.
    again = planners.build(config, OBS, ACT).fit(episodes, tmp_path, data_key="k")
    assert again.components["dense"]["resumed_from"] == 24
    assert again.components["dense"]["value_val_loss"] == loss

    # The number is J's MSE on the held-out windows in raw return units, at t and noise drawn
    # from a generator of the seed (computed here independently of the component's code).
    dense = planner.components["dense"]
    flat = windows.FlatData.from_episodes(episodes, terminal_pad=planner.terminal_pad)
    train, val = dense.value_split(windows.window_starts(flat, 8))
    assert len(val) == round(0.1 * (len(train) + len(val))) and not set(train) & set(val)
    x, ret = dense.gather(flat, val)
    x = torch.as_tensor(dense.normalizer.normalize(x))
    gen = torch.Generator().manual_seed(config.seed)
    t = torch.randint(0, 4, (len(x),), generator=gen)
    noisy = dense.diffusion.q_sample(x, t, torch.randn(x.shape, generator=gen))
    noisy = dense.condition(x, goal=False).apply(noisy)
    mean, std = dense.value_scale
    with torch.no_grad():
        pred = dense.value_net(noisy, t).numpy() * std + mean
    np.testing.assert_allclose(loss, np.mean((pred - ret) ** 2), rtol=1e-4)


@pytest.mark.slow
def test_value_errors_per_window_are_kept_and_recomputed_the_same(episodes, tmp_path) -> None:
    """Beside J's held-out loss, each held-out window's squared error (Table 4 pairs two
    planners' J on them): their mean is the loss; a J scored before the file existed gets it on
    its next fit, equal; a loss that the weights no longer give is an error, not a new number."""
    config = _config("diffuser")
    planner = planners.build(config, OBS, ACT)
    loss = planner.fit(episodes, tmp_path, data_key="k").components["dense"]["value_val_loss"]
    starts, errors = planner.value_errors(tmp_path, "k")["dense"]
    dense = planner.components["dense"]
    flat = windows.FlatData.from_episodes(episodes, terminal_pad=planner.terminal_pad)
    _, val = dense.value_split(windows.window_starts(flat, 8))
    np.testing.assert_array_equal(starts, val)
    assert (errors >= 0).all() and errors.std() > 0
    assert np.mean(errors) == pytest.approx(loss, rel=1e-5)

    value_dir = tmp_path / planner.component_keys("k")["dense"] / "value"
    (value_dir / "val_errors.csv").unlink()
    again = planners.build(config, OBS, ACT)
    assert again.fit(episodes, tmp_path, data_key="k").components["dense"]["value_val_loss"] == loss
    starts2, errors2 = again.value_errors(tmp_path, "k")["dense"]
    np.testing.assert_array_equal(starts2, starts)
    np.testing.assert_allclose(errors2, errors, rtol=1e-6)

    (value_dir / "val_errors.csv").unlink()
    stored = json.loads((value_dir / "val_loss.json").read_text())
    (value_dir / "val_loss.json").write_text(json.dumps({**stored, "value_val_loss": loss * 2}))
    with pytest.raises(ValueError, match="the weights or the data changed"):
        planners.build(config, OBS, ACT).fit(episodes, tmp_path, data_key="k")


def test_padding_must_match_the_component(episodes) -> None:
    planner = planners.build(_config("diffuser"), OBS, ACT)
    assert planner.terminal_pad == 8
    short = windows.FlatData.from_episodes(episodes, terminal_pad=3)
    with pytest.raises(ValueError, match="absorbing"):
        planner.components["dense"].fit(short, Path("/nonexistent"), lambda *a: None)
    plain = planners.build(_config("diffuser", terminal_padding=False), OBS, ACT)
    assert plain.terminal_pad == 0
    with pytest.raises(ValueError, match="terminal padding"):
        plain.components["dense"].fit(short, Path("/nonexistent"), lambda *a: None)


def test_config_checks_for_reward_tasks() -> None:
    with pytest.raises(ConfigError, match="guide_scale / value_train_steps") as err:
        planners.check(PlannerConfig(guide_scale=0.1))
    assert "guidance needs a trained return model" in str(err.value)
    with pytest.raises(ValueError, match="n_samples"):
        PlannerConfig(n_samples=0)
    # Guidance on a goal-conditioned plan is unusual, not an error.
    planners.check(PlannerConfig(guide_scale=0.1, value_train_steps=10, goal_conditioned=True))


def test_default_maze_keys_are_pinned() -> None:
    # Recorded before terminations, J's hold-out and n_samples existed: new spec fields at their
    # defaults must leave every maze model's key (and so its trained folder) as it was.
    hd = PlannerConfig(planner="hd", horizon=120, K=15)
    sparse = component_spec(hd, SPARSE, 8, 15, 4, 2, with_actions=False)
    assert sparse.key("maze2d-umaze") == "1729e8289ff4de85"
    low = component_spec(hd, DENSE, 16, 1, 4, 2, with_actions=True, low_level=True)
    assert low.key("maze2d-umaze") == "67877b188d3fca1d"
    flat = component_spec(PlannerConfig(), DENSE, 128, 1, 4, 2, with_actions=True)
    assert flat.key("maze2d-umaze") == "ab60a9ddde27e2e8"
    da = component_spec(hd, SPARSE_DA, 8, 15, 4, 2, with_actions=False)
    assert da.key("maze2d-umaze") == "71627b07e51d8384"
    # The new fields do enter the key once set.
    padded = component_spec(
        hd.model_copy(update={"terminal_padding": True}), SPARSE, 8, 15, 4, 2, with_actions=False
    )
    assert padded.key("maze2d-umaze") != sparse.key("maze2d-umaze")
