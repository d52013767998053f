"""Verdicts carry size: the Markdown says the ordering was reproduced, shows the paper's
difference beside ours, and flags a side scoring under half the paper's value; claims.csv keeps
its verdict values (the index, the demo and the summaries match them)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hdbench.report import claims as claims_mod
from hdbench.suites import load_suite

FIXTURES = Path(__file__).parent / "fixtures"
# The fake suite's paper values on maze2d-umaze (multi2d-umaze has none).
PAPER = {"Diffuser": 113.9, "HD": 128.4}


def _final(hd: float, diffuser: float) -> pd.DataFrame:
    """Final-budget episodes of the fake suite: 12 per (column, env) around the given means,
    paired on (seed, env seed), HD ahead of Diffuser on every episode."""
    rng = np.random.default_rng(0)
    rows = []
    for env in ("maze2d-umaze", "multi2d-umaze"):
        noise = rng.normal(0, 1, 12)
        for label, mean in (("HD", hd), ("Diffuser", diffuser)):
            for i, e in enumerate(noise):
                rows.append(
                    {
                        "label": label,
                        "env": env,
                        "seed": i % 2,
                        "eval_episode_seed": i,
                        "score": mean + e,
                    }
                )
    return pd.DataFrame(rows)


def _claims(hd: float, diffuser: float) -> pd.DataFrame:
    loaded = load_suite(FIXTURES / "fake_suite.yaml")
    return claims_mod.claims_table(loaded, _final(hd, diffuser))


def _row(table: pd.DataFrame, row: str) -> pd.Series:
    return table[table["row"] == row].iloc[0]


@pytest.mark.parametrize(
    ("hd", "diffuser", "flagged"),
    [
        (128.0, 110.0, []),  # both near the paper
        (80.0, 60.0, []),  # both at or above half of the paper's value
        (60.0, 40.0, ["HD", "Diffuser"]),  # both under half
        (120.0, 40.0, ["Diffuser"]),  # one side under half
    ],
)
def test_flag_appears_exactly_when_a_side_is_under_half_the_paper(hd, diffuser, flagged):
    level = _row(_claims(hd, diffuser), "maze2d-umaze")["level"]
    for label in ("HD", "Diffuser"):
        mean = hd if label == "HD" else diffuser
        assert (label in level) == (label in flagged), (label, level)
        assert (mean < claims_mod.FAR_BELOW * PAPER[label]) == (label in flagged)
    assert level.startswith("far below the paper's level (") == bool(flagged)


def test_no_flag_where_the_paper_has_no_value():
    # multi2d-umaze has no paper values in the fake suite: scores near 0 raise no flag.
    assert _row(_claims(2.0, 1.0), "multi2d-umaze")["level"] == ""


def test_flag_names_ours_beside_the_papers_value():
    level = _row(_claims(120.0, 40.0), "maze2d-umaze")["level"]
    assert level == "far below the paper's level (Diffuser 40.0 vs the paper's 113.9)"


def test_level_flag_reads_a_score_table_and_the_boundary_is_not_flagged():
    scores = pd.DataFrame(
        {
            "row": ["r", "r", "r"],
            "column": ["A", "B", "C"],
            "mean": [50.0, 49.9, 1.0],
            "paper_mean": [100.0, 100.0, float("nan")],
        }
    )
    assert claims_mod.level_flag(scores, "r", ["A"]) == ""  # exactly half: not under it
    assert claims_mod.level_flag(scores, "r", ["B", "C"]) == (
        "far below the paper's level (B 49.9 vs the paper's 100.0)"
    )
    assert claims_mod.level_flag(scores, "other", ["A", "B"]) == ""


def test_markdown_says_ordering_reproduced_and_csv_keeps_the_verdict():
    table = _claims(60.0, 40.0)
    row = _row(table, "maze2d-umaze")
    assert row["verdict"] == "reproduced"  # the csv's value, unchanged
    assert set(table["verdict"]) <= set(claims_mod.VERDICTS)
    md = claims_mod.to_markdown(table)
    line = next(x for x in md.splitlines() if x.startswith(f"| {row['row_label']} |"))
    cells = [c.strip() for c in line.strip("|").split("|")]
    header = [c.strip() for c in md.splitlines()[0].strip("|").split("|")]
    by = dict(zip(header, cells, strict=True))
    assert by["Verdict"] == "ordering reproduced"
    assert by["Paper: difference"] == "+14.5"
    # Our difference sits beside the paper's.
    assert header.index("Paper: difference") == header.index("Ours: difference [95% CI]") + 1
    assert by["Level"].startswith("far below the paper's level (HD 60.")


def test_markdown_reads_a_claims_csv_without_flags(tmp_path):
    # claims.csv stores '' as an empty field, which pandas reads back as NaN.
    path = tmp_path / "claims.csv"
    _claims(128.0, 110.0).to_csv(path, index=False)
    md = claims_mod.to_markdown(pd.read_csv(path))
    assert "nan" not in md and "| ordering reproduced |  |" in md


def test_verdict_words():
    assert claims_mod.verdict_text("reproduced") == "ordering reproduced"
    assert claims_mod.verdict_text("not reproduced") == "ordering not reproduced"
    assert claims_mod.verdict_text("inconclusive") == "inconclusive"
    assert claims_mod.verdict_text("missing") == "missing"


@pytest.mark.parametrize(
    ("hd", "diffuser", "flagged"), [(128.0, 110.0, False), (120.0, 40.0, True), (60.0, 40.0, True)]
)
def test_demo_flags_the_sides_the_report_flags(hd, diffuser, flagged):
    # The demo's verdict line, fed what a report writes (table.csv's scores, claims.csv's row),
    # carries the report's level flag word for word, and the rule beside it; nothing else.
    from hdbench import demo
    from hdbench.report.tables import score_table

    loaded = load_suite(FIXTURES / "fake_suite.yaml")
    final = _final(hd, diffuser)
    row = _row(claims_mod.claims_table(loaded, final), "maze2d-umaze")
    line = demo._verdict_line(row, score_table(loaded, final))
    assert bool(row["level"]) == flagged
    assert line.startswith("HD > Diffuser: +") and "(paper: +14.5)" in line
    if row["level"]:
        assert line.endswith(f"; {row['level']}: under 50% of it")
    else:
        assert "far below" not in line and line.endswith("(paper: +14.5)")


def test_a_claim_skips_rows_a_sides_envs_leave_out_and_keeps_missing_ones(tmp_path):
    """HD limited to maze2d-umaze by `envs:` has no claim on multi2d-umaze (it can never have
    cells there); unlimited, the same row with no HD episodes reads `missing`."""
    text = (FIXTURES / "fake_suite.yaml").read_text()
    limited = text.replace(
        "{label: HD, planner: hd,", "{label: HD, planner: hd, envs: [maze2d-umaze],"
    )
    assert limited != text
    (tmp_path / "fake.yaml").write_text(limited)
    final = _final(120.0, 100.0)
    table = claims_mod.claims_table(load_suite(tmp_path / "fake.yaml"), final)
    assert list(table["row"]) == ["maze2d-umaze"]
    assert _row(table, "maze2d-umaze")["verdict"] == "reproduced"

    no_hd_there = final[~((final["label"] == "HD") & (final["env"] == "multi2d-umaze"))]
    table = claims_mod.claims_table(load_suite(FIXTURES / "fake_suite.yaml"), no_hd_there)
    assert _row(table, "multi2d-umaze")["verdict"] == "missing"
