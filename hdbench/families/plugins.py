"""Env families from installed distributions (entry point group `hdbench.families`).

A distribution declares `name = "pkg.module:Family"`, a class of `EnvFamily`
(hdbench.families.base) built with no arguments; its envs join the catalogue, so a suite lists
them under `envs:`. Names are metadata only; the family's module is imported when the catalogue
is read, so, like the built-ins, it must be cheap to import (simulators built on first use).
A built-in name always wins over a plugin of that name.
"""

from __future__ import annotations

from hdbench import plugins
from hdbench.families.base import EnvFamily


def names(builtin: set[str]) -> list[str]:
    """Installed plugin family names that no built-in name shadows (metadata only)."""
    return sorted(set(plugins.discover(plugins.FAMILIES)) - builtin)


def create(name: str) -> EnvFamily:
    """A fresh instance of plugin family `name`; PluginError naming it if it cannot be made."""
    made = plugins.load(plugins.FAMILIES, name)
    try:
        family = made()
    except Exception as err:  # noqa: BLE001 - foreign code: one clear message
        plugin = plugins.discover(plugins.FAMILIES)[name]
        raise plugins.PluginError(
            f"{plugin.describe()} failed to build its family: {type(err).__name__}: {err}"
        ) from err
    return family
