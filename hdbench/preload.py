"""Import every hdbench module at the start of a long command (`hdbench run`, `sweep`,
`data generate`).

Families and planners import their internals lazily, which keeps `hdbench --help` quick, but a
run of hours would then import part of its code only when first needed: edit or `git pull` the
checkout meanwhile, and one run computes with two versions of the code under the one commit its
records name. Importing everything first (~0.5 s beyond what any run imports anyway) pins the
run to the code it started with. Ray's executor is left to `--executor ray` (it imports Ray).
"""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

# The package's folder, found without importing the package from inside it.
PACKAGE_DIR = Path(__file__).resolve().parent
SKIP = ("hdbench.executors.ray_executor",)


def import_all(skip: tuple[str, ...] = SKIP) -> list[str]:
    """Import every module of the hdbench package but `skip`; -> their names."""
    names = []
    for info in pkgutil.walk_packages([str(PACKAGE_DIR)], "hdbench."):
        if info.name in skip:
            continue
        importlib.import_module(info.name)
        names.append(info.name)
    return names
