"""Diffusion core: shapes, conditioning, learning a toy distribution, guidance, EMA, checkpoints."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from hdbench.models.conditioning import Conditioning
from hdbench.models.diffusion import GaussianDiffusion, make_loss_weights
from hdbench.models.ema import EMA
from hdbench.models.guidance import Guidance, ValueNet, return_guidance, value_loss
from hdbench.models.normalize import GaussianNormalizer, LimitsNormalizer, Normalizer
from hdbench.models.trainer import (
    Trainer,
    TrainSettings,
    load_snapshot,
    snapshot_steps,
    stored_report,
)
from hdbench.models.unet import TemporalUnet

TOY_H = 16
TOY_T = 16


@pytest.mark.parametrize("horizon", [8, 16, 17, 26, 128, 384])
@pytest.mark.parametrize("kernel_size", [5, 13, 25])
def test_unet_keeps_shape_for_paper_horizons(horizon: int, kernel_size: int) -> None:
    net = TemporalUnet(6, dim=8, dim_mults=(1, 4, 8), kernel_size=kernel_size)
    x = torch.randn(2, horizon, 6)
    assert net(x, torch.tensor([0, 3])).shape == x.shape


def test_unet_rejects_even_kernel() -> None:
    with pytest.raises(ValueError, match="odd"):
        TemporalUnet(4, dim=8, kernel_size=6)


def test_value_net_returns_one_scalar_per_trajectory() -> None:
    net = ValueNet(6, dim=8, dim_mults=(1, 2, 4))
    assert net(torch.randn(5, 26, 6), torch.zeros(5, dtype=torch.long)).shape == (5,)


def _start_goal(x: torch.Tensor) -> Conditioning:
    return Conditioning.at_steps(
        x.shape[0], x.shape[1], x.shape[2], [0, -1], [x[:, 0], x[:, -1]], slice(0, 2)
    )


def _lines(rng: np.random.Generator, n: int) -> torch.Tensor:
    """Straight 2-D lines between random endpoints: (n, TOY_H, 2)."""
    a, b = rng.uniform(-0.8, 0.8, (n, 2)), rng.uniform(-0.8, 0.8, (n, 2))
    s = np.linspace(0, 1, TOY_H)[None, :, None]
    return torch.tensor(a[:, None] + (b - a)[:, None] * s, dtype=torch.float32)


def _toy_diffusion(predict_epsilon: bool = False) -> GaussianDiffusion:
    net = TemporalUnet(2, dim=16, dim_mults=(1, 2), kernel_size=5)
    return GaussianDiffusion(net, TOY_H, 2, n_timesteps=TOY_T, predict_epsilon=predict_epsilon)


def test_conditioned_entries_are_held_exactly_in_every_sample() -> None:
    torch.manual_seed(0)
    diffusion = _toy_diffusion()  # untrained: conditioning must hold regardless
    x = _lines(np.random.default_rng(0), 7)
    cond = _start_goal(x)
    chain = diffusion.sample(cond, 7, return_chain=True)
    assert chain.shape == (17, 7, TOY_H, 2)
    assert torch.equal(chain[:, :, 0], x[:, 0].expand(17, -1, -1))
    assert torch.equal(chain[:, :, -1], x[:, -1].expand(17, -1, -1))


@pytest.fixture(scope="module")
def trained_toy(tmp_path_factory) -> tuple[GaussianDiffusion, list[float]]:
    torch.manual_seed(0)
    diffusion = _toy_diffusion()
    losses: list[float] = []
    settings = TrainSettings(
        steps=400, batch_size=64, lr=1e-3, ema_start=10**9, ema_every=1, checkpoint_every=10**6
    )
    trainer = Trainer(
        diffusion,
        _lines,
        lambda m, x: m.loss(x, _start_goal(x)),
        settings,
        tmp_path_factory.mktemp("toy"),
    )
    trainer.run(lambda name, value, step: losses.append(value) if name == "loss" else None)
    trained = trainer.ema.shadow
    return trained, losses


@pytest.mark.slow
def test_loss_falls_and_samples_follow_the_data(trained_toy) -> None:
    diffusion, losses = trained_toy
    assert np.mean(losses[-5:]) < 0.2 * np.mean(losses[:3])
    x = _lines(np.random.default_rng(123), 64)
    torch.manual_seed(1)
    sample = diffusion.sample(_start_goal(x), 64)
    # Stated error: mean absolute deviation from the true line under 0.06 (data in [-0.8, 0.8]).
    assert (sample - x).abs().mean() < 0.06
    untrained = _toy_diffusion().sample(_start_goal(x), 64)
    assert (untrained - x).abs().mean() > 0.2


@pytest.mark.slow
@pytest.mark.parametrize("target", ["mean", "x_t"])
def test_guided_samples_score_higher_under_the_guide(trained_toy, target: str) -> None:
    """Moving the posterior mean (classifier guidance) or x_t before denoising (the official
    Diffuser step) both move samples uphill, pins kept."""
    diffusion, _ = trained_toy

    def j(x: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        return x[:, :, 1].mean(dim=1)  # prefer paths with high y

    x = _lines(np.random.default_rng(7), 64)
    cond = Conditioning.at_steps(64, TOY_H, 2, [0], [x[:, 0]], slice(0, 2))
    torch.manual_seed(2)
    plain = diffusion.sample(cond, 64)
    torch.manual_seed(2)
    guide = Guidance(j, scale=50.0, n_steps=2, t_stopgrad=0, target=target)
    guided = diffusion.sample(cond, 64, guidance=guide)
    zero = torch.zeros(64, dtype=torch.long)
    assert j(guided, zero).mean() > j(plain, zero).mean() + 0.05
    assert torch.equal(guided[:, 0], x[:, 0])


def test_return_guidance_rescales_z_scored_j_by_the_return_std() -> None:
    net = ValueNet(2, dim=8, dim_mults=(1, 2))
    fields = dict(n_guide_steps=3, t_stopgrad=1, scale_grad_by_std=False, target="x_t")
    assert return_guidance(net, 4.0, guide_scale=0.0, **fields) is None
    assert return_guidance(None, 4.0, guide_scale=0.1, **fields) is None
    guide = return_guidance(net, 4.0, guide_scale=0.1, **fields)
    assert (guide.scale, guide.n_steps, guide.t_stopgrad) == (0.1, 3, 1)
    assert guide.scale_grad_by_std is False and guide.target == "x_t"
    x, t = torch.randn(3, TOY_H, 2), torch.tensor([0, 1, 2])
    with torch.no_grad():
        torch.testing.assert_close(guide.value_fn(x, t), 4.0 * net(x, t))


def test_guide_step_is_zero_below_t_stopgrad_and_keeps_conditions() -> None:
    guide = Guidance(lambda x, t: x.sum(dim=(1, 2)), scale=0.5, n_steps=2, t_stopgrad=2)
    mean = torch.zeros(2, 4, 1)
    cond = Conditioning.at_steps(2, 4, 1, [0], [torch.full((2, 1), 7.0)], slice(0, 1))
    variance = torch.full((2, 1, 1), 0.1)
    out = guide.apply(cond.apply(mean), torch.tensor([1, 2]), variance, cond)
    assert torch.equal(out[0, 1:], mean[0, 1:])  # t = 1 < t_stopgrad: unguided
    # grad J = 1 everywhere: two steps of 0.5 * 0.1 * 1.
    torch.testing.assert_close(out[1, 1:], torch.full((3, 1), 0.1))
    assert torch.equal(out[:, 0], torch.full((2, 1), 7.0))


def test_value_loss_scores_conditioned_noisy_inputs() -> None:
    torch.manual_seed(0)
    diffusion = _toy_diffusion()
    x = _lines(np.random.default_rng(0), 8)
    seen = {}

    def j(x_t: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        seen["x_t"], seen["t"] = x_t, t
        return torch.zeros(x_t.shape[0])

    target = torch.full((8,), 2.0)
    loss = value_loss(j, diffusion, x, target, _start_goal(x))
    assert loss.item() == pytest.approx(4.0)  # mean((0 - 2)^2)
    assert seen["t"].min() >= 0 and seen["t"].max() < diffusion.n_timesteps
    assert not torch.equal(seen["x_t"][:, 1:-1], x[:, 1:-1])  # noised
    assert torch.equal(seen["x_t"][:, [0, -1]], x[:, [0, -1]])  # conditions re-applied


def test_value_loss_with_a_generator_is_reproducible_and_leaves_torch_rng_alone() -> None:
    diffusion = _toy_diffusion()
    x = _lines(np.random.default_rng(0), 8)
    net = ValueNet(2, dim=8, dim_mults=(1, 2))
    target = torch.randn(8)

    def val(seed: int) -> float:
        gen = torch.Generator().manual_seed(seed)
        with torch.no_grad():
            return value_loss(net, diffusion, x, target, _start_goal(x), gen).item()

    state = torch.get_rng_state()
    first = val(3)
    # Validation draws t and the noise from its own generator, not from torch's.
    assert torch.equal(torch.get_rng_state(), state)
    assert val(3) == first
    assert val(4) != first


@pytest.mark.slow
def test_epsilon_prediction_trains() -> None:
    torch.manual_seed(0)
    diffusion = _toy_diffusion(predict_epsilon=True)
    x = _lines(np.random.default_rng(0), 32)
    opt = torch.optim.Adam(diffusion.parameters(), lr=1e-3)
    first = None
    for _ in range(60):
        loss = diffusion.loss(x, _start_goal(x))
        first = first if first is not None else float(loss.detach())
        opt.zero_grad()
        loss.backward()
        opt.step()
    assert float(loss.detach()) < first


def test_loss_weights_put_action_weight_on_first_action() -> None:
    w = make_loss_weights(4, 6, action_dims=slice(4, 6), action_weight=10.0, discount=0.5)
    assert w[0, 4] == 10.0 and w[0, 5] == 10.0
    assert w[1, 0] == pytest.approx(0.5 * w[0, 0])
    assert w[1, 4] == pytest.approx(w[1, 0])


def test_ema_update_arithmetic() -> None:
    model = torch.nn.Linear(1, 1, bias=False)
    with torch.no_grad():
        model.weight.fill_(1.0)
    ema = EMA(model, decay=0.9, start_step=2, every=1)
    with torch.no_grad():
        model.weight.fill_(3.0)
    ema.step(model, 0)  # before start: a plain copy
    assert ema.shadow.weight.item() == pytest.approx(3.0)
    with torch.no_grad():
        model.weight.fill_(13.0)
    ema.step(model, 2)  # 0.9 * 3 + 0.1 * 13
    assert ema.shadow.weight.item() == pytest.approx(4.0)
    ema2 = EMA(model, decay=0.9, start_step=0, every=10)
    with torch.no_grad():
        model.weight.fill_(0.0)
    ema2.step(model, 5)  # off-period: unchanged
    assert ema2.shadow.weight.item() == pytest.approx(13.0)


@pytest.mark.parametrize("cls", [LimitsNormalizer, GaussianNormalizer])
def test_normalizer_round_trip_and_save(cls) -> None:
    data = np.random.default_rng(0).normal(3.0, 2.0, (500, 3)).astype(np.float32)
    norm = cls.fit(data)
    z = norm.normalize(data)
    if cls is LimitsNormalizer:
        assert z.min() == pytest.approx(-1.0) and z.max() == pytest.approx(1.0)
    np.testing.assert_allclose(norm.unnormalize(z), data, atol=1e-4)
    restored = Normalizer.from_state_dict(norm.state_dict())
    np.testing.assert_array_equal(restored.normalize(data), z)


def test_checkpoint_round_trip_is_bit_exact(tmp_path) -> None:
    torch.manual_seed(0)
    diffusion = _toy_diffusion()
    settings = TrainSettings(steps=3, batch_size=8, ema_start=0, ema_every=1, checkpoint_every=3)
    Trainer(diffusion, _lines, lambda m, x: m.loss(x), settings, tmp_path).run()
    state, step = load_snapshot(tmp_path)
    assert step == 3
    a, b = _toy_diffusion(), _toy_diffusion()
    a.load_state_dict(state)
    b.load_state_dict(torch.load(tmp_path / "ema_00000003.pt", weights_only=True))
    x, t = torch.randn(4, TOY_H, 2), torch.tensor([0, 5, 10, 15])
    assert torch.equal(a.model(x, t), b.model(x, t))
    g1, g2 = torch.Generator().manual_seed(9), torch.Generator().manual_seed(9)
    cond = _start_goal(x)
    assert torch.equal(a.sample(cond, 4, generator=g1), b.sample(cond, 4, generator=g2))


def _straight_and_resumed(settings: TrainSettings, tmp_path) -> tuple[Trainer, Trainer, dict]:
    """One run of `settings.steps` updates in tmp_path/a, and the same run stopped halfway in
    tmp_path/b and resumed there -> (straight trainer, resumed trainer, the resume's report)."""
    torch.manual_seed(0)
    straight = Trainer(_toy_diffusion(), _lines, lambda m, x: m.loss(x), settings, tmp_path / "a")
    straight.run()
    torch.manual_seed(0)
    short = TrainSettings(**{**settings.__dict__, "steps": settings.steps // 2})
    Trainer(_toy_diffusion(), _lines, lambda m, x: m.loss(x), short, tmp_path / "b").run()
    torch.manual_seed(0)
    resumed = Trainer(_toy_diffusion(), _lines, lambda m, x: m.loss(x), settings, tmp_path / "b")
    return straight, resumed, resumed.run()


@pytest.mark.slow
def test_resumed_training_continues_from_checkpoint(tmp_path) -> None:
    settings = TrainSettings(steps=6, batch_size=8, checkpoint_every=3, ema_start=0, ema_every=1)
    straight, resumed, report = _straight_and_resumed(settings, tmp_path)
    assert report["resumed_from"] == 3 and report["updates"] == 6
    for p, q in zip(straight.module.parameters(), resumed.module.parameters(), strict=True):
        torch.testing.assert_close(p, q)


@pytest.mark.slow
def test_the_checkpoint_keeps_the_rate_and_loss_across_processes(tmp_path) -> None:
    # 20 updates, stopped at 10 and resumed: each process leaves its first 5 updates untimed,
    # so the rate is over 5 + 5 updates of two processes; the loss is the last update's, the
    # same as a straight run's (training resumes exactly).
    settings = TrainSettings(steps=20, batch_size=8, checkpoint_every=10, ema_start=0)
    straight, _, report = _straight_and_resumed(settings, tmp_path)
    state = torch.load(tmp_path / "b" / "latest.pt", weights_only=True)
    assert state["timed_steps"] == 10
    assert report["sec_per_100_updates"] == pytest.approx(100 * state["timed_seconds"] / 10)
    assert report["final_loss"] == straight.loss == stored_report(tmp_path / "a")["final_loss"]
    # Resumed at its end (a process killed after the last update, before its caller kept the
    # report): nothing trains, and the report is the one the training ended with.
    torch.manual_seed(0)
    again = Trainer(_toy_diffusion(), _lines, lambda m, x: m.loss(x), settings, tmp_path / "b")
    late = again.run()
    assert late["resumed_from"] == 20
    assert late["final_loss"] == report["final_loss"]
    assert late["sec_per_100_updates"] == pytest.approx(report["sec_per_100_updates"])
    assert stored_report(tmp_path / "b")["sec_per_100_updates"] == pytest.approx(
        report["sec_per_100_updates"]
    )
    assert stored_report(tmp_path / "none")["final_loss"] is None


@pytest.mark.slow
def test_ddim_keeps_the_schedule_ends_and_the_conditions(trained_toy) -> None:
    diffusion, _ = trained_toy
    assert diffusion.ddim_timesteps(TOY_T) == list(range(TOY_T - 1, -1, -1))
    few = diffusion.ddim_timesteps(4)
    assert few[0] == TOY_T - 1 and few[-1] == 0 and len(few) == 4
    x = _lines(np.random.default_rng(5), 8)
    chain = diffusion.sample_ddim(_start_goal(x), 8, 4, return_chain=True)
    assert chain.shape == (5, 8, TOY_H, 2)
    assert torch.equal(chain[:, :, 0], x[:, 0].expand(5, -1, -1))
    assert torch.equal(chain[:, :, -1], x[:, -1].expand(5, -1, -1))
    with pytest.raises(ValueError, match="DDIM steps"):
        diffusion.ddim_timesteps(TOY_T + 1)


@pytest.mark.slow
@pytest.mark.parametrize("steps", [TOY_T, TOY_T // 4])
def test_ddim_samples_follow_the_data_like_ddpm(trained_toy, steps: int) -> None:
    # At as many steps as training, and at a quarter of them, DDIM's samples stay as close to
    # the true lines as DDPM's do (the same stated bound), and depend only on the initial noise.
    diffusion, _ = trained_toy
    x = _lines(np.random.default_rng(123), 64)
    cond = _start_goal(x)
    ddpm = diffusion.sample(cond, 64, generator=torch.Generator().manual_seed(1))
    ddim = diffusion.sample_ddim(cond, 64, steps, generator=torch.Generator().manual_seed(1))
    err_ddpm, err_ddim = (ddpm - x).abs().mean(), (ddim - x).abs().mean()
    assert err_ddim < 0.06 and err_ddpm < 0.06
    again = diffusion.sample_ddim(cond, 64, steps, generator=torch.Generator().manual_seed(1))
    assert torch.equal(ddim, again)


@pytest.mark.slow
def test_tracked_averages_resume_exactly_and_raw_is_the_weights(tmp_path) -> None:
    tracked = ((0.0, 1), (0.9, 1), (0.99, 2))
    settings = TrainSettings(
        steps=6,
        batch_size=8,
        checkpoint_every=3,
        ema_start=0,
        ema_every=1,
        ema_decay=0.9,
        ema_tracked=tracked,
    )
    straight, _, report = _straight_and_resumed(settings, tmp_path)
    assert report["resumed_from"] == 3
    for tag in ("0x1", "0.9x1", "0.99x2"):
        a, _ = load_snapshot(tmp_path / "a", 6, tag)
        b, _ = load_snapshot(tmp_path / "b", 6, tag)
        assert all(torch.equal(a[k], b[k]) for k in a), tag
    raw, _ = load_snapshot(tmp_path / "a", 6, "0x1")
    weights = straight.module.state_dict()
    assert all(torch.equal(raw[k], weights[k]) for k in raw)
    # The pick (0.9 every step) is the trainer's EMA; no untagged snapshot is written.
    picked, _ = load_snapshot(tmp_path / "a", None, "0.9x1")
    assert all(torch.equal(picked[k], straight.ema.shadow.state_dict()[k]) for k in picked)
    assert not list((tmp_path / "a").glob("ema_*.pt"))
    # Each average's steps are read from its own file names; `any_tag` takes them all.
    assert snapshot_steps(tmp_path / "a", "0.9x1") == [3, 6]
    assert snapshot_steps(tmp_path / "a") == []
    assert snapshot_steps(tmp_path / "a", any_tag=True) == [3, 6]
