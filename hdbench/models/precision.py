"""Whether a device computes bfloat16 natively.

bf16 autocast halves a Diffuser's training time on a CPU with AVX512-BF16 or AMX, and on one
without them (AVX2 only, e.g. many AMD EPYC hosts) torch emulates it: measured here, a kernel-5
Diffuser's training step took 12.5 s in bf16 against 1.0 s in fp32 (bench/unet.py). The runner
asks this before it trains a bf16 recipe on the CPU.
"""

from __future__ import annotations

from pathlib import Path

# /proc/cpuinfo flags of CPUs whose bf16 matmuls and convolutions run in hardware: x86's
# AVX512-BF16 and AMX, Arm's BF16 extension (reported as `bf16` under Features).
NATIVE_BF16_FLAGS = frozenset({"avx512_bf16", "amx_bf16", "bf16"})


def cpu_flags(cpuinfo: Path = Path("/proc/cpuinfo")) -> set[str] | None:
    """The CPU's feature flags (x86 `flags`, Arm `Features`), or None where they cannot be read
    (no /proc/cpuinfo, e.g. macOS)."""
    try:
        text = cpuinfo.read_text()
    except OSError:
        return None
    flags: set[str] = set()
    for line in text.splitlines():
        name, _, value = line.partition(":")
        if name.strip().lower() in ("flags", "features"):
            flags.update(value.split())
    return flags


def native_bf16(device: str = "cpu", cpuinfo: Path = Path("/proc/cpuinfo")) -> bool | None:
    """True / False where known; None where the CPU's flags cannot be read."""
    if device.startswith("cuda"):
        import torch  # lazy: +3 s measured, and only a CUDA device needs it

        return bool(torch.cuda.is_bf16_supported())
    if device != "cpu":
        return None
    flags = cpu_flags(cpuinfo)
    return None if flags is None else bool(flags & NATIVE_BF16_FLAGS)
