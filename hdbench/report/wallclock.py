"""The Table 6 report (wall-clock, HD vs Diffuser): rendered from the results files that
`bench/wallclock.py` writes, beside the paper's values and the score each recipe reaches.

Inputs, all inside the project:
  results/table6_wallclock/*.json   one file per benchmark run (a tier's recipe on one machine)
  hdbench/report/paper/table6_wallclock.yaml   the paper's Table 6 (one RTX 8000 GPU)
  results/table6_latency/           D4RL-scale scores of the cpu tier's models per sampler (8k)
  results/table6_latency32k/        the same at 32k updates, where run
  suites/table1_maze2d.yaml         the paper's Table 1 scores (its recipe, 2M updates)
Absolute seconds compare only on the same hardware, so the headline is the ratio Diffuser / HD
measured within one run.
"""

from __future__ import annotations

import json
import math
import textwrap
from importlib import resources
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: reports render on machines without a display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402
from matplotlib.ticker import FixedFormatter, FixedLocator, NullLocator  # noqa: E402

from hdbench.paths import project_root  # noqa: E402
from hdbench.planners.config import PlannerConfig  # noqa: E402
from hdbench.report.latency_scores import (  # noqa: E402
    SCORE_COLUMNS,
    SCORE_SUITE,
    SCORE_SUITE_32K,
    latency_scores,
    paper_scores,
    sampler_label,
    score_32k,
    score_text,
)
from hdbench.report.tables import md_table  # noqa: E402
from hdbench.suites.tiers import TierFile, load_tiers  # noqa: E402

NAME = "table6_wallclock"
ENV_LABELS = {"umaze": "U-Maze", "medium": "Medium", "large": "Large", "hopper": "Hopper"}


def paper_values() -> dict:
    """The paper's Table 6: {'train_s_per_100_updates' | 'plan_s': {planner: {env: s}}, ...}."""
    text = resources.files("hdbench.report").joinpath("paper/table6_wallclock.yaml").read_text()
    return yaml.safe_load(text)


def load_runs(results_dir: Path) -> list[dict]:
    """Every benchmark run's results, by file name."""
    runs = []
    for path in sorted(Path(results_dir).glob("*.json")):
        run = json.loads(path.read_text())
        run["file"] = path.name
        runs.append(run)
    return runs


def hd_train_wall(rates: dict[str, float], parallel: bool) -> float:
    """HD's training wall-clock per 100 updates: the slower level when the levels trained at
    once, their sum when in turn."""
    return max(rates.values()) if parallel else sum(rates.values())


def _ratio(a: float, b: float) -> float:
    return a / b if b and math.isfinite(a) and math.isfinite(b) else math.nan


def train_table(runs: list[dict], paper: dict) -> pd.DataFrame:
    """One row per (run, env): seconds per 100 updates of Diffuser and of each HD level, HD's
    wall-clock, the ratio, the paper's values beside them, and the precision each trained at."""
    rows = []
    for run in runs:
        rates = {(r["env"], r["planner"]): r["s_per_100_updates"] for r in run["train"]}
        precision = {(r["env"], r["planner"]): r.get("precision") for r in run["train"]}
        for env in dict.fromkeys(r["env"] for r in run["train"]):
            d = rates[(env, "Diffuser")]["dense"]
            hd = rates[(env, "HD")]
            wall = hd_train_wall(hd, run["parallel_levels"])
            pd_ = paper["train_s_per_100_updates"]["Diffuser"].get(env, math.nan)
            ph = paper["train_s_per_100_updates"]["HD"].get(env, math.nan)
            rows.append(
                {
                    "run": run["variant"],
                    "env": ENV_LABELS[env],
                    "Diffuser": d,
                    "HD high": hd["high"],
                    "HD low": hd["low"],
                    "HD levels": "at once" if run["parallel_levels"] else "in turn",
                    "HD": wall,
                    "Diffuser / HD": _ratio(d, wall),
                    "paper Diffuser": pd_,
                    "paper HD": ph,
                    "paper Diffuser / HD": _ratio(pd_, ph),
                    "precision": _precision(precision[(env, "Diffuser")], precision[(env, "HD")]),
                }
            )
    return pd.DataFrame(rows)


