"""The score each timed recipe of the Table 6 report reaches: ours from the latency suites'
results (`results/table6_latency/`, `results/table6_latency32k/`), the paper's from its Table 1
(`suites/table1_maze2d.yaml`), matched to a timed run by tier, env, planner, sampler and the
trained networks' shape."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import yaml

from hdbench.results import load_cells, load_episodes
from hdbench.stats import mean_se

SCORE_SUITE = "table6_latency"
# The same recipes trained on to 32k updates (table1_budget32k's models, the 1-2-4 high level).
SCORE_SUITE_32K = "table6_latency32k"
PAPER_SCORE_SUITE = "table1_maze2d"
# Maze benchmark env -> the suites' env name (Hopper's scores are not part of this report).
SCORE_ENVS = {"umaze": "maze2d-umaze", "medium": "maze2d-medium", "large": "maze2d-large"}
PLANNER_KEYS = {"Diffuser": "diffuser", "HD": "hd"}
SCORE_COLUMNS = ["tier", "env", "planner", "sampler", "label", "score", "se", "episodes", "model"]


def sampler_label(steps: int | None, low_steps: int | None = None) -> str:
    """How a plan was sampled: 'DDPM' (all T, as trained), 'DDIM 16', 'DDIM 16, low 4'."""
    if steps is None:
        return "DDPM"
    return f"DDIM {steps}" + (f", low {low_steps}" if low_steps is not None else "")


def latency_scores(results_root: Path, suite: str = SCORE_SUITE) -> pd.DataFrame:
    """Finished cells of a latency suite: tier, env, planner, sampler (`sampler_label`),
    label, mean and s.e. of the D4RL-scale score at the cell's final evaluation."""
    root = Path(results_root) / suite
    cells = load_cells(root)
    episodes = load_episodes(root)
    if cells.empty or episodes.empty:
        return pd.DataFrame(columns=SCORE_COLUMNS)
    rows = []
    for _, cell in cells[cells["status"] == "finished"].iterrows():
        eps = episodes[episodes["cell_key"] == cell["key"]]
        if eps.empty or cell["kind"] != "planner":
            continue
        final = eps[eps["updates"] == eps["updates"].max()]["score"]
        mean, se = mean_se(final)
        steps, low = (cell.get(f"cfg_{k}") for k in ("sample_steps", "low_sample_steps"))
        rows.append(
            {
                "tier": cell["tier"],
                "env": cell["env"],
                "planner": cell["planner"],
                "sampler": sampler_label(*(None if pd.isna(x) else int(x) for x in (steps, low))),
                "label": cell["label"],
                "score": mean,
                "se": se,
                "episodes": len(final),
                # The trained networks' shape, to match a timed recipe (`_same_model`).
                "model": {k[4:]: v for k, v in cell.items() if k.startswith("cfg_")},
            }
        )
    return pd.DataFrame(rows, columns=SCORE_COLUMNS)


def paper_scores(suites_dir: Path) -> dict[tuple[str, str], str]:
    """(suite env, planner label) -> the paper's Table 1 score text, e.g. '123.0 ± 6.4'."""
    path = Path(suites_dir) / f"{PAPER_SCORE_SUITE}.yaml"
    if not path.is_file():
        return {}
    paper = yaml.safe_load(path.read_text()).get("paper") or {}
    return {(env, label): str(v) for env, cols in paper.items() for label, v in cols.items()}


def _same_model(timed: dict | None, evaluated: dict) -> bool:
    """Whether an evaluated cell's config (cfg_* values as stored) has the timed recipe's
    network fields (bench/wallclock.py `model`); runs without that record match any."""
    if not timed:
        return True
    for key, value in timed.items():
        stored = evaluated.get(key)
        if isinstance(value, list):
            value = str(value)
        elif isinstance(value, (int, float)) and stored is not None and not pd.isna(stored):
            stored = float(stored)
            value = float(value)
        if stored != value:
            return False
    return True


def score_text(
    run: dict,
    env: str,
    planner: str,
    sampler: str,
    ours: pd.DataFrame,
    paper: dict,
    model: dict | None = None,
) -> str:
    """The score the run's recipe reaches on `env`: ours from the latency suite for the cpu
    tier, the paper's Table 1 for its own recipe (DDPM), else n/a."""
    suite_env = SCORE_ENVS.get(env)
    if suite_env is None:
        return "n/a"
    if run["tier"] == "paper":
        text = paper.get((suite_env, planner)) if sampler == "DDPM" else None
        return f"{text} (paper, 2M updates)" if text else "n/a"
    hit = ours[
        (ours["tier"] == run["tier"])
        & (ours["env"] == suite_env)
        & (ours["planner"] == PLANNER_KEYS[planner])
        & (ours["sampler"] == sampler)
        & ours["model"].apply(lambda m: _same_model(model, m))
    ]
    if hit.empty:
        return "not evaluated"
    row = hit.iloc[0]
    return f"{row['score']:.1f} ± {row['se']:.1f}"


def score_32k(
    run: dict, env: str, planner: str, sampler: str, ours: pd.DataFrame, model: dict | None
) -> str:
    """The recipe's score after 32k updates (cpu tier rows only; '–' for the paper's)."""
    if run["tier"] == "paper":
        return "–"
    return score_text(run, env, planner, sampler, ours, {}, model)
