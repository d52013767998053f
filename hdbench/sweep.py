"""`hdbench sweep SUITE`: an Optuna search over a suite's `sweep:` space (e.g. K and kernel size).

Each trial is one runner cell (the sweep's baseline with the trial's overrides, on the sweep's env
and seed), so trials are cached, resumable and recorded like any cell, under
`results/<suite>-sweep/`. The Optuna study lives in `sqlite:///<project root>/optuna.db` (resumed
with `load_if_exists`); each trial is logged to MLflow by us, as a run nested under one sweep run
(optuna-integration's MLflowCallback is deprecated). A trial whose K does not fit the horizon is
pruned, not failed.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from hdbench import families as family_registry
from hdbench.errors import ConfigError
from hdbench.families.base import EnvFamily
from hdbench.paths import project_root
from hdbench.results import ResultStore
from hdbench.runner import PlannerFactory, Runner, default_results_dir
from hdbench.stats import mean_se
from hdbench.suites import Baseline, LoadedSuite, expand
from hdbench.tracking import Tracker


def default_storage(root: Path | None = None) -> str:
    return f"sqlite:///{(root or project_root()).resolve() / 'optuna.db'}"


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
    trials: int | None = None,
    storage: str | None = None,
    tracker: Tracker | None = None,
    families: Mapping[str, EnvFamily] | None = None,
    planner_factory: PlannerFactory | None = None,
    results_dir: Path | None = None,
    model_root: Path | None = None,
    progress: bool = True,
    force: bool = False,
    reeval: bool = False,
    sampler_seed: int | None = None,
):
    """Run (or continue) the suite's sweep; returns the optuna Study. Objective: mean normalised
    score at the full budget over the cell's evaluation episodes (maximised). `force` retrains
    and re-evaluates each trial's cell, `reeval` re-evaluates it (the runner's meanings)."""
    import optuna

    spec = loaded.suite.sweep
    if spec is None:
        raise ConfigError(f"{loaded.path}: no `sweep:` section; add baseline, env, space, trials")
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

    def objective(trial: optuna.Trial) -> float:
        overrides = {k: trial.suggest_categorical(k, list(v)) for k, v in spec.space.items()}
        try:
            trial_loaded = _trial_suite(loaded, overrides)
            cells = expand(trial_loaded)
        except ConfigError as err:
            trial.set_user_attr("pruned_because", str(err))
            raise optuna.TrialPruned(str(err)) from None
        cell = cells[0]
        runner = Runner(
            trial_loaded,
            results_dir=results_dir,
            model_root=model_root,
            tracker=tracker,
            families=shared,
            planner_factory=planner_factory,
            progress=progress,
            force=force,
            reeval=reeval,
        )
        runner.run()  # the trial suite is this one cell: skipped if finished, else run
        record = store.record(cell.key)
        child = tracker.start_child(
            sweep_run,
            run_name=f"trial {trial.number}",
            tags={
                "hdbench.role": "trial",
                "hdbench.cell_key": cell.key,
                "hdbench.cell_run_id": record.get("mlflow_run_id", ""),
            },
        )
        child.log_params({**overrides, "trial": trial.number})
        if record["status"] != "finished":
            child.set_tags({"hdbench.error": record["error"][:5000]})
            child.end("FAILED")
            raise RuntimeError(f"trial {trial.number} failed: {record['error']}")
        eps = store.episodes(cell.key)
        final = eps[eps["updates"] == eps["updates"].max()]
        value, se = mean_se(final["score"])
        child.log_metric("score_mean", value, int(final["updates"].iloc[0]))
        child.log_metric("score_se", se, int(final["updates"].iloc[0]))
        child.end("FINISHED")
        sweep_run.log_metric("trial_score", value, trial.number)
        return value

    study = optuna.create_study(
        study_name=f"{loaded.name}-sweep",
        storage=storage or default_storage(),
        load_if_exists=True,
        direction="maximize",
        # Parallel workers on one study pass distinct seeds, so they do not propose in lockstep.
        sampler=optuna.samplers.TPESampler(
            seed=spec.seed if sampler_seed is None else sampler_seed
        ),
    )
    try:
        study.optimize(objective, n_trials=trials or spec.trials, catch=(RuntimeError,))
    finally:
        if created:  # a family the caller gave is the caller's to close
            shared[family].close()
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if done:
        sweep_run.log_metric("best_score", study.best_value, len(study.trials))
        sweep_run.log_params({f"best.{k}": v for k, v in study.best_params.items()})
    sweep_run.end("FINISHED")
    return study
