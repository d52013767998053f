"""Planner registry: the names suite files use, mapped to planner classes and their structure.

Facts a suite needs before anything is built (is a planner flat or hierarchical, does its config
hold together) live here and in `config.validate_config`, so listing or validating never imports
torch.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

from hdbench.errors import ConfigError
from hdbench.planners.config import PlannerConfig, validate_config

Structure = Literal["flat", "hierarchical"]

# name -> ("module:Class", structure), imported lazily so listing names never imports torch.
# `flat`: one dense window (Diffuser). `hierarchical`: a sparse window of horizon // K jumps
# (SD, SD-DA) refined by a low level (HD, HD-DA).
_REGISTRY: dict[str, tuple[str, Structure]] = {
    "diffuser": ("hdbench.planners.diffuser:DiffuserPlanner", "flat"),
    "sd": ("hdbench.planners.sparse:SparsePlanner", "hierarchical"),
    "sd_da": ("hdbench.planners.sparse:SparseDenseActionPlanner", "hierarchical"),
    "hd": ("hdbench.planners.hierarchical:HierarchicalPlanner", "hierarchical"),
    "hd_da": ("hdbench.planners.hierarchical:HierarchicalDenseActionPlanner", "hierarchical"),
    # Behaviour cloning, the offline-RL tables' reference row (not diffusion; closed loop only).
    "bc": ("hdbench.planners.bc:BCPlanner", "flat"),
}


def available() -> list[str]:
    """Names a suite file may use as `planner:`."""
    return sorted(_REGISTRY)


def _entry(name: str) -> tuple[str, Structure]:
    if name not in _REGISTRY:
        raise ConfigError(f"unknown planner {name!r}; known planners: {', '.join(available())}")
    return _REGISTRY[name]


def structure(name: str) -> Structure:
    """`flat` (Diffuser) or `hierarchical` (SD, SD-DA, HD, HD-DA): selects tier defaults."""
    return _entry(name)[1]


def check(config: PlannerConfig) -> None:
    """The one validator of a resolved config (ConfigError naming the key and what is allowed)."""
    validate_config(config, hierarchical=structure(config.planner) == "hierarchical")


def planner_class(name: str) -> Callable:
    """The class registered under `name`; an unknown name lists the known ones."""
    import importlib

    module_name, class_name = _entry(name)[0].split(":")
    return getattr(importlib.import_module(module_name), class_name)


def build(config: PlannerConfig, obs_dim: int, act_dim: int, device: str = "cpu"):
    """Construct the planner `config.planner` for an environment's dimensions."""
    check(config)
    return planner_class(config.planner)(config, obs_dim=obs_dim, act_dim=act_dim, device=device)
