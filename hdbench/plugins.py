"""Plugins by the Python packaging convention: installed distributions declare entry points in
the groups `hdbench.planners` and `hdbench.families`, e.g. in their pyproject.toml:

    [project.entry-points."hdbench.planners"]
    ddim_diffuser = "hdbench_ddim.planner:DDIMDiffuser"

Finding plugins reads installed metadata only (names, values, distributions): no plugin module is
imported, so listing names or refusing an unknown one stays fast and never imports torch. A
plugin's object is imported by `load`, only when something needs it, and an import that fails is
one `PluginError` naming the plugin, its entry point and its distribution.
"""

from __future__ import annotations

import functools
import importlib
from dataclasses import dataclass
from importlib import metadata
from typing import Any

from hdbench.errors import ConfigError

PLANNERS = "hdbench.planners"
FAMILIES = "hdbench.families"


class PluginError(ConfigError):
    """A plugin that cannot be loaded or built (a ConfigError: the run stops before it starts)."""


@dataclass(frozen=True)
class Plugin:
    """One installed entry point: `name = value` from distribution `dist` at `version`."""

    group: str
    name: str
    value: str  # "module:attr"
    dist: str
    version: str

    @property
    def source(self) -> str:
        """Where it comes from, as records and MLflow name it: `"<dist> <version>"`."""
        return f"{self.dist} {self.version}"

    def describe(self) -> str:
        """How error messages name it: the plugin, its entry point and its distribution."""
        where = f"entry point {self.name} = {self.value!r} of {self.source}"
        return f"{self.group} plugin {self.name!r} ({where})"


@functools.cache
def discover(group: str) -> dict[str, Plugin]:
    """Entry point name -> Plugin for every installed distribution declaring one in `group`.
    Cached: the installed set does not change under a running process (`refresh` for tests).
    The first distribution found wins a name two of them declare."""
    found: dict[str, Plugin] = {}
    for ep in metadata.entry_points(group=group):
        dist = getattr(ep, "dist", None)
        name = dist.metadata["Name"] if dist is not None else "unknown"
        version = dist.version if dist is not None else "unknown"
        found.setdefault(ep.name, Plugin(group, ep.name, ep.value, name, version))
    return found


def refresh() -> None:
    """Forget what `discover` and `load` found (after installing a distribution in-process)."""
    discover.cache_clear()
    load.cache_clear()


@functools.cache
def load(group: str, name: str) -> Any:
    """The object entry point `name` of `group` names (imported now); PluginError if it fails."""
    plugin = discover(group)[name]
    module_name, _, attr = plugin.value.partition(":")
    try:
        obj: Any = importlib.import_module(module_name.strip())
        for part in attr.strip().split(".") if attr.strip() else ():
            obj = getattr(obj, part)
    except Exception as err:  # noqa: BLE001 - any failure of foreign code is one clear message
        raise PluginError(
            f"{plugin.describe()} failed to load: {type(err).__name__}: {err}"
        ) from err
    return obj
