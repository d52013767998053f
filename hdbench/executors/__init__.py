"""Where a suite's cells run: `local` (this process, the default) or `ray` (a Ray cluster).

Both run the same `Runner` code for every cell, so results, MLflow runs, locks and resuming are
the same; an executor only decides which process runs which cell. `ray` needs the optional extra
(`pip install 'hdbench[ray]'`) and is imported only when asked for.
"""

from __future__ import annotations

from typing import Any

from hdbench.errors import ConfigError
from hdbench.executors.local import LocalExecutor

EXECUTORS = ("local", "ray")


def make_executor(name: str, **options: Any) -> Any:
    """The executor called `name`; `options` go to its constructor (none for `local`)."""
    if name == "local":
        return LocalExecutor()
    if name == "ray":
        from hdbench.executors.ray_executor import RayExecutor

        return RayExecutor(**options)
    raise ConfigError(f"unknown executor {name!r}; allowed: {', '.join(EXECUTORS)}")


__all__ = ["EXECUTORS", "LocalExecutor", "make_executor"]
