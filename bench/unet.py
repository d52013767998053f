"""ms per training step and per denoising forward for the paper's maze configs, fp32 vs bf16.

Run: `.venv/bin/python bench/unet.py [--repeats 5] [--threads 2]` (or `make bench`). Prints a
Markdown table; medians over `--repeats` timed calls after one warm-up call.
`--kernels 5 19 25 31 [--horizon 128]` times Diffuser with those kernels instead (Figure 3's
models on U-Maze), e.g. to plan that figure's compute on a new machine. On a CPU without native
bf16 (see hdbench.models.precision) the bf16 rows show torch's emulation, ~10x the fp32 time:
`--precisions fp32` leaves them out. `--device cuda` times them on a GPU (each timed call
synchronised, so the milliseconds are the kernels', not the launch's).
"""

from __future__ import annotations

import argparse
import statistics
import time
from functools import partial

import torch

from hdbench.machine import describe, machine_info
from hdbench.models.diffusion import GaussianDiffusion
from hdbench.models.precision import native_bf16
from hdbench.models.unet import TemporalUnet

# (label, horizon, transition_dim, dim_mults, kernel): maze2d obs 4 + action 2 = 6.
CONFIGS = [
    ("Diffuser H128 k5", 128, 6, (1, 4, 8), 5),
    ("Diffuser H256 k5", 256, 6, (1, 4, 8), 5),
    ("Diffuser H384 k5", 384, 6, (1, 4, 8), 5),
    ("Diffuser H384 k13", 384, 6, (1, 4, 8), 13),
    ("Diffuser H384 k25", 384, 6, (1, 4, 8), 25),
    ("HD high 26 points (states)", 26, 4, (1, 4, 8), 5),
    ("HD low 16 steps", 16, 6, (1, 2, 4), 5),
]


# The demo's networks (suites/demo.yaml: dim 32, dim_mults [1, 2, 4] everywhere), whose ratio
# of step times sets its equal-time budgets: `--demo`.
DEMO_CONFIGS = [
    ("demo Diffuser H128", 128, 6, (1, 2, 4), 5),
    ("demo HD high 8 points (states)", 8, 4, (1, 2, 4), 5),
    ("demo HD low 16 steps", 16, 6, (1, 2, 4), 5),
]


def _sync(device: str) -> None:
    # CUDA runs asynchronously: without a sync the clock would stop before the kernels do.
    if device.startswith("cuda"):
        torch.cuda.synchronize(device)


def _median_ms(fn, repeats: int, device: str = "cpu") -> float:
    fn()
    _sync(device)
    times = []
    for _ in range(repeats):
        tick = time.perf_counter()
        fn()
        _sync(device)
        times.append(1000 * (time.perf_counter() - tick))
    return statistics.median(times)


def _train_step(diffusion: GaussianDiffusion, opt, x: torch.Tensor, bf16: bool) -> None:
    with torch.autocast(x.device.type, dtype=torch.bfloat16, enabled=bf16):
        loss = diffusion.loss(x)
    loss.backward()
    opt.step()
    opt.zero_grad(set_to_none=True)


@torch.no_grad()
def _forward(net: TemporalUnet, x: torch.Tensor, t: torch.Tensor, bf16: bool) -> None:
    with torch.autocast(x.device.type, dtype=torch.bfloat16, enabled=bf16):
        net(x, t)


def bench(
    repeats: int,
    batch: int,
    configs: list[tuple[str, int, int, tuple[int, ...], int]],
    precisions: tuple[str, ...] = ("fp32", "bf16"),
    device: str = "cpu",
) -> list[tuple[str, str, float, float]]:
    rows = []
    for label, horizon, tdim, mults, kernel in configs:
        net = TemporalUnet(tdim, dim=32, dim_mults=mults, kernel_size=kernel)
        diffusion = GaussianDiffusion(net, horizon, tdim, n_timesteps=64).to(device)
        opt = torch.optim.Adam(diffusion.parameters(), lr=2e-4)
        x = torch.randn(batch, horizon, tdim, device=device)
        x1 = torch.randn(1, horizon, tdim, device=device)
        t = torch.zeros(1, dtype=torch.long, device=device)
        for precision in precisions:
            bf16 = precision == "bf16"
            step = partial(_train_step, diffusion, opt, x, bf16)
            train_ms = _median_ms(step, repeats, device)
            fwd_ms = _median_ms(partial(_forward, net, x1, t, bf16), repeats, device)
            rows.append((label, precision, train_ms, fwd_ms))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--batch", type=int, default=32)
    parser.add_argument("--kernels", type=int, nargs="+", help="Diffuser kernels to time instead")
    parser.add_argument("--horizon", type=int, default=128, help="their horizon (with --kernels)")
    parser.add_argument(
        "--demo", action="store_true", help="time the demo's networks (suites/demo.yaml) instead"
    )
    parser.add_argument(
        "--precisions",
        nargs="+",
        choices=("fp32", "bf16"),
        default=["fp32", "bf16"],
        help="which to time (on a CPU without native bf16, bf16 is ~10x fp32: `--precisions fp32`)",
    )
    parser.add_argument("--device", default="cpu", help="cpu, cuda or cuda:N")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    configs = DEMO_CONFIGS if args.demo else CONFIGS
    if args.kernels:
        configs = [
            (f"Diffuser H{args.horizon} k{k}", args.horizon, 6, (1, 4, 8), k) for k in args.kernels
        ]
    print(
        f"{describe(machine_info())}, batch {args.batch}, median of {args.repeats}, "
        f"device {args.device}, native bf16: {native_bf16(args.device)}"
    )
    print("| model | precision | ms / training step | ms / denoising forward (1 plan) |")
    print("|---|---|---|---|")
    rows = bench(args.repeats, args.batch, configs, tuple(args.precisions), args.device)
    for label, precision, train_ms, fwd_ms in rows:
        print(f"| {label} | {precision} | {train_ms:.0f} | {fwd_ms:.1f} |")


if __name__ == "__main__":
    main()
