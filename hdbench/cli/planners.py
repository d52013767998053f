"""`hdbench planners`: the planners a suite may name, built-in or installed as plugins, with where
each comes from (a plugin's distribution, version and entry point)."""

from __future__ import annotations

import argparse


def planner_rows() -> list[tuple[str, str, str, str]]:
    """(name, structure, tasks, source) per planner; a plugin that cannot load says why in its
    structure column rather than hiding the others."""
    from hdbench import planners
    from hdbench.errors import ConfigError
    from hdbench.planners import plugins

    rows = []
    for name in planners.available():
        plugin = None if not planners.source(name) else plugins.find(name)
        where = "built-in" if plugin is None else f"{plugin.source} ({name} = {plugin.value})"
        try:
            shape, serves = planners.structure(name), ", ".join(planners.tasks(name))
        except ConfigError as err:
            shape, serves = f"cannot load: {err}", "?"
        rows.append((name, shape, serves, where))
    return rows


def _cmd_planners(args: argparse.Namespace) -> int:
    rows = [("planner", "structure", "tasks", "source"), *planner_rows()]
    widths = [max(len(row[i]) for row in rows) for i in range(3)]
    for name, shape, serves, where in rows:
        cells = (name.ljust(widths[0]), shape.ljust(widths[1]), serves.ljust(widths[2]), where)
        print("  ".join(cells))
    return 0


def add_planners_command(sub: argparse._SubParsersAction) -> None:
    cmd = sub.add_parser(
        "planners",
        help="list built-in and installed (plugin) planners",
        description="The planners a suite's `planner:` may name: built-in ones and those "
        "installed distributions declare (entry point group hdbench.planners), with each "
        "one's structure, tasks and source (distribution, version, entry point).",
    )
    cmd.set_defaults(func=_cmd_planners)