def _precision(diffuser: str | None, hd: str | None) -> str:
    """What each planner trained at, as the run recorded it ("not recorded": a run from before
    bench/wallclock.py applied the runner's precision policy)."""
    if diffuser is None and hd is None:
        return "not recorded"
    if diffuser == hd:
        return str(diffuser)
    return f"Diffuser {diffuser or 'not recorded'}; HD {hd or 'not recorded'}"


def plan_table(
    runs: list[dict],
    paper: dict,
    ours: pd.DataFrame,
    pscore: dict,
    ours_32k: pd.DataFrame | None = None,
) -> pd.DataFrame:
    """One row per (run, env, HD sampler): seconds per plan of HD and of Diffuser with the
    same sampler, their ratio, HD's ratio to Diffuser as trained (DDPM), each one's score
    (`ours`: 8k updates; `ours_32k`: 32k, cpu tier only; `pscore`: the paper's Table 1 for
    its recipe), the paper's seconds (DDPM rows)."""
    if ours_32k is None:
        ours_32k = pd.DataFrame(columns=SCORE_COLUMNS)
    rows = []
    for run in runs:
        rows_by = {
            (r["env"], r["planner"], r["sample_steps"], r.get("low_sample_steps")): r
            for r in run["plan"]
        }
        plan = {k: r["plan_s"] for k, r in rows_by.items()}
        for key in plan:
            env, label, steps, low = key
            if label != "HD":
                continue
            h = plan[key]
            d = plan.get((env, "Diffuser", steps, None), math.nan)
            d_model = rows_by.get((env, "Diffuser", steps, None), {}).get("model")
            d_ddpm = plan.get((env, "Diffuser", None, None), math.nan)
            ddpm = steps is None
            pd_ = paper["plan_s"]["Diffuser"].get(env, math.nan) if ddpm else math.nan
            ph = paper["plan_s"]["HD"].get(env, math.nan) if ddpm else math.nan
            # Diffuser has no low level: its row for "DDIM N, low M" is its DDIM N one.
            d_sampler, h_sampler = sampler_label(steps), sampler_label(steps, low)
            rows.append(
                {
                    "run": run["variant"],
                    "env": ENV_LABELS[env],
                    "sampler": h_sampler,
                    "Diffuser s": d,
                    "HD s": h,
                    "Diffuser / HD": _ratio(d, h),
                    "Diffuser DDPM / HD": _ratio(d_ddpm, h),
                    "Diffuser score": score_text(
                        run, env, "Diffuser", d_sampler, ours, pscore, d_model
                    ),
                    "HD score": score_text(
                        run, env, "HD", h_sampler, ours, pscore, rows_by[key].get("model")
                    ),
                    "Diffuser score 32k": score_32k(
                        run, env, "Diffuser", d_sampler, ours_32k, d_model
                    ),
                    "HD score 32k": score_32k(
                        run, env, "HD", h_sampler, ours_32k, rows_by[key].get("model")
                    ),
                    "paper Diffuser s": pd_,
                    "paper HD s": ph,
                    "paper Diffuser / HD": _ratio(pd_, ph),
                }
            )
    return pd.DataFrame(rows)


# The paper's Table 6 envs -> (family, tier group) whose paper-tier budget they run at.
COST_ENVS = {
    "umaze": ("maze2d", "umaze"),
    "medium": ("maze2d", "medium"),
    "large": ("maze2d", "large"),
    "hopper": ("locomotion", "hopper-medium-expert"),
}
STRUCTURES = {"Diffuser": "flat", "HD": "hierarchical"}


