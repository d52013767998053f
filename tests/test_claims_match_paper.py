"""Every claim a suite tests is one the paper's own numbers make: on each row it is tested on,
the paper's value for `better` beats its value for `worse` (a claim the paper reverses would
mark a reproduction of the paper as a failure)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hdbench.suites import load_suite

SUITES = sorted(
    p
    for p in (Path(__file__).resolve().parent.parent / "suites").glob("*.yaml")
    if p.stem != "tiers"
)


def reversed_claims(path: Path) -> list[str]:
    """'row: better > worse' for each claim whose paper values on a tested row have the other
    sign; rows where the paper lacks either value are skipped."""
    suite = load_suite(path, missing_data_ok=True).suite
    out = []
    for claim in suite.claims:
        if claim.metric != "score" and claim.paper_row is None:
            continue  # the paper's per-row values are scores, not this metric
        rows = claim.rows or [r.id for r in suite.table_rows()]
        for row in rows:
            key = claim.paper_row or row
            better, worse = (
                suite.paper_value(key, claim.better),
                suite.paper_value(key, claim.worse),
            )
            if better is None or worse is None:
                continue
            gap = better.mean - worse.mean
            if (gap < 0) != claim.lower_is_better and gap != 0:
                out.append(f"{row}: {claim.better} > {claim.worse} ({better.mean} vs {worse.mean})")
    return out


@pytest.mark.parametrize("path", SUITES, ids=[p.stem for p in SUITES])
def test_claims_have_the_papers_sign(path: Path) -> None:
    assert reversed_claims(path) == []


def test_a_reversed_claim_is_found(tmp_path: Path) -> None:
    source = Path(__file__).resolve().parent.parent / "suites" / "table7_budget32k.yaml"
    text = source.read_text().replace(
        "{better: HD-K21, worse: HD-K15}", "{better: HD-K15, worse: HD-K21}"
    )
    bad = tmp_path / "table7_budget32k.yaml"
    bad.write_text(text)
    (tmp_path / "tiers.yaml").write_text((source.parent / "tiers.yaml").read_text())
    assert reversed_claims(bad) == ["maze2d-large: HD-K15 > HD-K21 (155.8 vs 158.9)"]
