"""How the finished cells were trained, beside the paper's recipe: the config fields that differ
from the paper tier's, and the datasets the cells trained on."""

from __future__ import annotations

import pandas as pd

from hdbench import families
from hdbench.report.tables import Selection
from hdbench.suites import LoadedSuite, resolve_config


def recipe_differences(loaded: LoadedSuite) -> pd.DataFrame:
    """Per baseline and env group: every config field whose value differs from the paper
    tier's."""
    if loaded.suite.tier == "paper":
        return pd.DataFrame()
    paper = loaded.model_copy(update={"suite": loaded.suite.model_copy(update={"tier": "paper"})})
    rows = []
    seen = set()
    for baseline in loaded.suite.baselines:
        for env in loaded.suite.envs:
            group = families.env_spec(env).group
            if (baseline.label, group) in seen:
                continue
            seen.add((baseline.label, group))
            ours = resolve_config(loaded, baseline, env, 0).model_dump()
            theirs = resolve_config(paper, baseline, env, 0).model_dump()
            for key in ours:
                if ours[key] != theirs[key]:
                    rows.append(
                        {
                            "baseline": baseline.label,
                            "group": group,
                            "field": key,
                            "ours": ours[key],
                            "paper recipe": theirs[key],
                        }
                    )
    return pd.DataFrame(rows)


def data_table(sel: Selection) -> pd.DataFrame:
    """One row per dataset the finished cells trained on, with the summary its family gave
    (`DatasetInfo.summary`, stored in each cell's record); empty when no record has one."""
    if "dataset_summary" not in sel.records.columns:
        return pd.DataFrame()
    rows = {}
    for rec in sel.records.itertuples():
        summary = getattr(rec, "dataset_summary", None)
        if isinstance(summary, dict) and rec.dataset_id not in rows:
            # Structured entries (a coverage map's route counts) have sections of their own.
            flat = {k: v for k, v in summary.items() if not isinstance(v, dict | list)}
            rows[rec.dataset_id] = {"dataset": f"`{rec.dataset_id}`", **flat}
    return pd.DataFrame([rows[k] for k in sorted(rows)])


def compact(df: pd.DataFrame) -> pd.DataFrame:
    """Rows of identical fields collapse: one line per (baseline, field) listing its groups."""
    if df.empty:
        return df
    df = df.assign(ours=df["ours"].astype(str), **{"paper recipe": df["paper recipe"].astype(str)})
    out = (
        df.groupby(["baseline", "field", "ours", "paper recipe"], sort=False)["group"]
        .apply(lambda m: ", ".join(m))
        .reset_index()
    )
    return out[["baseline", "group", "field", "ours", "paper recipe"]]