def paper_tier_cost(paper: dict, tiers: TierFile) -> pd.DataFrame:
    """What the paper tier (`suites/tiers.yaml`) costs at the paper's own Table 6 rates (its
    GPU): per env and planner, GPU-hours to train one model to the tier's updates, and at most
    the GPU-hours to evaluate one cell (every episode planning until its time limit, one
    episode after another; episodes that end early or run batched cost less). J's training
    (closed-loop tasks) is not timed by the paper and is left out."""
    from hdbench.families.episode_limits import LOCOMOTION_MAX_STEPS as MAX_STEPS

    time_limits = {"locomotion": MAX_STEPS}
    spec = tiers.paper
    rows = []
    for env, (family, group) in COST_ENVS.items():
        fam = spec.families.get(family)
        protocol = fam.eval.values() if fam is not None and fam.eval is not None else {}
        if protocol.get("mode", "open") == "open":
            plans = 1
        else:
            limit = protocol.get("max_steps") or time_limits[family]
            plans = math.ceil(limit / protocol.get("replan_every", 1))
        episodes = int(spec.for_family(family, "episodes"))
        for planner, structure in STRUCTURES.items():
            config: dict = {}
            for layer in spec.planner_layers(family, group, structure):
                config.update(layer)
            updates = int(
                config.get("train_steps", PlannerConfig.model_fields["train_steps"].default)
            )
            rate = paper["train_s_per_100_updates"][planner][env]
            plan_s = paper["plan_s"][planner][env]
            rows.append(
                {
                    "env": ENV_LABELS[env],
                    "planner": planner,
                    "updates": updates,
                    "paper s per 100 updates": rate,
                    "GPU-hours to train": updates / 100 * rate / 3600,
                    "paper s per plan": plan_s,
                    "plans per episode": plans,
                    "episodes per cell": episodes,
                    "GPU-hours per cell's evaluation (at most)": plan_s * plans * episodes / 3600,
                }
            )
    return pd.DataFrame(rows)


PHASES = {"training": "training (s per 100 updates)", "planning": "planning (s per plan, DDPM)"}
# Runs that recorded only when they finished (older bench/wallclock.py) and finished closer
# together than this may have run at the same time: these benchmarks take minutes.
OVERLAP_MINUTES = 30
# A 1-minute load from which a small machine was busy with other jobs (the Runs caption's rule).
BUSY_LOAD = 0.5
RATIO_TICKS = [0.25, 0.5, 1, 2, 4, 8, 16]


def speedups(train: pd.DataFrame, plan: pd.DataFrame) -> pd.DataFrame:
    """HD's speed-up over Diffuser (Diffuser / HD) per phase, env and run, beside the paper's:
    training from `train_table`, planning from `plan_table`'s DDPM rows (all T steps: the
    sampler the paper timed). Columns: phase, env, run, ours, paper."""
    parts = []
    if not train.empty:
        parts.append(train.assign(phase="training"))
    if not plan.empty:
        parts.append(plan[plan["sampler"] == "DDPM"].assign(phase="planning"))
    if not parts:
        return pd.DataFrame(columns=["phase", "env", "run", "ours", "paper"])
    rows = pd.concat(parts, ignore_index=True)
    out = rows[["phase", "env", "run", "Diffuser / HD", "paper Diffuser / HD"]]
    return out.rename(columns={"Diffuser / HD": "ours", "paper Diffuser / HD": "paper"})


def _envs(speed: pd.DataFrame) -> list[str]:
    """The envs present, in the paper's order."""
    return [e for e in ENV_LABELS.values() if e in set(speed["env"])]


def _span(values: pd.Series) -> str:
    lo, hi = float(values.min()), float(values.max())
    return f"{lo:.1f}x" if f"{lo:.1f}" == f"{hi:.1f}" else f"{lo:.1f}x-{hi:.1f}x"


def _phase_text(sub: pd.DataFrame, runs: list[dict]) -> str:
    """`ours 2.0x-2.7x over 3 runs (2.0x with the paper's recipe), the paper's 3.3x`."""
    paper_tier = {r["variant"] for r in runs if r["tier"] == "paper"}
    ours = sub["ours"].dropna()
    text = f"ours {_span(ours)} over {len(ours)} run{'s' if len(ours) != 1 else ''}"
    own = sub[sub["run"].isin(paper_tier)]["ours"].dropna()
    if len(own) and len(ours) > 1:
        text += f" ({_span(own)} with the paper's recipe)"
    paper = sub["paper"].dropna()
    return text + (f", the paper's {paper.iloc[0]:.1f}x" if len(paper) else ", no paper value")


def summary_lines(speed: pd.DataFrame, runs: list[dict]) -> list[str]:
    """One line per env: HD's training and planning speed-up over Diffuser, ours (across the
    runs) against the paper's."""
    lines = []
    for env in _envs(speed):
        parts = []
        for phase in PHASES:
            sub = speed[(speed["env"] == env) & (speed["phase"] == phase)]
            if not sub.empty:
                parts.append(f"{phase} {_phase_text(sub, runs)}")
        lines.append(f"- **{env}**: " + "; ".join(parts) + ".")
    return lines


