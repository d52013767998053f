"""`hdbench sweep SUITE`: an Optuna search over a suite's `sweep:` space (e.g. K and kernel size).

Each trial is one runner cell (the sweep's baseline with the trial's overrides, on the sweep's env
and seed), so trials are cached, resumable and recorded like any cell, under
`results/<suite>-sweep/`. The Optuna study lives in `sqlite:///<project root>/optuna.db` (resumed
with `load_if_exists`), its one objective named `score_mean`; each trial is logged to MLflow by
us, as a run nested under one sweep run (optuna-integration's MLflowCallback is deprecated),
holding its params, its score at every evaluation checkpoint (`score_mean` by updates) and, when
it completes, `final_score`. A trial whose K does not fit the horizon is pruned, not failed.

Trials are scored on validation episodes, never the ones the suite's tables report: their env
seeds start at `sweep.eval_seed` (default: the suite's eval_seed + 1,000,000), and a sweep whose
seeds would overlap the reported ones stops with a ConfigError before its first trial.

The study's trials are also written to `results/<suite>-sweep/trials.csv` after every trial
(`study_tables.trials_frame`), so the sweep's report renders from `results/` alone (optuna.db is
not committed) and a killed sweep leaves the trials it finished. A sweep whose storage has no
such study (a fresh clone) restores it from those files first, and continues it.

Pruning (`sweep.pruner`, default `median`). The trial's score at each evaluation checkpoint is
reported to Optuna as soon as it is evaluated (`trial.report(score_mean, step=updates)`; the
runner's `on_evaluated` callback, which makes the cell train checkpoint by checkpoint), and
`trial.should_prune()` decides whether it trains on. A pruned trial's cell stops there, recorded
`pruned` (never finished: any later run computes it again, resuming its models), and Optuna
records the trial PRUNED with `pruned_at` (updates) among its user attributes. With `pruner: none`
trials train as plain cells and their curves are reported once they finish.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd
from filelock import FileLock

from hdbench import families as family_registry
from hdbench.errors import ConfigError
from hdbench.families.base import EnvFamily
from hdbench.paths import project_root
from hdbench.results import SWEEP_TRIALS_FILE, ResultStore
from hdbench.runner import PlanFigure, PlannerFactory, Runner, RunOptions, default_results_dir
from hdbench.stats import mean_se
from hdbench.study_tables import METRIC, check_matches, export_trials, restore_study
from hdbench.suites import Baseline, Cell, LoadedSuite, expand
from hdbench.suites.schema import VALIDATION_SEED_OFFSET, SweepSpec
from hdbench.tracking import CellRun, Tracker

if TYPE_CHECKING:  # optuna is imported when a sweep runs, not with this module
    import optuna


def default_storage(root: Path | None = None) -> str:
    return f"sqlite:///{(root or project_root()).resolve() / 'optuna.db'}"


# A running trial beats every HEARTBEAT_S seconds; one silent for GRACE_S (its process was
# killed) is marked FAIL when a sweep next starts a trial, and a copy with the same choices is
# queued, so the interrupted cell resumes from its checkpoints instead of being lost.
HEARTBEAT_S = 60
GRACE_S = 180
MAX_RETRY = 3
# A space of a few categorical choices soon leads TPE to propose choices tried before. Such a
# proposal reuses the earlier trial's result and does not count towards `trials`; a sweep stops
# once every choice was tried, or after this many proposals in a row repeated one.
MAX_REPEATS = 20
# Trials whose choices a new trial does not run again: their result stands, or (RUNNING)
# another worker is computing it.
_TRIED = ("COMPLETE", "PRUNED", "RUNNING")


class RepeatsRunningTrial(RuntimeError):
    """The proposal repeats a trial another worker is running: this one fails at once."""


def open_storage(url: str) -> optuna.storages.BaseStorage | str:
    """The study's storage: a database URL gets heartbeats and retries of killed trials (see
    HEARTBEAT_S); other storages are passed to Optuna as they are."""
    import optuna

    if not url.startswith(("sqlite:", "postgresql", "mysql")):
        return url
    with warnings.catch_warnings():  # heartbeats are flagged experimental; they are the point
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        retry = optuna.storages.RetryHeartbeatStaleTrialCallback(max_retry=MAX_RETRY)
        return optuna.storages.RDBStorage(
            url,
            heartbeat_interval=HEARTBEAT_S,
            grace_period=GRACE_S,
            heartbeat_stale_trial_callback=retry,
        )


def worker_seed(loaded: LoadedSuite, worker: int) -> int:
    """The TPE sampler seed of parallel worker `worker` (0, 1, ...) on one study: distinct per
    worker, so workers started together do not propose the same trials in lockstep."""
    return (loaded.suite.sweep.seed if loaded.suite.sweep else 0) + 1000 * (worker + 1)


def study_name(loaded: LoadedSuite) -> str:
    return f"{loaded.name}-sweep"


def make_pruner(spec: SweepSpec) -> optuna.pruners.BasePruner:
    """The Optuna pruner the sweep's `pruner` names. Its warm-up is left to the objective,
    which knows each trial's budget (`prune_warmup` is a fraction of it, steps are updates)."""
    import optuna

    if spec.pruner == "none":
        return optuna.pruners.NopPruner()
    return optuna.pruners.MedianPruner(n_startup_trials=spec.prune_startup_trials, n_warmup_steps=0)


