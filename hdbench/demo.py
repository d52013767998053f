"""`hdbench demo`: suites/demo.yaml end to end in a few minutes, and the screens around it.

Before the run it says what it will do and how long that took when measured; the planners'
cells then train side by side, one single-thread process each (`hdbench run <demo> --only
<label>`, the same runner as every suite), each printing its scores as they land; the
reference rows, the report and the last screen follow in this process. The last screen reads
the rendered report's CSVs only, so what it prints is what the report says.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import pandas as pd

from hdbench.report.claims import FAR_BELOW, level_flag
from hdbench.suites import Cell, LoadedSuite, expand

# What `make demo` cost where it was last measured, for the estimate printed before the run
# when this machine has no earlier demo records of its own (README, "Two commands").
MEASURED = (200, "2026-12-23 on a 2-core AMD EPYC without native bf16, nothing else running")
PAPER_UPDATES = 2_000_000


def planner_labels(cells: Sequence[Cell]) -> list[str]:
    """The planner columns (one child process each), in suite order."""
    return list(dict.fromkeys(c.label for c in cells if c.kind == "planner"))


def _recipe(cell: Cell) -> str:
    c = cell.config
    assert c is not None
    return (
        f"{c.train_steps:,} updates, horizon {c.horizon}, dim {c.dim} x {list(c.dim_mults)}, "
        f"T {c.n_diffusion_steps}" + (f", K {c.K}" if cell.planner in ("sd", "hd") else "")
    )


def previous_seconds(results: Path, cells: Sequence[Cell]) -> float | None:
    """Wall seconds this machine's earlier demo spent: the slowest planner's cells (one process
    per planner, side by side), from their finished records; None unless every one finished."""
    from hdbench.results import ResultStore

    store = ResultStore(results)
    spent: dict[str, float] = {}
    for cell in cells:
        if cell.kind != "planner":
            continue
        record = store.record(cell.key) or {}
        if record.get("status") != "finished":
            return None
        seconds = float(record.get("train_seconds") or 0) + float(record.get("eval_seconds") or 0)
        spent[cell.label] = spent.get(cell.label, 0.0) + seconds
    return max(spent.values()) if spent else None


def plan_screen(loaded: LoadedSuite, results: Path) -> str:
    """What the demo will do, and an estimate of how long."""
    cells = expand(loaded)
    suite = loaded.suite
    lines = [f"hdbench demo: {suite.description}"]
    for cell in cells:
        if cell.kind == "planner":
            lines.append(f"  {cell.label} on {cell.env}: {_recipe(cell)}")
    refs = [c.label for c in cells if c.kind == "reference"]
    episodes = cells[0].episodes
    lines.append(
        f"  each evaluated on the same {episodes} episodes (env seeds {cells[0].eval_seed}-"
        f"{cells[0].eval_seed + episodes - 1}), beside {', '.join(refs)}; the planners train "
        "side by side, one single-thread process each"
    )
    again = previous_seconds(results, cells)
    if again is not None:
        lines.append(
            f"  estimate: its cells are finished here ({again:.0f} s of the slowest); they are "
            "reused (`--force` recomputes them)"
        )
    else:
        seconds, where = MEASURED
        lines.append(f"  estimate: about {seconds / 60:.0f} min after the venv (measured {where})")
    return "\n".join(lines)


def _stream(name: str, proc: subprocess.Popen) -> None:
    assert proc.stdout is not None
    for line in proc.stdout:
        print(f"[{name}] {line.rstrip()}", flush=True)


def run_planners_side_by_side(
    loaded: LoadedSuite, labels: Sequence[str], flags: Sequence[str]
) -> list[int]:
    """One `hdbench run <demo> --only <label> --threads 1` process per planner, their output
    prefixed and interleaved line by line; their exit codes."""
    procs = []
    for label in labels:
        cmd = [sys.executable, "-m", "hdbench.cli", "run", str(loaded.path), "--only", label]
        # --yes: the demo printed its own estimate; a child at the demo's terminal would time
        # the suite again before it starts.
        cmd += ["--threads", "1", "--no-progress", "--yes", *flags]
        procs.append(
            (
                label,
                subprocess.Popen(
                    cmd,
                    env={**os.environ, "TQDM_DISABLE": "1"},
                    stdout=subprocess.PIPE,
                    stderr=subprocess.STDOUT,
                    text=True,
                    bufsize=1,
                ),
            )
        )
    readers = [threading.Thread(target=_stream, args=p, daemon=True) for p in procs]
    for t in readers:
        t.start()
    codes = [proc.wait() for _, proc in procs]
    for t in readers:
        t.join()
    return codes


def _verdict_line(r: pd.Series, table: pd.DataFrame) -> str:
    """`HD > Diffuser: +96.4 [+82.0, +109.9] -> ordering reproduced (paper: +14.5)`, with a
    flag where either side scores far below the paper's own value."""
    line = (
        f"{r['claim']}: {r['difference']:+.1f} [{r['ci_low']:+.1f}, {r['ci_high']:+.1f}] -> "
        f"ordering {r['verdict']}"
    )
    if pd.notna(r.get("paper_difference")):
        line += f" (paper: {r['paper_difference']:+.1f})"
    # The reports' rule and words (hdbench.report.claims), the rule spelled out: no caption here.
    flag = level_flag(table, r["row"], (r["better"], r["worse"]))
    if flag:
        line += f"; {flag}: under {FAR_BELOW:.0%} of it"
    return line


