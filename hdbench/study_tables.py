"""A sweep's Optuna study as the tables committed under `results/<suite>-sweep/`, and back.

`export_trials` writes the study after every trial: `trials.csv` (one row per trial, see
`trials_frame`) and `trial_curves.csv` (every trial's score at each evaluation checkpoint). The
report renders from them alone, since optuna.db is not committed.

`restore_study` reads them back into an empty study: a fresh clone, or a machine that lost its
optuna.db, continues the committed sweep (its sampler sees the trials already scored, and the
next export keeps their rows) instead of starting a new study that would overwrite them. A
trial that was running at export belonged to a process that is gone: it is restored as failed
and retried with its choices, as Optuna's heartbeat retry does for a killed trial.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from hdbench.errors import ConfigError
from hdbench.results import KEY_DTYPES, SWEEP_CURVES_FILE, SWEEP_TRIALS_FILE

if TYPE_CHECKING:  # optuna is imported when a sweep runs, not with this module
    import optuna

# The study's objective, as the dashboard names it: a trial's mean normalised score.
METRIC = "score_mean"
# WAITING: enqueued, or a retry queued when the study was exported; it stays queued.
_STATES = ("COMPLETE", "PRUNED", "FAIL", "RUNNING", "WAITING")


def _repeat_of(trials: Sequence[optuna.trial.FrozenTrial], t: optuna.trial.FrozenTrial) -> Any:
    """The trial `t` repeats: its `repeat_of` attribute, or for a trial of a sweep from before
    that attribute, an earlier trial with the same choices, state and value (a proposal that
    found the earlier one's cell finished)."""
    if "repeat_of" in t.user_attrs:
        return t.user_attrs["repeat_of"]
    if t.state.name not in ("COMPLETE", "PRUNED"):
        return None
    for e in trials:
        if e.number < t.number and e.params == t.params and e.state == t.state:
            if e.value == t.value and "repeat_of" not in e.user_attrs:
                return e.number
    return None


def trials_frame(study: optuna.Study, space: Mapping[str, Any]) -> pd.DataFrame:
    """One row per trial: `trial`, `state` (COMPLETE / PRUNED / FAIL / RUNNING), one column per
    space field (the trial's choice), `value` (the objective, completed trials only),
    `pruned_at` (updates, for a trial stopped at a checkpoint), `pruned_because` (a trial that
    could not run, e.g. K does not fit the horizon) and `cell_key` (its cell under
    `results/<suite>-sweep/`), `retry_of` (the killed trial this one re-runs) and `repeat_of`
    (the earlier trial whose choices and result this proposal repeated)."""
    import optuna

    retried = optuna.storages.RetryHeartbeatStaleTrialCallback.retried_trial_number
    rows = []
    every = study.get_trials(deepcopy=False)
    for t in every:
        attrs = t.user_attrs
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            retry_of = retried(t)
        rows.append(
            {
                "trial": t.number,
                "state": t.state.name,
                **{k: t.params.get(k) for k in space},
                "value": t.value,
                "pruned_at": attrs.get("pruned_at"),
                "pruned_because": attrs.get("pruned_because", ""),
                "cell_key": attrs.get("cell_key", ""),
                "retry_of": retry_of,
                "repeat_of": _repeat_of(every, t),
            }
        )
    columns = [
        "trial",
        *["state", *space, "value", "pruned_at", "pruned_because", "cell_key", "retry_of"],
        "repeat_of",
    ]
    return pd.DataFrame(rows, columns=columns)


def curves_frame(study: optuna.Study) -> pd.DataFrame:
    """Every trial's intermediate values: columns `trial`, `updates`, `score_mean`."""
    rows = [
        {"trial": t.number, "updates": int(step), METRIC: value}
        for t in study.trials
        for step, value in sorted(t.intermediate_values.items())
    ]
    return pd.DataFrame(rows, columns=["trial", "updates", METRIC])


def export_trials(study: optuna.Study, space: Mapping[str, Any], results_dir: Path) -> Path:
    """Write `trials_frame` to `results_dir/trials.csv` and `curves_frame` to
    `trial_curves.csv` beside it (each atomically); returns the trials file's path."""
    folder = Path(results_dir)
    folder.mkdir(parents=True, exist_ok=True)
    for name, frame in (
        (SWEEP_TRIALS_FILE, trials_frame(study, space)),
        (SWEEP_CURVES_FILE, curves_frame(study)),
    ):
        # Ray workers of one study export side by side: each writes its own temporary file.
        tmp = folder / f"{name}.{os.getpid()}.tmp"
        frame.to_csv(tmp, index=False)
        tmp.replace(folder / name)
    return folder / SWEEP_TRIALS_FILE


def _choice(path: Path, row: pd.Series, field: str, choices: Sequence[Any]) -> Any:
    """The element of `choices` that the CSV cell holds (CSV reads 8 as 8 or 8.0, and every
    choice as text when a column mixes types)."""
    raw = row[field]
    for choice in choices:
        if choice == raw or str(choice) == str(raw):
            return choice
    raise ConfigError(
        f"{path}: trial {int(row['trial'])} has {field} = {raw!r}, not among the suite's "
        f"sweep.space.{field} {list(choices)}; the study can only be restored into the space it "
        "ran in (move the file aside to start a new study)"
    )


def _number(value: Any) -> int | None:
    return None if pd.isna(value) else int(value)


def _read_rows(path: Path, space: Mapping[str, Any]) -> pd.DataFrame:
    """trials.csv, checked to be an export of a study over `space` (ConfigError if not)."""
    rows = pd.read_csv(path, keep_default_na=False, na_values=[""], dtype=KEY_DTYPES)
    missing = {"trial", "state", *space} - set(rows.columns)
    if missing:
        raise ConfigError(
            f"{path}: no column {sorted(missing)}; a sweep's trials file holds trial, state and "
            f"one column per sweep.space field ({', '.join(space)})"
        )
    if list(rows["trial"]) != list(range(len(rows))):
        raise ConfigError(f"{path}: key trial: the rows must number the trials 0, 1, 2, ...")
    bad = sorted(set(rows["state"]) - set(_STATES))
    if bad:
        raise ConfigError(f"{path}: key state: {bad} not among {list(_STATES)}")
    return rows


def _params(path: Path, row: pd.Series, space: Mapping[str, Any]) -> dict[str, Any]:
    """A row's choices, as the space's own values (a field left empty was never suggested)."""
    return {k: _choice(path, row, k, space[k]) for k in space if not pd.isna(row[k])}


def check_matches(study: optuna.Study, space: Mapping[str, Any], results_dir: Path) -> None:
    """ConfigError when `results_dir/trials.csv` holds trials that `study` lacks, or other
    choices under the same numbers: it was exported from another study (e.g. a colleague's,
    pulled), and the next export would overwrite those rows. A study none of whose trials has
    started (only enqueued ones, or none: then it is restored from the file) is not checked."""
    import optuna

    path = Path(results_dir) / SWEEP_TRIALS_FILE
    waiting = optuna.trial.TrialState.WAITING
    # All of them, numbers and queued ones included: the file may hold queued rows too.
    trials = study.get_trials(deepcopy=False)
    if all(t.state == waiting for t in trials) or not path.is_file():
        return
    rows = _read_rows(path, space)
    fix = (
        "move the storage's study aside to continue from the file (it is restored from it), "
        "or the file aside to continue the storage's study"
    )
    if len(rows) > len(trials):
        raise ConfigError(
            f"{path}: {len(rows)} trials, but study {study.study_name!r} in its storage has "
            f"{len(trials)}: the file comes from another study, and exporting this one would "
            f"overwrite it; {fix}"
        )
    for (_, row), trial in zip(rows.iterrows(), trials, strict=False):
        params = _params(path, row, space)
        if params != trial.params:
            raise ConfigError(
                f"{path}: trial {int(row['trial'])} has {params}, study {study.study_name!r} "
                f"in its storage has {trial.params}: the file comes from another study; {fix}"
            )


def restore_study(
    study: optuna.Study,
    space: Mapping[str, Any],
    results_dir: Path,
    max_retry: int | None = None,
) -> int:
    """Add the trials of `results_dir/trials.csv` (with their curves from `trial_curves.csv`)
    to `study`, which must have none, keeping their numbers, choices, states, values and
    attributes; a trial running at export is added failed, then retried (a waiting trial with
    its choices) unless it was retried `max_retry` times already.
    -> how many trials were restored (0 without a trials file).
    ConfigError for a file that is not an export of a study over `space`."""
    import optuna
    from optuna.distributions import CategoricalDistribution

    path = Path(results_dir) / SWEEP_TRIALS_FILE
    if not path.is_file():
        return 0
    if study.get_trials(deepcopy=False):
        raise ValueError(f"restore_study needs an empty study; {study.study_name} has trials")
    trials = _read_rows(path, space)
    curves_path = path.with_name(SWEEP_CURVES_FILE)
    curves = pd.read_csv(curves_path) if curves_path.is_file() else pd.DataFrame()
    by_trial = {
        int(n): {int(u): float(v) for u, v in zip(g["updates"], g[METRIC], strict=True)}
        for n, g in (curves.groupby("trial") if len(curves) else [])
    }
    distributions = {k: CategoricalDistribution(list(v)) for k, v in space.items()}
    state = optuna.trial.TrialState
    # (number, trial): a created trial is numbered only once the study stores it.
    retries: list[tuple[int, optuna.trial.FrozenTrial]] = []
    built: list[optuna.trial.FrozenTrial] = []
    for _, row in trials.iterrows():
        number = int(row["trial"])
        params = _params(path, row, space)
        user_attrs: dict[str, Any] = {}
        for name, read in (("cell_key", str), ("pruned_because", str), ("pruned_at", int)):
            if name in row and not pd.isna(row[name]) and row[name] != "":
                user_attrs[name] = read(row[name])
        if _number(row.get("repeat_of")) is not None:
            user_attrs["repeat_of"] = _number(row["repeat_of"])
        system_attrs: dict[str, Any] = {}
        first = _number(row.get("retry_of"))
        if first is not None:
            retried = (trials["retry_of"] == first) & (trials["trial"] < number)
            earlier = trials.loc[retried, "trial"]
            system_attrs = {"failed_trial": first, "retry_history": [first, *map(int, earlier)]}
        value = row.get("value")
        has_value = row["state"] in ("COMPLETE", "PRUNED") and not pd.isna(value)
        restored = optuna.trial.create_trial(
            state=state.FAIL if row["state"] == "RUNNING" else state[row["state"]],
            value=float(value) if has_value else None,
            params=params,
            distributions={k: distributions[k] for k in params},
            user_attrs=user_attrs,
            system_attrs=system_attrs,
            intermediate_values=by_trial.get(number, {}),
        )
        built.append(restored)
        if row["state"] == "RUNNING":
            retries.append((number, restored))
    # Added only once every row was read: a bad row leaves the study as it was.
    for restored in built:
        study.add_trial(restored)
    for number, killed in retries:
        # What optuna.storages.RetryHeartbeatStaleTrialCallback adds for a killed trial.
        first = killed.system_attrs.get("failed_trial", number)
        history = [*killed.system_attrs.get("retry_history", []), number]
        if max_retry is not None and len(history) > max_retry:
            continue
        study.add_trial(
            optuna.trial.create_trial(
                state=state.WAITING,
                params=killed.params,
                distributions=killed.distributions,
                user_attrs={k: v for k, v in killed.user_attrs.items() if k != "repeat_of"},
                system_attrs={"failed_trial": first, "retry_history": history},
            )
        )
    return len(trials)
