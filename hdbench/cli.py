"""The `hdbench` command line: data, run, report, ui, sweep, demo."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


def _family_for_dataset(name: str):
    from hdbench import families
    from hdbench.errors import ConfigError

    known = {}
    for fam_name in families.available():
        family = families.create(fam_name)
        for dataset in family.dataset_names():
            known[dataset] = family
    if name not in known:
        raise ConfigError(f"unknown dataset {name!r}; allowed: {', '.join(sorted(known))}")
    return known[name]


def _cmd_data_generate(args: argparse.Namespace) -> int:
    from hdbench.preload import import_all

    import_all()  # a SAC run takes hours: pin it to the code it starts with
    family = _family_for_dataset(args.name)
    dataset_id = family.generate(args.name, tier=args.tier, seed=args.seed, steps=args.steps)
    print(f"wrote {dataset_id}")
    return 0


def _cmd_data_info(args: argparse.Namespace) -> int:
    from hdbench.data.minari_io import dataset_info

    print(dataset_info(args.dataset_id))
    return 0


def _cmd_data_refs(args: argparse.Namespace) -> int:
    from hdbench import families
    from hdbench.errors import ConfigError

    family = families.create(args.family)
    print(family.describe_references(args.tier, args.seed))
    if args.csv is not None:
        rows = getattr(family, "level_rows", None)
        if rows is None:
            raise ConfigError(f"--csv: family {args.family!r} has no per-dataset table")
        from hdbench.data.level_table import merge_rows

        table, changes = merge_rows(args.csv, rows(args.tier, args.seed))
        for line in changes:
            print(line)
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        table.to_csv(args.csv, index=False)
        print(f"wrote {len(table)} datasets to {args.csv}")
    return 0


def _cmd_results_migrate(args: argparse.Namespace) -> int:
    from hdbench.migrate import migrate
    from hdbench.results import ResultStore
    from hdbench.runner import default_results_dir
    from hdbench.suites import load_suite

    loaded = load_suite(args.suite)
    store = ResultStore(args.results_dir or default_results_dir(loaded.name))
    moved = migrate(loaded, store)
    print(f"{loaded.name}: {len(moved)} cell(s) moved to their current keys in {store.root}")
    return 0


def _cmd_results_apply_selection(args: argparse.Namespace) -> int:
    from hdbench.errors import ConfigError
    from hdbench.report import selection, tables
    from hdbench.results import load_cells, load_episodes
    from hdbench.runner import default_results_dir
    from hdbench.suites import load_suite
    from hdbench.suites.edit import set_override
    from hdbench.suites.loading import resolve_suite_path

    loaded = load_suite(args.suite, missing_data_ok=True)
    spec = selection.figure_spec(loaded)
    if spec is None or not spec.used_by or spec.groups is None:
        raise ConfigError(
            f"{loaded.path}: no `figures: - kind: select` entry with `groups` and `used_by`: "
            "nothing to apply"
        )
    results = args.results_dir or default_results_dir(loaded.name)
    sel = tables.select(loaded, load_cells(results), load_episodes(results))
    table = selection.choices_table(loaded, sel)
    field = str(spec.field)
    by_planner = selection.choices_by_planner(loaded, table)
    changed = 0
    for name in spec.used_by:
        # A reporting suite beside the select suite (a fork, a test) before the project's.
        sibling = loaded.path.parent / f"{name}.yaml"
        path = sibling if sibling.is_file() else resolve_suite_path(name)
        user = load_suite(path, missing_data_ok=True)
        for b in user.suite.baselines:
            if b.planner not in by_planner:
                continue
            want = by_planner[b.planner] or None
            if (b.overrides.get(field) or None) == want:
                continue
            changed += 1
            old = b.overrides.get(field)
            if not args.dry_run:
                set_override(path, b.label, field, want)
            verb = "would set" if args.dry_run else "set"
            print(f"{path}: baselines[{b.label}] {verb} {field}: {want!r} (was {old!r})")
    rows = int((table["chosen"] != "").sum())
    print(
        f"{loaded.name}: {rows} of {len(table)} rows chosen; {changed} baseline(s) "
        + ("to change (--dry-run: nothing written)" if args.dry_run else "changed")
    )
    if changed and not args.dry_run:
        print(
            "Cells of the envs whose value changed have new keys: rerun those suites "
            "(`hdbench results prune <suite>` lists the cells they leave stale)"
        )
    return 0


def _cmd_results_value_errors(args: argparse.Namespace) -> int:
    from hdbench.runner import Runner
    from hdbench.suites import load_suite
    from hdbench.tracking import Tracker

    loaded = load_suite(args.suite)
    if not loaded.suite.keeps_value_errors():
        print(
            f"{loaded.path}: no figure reads J's held-out errors (only a `guidance` figure's "
            "`lower:` pairs do), so its cells keep none; nothing stored",
            file=sys.stderr,
        )
        return 2
    _set_threads(args.threads)
    runner = Runner(
        loaded,
        results_dir=args.results_dir,
        only=args.only,
        envs=args.envs,
        tracker=Tracker(enabled=False),
        progress=False,
    )
    stored = 0
    for cell in runner.cells():
        line = runner.store_value_errors(cell)
        stored += ": stored " in line
        print(line)
    print(f"{loaded.name}: J's held-out errors stored for {stored} cell(s) in {runner.store.root}")
    return 0


def _cmd_results_status(args: argparse.Namespace) -> int:
    from collections import Counter

    from hdbench.data.minari_io import generated_digest
    from hdbench.results import ResultStore
    from hdbench.runner import (
        copy_conflict,
        default_model_root,
        default_results_dir,
        running_progress,
    )
    from hdbench.suites import expand, load_suite

    loaded = load_suite(args.suite, missing_data_ok=True)
    store = ResultStore(args.results_dir or default_results_dir(loaded.name))
    counts: Counter[str] = Counter()
    used: dict[str, set[str]] = {}
    for cell in expand(loaded):
        record = store.record(cell.key) or {}
        status = record.get("status")
        if status == "finished" and record.get("dataset_id") and record.get("dataset_hash"):
            used.setdefault(str(record["dataset_id"]), set()).add(str(record["dataset_hash"]))
        if status is None:
            done = [
                (other.root.name, other.record(cell.key) or {})
                for other in store.siblings_with(cell.key)
            ]
            done = [(name, rec) for name, rec in done if rec.get("status") == "finished"]
            # What `hdbench run` would do: no copy of a cell on other contents of its dataset
            # than this machine's copy or this suite's cells (hdbench.runner.copy_conflict).
            why = {
                name: copy_conflict(
                    store, cell.key, rec, generated_digest(str(rec.get("dataset_id")))
                )
                for name, rec in done
            }
            fits = [name for name, _ in done if not why[name]]
            if fits:
                status = f"copyable from {fits[0]}"
            elif done:
                status = f"not run (finished in {done[0][0]}, but {why[done[0][0]]}: not copyable)"
            else:
                status = "not run"
        detail = {
            "running": f" since {record.get('started', '?')} (or killed: a rerun resumes it)",
            "failed": f": {str(record.get('error', ''))[:120]}",
            "pruned": f" at {record.get('pruned_at')} updates",
        }.get(str(status), "")
        counts[str(status).split(" from ")[0].split(" (")[0]] += 1
        print(f"{cell.label} / {cell.env} / seed {cell.seed}: {status}{detail}")
        if status == "running":
            for line in running_progress(record, default_model_root()):
                print(f"    {line}")
    summary = ", ".join(f"{n} {what}" for what, n in sorted(counts.items()))
    print(f"{loaded.name}: {sum(counts.values())} cells: {summary} ({store.root})")
    for line in _data_lines(used):
        print(line)
    return 0


def _data_lines(used: dict[str, set[str]]) -> list[str]:
    """Per dataset the finished cells trained on: whether this machine's generated copy has the
    contents they used, so that on a new machine the data is checked before any training."""
    from hdbench.data.minari_io import generated_digest

    lines = []
    for dataset_id, hashes in sorted(used.items()):
        here = generated_digest(dataset_id)
        if here is None:
            state = "not generated on this machine (or not one hdbench generates)"
        elif here in hashes:
            state = "this machine's copy has the same contents: new cells can join them"
        else:
            state = (
                f"this machine's copy has other contents ({here}): new cells on it fail "
                "until the suite is redone on it (`--force`) or those contents are restored"
            )
        lines.append(f"data {dataset_id}: finished cells used {', '.join(sorted(hashes))}; {state}")
    return lines


def _cmd_results_prune(args: argparse.Namespace) -> int:
    from hdbench.results import ResultStore, load_cell_records
    from hdbench.runner import default_results_dir
    from hdbench.suites import expand, load_suite

    loaded = load_suite(args.suite)
    store = ResultStore(args.results_dir or default_results_dir(loaded.name))
    current = {c.key for c in expand(loaded)}
    stale = [r for r in load_cell_records(store.root) if r.get("key") not in current]
    for r in stale:
        what = f"{r.get('label')} / {r.get('env')} / seed {r.get('seed')} ({r.get('status')})"
        print(f"{'removing' if args.yes else 'would remove'} {r['key']}: {what}")
        if args.yes:
            store.remove_cell(r["key"])
    if args.yes:
        store.consolidate()
        print(f"{loaded.name}: {len(stale)} stale cell(s) removed from {store.root}")
    else:
        print(f"{loaded.name}: {len(stale)} stale cell(s); nothing removed (pass --yes)")
    return 0


# --- run / report / ui / sweep / demo (the harness) ------------------------------------------


def _set_threads(n: int | None) -> None:
    # On a busy 2-core machine, torch's default of one thread per core loses ~10x to
    # oversubscription (measured: 78 ms vs 1-3 s per smoke update); 1 thread avoids it.
    if n:
        import torch

        torch.set_num_threads(n)


def _cmd_run(args: argparse.Namespace) -> int:
    if args.no_progress:
        # Read by tqdm when it is first imported: every bar (cells, datasets, training) goes.
        os.environ["TQDM_DISABLE"] = "1"
    from hdbench.suites import load_suite

    # A bad suite is refused before the seconds of imports that only a run needs.
    loaded = load_suite(args.suite)
    from hdbench.preload import import_all
    from hdbench.runner import Runner
    from hdbench.tracking import Tracker

    import_all()  # pin a run of hours to the code it starts with (hdbench.preload)
    _set_threads(args.threads)
    tracker = Tracker(enabled=not args.no_mlflow)
    runner = Runner(
        loaded,
        force=args.force,
        reeval=args.reeval,
        only=args.only,
        seeds=args.seeds,
        envs=args.envs,
        reuse_only=args.reuse_only,
        train_only=args.train_only,
        tracker=tracker,
        parallel_components=args.parallel_levels,
        slow_bf16=args.slow_bf16,
        progress=not args.no_progress,
        log_checkpoints=args.log_checkpoints,
    )
    summary = _executor(args).run(runner)
    print(f"{loaded.name}: {summary}; results in {runner.store.root}")
    if tracker.enabled:
        print(f"MLflow store: {tracker.uri} (browse with `make ui` or `hdbench ui`)")
    return 1 if summary.failed else 0


def _executor(args: argparse.Namespace):
    """The executor `run` was asked for; the Ray flags only go with `--executor ray`."""
    from hdbench.errors import ConfigError
    from hdbench.executors import make_executor

    if args.executor != "ray":
        given = [
            flag
            for flag, value in (
                ("--address", args.address),
                ("--cpus-per-cell", args.cpus_per_cell),
                ("--gpus-per-cell", args.gpus_per_cell),
            )
            if value is not None
        ]
        if given:
            raise ConfigError(f"{', '.join(given)}: only with --executor ray")
        return make_executor(args.executor)
    return make_executor(
        "ray",
        address=args.address,
        cpus_per_cell=args.cpus_per_cell if args.cpus_per_cell is not None else 1,
        gpus_per_cell=args.gpus_per_cell if args.gpus_per_cell is not None else 0,
    )


def _cmd_report(args: argparse.Namespace) -> int:
    from hdbench.report import wallclock

    if args.suite == wallclock.NAME:
        # Not a suite: the wall-clock benchmark's results (bench/wallclock.py).
        root = args.results_dir.parent if args.results_dir else None
        readme = wallclock.render(results_root=root, out_dir=args.out)
        name = wallclock.NAME
    else:
        from hdbench.suites import load_suite

        loaded = load_suite(args.suite, missing_data_ok=True)
        name = loaded.name
        nothing = _nothing_to_report(loaded, args.results_dir)
        if nothing:
            print(f"hdbench: error: {nothing}", file=sys.stderr)
            return 2
        from hdbench.report.render import render_report

        readme = render_report(loaded.path, results_dir=args.results_dir, out_dir=args.out)
    print(f"report: {readme}")
    if not args.no_mlflow:
        _log_report(readme, name, args.results_dir)
    if args.out is None:  # a report elsewhere (--out) is not one of reports/'s
        _write_report_index()
    return 0


def _cmd_report_or_index(args: argparse.Namespace) -> int:
    """`hdbench report --index` rewrites only reports/README.md; otherwise one suite's report."""
    if args.index != (args.suite is None):
        print("hdbench: error: report takes a suite, or --index alone", file=sys.stderr)
        return 2
    if args.index:
        _write_report_index()
        return 0
    return _cmd_report(args)