def validation_seed(loaded: LoadedSuite) -> int:
    """The first env seed of the trials' evaluation episodes (see `SweepSpec.eval_seed`)."""
    spec = loaded.suite.sweep
    assert spec is not None
    return spec.validation_seed(loaded.suite.eval_seed)


def check_validation_seeds(loaded: LoadedSuite) -> None:
    """ConfigError when the trials' episode seeds overlap the suite's reported ones: a config
    chosen on the episodes it is then reported on would be scored optimistically. (Trials run
    as many episodes as the suite's cells.)"""
    first, n = loaded.suite.eval_seed, max((c.episodes for c in expand(loaded)), default=0)
    start = validation_seed(loaded)
    if start < first + n and first < start + n:
        raise ConfigError(
            f"{loaded.path}: key sweep.eval_seed: {start} makes the trials' episodes (env seeds "
            f"{start}..{start + n - 1}) overlap the suite's reported ones "
            f"({first}..{first + n - 1}); pick a seed outside them, or leave it unset "
            f"(default {loaded.suite.eval_seed + VALIDATION_SEED_OFFSET:,})"
        )


def _trial_suite(loaded: LoadedSuite, overrides: dict[str, Any]) -> LoadedSuite:
    """The sweep's baseline with `overrides`, alone on the sweep's env and seed."""
    spec = loaded.suite.sweep
    assert spec is not None
    base = next(b for b in loaded.suite.baselines if b.label == spec.baseline)
    tag = ",".join(f"{k}={v}" for k, v in sorted(overrides.items()))
    baseline = Baseline(
        label=f"{base.label}[{tag}]",
        planner=base.planner,
        overrides={**base.overrides, **overrides},
    )
    suite = loaded.suite.model_copy(
        update=dict(
            name=f"{loaded.name}-sweep",
            eval_seed=validation_seed(loaded),
            envs=[spec.env],
            seeds=[spec.seed],
            baselines=[baseline],
            references=[],
            rows=None,
            paper={},
            claims=[],
            figures=[],
        )
    )
    return loaded.model_copy(update={"suite": suite})