def _loads(runs: list[dict]) -> list[float]:
    loads = [r.get("load_before") for r in runs]
    return [float(x) for x in loads if isinstance(x, (int, float)) and math.isfinite(x)]


def load_caveat(runs: list[dict]) -> str:
    """The caveat beside the ratios, from what the runs recorded: the machine's cores, the load
    each began at, and whether they overlapped (from each run's start and length where all
    recorded them; older runs recorded only when they finished, so closeness stands in)."""
    cores = sorted({r["machine"]["cores"] for r in runs if r["machine"].get("cores")})
    where = f"a {'/'.join(map(str, cores))}-core machine" if cores else "a machine"
    loads = _loads(runs)
    n = len(runs)
    if not loads:
        return (
            f"Caveat: measured on {where}; no run recorded the load it began at, so whether "
            "other jobs shared it is not known."
        )
    shared = " shared with other jobs" if max(loads) >= BUSY_LOAD else ""
    text = (
        f"Caveat: measured on {where}{shared}: the {n} run{'s' if n != 1 else ''} "
        f"began at a 1-minute load of {min(loads):.2f}"
        + (f"-{max(loads):.2f}" if max(loads) != min(loads) else "")
        + (f" on {cores[0]} cores" if len(cores) == 1 else "")
    )
    if len(loads) < n:
        text += f" ({n - len(loads)} recorded none)"
    spans = _spans(runs)
    if spans is not None:
        overlaps = sum(
            1 for i, a in enumerate(spans) for b in spans[i + 1 :] if a[0] < b[1] and b[0] < a[1]
        )
        text += (
            f" (recorded start and length: {overlaps} pair{'s' if overlaps != 1 else ''} of "
            "runs overlapped)"
            if overlaps
            else "; each run's recorded start and length show that none overlapped another"
        )
        return text + ". " + _CONTENTION
    ends = sorted(pd.Timestamp(r["date"]) for r in runs if r.get("date"))
    minutes = (ends[-1] - ends[0]).total_seconds() / 60 if len(ends) > 1 else math.inf
    if minutes <= OVERLAP_MINUTES:
        text += (
            f", and finished within {minutes:.1f} minutes of one another "
            f"({ends[0]:%H:%M}-{ends[-1]:%H:%M} UTC on {ends[0]:%Y-%m-%d}; how long each ran is "
            "not recorded), so they likely overlapped one another"
        )
    return text + ". " + _CONTENTION


_CONTENTION = (
    "Contention that changes during a run slows one planner's timing more than the other's: "
    "read every ratio here as rough."
)


def _spans(runs: list[dict]) -> list[tuple[pd.Timestamp, pd.Timestamp]] | None:
    """(start, end) per run where every run recorded `started` and `elapsed_s`, else None."""
    if not runs or not all(r.get("started") and r.get("elapsed_s") is not None for r in runs):
        return None
    return [
        (
            pd.Timestamp(r["started"]),
            pd.Timestamp(r["started"]) + pd.Timedelta(seconds=float(r["elapsed_s"])),
        )
        for r in runs
    ]


def _from_one(values: list[float]) -> list[float]:
    # Bars grow from 1x (no speed-up), up for HD faster and down for HD slower: on a log axis a
    # bar from the axis' bottom would make a slow-down look like a small speed-up.
    return [v - 1.0 for v in values]


