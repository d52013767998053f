"""Gaussian diffusion over trajectories (Diffuser's semantics): DDPM with a cosine schedule.

Trajectories are x: (batch, horizon, transition_dim), normalised. The network predicts x0 or
epsilon (`predict_epsilon`). Inpainting conditions are applied to the noisy input in training and
after every reverse step. Value guidance (`hdbench.models.guidance`) moves the posterior mean
along grad J; the sampler only hands it the mean, t and the posterior variance.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from hdbench.models.conditioning import Conditioning
from hdbench.models.guidance import Guidance


def cosine_beta_schedule(n_timesteps: int, s: float = 0.008) -> torch.Tensor:
    """Nichol & Dhariwal's cosine schedule, betas: (n_timesteps,), clipped to 0.999."""
    steps = n_timesteps + 1
    x = np.linspace(0, steps, steps)
    alphas_cumprod = np.cos(((x / steps) + s) / (1 + s) * np.pi * 0.5) ** 2
    alphas_cumprod = alphas_cumprod / alphas_cumprod[0]
    betas = 1 - (alphas_cumprod[1:] / alphas_cumprod[:-1])
    return torch.tensor(np.clip(betas, 0, 0.999), dtype=torch.float32)


def make_loss_weights(
    horizon: int,
    transition_dim: int,
    action_dims: slice | None = None,
    action_weight: float = 1.0,
    discount: float = 1.0,
) -> torch.Tensor:
    """(horizon, transition_dim) weights: discount**t over time, `action_weight` on action 0."""
    weights = torch.ones(horizon, transition_dim)
    weights *= (discount ** torch.arange(horizon, dtype=torch.float32))[:, None]
    weights = weights / weights.mean()
    if action_dims is not None:
        weights[0, action_dims] = action_weight
    return weights


def _extract(a: torch.Tensor, t: torch.Tensor, ndim: int) -> torch.Tensor:
    """a: (T,), t: (batch,) -> (batch, 1, ..., 1) with `ndim` dims."""
    return a.gather(0, t).reshape(-1, *([1] * (ndim - 1)))


