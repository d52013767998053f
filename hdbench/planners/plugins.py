"""Planners from installed distributions (entry point group `hdbench.planners`).

A distribution declares `name = "pkg.module:Factory"`; a suite then lists `planner: name`. The
factory is called as `Factory(config, obs_dim=..., act_dim=..., device=...)` and returns a
`TrainablePlanner` (hdbench.planners.interfaces). It declares, as attributes read when a suite
names it:

- `structure`: "flat" (default; tier defaults of Diffuser) or "hierarchical" (those of HD);
- `tasks`: the tasks it serves, a subset of ("goal", "reward") (default: both);
- `window_span(config) -> int`, optional: the dense steps one training window spans (default:
  `config.horizon`), so a suite's `dataset_steps` is checked against it.

Only metadata is read to list names or refuse an unknown one; the factory's module is imported
when a suite names the plugin, so it should keep torch and other heavy imports inside the factory
(or in a module the factory imports). A built-in name always wins over a plugin of that name.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from hdbench import plugins
from hdbench.errors import ConfigError
from hdbench.planners.config import PlannerConfig

STRUCTURES = ("flat", "hierarchical")
TASKS = ("goal", "reward")


def names(builtin: set[str]) -> list[str]:
    """Installed plugin planner names that no built-in name shadows (metadata only)."""
    return sorted(set(plugins.discover(plugins.PLANNERS)) - builtin)


def find(name: str) -> plugins.Plugin | None:
    """The installed entry point `name`, or None (metadata only)."""
    return plugins.discover(plugins.PLANNERS).get(name)


def _factory(name: str) -> Any:
    return plugins.load(plugins.PLANNERS, name)


def structure(name: str) -> str:
    """The factory's `structure` attribute ("flat" unless it says otherwise)."""
    value = getattr(_factory(name), "structure", "flat")
    if value not in STRUCTURES:
        raise plugins.PluginError(
            f"{find(name).describe()}: structure {value!r}; allowed: {', '.join(STRUCTURES)}"
        )
    return value


def tasks(name: str) -> tuple[str, ...]:
    """The factory's `tasks` attribute (both tasks unless it says otherwise)."""
    value = getattr(_factory(name), "tasks", TASKS)
    value = (value,) if isinstance(value, str) else tuple(value)
    if not value or any(t not in TASKS for t in value):
        raise plugins.PluginError(
            f"{find(name).describe()}: tasks {value!r}; allowed: a subset of {', '.join(TASKS)}"
        )
    return value


def window_span(config: PlannerConfig) -> int:
    """The factory's `window_span(config)`, else the config's horizon."""
    span = getattr(_factory(config.planner), "window_span", None)
    return int(span(config)) if span is not None else config.horizon


def factory(name: str) -> Callable[..., Any]:
    """The plugin's factory, wrapped so that whatever it raises becomes one PluginError naming
    the plugin and its entry point (a ConfigError: the run stops rather than failing cells)."""
    plugin, made = find(name), _factory(name)
    if not callable(made):
        raise plugins.PluginError(f"{plugin.describe()} is not callable ({type(made).__name__})")

    def build(config: PlannerConfig, **dims: Any) -> Any:
        try:
            return made(config, **dims)
        except ConfigError:
            raise
        except Exception as err:  # noqa: BLE001 - foreign code: one clear message
            raise plugins.PluginError(
                f"{plugin.describe()} failed to build a planner: {type(err).__name__}: {err}"
            ) from err

    return build


def source(name: str) -> str:
    """`"<distribution> <version>"` of plugin `name` (its cells are keyed with it)."""
    plugin = find(name)
    return plugin.source if plugin else ""
