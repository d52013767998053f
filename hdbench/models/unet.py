"""Temporal U-Net backbone (Diffuser's architecture), plus the encoder used by return models.

The backbone knows nothing of noise schedules, conditioning or guidance: it maps a noisy
trajectory and a diffusion step to a tensor of the same shape. The return model J
(`hdbench.models.guidance.ValueNet`) reuses `_Encoder` and `ResidualTemporalBlock` from here;
this module imports nothing from guidance.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import nn


class SinusoidalPosEmb(nn.Module):
    """t: (batch,) -> (batch, dim) sinusoidal embedding of the diffusion step."""

    def __init__(self, dim: int):
        super().__init__()
        self.dim = dim

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        half = self.dim // 2
        freqs = torch.exp(torch.arange(half, device=t.device) * -(math.log(10000) / (half - 1)))
        args = t.float()[:, None] * freqs[None, :]
        return torch.cat((args.sin(), args.cos()), dim=-1)


class Conv1dBlock(nn.Sequential):
    """Conv1d -> GroupNorm -> Mish on x: (batch, channels, horizon)."""

    def __init__(self, inp: int, out: int, kernel_size: int, n_groups: int = 8):
        super().__init__(
            nn.Conv1d(inp, out, kernel_size, padding=kernel_size // 2),
            nn.GroupNorm(n_groups, out),
            nn.Mish(),
        )


class ResidualTemporalBlock(nn.Module):
    """Two conv blocks with a time-embedding bias after the first and a 1x1 residual."""

    def __init__(self, inp: int, out: int, embed_dim: int, kernel_size: int):
        super().__init__()
        self.blocks = nn.ModuleList(
            [Conv1dBlock(inp, out, kernel_size), Conv1dBlock(out, out, kernel_size)]
        )
        self.time_mlp = nn.Sequential(nn.Mish(), nn.Linear(embed_dim, out))
        self.residual_conv = nn.Conv1d(inp, out, 1) if inp != out else nn.Identity()

    def forward(self, x: torch.Tensor, t_emb: torch.Tensor) -> torch.Tensor:
        """x: (batch, inp, horizon), t_emb: (batch, embed_dim) -> (batch, out, horizon)."""
        h = self.blocks[0](x) + self.time_mlp(t_emb)[:, :, None]
        h = self.blocks[1](h)
        return h + self.residual_conv(x)


def _check_kernel(kernel_size: int) -> None:
    if kernel_size % 2 == 0 or not 3 <= kernel_size <= 63:
        raise ValueError(f"kernel_size must be odd and in [3, 63], got {kernel_size}")


class _Encoder(nn.Module):
    """The U-Net's down path and time MLP, shared by the backbone and the return model."""

    def __init__(self, transition_dim: int, dim: int, dim_mults: tuple[int, ...], kernel_size: int):
        super().__init__()
        _check_kernel(kernel_size)
        dims = [transition_dim, *(dim * m for m in dim_mults)]
        self.in_out = list(zip(dims[:-1], dims[1:], strict=True))
        self.n_down = len(self.in_out) - 1
        self.time_mlp = nn.Sequential(
            SinusoidalPosEmb(dim), nn.Linear(dim, dim * 4), nn.Mish(), nn.Linear(dim * 4, dim)
        )
        self.downs = nn.ModuleList()
        for i, (d_in, d_out) in enumerate(self.in_out):
            is_last = i == len(self.in_out) - 1
            self.downs.append(
                nn.ModuleList(
                    [
                        ResidualTemporalBlock(d_in, d_out, dim, kernel_size),
                        ResidualTemporalBlock(d_out, d_out, dim, kernel_size),
                        nn.Identity() if is_last else nn.Conv1d(d_out, d_out, 3, 2, 1),
                    ]
                )
            )
        self.mid_dim = dims[-1]

    def padded_length(self, horizon: int) -> int:
        """Smallest length >= horizon that survives `n_down` stride-2 halvings exactly."""
        multiple = 2**self.n_down
        return -(-horizon // multiple) * multiple

    def encode(
        self, x: torch.Tensor, t: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor, list[torch.Tensor]]:
        """x: (batch, horizon, transition_dim) -> (h, t_emb, skips), zero-padding the horizon
        at the end to `padded_length` so every halving is exact."""
        pad = self.padded_length(x.shape[1]) - x.shape[1]
        if pad:
            x = F.pad(x, (0, 0, 0, pad))
        h = x.transpose(1, 2)
        t_emb = self.time_mlp(t)
        skips = []
        for block1, block2, down in self.downs:
            h = block2(block1(h, t_emb), t_emb)
            skips.append(h)
            h = down(h)
        return h, t_emb, skips


class TemporalUnet(_Encoder):
    """eps/x0 network: x: (batch, horizon, transition_dim), t: (batch,) -> same shape as x.

    Any horizon >= 2 is accepted: the input is zero-padded at the end to a multiple of
    2**(len(dim_mults) - 1) and the output cropped back (the official HD code fails at 26 points).
    """

    def __init__(
        self,
        transition_dim: int,
        dim: int = 32,
        dim_mults: tuple[int, ...] = (1, 4, 8),
        kernel_size: int = 5,
    ):
        super().__init__(transition_dim, dim, dim_mults, kernel_size)
        mid = self.mid_dim
        self.mid1 = ResidualTemporalBlock(mid, mid, dim, kernel_size)
        self.mid2 = ResidualTemporalBlock(mid, mid, dim, kernel_size)
        self.ups = nn.ModuleList()
        # One transposed up-sampling per down-sampling, so the output length equals the input's.
        for d_in, d_out in reversed(self.in_out[1:]):
            self.ups.append(
                nn.ModuleList(
                    [
                        ResidualTemporalBlock(d_out * 2, d_in, dim, kernel_size),
                        ResidualTemporalBlock(d_in, d_in, dim, kernel_size),
                        nn.ConvTranspose1d(d_in, d_in, 4, 2, 1),
                    ]
                )
            )
        # Diffuser fixes the output block's kernel at 5 whatever the blocks' kernel size.
        self.final = nn.Sequential(Conv1dBlock(dim, dim, 5), nn.Conv1d(dim, transition_dim, 1))

    def forward(self, x: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        horizon = x.shape[1]
        h, t_emb, skips = self.encode(x, t)
        h = self.mid2(self.mid1(h, t_emb), t_emb)
        for block1, block2, up in self.ups:
            h = torch.cat((h, skips.pop()), dim=1)
            h = block2(block1(h, t_emb), t_emb)
            h = up(h)
        out = self.final(h).transpose(1, 2)
        return out[:, :horizon]
