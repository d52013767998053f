"""The torch device a run computes on: `--device` (checked in hdbench.runner.options) made
concrete when the runner starts, and the name a record gives it."""

from __future__ import annotations

from hdbench.errors import ConfigError
from hdbench.machine import cpu_name


def resolve_device(choice: str) -> str:
    """`auto` -> "cuda" where torch sees a CUDA device, else "cpu"; `cpu`, `cuda`, `cuda:N` as
    given once CUDA is known to have that device (ConfigError before any work otherwise)."""
    import torch  # lazy: the command line checks options without torch

    if choice == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if choice == "cpu":
        return choice
    if not torch.cuda.is_available():
        raise ConfigError(
            f"--device {choice}: torch sees no CUDA device here (torch {torch.__version__}); "
            "use --device cpu or auto"
        )
    index = int(choice.partition(":")[2] or 0)
    count = torch.cuda.device_count()
    if index >= count:
        raise ConfigError(
            f"--device {choice}: this machine has {count} CUDA device(s): cuda:0..cuda:{count - 1}"
        )
    return choice


def device_name(device: str) -> str:
    """What a record calls `device`: the GPU's name, or the CPU's model name."""
    if device.startswith("cuda"):
        import torch

        return str(torch.cuda.get_device_name(device))
    return cpu_name()
