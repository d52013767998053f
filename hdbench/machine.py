"""What a measurement ran on, so that seconds in a record can be read against their hardware.

Timings differ between machines more than between many recipes: HD's maze high level (H 255,
K 15, one thread) trained at 10.7 s per 100 updates for table1_maze2d and at 31-38 s for
fig4_coverage on a later machine, and both machines call themselves `AMD EPYC`; their CPU
flags differ. So each cell record keeps this description beside its seconds.
"""

from __future__ import annotations

import os
import platform
from pathlib import Path
from typing import Any

from hdbench.models.precision import NATIVE_BF16_FLAGS, cpu_flags

# The vector extensions that decide a U-Net's speed on a CPU (x86, then Arm), widest last.
SIMD_FLAGS = ("avx2", "avx512f", "avx512_bf16", "amx_bf16", "asimd", "sve", "bf16")


def cpu_name(cpuinfo: Path = Path("/proc/cpuinfo")) -> str:
    """The CPU's model name (`/proc/cpuinfo`), else what `platform` says."""
    try:
        for line in cpuinfo.read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_info(cpuinfo: Path = Path("/proc/cpuinfo")) -> dict[str, Any]:
    """`cpu` (model name), `cores`, `simd` (the SIMD_FLAGS present, '+'-joined; '' where the
    flags cannot be read), `native_bf16` (None: unknown), `torch`, `threads` (torch's, now) and
    `gpu` (the first CUDA device's name, or None)."""
    import torch

    flags = cpu_flags(cpuinfo)
    gpu = torch.cuda.get_device_name(0) if torch.cuda.is_available() else None
    return {
        "cpu": cpu_name(cpuinfo),
        "cores": os.cpu_count() or 1,
        "simd": "+".join(f for f in SIMD_FLAGS if flags and f in flags),
        "native_bf16": None if flags is None else bool(flags & NATIVE_BF16_FLAGS),
        "torch": torch.__version__,
        "threads": torch.get_num_threads(),
        "gpu": gpu,
    }


def describe(info: dict[str, Any]) -> str:
    """One line, e.g. `AMD EPYC, 2 cores, avx2, torch 2.13.0+cpu, 1 thread`."""
    parts = [str(info.get("cpu", "?")), f"{info.get('cores', '?')} cores"]
    if info.get("simd"):
        parts.append(str(info["simd"]))
    if info.get("gpu"):
        parts.append(str(info["gpu"]))
    parts.append(f"torch {info.get('torch', '?')}")
    threads = info.get("threads")
    parts.append(f"{threads} thread{'s' if threads != 1 else ''}")
    return ", ".join(parts)