def _write_report_index() -> None:
    from hdbench.report.index import write_index

    print(f"index: {write_index()}")


def _nothing_to_report(loaded, results_dir: Path | None) -> str:
    """Why a report of `loaded` would be empty ('' when it would not): no finished cell of the
    suite in its results, and no missing real dataset for the report to name instead."""
    from hdbench.paths import suite_folder
    from hdbench.results import load_cells

    if loaded.missing_data:
        return ""  # the report says which Minari datasets to download
    root = results_dir or suite_folder("results", loaded.name)
    cells = load_cells(root)
    if "status" in cells and (cells["status"] == "finished").any():
        return ""
    return (
        f"{loaded.path}: no finished cells in {root}, so there is nothing to report; run it "
        f"first (`hdbench run {loaded.name}`), or `hdbench results status {loaded.name}` to "
        "see where each cell stands"
    )


def _log_report(readme: Path, suite: str, results_dir: Path | None = None) -> None:
    """The rendered report (tables, figures) as artifacts of the suite's one `report` run, so
    the MLflow UI shows the plots beside the runs; runs that killed processes left RUNNING are
    closed first (FINISHED where `results_dir`, default results/<suite>, holds their result)."""
    from hdbench.paths import suite_folder
    from hdbench.results import load_cell_records
    from hdbench.tracking import Tracker

    records = load_cell_records(results_dir or suite_folder("results", suite))
    finished = {
        str(r["mlflow_run_id"])
        for r in records
        if r.get("status") == "finished" and r.get("mlflow_run_id")
    }
    Tracker().log_report(suite, readme.parent, finished)