def run_sweep(
    loaded: LoadedSuite,
    *,
    options: RunOptions | None = None,
    trials: int | None = None,
    storage: str | None = None,
    tracker: Tracker | None = None,
    families: Mapping[str, EnvFamily] | None = None,
    planner_factory: PlannerFactory | None = None,
    plan_figure: PlanFigure | None = None,
    results_dir: Path | None = None,
    model_root: Path | None = None,
    progress: bool = True,
    sampler_seed: int | None = None,
    echo: Callable[[str], None] = print,
) -> optuna.Study:
    """Run (or continue) the suite's sweep; returns the optuna Study. Objective (`score_mean`):
    mean normalised score at the full budget over the cell's evaluation episodes (maximised);
    the score at every evaluation checkpoint is reported on the way, for the suite's pruner
    (module docstring). `trials` counts new choices: a proposal that repeats a tried one reuses
    its result (`repeat_of`) and the sweep asks again (see MAX_REPEATS). `options` go to each
    trial's runner (e.g. `force` retrains and re-evaluates each trial's cell, `reeval`
    re-evaluates it); a trial is one cell, so the options' cell selection does not apply."""
    import optuna

    spec = loaded.suite.sweep
    if spec is None:
        raise ConfigError(f"{loaded.path}: no `sweep:` section; add baseline, env, space, trials")
    check_validation_seeds(loaded)
    options = options or RunOptions()
    if options.reuse_only or options.train_only:
        raise ConfigError("a sweep trial needs a result: reuse_only and train_only do not apply")
    # Each trial suite is one cell: the suite's cell selection would only drop it.
    trial_options = options.replace(only=None, seeds=None, envs=None)
    tracker = tracker or Tracker()
    # One family instance for every trial, so its simulators are built once and closed at the end.
    family = family_registry.env_spec(spec.env).family
    shared = dict(families or {})
    created = family not in shared
    if created:
        shared[family] = family_registry.create(family)
    results_dir = results_dir or default_results_dir(f"{loaded.name}-sweep")
    store = ResultStore(results_dir)
    sweep_run = tracker.start_run(
        f"{loaded.name}-sweep",
        run_name=f"sweep {spec.baseline} on {spec.env}",
        tags={
            "hdbench.role": "sweep",
            "hdbench.suite": loaded.name,
            "hdbench.tier": loaded.suite.tier,
        },
    )
    sweep_run.log_params({f"space.{k}": v for k, v in spec.space.items()})

    proposal: dict[str, bool] = {}

    def objective(trial: optuna.Trial) -> float:
        overrides = {k: trial.suggest_categorical(k, list(v)) for k, v in spec.space.items()}
        earlier = repeated_trial(trial.study.get_trials(deepcopy=False), trial.number, overrides)
        proposal["repeat"] = earlier is not None
        if earlier is not None:
            return _repeat(trial, earlier)
        try:
            trial_loaded = _trial_suite(loaded, overrides)
            cells = expand(trial_loaded)
        except ConfigError as err:
            trial.set_user_attr("pruned_because", str(err))
            raise optuna.TrialPruned(str(err)) from None
        cell = cells[0]
        trial.set_user_attr("cell_key", cell.key)
        child = tracker.start_child(
            sweep_run,
            run_name=f"trial {trial.number}",
            tags={"hdbench.role": "trial", "hdbench.cell_key": cell.key},
        )
        child.log_params({**overrides, "trial": trial.number})
        curve: dict[int, float] = {}

        def on_evaluated(evaluated: Cell, updates: int, episodes: pd.DataFrame) -> bool:
            _report(trial, child, curve, updates, episodes)
            budget = evaluated.config.train_steps if evaluated.config is not None else 0
            # Judged only past the warm-up, and never at the full budget: nothing is left to
            # save there, and the finished result is worth keeping.
            if updates < spec.prune_warmup * budget or updates >= budget:
                return False
            return trial.should_prune()

        runner = Runner(
            trial_loaded,
            trial_options,
            results_dir=results_dir,
            model_root=model_root,
            tracker=tracker,
            families=shared,
            planner_factory=planner_factory,
            plan_figure=plan_figure,
            progress=progress,
            # Without a pruner the cell runs as a plain cell, in one fit to its budget.
            on_evaluated=None if spec.pruner == "none" else on_evaluated,
            mlflow_parent=child.run_id or None,
        )
        runner.run()  # the trial suite is this one cell: skipped if finished, else run
        # The cell the run computed: at another precision than the recipe's, a key of its own.
        computed = runner.at_precision(cell)
        if computed.key != cell.key:
            cell = computed
            trial.set_user_attr("cell_key", cell.key)
            child.set_tags({"hdbench.cell_key": cell.key})
        record = store.record(cell.key)
        assert record is not None  # run() leaves a record for every cell it computes
        child.set_tags({"hdbench.cell_run_id": record.get("mlflow_run_id", "")})
        if record["status"] == "pruned":
            at = int(record["pruned_at"])
            trial.set_user_attr("pruned_at", at)
            child.set_tags({"hdbench.trial_state": "PRUNED", "hdbench.pruned_at": at})
            child.end("KILLED")
            raise optuna.TrialPruned(f"pruned at {at} updates: {curve.get(at, float('nan')):.1f}")
        if record["status"] != "finished":
            child.set_tags(
                {"hdbench.trial_state": "FAILED", "hdbench.error": record["error"][:5000]}
            )
            child.end("FAILED")
            raise RuntimeError(f"trial {trial.number} failed: {record['error']}")
        eps = store.episodes(cell.key)
        # A cell finished earlier (cached, copied, or with `pruner: none`) reported nothing yet:
        # its whole curve goes to Optuna now, so later trials are compared with it.
        for updates, episodes in eps.groupby("updates", sort=True):
            if int(updates) not in curve:
                _report(trial, child, curve, int(updates), episodes)
        last = int(eps["updates"].max())
        value = curve[last]
        child.log_metric("final_score", value, last)
        child.set_tags({"hdbench.trial_state": "COMPLETE"})
        child.end("FINISHED")
        sweep_run.log_metric("trial_score", value, trial.number)
        return value

    def export(study: optuna.Study, _trial: optuna.trial.FrozenTrial) -> None:
        export_trials(study, spec.space, results_dir)

    study = optuna.create_study(
        study_name=study_name(loaded),
        storage=open_storage(storage or default_storage()),
        load_if_exists=True,
        direction="maximize",
        # Parallel workers on one study pass distinct seeds, so they do not propose in lockstep.
        sampler=optuna.samplers.TPESampler(
            seed=spec.seed if sampler_seed is None else sampler_seed
        ),
        pruner=make_pruner(spec),
    )
    # A storage whose study is not the one the committed tables hold would overwrite them.
    check_matches(study, spec.space, results_dir)
    restored = _restore_once(study, spec.space, results_dir)
    if restored:
        echo(
            f"{study.study_name}: its storage had no trials; restored {restored} from "
            f"{results_dir / SWEEP_TRIALS_FILE} (trials running at export are retried)"
        )
    # The objective's name for the dashboard; Optuna flags the call experimental, which is no
    # news to a user running a sweep.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        study.set_metric_names([METRIC])
    wanted, ran, repeats = trials or spec.trials, 0, 0
    try:
        while ran < wanted:
            if not untried(study, spec.space):
                echo(f"{study.study_name}: every choice of the space was tried; stopping")
                break
            study.optimize(objective, n_trials=1, catch=(RuntimeError,), callbacks=[export])
            if not proposal.get("repeat"):
                ran, repeats = ran + 1, 0
                continue
            repeats += 1
            if repeats >= MAX_REPEATS:
                echo(
                    f"{study.study_name}: the last {repeats} proposals all repeated tried "
                    f"choices; stopping after {ran} new trials"
                )
                break
    finally:
        if created:  # a family the caller gave is the caller's to close
            shared[family].close()
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if done:
        sweep_run.log_metric("best_score", study.best_value, len(study.trials))
        sweep_run.log_params({f"best.{k}": v for k, v in study.best_params.items()})
    sweep_run.end("FINISHED")
    return study


