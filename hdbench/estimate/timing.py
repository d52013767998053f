"""Timings on this machine, once per model shape and per plan shape, as bench/wallclock.py
measures them: updates through the real training path (`Planner.fit` -> `Trainer`, which
leaves its first 5 updates out as warm-up) on a synthetic episode, and plan calls of random-
init weights at the evaluation's batch (at most `PLAN_BATCH` rows, scaled per episode)."""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from hdbench import families
from hdbench.data.minari_io import Episode
from hdbench.estimate.table import CellWork, Timings
from hdbench.estimate.work import dims, eval_batch, model_for_timing
from hdbench.suites import Cell

WARMUP_UPDATES = 5  # hdbench.models.trainer.Trainer leaves its first 5 updates out of timing
DEFAULT_UPDATES = 10  # timed per shape after the warm-up: ~1 s per cpu-tier shape here
# Rows per timed plan call: a batch of 50 costs about 50/16 of one of 16 on a CPU (compute
# bound), and timing the full batch would cost a paper-tier estimate minutes per shape.
PLAN_BATCH = 16
PLAN_REPEATS = 1  # one batched call already averages over its rows


def synthetic_episode(length: int, obs_dim: int, act_dim: int, seed: int = 0) -> Episode:
    """One random episode of `length` steps: observations (length + 1, obs_dim), actions
    (length, act_dim), rewards (length,). Content is irrelevant for timing."""
    rng = np.random.default_rng(seed)
    return Episode(
        observations=rng.normal(0, 1, (length + 1, obs_dim)).astype(np.float32),
        actions=rng.uniform(-1, 1, (length, act_dim)).astype(np.float32),
        rewards=rng.uniform(0, 1, length).astype(np.float32),
    )


def unit_normalizer(obs_dim: int, feature_dim: int):
    """Limits a fit might find: +-3 for observations, +-1 for actions (timing only)."""
    from hdbench.models.normalize import LimitsNormalizer

    hi = np.full(feature_dim, 3.0, dtype=np.float32)
    hi[obs_dim:] = 1.0
    return LimitsNormalizer(-hi, hi)


def time_training(
    cell: Cell, updates: int, device: str, skip: frozenset[str] = frozenset()
) -> dict[str, float]:
    """Component name -> seconds per update of the cell's planner config, for its components
    but `skip` (timed already); J left out. Each component trains as `Planner.fit` trains it."""
    from hdbench.data import windows
    from hdbench.planners import build
    from hdbench.planners.interfaces import no_log

    assert cell.config is not None
    config = model_for_timing(cell.config, WARMUP_UPDATES + updates)
    config = config.model_copy(update={"guide_scale": 0.0})
    obs_dim, act_dim = dims(cell)
    planner = build(config, obs_dim=obs_dim, act_dim=act_dim, device=device)
    components = getattr(planner, "components", {})
    if not components:
        return {}  # not a diffusion planner (BC): not timed
    span = max(c.spec.span for c in components.values())
    episode = synthetic_episode(span + 64, obs_dim, act_dim)
    # What Planner.fit hands each component; calling them one by one skips the timed ones.
    flat = windows.FlatData.from_episodes([episode], terminal_pad=planner.terminal_pad)
    rates = {}
    with tempfile.TemporaryDirectory(prefix="hdbench-estimate-") as root:
        for name, component in components.items():
            if name not in skip:
                result = component.fit(flat, Path(root) / name, no_log)
                rates[name] = result["sec_per_100_updates"] / 100
    return rates


def time_planning(cell: Cell, device: str, repeats: int = PLAN_REPEATS) -> float | None:
    """Seconds per episode of one plan call (median over `repeats`, after a one-row warm-up)
    at the cell's evaluation batch, capped at PLAN_BATCH rows; None for a non-diffusion
    planner."""
    from hdbench.planners import build

    assert cell.config is not None
    obs_dim, act_dim = dims(cell)
    planner = build(model_for_timing(cell.config), obs_dim=obs_dim, act_dim=act_dim, device=device)
    components = getattr(planner, "components", {})
    if not components:
        return None
    for component in components.values():
        component.normalizer = unit_normalizer(obs_dim, component.spec.feature_dim)
        component.diffusion.eval()
        if cell.config.guide_scale:
            # Guided sampling ranks by J as the tier plans (a random-init J).
            component.value_net = component.value.build().eval()
    rows = min(eval_batch(cell), PLAN_BATCH)

    def call(n: int) -> None:
        starts = np.zeros((n, obs_dim), dtype=np.float32)
        if getattr(families.create(cell.family), "task", None) == "reward":
            planner.plan_actions(starts, None)
        else:
            planner.plan(starts, starts.copy())

    call(1)  # warm-up (one row: the allocator and kernels, not the batch's arithmetic)
    seconds = []
    for _ in range(repeats):
        tick = time.perf_counter()
        call(rows)
        seconds.append(time.perf_counter() - tick)
    return statistics.median(seconds) / rows


def measure(
    cells: list[Cell],
    works: list[CellWork],
    *,
    updates: int = DEFAULT_UPDATES,
    device: str = "cpu",
    echo=None,
) -> Timings:
    """Time every shape the unfinished planner cells need, each once (`works[i]` is
    `cells[i]`'s row)."""
    os.environ.setdefault("TQDM_DISABLE", "1")  # the Trainer's bars would break the table
    train: dict[str, float] = {}
    plan: dict[str, float] = {}
    for cell, work in zip(cells, works, strict=True):
        if work.finished or work.kind != "planner" or work.refused:
            continue
        if any(m.shape not in train for m in work.models):
            tick = time.perf_counter()
            skip = frozenset(m.name for m in work.models if m.shape in train)
            rates = time_training(cell, updates, device, skip)
            for model in work.models:
                if model.name in rates:
                    train.setdefault(model.shape, rates[model.name])
            if echo:
                took = time.perf_counter() - tick
                echo(f"timed training of {cell.label} on {cell.env} ({took:.0f} s)")
        if work.plan_shape not in plan:
            seconds = time_planning(cell, device)
            if seconds is not None:
                plan[work.plan_shape] = seconds
    return Timings(s_per_update=train, s_per_episode_plan=plan)
