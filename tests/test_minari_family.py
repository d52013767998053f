"""The shipped families share one base (`MinariFamily`): the optional `EnvFamily` members have
defaults there, so a family without a capability says so with None, and no family module
imports a sibling family's."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from hdbench import families
from hdbench.families.base import DEFAULT_SCALES
from hdbench.families.minari_family import MinariFamily

FAMILIES = Path(families.__file__).parent
SHIPPED = ("maze", "locomotion", "antmaze", "kitchen")


@pytest.mark.parametrize("name", families.available())
def test_every_shipped_family_extends_the_base(name):
    assert isinstance(families.create(name), MinariFamily)


def test_capabilities_a_family_lacks_are_none_not_missing():
    fams = {name: families.create(name) for name in families.available()}
    assert fams["maze2d"].replay_plans is not None and fams["kitchen"].replay_plans is None
    assert fams["locomotion"].level_rows is not None and fams["antmaze"].level_rows is None
    assert fams["kitchen"].optional_columns == () and fams["maze2d"].optional_columns
    base = MinariFamily()
    assert (base.scales, base.scoring, base.task) == (DEFAULT_SCALES, "", None)
    assert base.min_dataset_steps("any", 7) == 7


@pytest.mark.parametrize("family", SHIPPED)
def test_no_family_imports_a_sibling_family(family):
    # SAC stays in locomotion for now: AntMaze's goal-reaching policy trains with it.
    allowed = {("antmaze", "locomotion.sac")}
    for path in (FAMILIES / family).glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.ImportFrom) or not node.module:
                continue
            parts = node.module.split(".")
            if parts[:2] != ["hdbench", "families"] or len(parts) < 3:
                continue
            other = parts[2]
            if other in SHIPPED and other != family:
                # `from hdbench.families.x.mod import ...` or `from hdbench.families.x import mod`
                module = ".".join(parts[2:4]) if len(parts) > 3 else f"{other}.{node.names[0].name}"
                assert (family, module) in allowed, f"{path.name} imports {node.module}"