def _restore_once(study: optuna.Study, space: Mapping[str, Any], results_dir: Path) -> int:
    """Restore the committed trials into a study with none (see `restore_study`), under a
    lock on the results folder so workers starting together on a fresh storage restore once."""
    folder = Path(results_dir)
    if study.get_trials(deepcopy=False) or not (folder / SWEEP_TRIALS_FILE).is_file():
        return 0
    locks = folder / ".locks"  # beside the cells' locks, ignored by git
    locks.mkdir(exist_ok=True)
    with FileLock(str(locks / "restore.lock")):
        if study.get_trials(deepcopy=False):  # another worker restored it meanwhile
            return 0
        return restore_study(study, space, folder, max_retry=MAX_RETRY)


def repeated_trial(
    trials: Sequence[optuna.trial.FrozenTrial], number: int, params: Mapping[str, Any]
) -> optuna.trial.FrozenTrial | None:
    """The first trial before trial `number` with the same choices whose result stands (or is
    being computed), else None. A killed (FAIL) trial is no such trial: its retry runs."""
    for t in trials:
        if t.number < number and t.state.name in _TRIED and t.params == dict(params):
            return t
    return None


def _repeat(trial: optuna.Trial, earlier: optuna.trial.FrozenTrial) -> float:
    """Close `trial`, a repeat of `earlier`, with `earlier`'s outcome, computing nothing. It
    reports no curve: the pruner's medians are over distinct choices."""
    import optuna

    trial.set_user_attr("repeat_of", earlier.number)
    for name in ("cell_key", "pruned_at", "pruned_because"):
        if name in earlier.user_attrs:
            trial.set_user_attr(name, earlier.user_attrs[name])
    if earlier.state.name == "RUNNING":
        raise RepeatsRunningTrial(f"trial {trial.number} repeats running trial {earlier.number}")
    if earlier.state.name == "PRUNED":
        raise optuna.TrialPruned(f"repeats pruned trial {earlier.number}")
    return float(earlier.value)


def untried(study: optuna.Study, space: Mapping[str, Any]) -> int:
    """How many choices of the (categorical) space no trial has tried or is running."""
    tried = {
        tuple(sorted(t.params.items()))
        for t in study.get_trials(deepcopy=False)
        if t.state.name in _TRIED and set(t.params) == set(space)
    }
    return math.prod(len(v) for v in space.values()) - len(tried)


def _report(
    trial: optuna.Trial,
    child: CellRun,
    curve: dict[int, float],
    updates: int,
    episodes: pd.DataFrame,
) -> None:
    """One checkpoint's score to Optuna (intermediate value at step `updates`) and to the
    trial's MLflow run (the score curve), sent at once so both show a running trial."""
    value, se = mean_se(episodes["score"])
    curve[updates] = value
    trial.report(value, step=updates)
    child.log_metric(METRIC, value, updates)
    child.log_metric("score_se", se, updates)
    child.flush()