def ratio_chart(speed: pd.DataFrame, path: Path, caveat: str = "") -> Path | None:
    """Bars of Diffuser / HD per env, one panel per phase: each run's ratio beside the paper's,
    on a log axis (a 2x speed-up and a 2x slow-down sit equally far from 1x)."""
    if speed.empty or speed["ours"].notna().sum() == 0:
        return None
    envs = _envs(speed)
    runs = list(dict.fromkeys(speed["run"]))
    fig, axes = plt.subplots(1, len(PHASES), figsize=(11, 4.4), sharey=True, squeeze=False)
    width = 0.8 / (len(runs) + 1)
    for ax, (phase, title) in zip(axes.flat, PHASES.items(), strict=True):
        sub = speed[speed["phase"] == phase]
        x = np.arange(len(envs))
        for i, run in enumerate(runs):
            mine = sub[sub["run"] == run].set_index("env")["ours"]
            values = [float(mine.get(e, math.nan)) for e in envs]
            ax.bar(x + i * width, _from_one(values), width, bottom=1.0, label=f"ours: {run}",
                   color=f"C{i % 10}")  # fmt: skip
        paper = sub.groupby("env")["paper"].first()
        values = [float(paper.get(e, math.nan)) for e in envs]
        ax.bar(x + len(runs) * width, _from_one(values), width, bottom=1.0,
               label="the paper (GPU)", color="white", edgecolor="black", hatch="//")  # fmt: skip
        ax.axhline(1.0, color="gray", lw=1, ls="--")
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(FixedLocator(RATIO_TICKS))
        ax.yaxis.set_major_formatter(FixedFormatter([f"{t:g}x" for t in RATIO_TICKS]))
        ax.yaxis.set_minor_locator(NullLocator())
        ax.set_xticks(x + len(runs) * width / 2, envs)
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    lo = min(RATIO_TICKS[0], float(speed[["ours", "paper"]].min().min()) / 1.2)
    hi = max(RATIO_TICKS[-1], float(speed[["ours", "paper"]].max().max())) * 1.15
    axes.flat[0].set_ylim(lo, hi)
    axes.flat[0].set_ylabel("Diffuser / HD (above 1x: HD faster)")
    # Outside the panels: the bars fill them, and a legend inside would hide some.
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", ncol=min(len(labels), 5), fontsize=7,
               bbox_to_anchor=(0.5, 0.95), frameon=False)  # fmt: skip
    fig.suptitle("Table 6: HD's speed-up over Diffuser, ours per run vs the paper's", fontsize=10)
    bottom = 0.1 if caveat else 0.0
    if caveat:
        fig.text(0.01, 0.01, textwrap.fill(caveat, 190), fontsize=6.5, va="bottom")
    fig.tight_layout(rect=(0, bottom, 1, 0.9))
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _wallclock_number(column: str, v: float) -> str:
    # Ratio columns (named "HD/Diffuser" and the like) read as multiples.
    return f"{v:.1f}x" if "/" in column else f"{v:.3g}"


def _runs_text(runs: list[dict]) -> list[str]:
    lines = [
        "| run | machine | threads | date | load before | command |",
        "|---|---|---|---|---|---|",
    ]
    for run in runs:
        m = run["machine"]
        device = m["cpu"] if run["device"] == "cpu" else run["device"]
        # Recorded since 2026-12: bf16 autocast on a CPU without it is emulated (~10x fp32).
        if run["device"] == "cpu" and m.get("native_bf16") is not None:
            device += f", native bf16: {'yes' if m['native_bf16'] else 'no'}"
        # Recorded since 2026-12-17: the CPU's vector extensions (hdbench.machine).
        if run["device"] == "cpu" and m.get("simd"):
            device += f", {m['simd']}"
        lines.append(
            f"| {run['variant']} | {device} ({m['cores']} cores), torch {m['torch']} "
            f"| {m['threads']} | {run['date'][:10]} | {run['load_before']} | `{run['command']}` |"
        )
    return lines


