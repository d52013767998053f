"""The paper's Table 6 rates (one RTX 8000, its own shapes) for any cell: which planner's and
which env's figure stands in, and why (`MAPPING`, printed under the table)."""

from __future__ import annotations

from hdbench.report.wallclock import paper_values

# Table 6 times Diffuser and HD only, on three mazes and Hopper.
PLANNER_RATE = {"diffuser": "Diffuser", "hd": "HD", "hd_da": "HD", "sd": "HD", "sd_da": "HD"}
MAPPING = (
    "GPU column: the paper's Table 6 rates (one RTX 8000, the paper's shapes, plans one after "
    "another). Diffuser's model at Diffuser's rate; every HD level (SD's high level too, and "
    "HD-DA / SD-DA) at HD's rate each (an upper bound if HD's figure covers both levels). "
    "Mazes (Maze2D, Multi2D, AntMaze) take the maze of their size, other locomotion robots "
    "Hopper's; BC, other families and the return model J have no paper rate (counted 0)."
)


def paper_env(family: str, group: str) -> str | None:
    """A cell's env family and group -> the Table 6 env whose rates stand in (None: none)."""
    for size in ("umaze", "medium", "large"):
        if family in ("maze2d", "antmaze") and size in group:
            return size
    return "hopper" if family == "locomotion" else None


def rates(planner: str, family: str, group: str) -> tuple[float | None, float | None]:
    """(training seconds per 100 updates of one model, seconds per plan) at the paper's rate
    for `planner` on the env (family, group); None where Table 6 has nothing to map to."""
    label, env = PLANNER_RATE.get(planner), paper_env(family, group)
    if label is None or env is None:
        return None, None
    paper = paper_values()
    return paper["train_s_per_100_updates"][label][env], paper["plan_s"][label][env]