def _cmd_ui(args: argparse.Namespace) -> int:
    from hdbench.tracking import Tracker, default_tracking_uri, runs_url

    uri = default_tracking_uri()
    print(f"MLflow UI on http://{args.host}:{args.port} over {uri} (Ctrl-C stops it)")
    if Path(uri.removeprefix("sqlite:///")).is_file() or not uri.startswith("sqlite:///"):
        for exp in Tracker(uri).client.search_experiments():
            if exp.name != "Default":
                print(f"  {exp.name}: {runs_url(exp.experiment_id, args.host, args.port)}")
    # MLflow 3's server starts a job runner (workers for its GenAI jobs) unless told not to:
    # 12 processes and ~3 GiB against 2 and ~0.6 GiB without it (measured 2026-12-22).
    env = {"MLFLOW_SERVER_ENABLE_JOB_EXECUTION": "false", **os.environ}
    cmd = [
        sys.executable,
        "-m",
        "mlflow",
        "server",
        "--backend-store-uri",
        uri,
        "--host",
        args.host,
        "--port",
        str(args.port),
        "--workers",
        "1",
    ]
    os.execve(sys.executable, cmd, env)
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from hdbench.errors import ConfigError
    from hdbench.suites import load_suite

    loaded = load_suite(args.suite)  # a bad suite is refused before the imports a sweep needs
    from hdbench.preload import import_all
    from hdbench.study_tables import METRIC, export_trials
    from hdbench.sweep import default_storage, run_sweep, study_name, worker_seed
    from hdbench.tracking import Tracker

    import_all()
    _set_threads(args.threads)
    tracker = Tracker(enabled=not args.no_mlflow)
    executor = _executor(args)
    if loaded.suite.sweep is None:
        raise ConfigError(f"{loaded.path}: no `sweep:` section; add baseline, env, space")
    if args.worker is not None and (executor.name == "ray" or args.worker < 0):
        raise ConfigError(
            f"--worker {args.worker}: a local worker's index is >= 0, and Ray numbers its own "
            "workers (use --workers with --executor ray)"
        )
    storage = args.storage or default_storage()
    pruner = loaded.suite.sweep.pruner
    # Said first, so the study can be watched while the trials run.
    print(
        f"Optuna study {study_name(loaded)!r} in {storage} (objective {METRIC}, maximised; "
        f"pruner {pruner})"
    )
    dashboard = f"optuna-dashboard {storage}"
    print(f"browse it with: {dashboard}   (installed into .venv by `make dashboard`)")
    if executor.name == "ray":
        import optuna

        from hdbench.executors.ray_executor import sweep_on_ray
        from hdbench.runner import Runner, default_results_dir

        # The settings every worker's trials use (results dir, model store, MLflow).
        runner = Runner(
            loaded,
            results_dir=default_results_dir(f"{loaded.name}-sweep"),
            tracker=tracker,
            force=args.force,
            reeval=args.reeval,
            slow_bf16=args.slow_bf16,
        )
        trials = args.trials or loaded.suite.sweep.trials
        sweep_on_ray(
            executor, loaded, trials=trials, workers=args.workers, storage=storage, runner=runner
        )
        study = optuna.load_study(study_name=study_name(loaded), storage=storage)
        export_trials(study, loaded.suite.sweep.space, runner.store.root)
    else:
        study = run_sweep(
            loaded,
            trials=args.trials,
            storage=storage,
            tracker=tracker,
            force=args.force,
            reeval=args.reeval,
            slow_bf16=args.slow_bf16,
            sampler_seed=None if args.worker is None else worker_seed(loaded, args.worker),
        )
    done = [t for t in study.trials if t.value is not None]
    pruned = sum(t.state.name == "PRUNED" for t in study.trials)
    if done:
        print(
            f"best of {len(done)} completed trials ({pruned} pruned): {study.best_value:.1f} "
            f"with {study.best_params}"
        )
    print(f"study: {storage}; browse it with: {dashboard}")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from hdbench.suites import load_suite

    loaded = load_suite("demo")
    from hdbench.demo import run_demo

    flags = [
        flag
        for flag, on in (
            ("--force", args.force),
            ("--reeval", args.reeval),
            ("--no-mlflow", args.no_mlflow),
            ("--slow-bf16", args.slow_bf16),
        )
        if on
    ]
    return run_demo(
        loaded,
        flags=flags,
        force=args.force,
        tracker_enabled=not args.no_mlflow,
        log_report=_log_report,
    )