def render(
    results_root: Path | None = None, out_dir: Path | None = None, suites_dir: Path | None = None
) -> Path:
    """reports/table6_wallclock/README.md and its CSVs from the results files; -> README."""
    root = project_root()
    results_root = Path(results_root or root / "results")
    out_dir = Path(out_dir or root / "reports" / NAME)
    runs = load_runs(results_root / NAME)
    if not runs:
        raise FileNotFoundError(
            f"no benchmark results in {results_root / NAME}: run `python bench/wallclock.py`"
        )
    paper = paper_values()
    ours = latency_scores(results_root)
    ours_32k = latency_scores(results_root, SCORE_SUITE_32K)
    paper_score = paper_scores(Path(suites_dir or root / "suites"))
    train = train_table(runs, paper)
    plan = plan_table(runs, paper, ours, paper_score, ours_32k)
    cost = paper_tier_cost(paper, load_tiers(root / "suites" / "tiers.yaml"))
    out_dir.mkdir(parents=True, exist_ok=True)
    train.to_csv(out_dir / "train.csv", index=False)
    plan.to_csv(out_dir / "plan.csv", index=False)
    cost.to_csv(out_dir / "paper_tier_cost.csv", index=False)
    speed = speedups(train, plan)
    speed.to_csv(out_dir / "speedup.csv", index=False)
    caveat = load_caveat(runs)
    chart = ratio_chart(speed, out_dir / "speedup.png", caveat)
    lines = [
        "# Table 6: wall-clock, Hierarchical Diffuser vs Diffuser",
        "",
        f"Rendered by `hdbench report {NAME}` from `results/{NAME}/*.json` (each written by "
        "`bench/wallclock.py`, its command below), the paper's values "
        "(`hdbench/report/paper/table6_wallclock.yaml`: "
        f"{paper['source']}, on {paper['hardware']}) and the scores of "
        f"`results/{SCORE_SUITE}` (cpu tier) or the paper's Table 1 (its own recipe).",
        "",
        "Absolute seconds compare only on the same hardware: the paper measured on a GPU, we on "
        "the CPU named below. The comparable figures are the ratios Diffuser / HD, each measured "
        "within one run.",
        "",
        "## Summary",
        "",
        "HD's speed-up over Diffuser (Diffuser / HD; above 1x HD is faster), per env: training "
        "per 100 updates, and one plan with DDPM over all T steps (the sampler the paper timed); "
        "ours across the runs below, against the paper's on its GPU.",
        "",
        *summary_lines(speed, runs),
        "",
        caveat,
        "",
        *([f"![Diffuser / HD, ours per run vs the paper's]({chart.name})", ""] if chart else []),
        "## Runs",
        "",
        "`load before`: the 1-minute load average when the run started (0.5 or more on a "
        "small machine means other jobs were running, or had been until just before).",
        "",
        *_runs_text(runs),
        "",
        "## Training: seconds per 100 updates",
        "",
        "Each component through hdbench's real training path on a synthetic episode, the first "
        "5 updates left out. `HD` is HD's wall-clock: the slower level when the levels train "
        "at once (one process each, the threads split; `hdbench run --parallel-levels`), their "
        "sum when in turn.",
        "",
        caveat,
        "",
        md_table(train, _wallclock_number),
        "",
        "## Planning: seconds per plan (batch 1) and the score each recipe reaches",
        "",
        "One start and goal (Hopper: one closed-loop plan with the tier's samples and guidance), "
        "random-init weights, median of the run's repeats after a warm-up. `Diffuser / HD` "
        "compares the two planners with the same sampler; `Diffuser DDPM / HD` compares HD with "
        "Diffuser as trained and evaluated in Table 1 (DDPM over all its T). Scores: D4RL "
        "scale, mean ± s.e. over 100 episodes, from the trained models (cpu tier: 8k updates, "
        f"training seed 0, the same episodes for every column; `score 32k`: `results/"
        f"{SCORE_SUITE_32K}`, the same models trained on to 32k updates).",
        "",
        caveat,
        "",
        md_table(plan, _wallclock_number),
        "",
        "## The paper tier at the paper's rates",
        "",
        "No GPU has timed hdbench's paper tier (`bench/device_check.sh` is the prepared run), so "
        "this is the paper tier's budget (`suites/tiers.yaml`: updates, plans per episode, "
        "episodes per cell) at the paper's own Table 6 rates on its GPU: GPU-hours to train one "
        "model (one seed of one dataset; the paper's HD rate as it reports it, both levels), "
        "and at most the GPU-hours to evaluate one cell (every episode planning to its time "
        "limit, one after another; episodes that fall early, or run batched, cost less). J's "
        "training (Hopper: the tier's value updates) is not timed by the paper and is left out.",
        "",
        md_table(cost, _wallclock_number),
        "",
        "Files: `train.csv`, `plan.csv`, `paper_tier_cost.csv`, `speedup.csv` (the Summary's "
        "ratios" + (", drawn in `speedup.png`" if chart else "") + ").",
        "",
    ]
    readme = out_dir / "README.md"
    readme.write_text("\n".join(lines))
    return readme