class GaussianDiffusion(nn.Module):
    """DDPM over x: (batch, horizon, transition_dim) around a denoising network `model(x, t)`."""

    def __init__(
        self,
        model: nn.Module,
        horizon: int,
        transition_dim: int,
        n_timesteps: int = 64,
        predict_epsilon: bool = False,
        clip_denoised: bool = True,
        loss_weights: torch.Tensor | None = None,
    ):
        super().__init__()
        self.model = model
        self.horizon = horizon
        self.transition_dim = transition_dim
        self.n_timesteps = n_timesteps
        self.predict_epsilon = predict_epsilon
        self.clip_denoised = clip_denoised

        betas = cosine_beta_schedule(n_timesteps)
        alphas_cumprod = torch.cumprod(1.0 - betas, dim=0)
        prev = torch.cat([torch.ones(1), alphas_cumprod[:-1]])
        reg = self.register_buffer
        reg("betas", betas)
        reg("alphas_cumprod", alphas_cumprod)
        reg("sqrt_alphas_cumprod", alphas_cumprod.sqrt())
        reg("sqrt_one_minus_alphas_cumprod", (1 - alphas_cumprod).sqrt())
        reg("sqrt_recip_alphas_cumprod", (1 / alphas_cumprod).sqrt())
        reg("sqrt_recipm1_alphas_cumprod", (1 / alphas_cumprod - 1).sqrt())
        posterior_variance = betas * (1 - prev) / (1 - alphas_cumprod)
        reg("posterior_variance", posterior_variance)
        # The variance is 0 at t = 0; clip the log like DDPM/Diffuser do.
        reg("posterior_log_variance_clipped", posterior_variance.clamp(min=1e-20).log())
        reg("posterior_mean_coef1", betas * prev.sqrt() / (1 - alphas_cumprod))
        reg("posterior_mean_coef2", (1 - prev) * (1 - betas).sqrt() / (1 - alphas_cumprod))
        if loss_weights is None:
            loss_weights = torch.ones(horizon, transition_dim)
        reg("loss_weights", loss_weights.clone())

    # ---- forward process and training -------------------------------------------------------
    def q_sample(self, x0: torch.Tensor, t: torch.Tensor, noise: torch.Tensor) -> torch.Tensor:
        """Sample x_t ~ q(x_t | x0)."""
        return (
            _extract(self.sqrt_alphas_cumprod, t, x0.ndim) * x0
            + _extract(self.sqrt_one_minus_alphas_cumprod, t, x0.ndim) * noise
        )

    def loss(
        self,
        x0: torch.Tensor,
        cond: Conditioning | None = None,
        generator: torch.Generator | None = None,
    ) -> torch.Tensor:
        """Weighted MSE of the network's x0 (or epsilon) prediction; x0: (batch, horizon, dim).
        `generator` draws t and the noise (validation, reproducibly); None: torch's global one
        (training)."""
        batch = x0.shape[0]
        if generator is None:
            t = torch.randint(0, self.n_timesteps, (batch,), device=x0.device)
            noise = torch.randn_like(x0)
        else:
            t = torch.randint(0, self.n_timesteps, (batch,), device=x0.device, generator=generator)
            noise = torch.randn(x0.shape, device=x0.device, dtype=x0.dtype, generator=generator)
        x_noisy = self.q_sample(x0, t, noise)
        if cond is not None:
            x_noisy = cond.apply(x_noisy)
        pred = self.model(x_noisy, t)
        if cond is not None and not self.predict_epsilon:
            pred = cond.apply(pred)
        target = noise if self.predict_epsilon else x0
        return ((pred.float() - target) ** 2 * self.loss_weights).mean()

    # ---- reverse process --------------------------------------------------------------------
    def predict_x0(self, x_t: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        out = self.model(x_t, t).float()
        if self.predict_epsilon:
            out = (
                _extract(self.sqrt_recip_alphas_cumprod, t, x_t.ndim) * x_t
                - _extract(self.sqrt_recipm1_alphas_cumprod, t, x_t.ndim) * out
            )
        if self.clip_denoised:
            out = out.clamp(-1.0, 1.0)
        return out

    def p_mean(self, x_t: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        """Posterior mean of x_{t-1} given x_t, using the network's x0."""
        x0 = self.predict_x0(x_t, t)
        return (
            _extract(self.posterior_mean_coef1, t, x_t.ndim) * x0
            + _extract(self.posterior_mean_coef2, t, x_t.ndim) * x_t
        )

    @torch.no_grad()
    def sample(
        self,
        cond: Conditioning,
        batch: int,
        guidance: Guidance | None = None,
        generator: torch.Generator | None = None,
        return_chain: bool = False,
    ) -> torch.Tensor:
        """Batched DDPM ancestral sampling -> the chain's final x0: (batch, horizon, dim).

        `guidance` shifts each step's posterior mean, or x_t before it is denoised
        (`Guidance.target`; `Guidance.apply`, given sigma_t^2 as (batch, 1, 1)). With
        `return_chain`, returns (n_timesteps + 1, batch, horizon, dim).
        """
        device = self.betas.device
        shape = (batch, self.horizon, self.transition_dim)
        x = cond.apply(torch.randn(shape, device=device, generator=generator))
        chain = [x] if return_chain else None
        for step in reversed(range(self.n_timesteps)):
            t = torch.full((batch,), step, device=device, dtype=torch.long)
            guided = guidance is not None and guidance.scale != 0
            if guided and guidance.target == "x_t":
                variance = _extract(self.posterior_variance, t, x.ndim)
                x = guidance.apply(x, t, variance, cond)
            mean = self.p_mean(x, t)
            if guided and guidance.target == "mean":
                variance = _extract(self.posterior_variance, t, mean.ndim)
                mean = guidance.apply(mean, t, variance, cond)
            if step > 0:
                std = _extract(self.posterior_log_variance_clipped, t, x.ndim).mul(0.5).exp()
                noise = torch.randn(shape, device=device, generator=generator)
                x = mean + std * noise
            else:
                x = mean
            x = cond.apply(x)
            if chain is not None:
                chain.append(x)
        return torch.stack(chain) if chain is not None else x

    def ddim_timesteps(self, steps: int) -> list[int]:
        """`steps` timesteps of the training schedule, evenly spaced, descending, ending at 0."""
        if not 1 <= steps <= self.n_timesteps:
            raise ValueError(f"DDIM steps must be in [1, {self.n_timesteps}], got {steps}")
        # Host numbers only (a list of ints), so made on the CPU whatever the default device.
        grid = torch.linspace(0, self.n_timesteps - 1, steps, device="cpu").round().long().unique()
        return sorted(grid.tolist(), reverse=True)

    @torch.no_grad()
    def sample_ddim(
        self,
        cond: Conditioning,
        batch: int,
        steps: int,
        generator: torch.Generator | None = None,
        return_chain: bool = False,
    ) -> torch.Tensor:
        """Deterministic DDIM sampling (eta = 0) over `steps` of the training timesteps ->
        x0: (batch, horizon, dim); with `return_chain`, (len(timesteps) + 1, batch, horizon, dim).

        Each step predicts x0 (clipped like DDPM's), infers the noise it implies, and jumps to
        the next kept timestep along that same noise: x_s = sqrt(a_s) x0 + sqrt(1 - a_s) eps.
        The only randomness is the initial noise, so a plan costs `steps` network calls instead
        of `n_timesteps`. Conditioning is applied after every step, as in `sample`.
        """
        device = self.betas.device
        shape = (batch, self.horizon, self.transition_dim)
        x = cond.apply(torch.randn(shape, device=device, generator=generator))
        chain = [x] if return_chain else None
        timesteps = self.ddim_timesteps(steps)
        for i, step in enumerate(timesteps):
            t = torch.full((batch,), step, device=device, dtype=torch.long)
            x0 = self.predict_x0(x, t)
            a_t = _extract(self.alphas_cumprod, t, x.ndim)
            eps = (x - a_t.sqrt() * x0) / (1 - a_t).sqrt()
            if i + 1 < len(timesteps):
                s = torch.full((batch,), timesteps[i + 1], device=device, dtype=torch.long)
                a_s = _extract(self.alphas_cumprod, s, x.ndim)
                x = a_s.sqrt() * x0 + (1 - a_s).sqrt() * eps
            else:
                x = x0
            x = cond.apply(x)
            if chain is not None:
                chain.append(x)
        return torch.stack(chain) if chain is not None else x
