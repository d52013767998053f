"""The data a suite's unfinished cells need and this machine lacks: the learner runs that make
it (`EnvFamily.data_cost`), each counted once however many datasets it makes. Real data
(downloaded, not made) and generators without a learner (the mazes' waypoint controller:
minutes) are not counted."""

from __future__ import annotations

from collections.abc import Iterable

from hdbench.families.base import DataCost


def data_costs(cells: Iterable, done: set[str]) -> list[tuple[DataCost, list[str]]]:
    """(cost, the dataset ids it makes) per learner run the unfinished `cells` (suite Cells,
    keys in `done` finished) need first, in the order the cells first need them."""
    from hdbench import families

    made: dict[str, tuple[DataCost, list[str]]] = {}
    asked: set[tuple] = set()
    instances: dict[str, object] = {}
    for cell in cells:
        if cell.key in done or (cell.family, cell.dataset) in asked:
            continue
        asked.add((cell.family, cell.dataset))
        family = instances.setdefault(cell.family, families.create(cell.family))
        cost_of = getattr(family, "data_cost", None)
        cost = cost_of(cell.dataset) if cost_of is not None else None
        if cost is None:
            continue
        entry = made.setdefault(cost.run, (cost, []))
        if cost.dataset_id not in entry[1]:
            entry[1].append(cost.dataset_id)
    return list(made.values())


def data_hours(costs: list[tuple[DataCost, list[str]]]) -> float:
    return sum(cost.hours for cost, _ in costs)


def render(costs: list[tuple[DataCost, list[str]]]) -> list[str]:
    """The markdown lines for the data section ([] when nothing is missing)."""
    if not costs:
        return []
    lines = [
        "",
        "Data not on this machine, made before the cells that need it (learner steps at one "
        "gradient update each; collection and the random level take minutes and are not "
        "counted):",
        "",
        "| learner run | steps to train | h here | what | datasets | rate from |",
        "|---|---|---|---|---|---|",
    ]
    for cost, ids in costs:
        lines.append(
            f"| {cost.run} | {cost.steps:,} | {cost.hours:.2f} | {cost.how} | {', '.join(ids)} "
            f"| {cost.rate:.3f} s per step: {cost.rate_from} |"
        )
    return lines