def _add_executor_flags(p: argparse.ArgumentParser, unit: str) -> None:
    """--executor and the Ray flags, for `run` (a task per cell) and `sweep` (per worker)."""
    p.add_argument(
        "--executor",
        choices=["local", "ray"],
        default="local",
        help=f"where {unit}s run: local (this process, default) or ray (one Ray task per {unit}; "
        "needs pip install 'hdbench[ray]' and a filesystem every worker sees)",
    )
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster address (as `ray start --head` prints it, or auto); default: start a "
        "local Ray instance for this run",
    )
    p.add_argument(
        "--cpus-per-cell",
        type=float,
        default=None,
        metavar="N",
        help=f"CPUs Ray reserves for each {unit}, also its torch threads (default 1)",
    )
    p.add_argument(
        "--gpus-per-cell",
        type=float,
        default=None,
        metavar="G",
        help=f"GPUs Ray reserves for each {unit} (default 0; > 0 trains on cuda)",
    )


def _add_harness_commands(sub: argparse._SubParsersAction) -> None:
    run = sub.add_parser(
        "run",
        help="run a suite: datasets, training (resumable), evaluation, results, MLflow",
        description="Expand SUITE into cells (baseline x env x seed) and run each; finished "
        "cells are skipped, killed training resumes, a failing cell is recorded and the suite "
        "goes on.",
    )
    run.add_argument("suite", help="suite name (suites/<name>.yaml) or path")
    run.add_argument("--only", nargs="+", metavar="LABEL", help="only these baseline labels")
    run.add_argument(
        "--seeds",
        nargs="+",
        type=int,
        metavar="SEED",
        help="only these training seeds (split a suite across processes or machines)",
    )
    run.add_argument(
        "--envs",
        nargs="+",
        metavar="ENV",
        help="only these envs of the suite (another way to split it across processes)",
    )
    run.add_argument(
        "--reuse-only",
        action="store_true",
        help="only copy cells finished by other suites (same key); train and evaluate nothing",
    )
    run.add_argument(
        "--train-only",
        action="store_true",
        help="train (resumably) the models of unfinished cells and evaluate nothing; a later "
        "run without it evaluates them",
    )
    run.add_argument(
        "--log-checkpoints",
        action="store_true",
        help="also copy each cell's model snapshots into its MLflow run (off by default: they "
        "duplicate runs/models/, ~19 MB per maze cell)",
    )
    run.add_argument(
        "--parallel-levels",
        action="store_true",
        help="train HD's two levels at the same time, one process each, splitting --threads "
        "between them (give it the cores of both: e.g. --threads 2 on a 2-core machine)",
    )
    _add_executor_flags(run, "cell")
    run.set_defaults(func=_cmd_run)

    report = sub.add_parser(
        "report",
        help="render reports/<suite>/ (Markdown, LaTeX, claims, PNG) from results/",
        description="Render the suite's report from its results alone (nothing is run): tables "
        "beside the paper's values, claims with bootstrap intervals, floors, figures, cost.",
    )
    report.add_argument(
        "suite",
        nargs="?",
        help="suite name or path, or table6_wallclock (bench/wallclock.py's results, rendered "
        "beside the paper's Table 6); reports/README.md, the index, is rewritten after it",
    )
    report.add_argument("--results-dir", type=Path, default=None, help="default results/<suite>")
    report.add_argument("--out", type=Path, default=None, help="default reports/<suite>")
    report.add_argument("--no-mlflow", action="store_true", help="do not log the report to MLflow")
    report.add_argument(
        "--index", action="store_true", help="rewrite only reports/README.md (give no suite)"
    )
    report.set_defaults(func=_cmd_report_or_index)

    ui = sub.add_parser(
        "ui",
        help="MLflow UI over the tracking store (mlflow server)",
        description="Serve the MLflow UI over $MLFLOW_TRACKING_URI or the project's mlflow.db.",
    )
    ui.add_argument("--host", default="127.0.0.1")
    ui.add_argument("--port", type=int, default=5000)
    ui.set_defaults(func=_cmd_ui)

    sweep = sub.add_parser(
        "sweep",
        help="Optuna search over a suite's `sweep:` space",
        description="Each trial is one cached, resumable cell under results/<suite>-sweep/; its "
        "score at each evaluation checkpoint goes to Optuna as soon as it is evaluated, and a "
        "trial below the median of earlier ones stops there (the suite's `sweep: pruner`). The "
        "study is kept in optuna.db in the project (its path and the `optuna-dashboard` "
        "command to browse it are printed).",
    )
    sweep.add_argument("suite", help="suite name or path (needs a `sweep:` section)")
    sweep.add_argument("--trials", type=int, default=None, help="default: the suite's")
    sweep.add_argument(
        "--workers",
        type=int,
        default=2,
        help="with --executor ray: parallel Ray workers asking one Optuna study for trials",
    )
    sweep.add_argument(
        "--worker",
        type=int,
        default=None,
        metavar="I",
        help="this process is local worker I (0, 1, ...) of several `hdbench sweep` processes "
        "sharing one study, e.g. one per core with --threads 1; each worker proposes from its "
        "own sampler seed (default: the suite's seed, for a sweep run by one process)",
    )
    sweep.add_argument(
        "--storage",
        default=None,
        help="Optuna storage URL (default sqlite:///optuna.db in the project; on a cluster use "
        "an RDB URL every worker reaches, e.g. postgresql://...)",
    )
    _add_executor_flags(sweep, "worker")
    sweep.set_defaults(func=_cmd_sweep)

    demo = sub.add_parser(
        "demo",
        help="run and report suites/demo.yaml (HD vs Diffuser on U-Maze)",
        description="Run suites/demo.yaml end to end (data, training, evaluation, report, "
        "MLflow) and print the report's path, the MLflow store and the committed Table 1.",
    )
    demo.set_defaults(func=_cmd_demo)

    # Every command that trains takes the same flags.
    for p in (run, sweep, demo):
        p.add_argument(
            "--force",
            action="store_true",
            help="redo finished cells: retrain their models from scratch and re-evaluate",
        )
        p.add_argument(
            "--reeval",
            action="store_true",
            help="re-evaluate finished cells from their stored checkpoints (no training)",
        )
        p.add_argument("--no-mlflow", action="store_true", help="do not log to MLflow")
        p.add_argument(
            "--no-progress",
            action="store_true",
            help="no progress bars (scores are still printed as each checkpoint is evaluated)",
        )
        p.add_argument(
            "--slow-bf16",
            action="store_true",
            help="train bf16 recipes even on a CPU without native bf16 (AVX512-BF16 / AMX), "
            "where torch emulates it ~10x slower than fp32; without it such cells fail at once",
        )
        p.add_argument(
            "--threads",
            type=int,
            default=int(os.environ.get("HDBENCH_THREADS", "0")) or None,
            help="torch CPU threads (default: $HDBENCH_THREADS, else torch's default); use 1 "
            "when other jobs share the cores",
        )


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("hdbench")
    except PackageNotFoundError:  # a checkout run without installing it
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hdbench",
        description="Benchmark harness for Hierarchical Diffuser (ICLR 2024).",
    )
    parser.add_argument("--version", action="version", version=f"hdbench {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    data = sub.add_parser(
        "data",
        help="generate and inspect Minari datasets",
        description="Offline D4RL-style datasets (written as local Minari datasets) and the "
        "reference scores that normalise evaluation returns.",
    )
    data_sub = data.add_subparsers(dest="data_command", required=True)
    gen = data_sub.add_parser("generate", help="generate a D4RL-style dataset offline")
    gen.add_argument("name", help="a family's dataset name, e.g. maze2d-umaze")
    gen.add_argument("--tier", default="cpu", help="smoke | cpu | paper (sets the step count)")
    gen.add_argument("--seed", type=int, default=0)
    gen.add_argument("--steps", type=int, default=None, help="override the tier's step count")
    gen.set_defaults(func=_cmd_data_generate)
    info = data_sub.add_parser("info", help="print a dataset's size, reference scores, provenance")
    info.add_argument("dataset_id")
    info.set_defaults(func=_cmd_data_info)
    refs = data_sub.add_parser(
        "refs", help="print a family's reference scores (mazes: beside D4RL's)"
    )
    refs.add_argument("--family", default="maze2d")
    refs.add_argument("--tier", default="cpu")
    refs.add_argument("--seed", type=int, default=0)
    refs.add_argument(
        "--csv",
        type=Path,
        default=None,
        help="also write one row per generated dataset (locomotion: size, falls, returns on "
        "D4RL's scale, content hash) into this CSV, e.g. results/datasets/locomotion-cpu-s0.csv; "
        "merged by dataset_id: rows of datasets not on this machine are kept, and each row "
        "whose contents changed is listed",
    )
    refs.set_defaults(func=_cmd_data_refs)

    results = sub.add_parser(
        "results",
        help="maintain stored results",
        description="Maintenance of results/<suite>/ (the committed, tidy results).",
    )
    results_sub = results.add_subparsers(dest="results_command", required=True)
    mig = results_sub.add_parser(
        "migrate",
        help="move a suite's stored cells to the keys the current schema gives them",
        description="After a change in how cell keys are made (see hdbench/migrate.py), rename "
        "the suite's finished cells so a rerun finds them instead of recomputing them.",
    )
    mig.add_argument("suite", help="suite name or path")
    mig.add_argument("--results-dir", type=Path, default=None, help="default results/<suite>")
    mig.set_defaults(func=_cmd_results_migrate)
    prune = results_sub.add_parser(
        "prune",
        help="remove a suite's stored cells whose key is no current cell's (stale results)",
        description="List the suite's stored cells that no current cell matches (results of an "
        "older config or scoring, which reports already ignore) and, with --yes, delete them. "
        "Run `hdbench results migrate` first if they may only need new keys.",
    )
    prune.add_argument("suite", help="suite name or path")
    prune.add_argument("--results-dir", type=Path, default=None, help="default results/<suite>")
    prune.add_argument("--yes", action="store_true", help="delete them (default: only list)")
    prune.set_defaults(func=_cmd_results_prune)
    status = results_sub.add_parser(
        "status",
        help="where each cell of a suite stands: finished, running, failed, pruned, not run",
        description="One line per cell of the suite (from results/ alone: nothing is computed): "
        "finished, running (or killed mid-run: a rerun resumes it), failed (with its error), "
        "pruned (by a sweep), copyable from another suite's finished cell (`hdbench run "
        "--reuse-only`), or not run; then the counts.",
    )
    status.add_argument("suite", help="suite name or path")
    status.add_argument("--results-dir", type=Path, default=None, help="default results/<suite>")
    status.set_defaults(func=_cmd_results_status)
    apply = results_sub.add_parser(
        "apply-selection",
        help="write a select suite's choices into the suites that report with them",
        description="Read the choices of a suite with a `select` figure (e.g. gym_guide_select: "
        "the guide scale per dataset and planner) from its results, and set them as per-env "
        "overrides of every baseline of that planner in each `used_by` suite, rewriting only "
        "those baselines' lines. tests/test_committed.py checks the suites hold exactly these.",
    )
    apply.add_argument("suite", help="the select suite's name or path")
    apply.add_argument("--results-dir", type=Path, default=None, help="default results/<suite>")
    apply.add_argument("--dry-run", action="store_true", help="list the changes, write nothing")
    apply.set_defaults(func=_cmd_results_apply_selection)
    verr = results_sub.add_parser(
        "value-errors",
        help="store J's per-window held-out errors for finished cells that lack them",
        description="Only suites with a `guidance` figure's `lower:` pairs keep J's held-out "
        "errors (results/<suite>/value_errors/): Table 4 pairs two planners' J on these windows "
        "for its interval. Their cells store them as they train, and a cell copied from a suite "
        "that keeps none scores them when its data is here. For the rest (older cells, copies "
        "made where the data was not), score them from the trained models in the model store "
        "(only loaded, under shared locks; nothing is trained, no record or episode changes), "
        "after checking the models reproduce the loss the record holds.",
    )
    verr.add_argument("suite", help="suite name or path")
    verr.add_argument("--results-dir", type=Path, default=None, help="default results/<suite>")
    verr.add_argument("--only", nargs="+", default=None, help="baseline labels (default: all)")
    verr.add_argument("--envs", nargs="+", default=None, help="envs (default: all)")
    verr.add_argument("--threads", type=int, default=None, help="torch threads")
    verr.set_defaults(func=_cmd_results_value_errors)
    _add_harness_commands(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    from hdbench.errors import HdbenchError

    try:
        return args.func(args)
    except HdbenchError as err:
        # User-facing errors are one clear message, never a traceback.
        print(f"hdbench: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        # A read-only folder, a full disk, a file removed under us: the system's words, the
        # path, and what to do, not a traceback.
        print(f"hdbench: error: {_os_error_line(err)}", file=sys.stderr)
        return 2


def _os_error_line(err: OSError) -> str:
    """`<path>: <strerror>` and a hint, for an OSError that reached the command line."""
    import errno

    where = next((str(f) for f in (err.filename, err.filename2) if f is not None), "")
    what = err.strerror or str(err) or type(err).__name__
    hints = {
        errno.EACCES: "check that folder's permissions (or run somewhere writable)",
        errno.EPERM: "check that folder's permissions (or run somewhere writable)",
        errno.EROFS: "the file system is read-only; run where you can write",
        errno.ENOSPC: "free some disk space and rerun; finished cells are kept",
        errno.EDQUOT: "free some disk space and rerun; finished cells are kept",
        errno.ENOENT: "it is missing: check the path, or rerun to write it again",
    }
    hint = hints.get(err.errno or 0, "fix that and rerun; finished cells are kept")
    return f"{where + ': ' if where else ''}{what} ({hint})"


if __name__ == "__main__":
    sys.exit(main())