def result_screen(report_dir: Path, label: str, *, scores: bool = True) -> list[str]:
    """A report's HD > Diffuser lines (with, if `scores`, its scores per row and its floors),
    from its table.csv / claims.csv / floors.csv."""
    table_csv = report_dir / "table.csv"
    if not table_csv.is_file():
        return [f"(no rendered table in {report_dir})"]
    table = pd.read_csv(table_csv)
    lines = [
        f"{label}: normalised score (D4RL's scale), mean ± s.e. [the paper's value]"
        if scores
        else f"{label}: HD - Diffuser, 95% bootstrap interval, verdict (the paper's difference)"
    ]
    for row, sub in table.groupby("row_label", sort=False) if scores else ():
        cells = [
            f"{r.column} {r.mean:.1f} ± {r.se:.1f}"
            + ("" if pd.isna(r.paper_mean) else f" [{r.paper_mean:.1f}]")
            for r in sub.itertuples()
            if pd.notna(r.mean)
        ]
        lines.append(f"  {row}: " + "; ".join(cells))
    claims_csv = report_dir / "claims.csv"
    if claims_csv.is_file():
        for _, r in pd.read_csv(claims_csv).iterrows():
            if r["claim"] == "HD > Diffuser" and r["verdict"] != "missing":
                lines.append(f"  {r['row_label']}: {_verdict_line(r, table)}")
    floors_csv = report_dir / "floors.csv"
    if scores and floors_csv.is_file():
        for r in pd.read_csv(floors_csv).itertuples():
            lines.append(
                f"  {r.row_label}: {r.label} {r.floor}: {r.verdict} (a sanity floor, not a "
                "paper claim)"
            )
    return lines


def caveat(loaded: LoadedSuite) -> str:
    notes = [n for n in loaded.suite.notes if n.startswith("Caveat")]
    return notes[0] if notes else "Caveat: none stated"


def budget_line(loaded: LoadedSuite) -> str:
    steps = {c.label: c.config.train_steps for c in expand(loaded) if c.config is not None}
    share = ", ".join(
        f"{label} {n:,} updates ({n / PAPER_UPDATES:.3%} of the paper's 2M)"
        for label, n in steps.items()
    )
    return f"Budget: {share}; one training seed."


def final_screen(
    loaded: LoadedSuite,
    readme: Path,
    seconds: float,
    runs_url: str | None,
    committed: Path,
) -> str:
    lines = [f"demo finished in {seconds:.0f} s", budget_line(loaded), caveat(loaded), ""]
    lines += result_screen(readme.parent, "this run")
    plans = sorted(readme.parent.glob("plans*.png"))
    lines += ["", f"report: {readme}"]
    if plans:
        lines.append(f"plans: {', '.join(str(p) for p in plans)}")
    if runs_url:
        lines.append(f"MLflow: `make ui`, then open {runs_url}")
    title = f"committed {committed.name} ({committed / 'README.md'}; cpu tier, 8k updates)"
    lines += ["", *result_screen(committed, title, scores=False)]
    return "\n".join(lines)


def run_demo(
    loaded: LoadedSuite,
    *,
    flags: Sequence[str],
    force: bool,
    tracker_enabled: bool,
    log_report: Callable[[Path, str], None],
) -> int:
    """The whole demo; its exit code (non-zero when a cell failed). `flags` go to each
    planner's `hdbench run` process; `log_report(readme, suite)` logs the rendered report."""
    from hdbench import families
    from hdbench.paths import project_root, suite_folder
    from hdbench.report.render import render_report
    from hdbench.runner import Runner, RunOptions
    from hdbench.tracking import Tracker, runs_url

    t0 = time.perf_counter()
    print(plan_screen(loaded, suite_folder("results", loaded.name)), flush=True)
    cells = expand(loaded)
    # Made once here, so the side-by-side processes never both wait on its lock.
    family = families.create(cells[0].family)
    family.dataset(cells[0].dataset)
    family.close()
    codes = run_planners_side_by_side(loaded, planner_labels(cells), flags)
    tracker = Tracker(enabled=tracker_enabled)
    refs = [c.label for c in cells if c.kind == "reference"]
    options = RunOptions(only=refs, force=force)
    summary = Runner(loaded, options, tracker=tracker, progress=False).run()
    readme = render_report(loaded.path)
    url = None
    if tracker.enabled:
        log_report(readme, loaded.name)
        url = runs_url(tracker.experiment(loaded.name))
    committed = project_root() / "reports" / "table1_maze2d"
    print(final_screen(loaded, readme, time.perf_counter() - t0, url, committed))
    return 1 if summary.failed or any(codes) else 0
