"""Planner registry: the names suite files use, mapped to planner classes."""

from __future__ import annotations

from collections.abc import Callable

from hdbench.errors import ConfigError
from hdbench.planners.config import PlannerConfig

# name -> "module:Class", imported lazily so listing names never imports torch.
_REGISTRY: dict[str, str] = {
    "diffuser": "hdbench.planners.diffuser:DiffuserPlanner",
    "sd": "hdbench.planners.sparse:SparsePlanner",
    "sd_da": "hdbench.planners.sparse:SparseDenseActionPlanner",
    "hd": "hdbench.planners.hierarchical:HierarchicalPlanner",
    "hd_da": "hdbench.planners.hierarchical:HierarchicalDenseActionPlanner",
}


def available() -> list[str]:
    """Names a suite file may use as `planner:`."""
    return sorted(_REGISTRY)


def planner_class(name: str) -> Callable:
    """The class registered under `name`; an unknown name lists the known ones."""
    if name not in _REGISTRY:
        raise ConfigError(f"unknown planner {name!r}; known planners: {', '.join(available())}")
    import importlib

    module_name, class_name = _REGISTRY[name].split(":")
    return getattr(importlib.import_module(module_name), class_name)


def build(config: PlannerConfig, obs_dim: int, act_dim: int, device: str = "cpu"):
    """Construct the planner `config.planner` for an environment's dimensions."""
    return planner_class(config.planner)(config, obs_dim=obs_dim, act_dim=act_dim, device=device)
