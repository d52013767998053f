"""Issue 44's report side: rliable's aggregates across datasets (IQM and probability of
improvement with stratified bootstrap intervals), the minimum-episodes rule for claim verdicts,
and a caveat in every Gym report."""

from __future__ import annotations

import importlib
import inspect
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import scipy.stats
from rliable import metrics

from hdbench import families
from hdbench.paths import project_root
from hdbench.report import aggregates as agg
from hdbench.report import claims as claims_mod
from hdbench.report import sections, tables
from hdbench.report.summary import caveat
from hdbench.suites import load_suite

ROOT = project_root()
ENVS = ["maze2d-umaze", "maze2d-medium", "maze2d-large"]
SUITE = """
name: agg_check
tier: smoke
envs: [maze2d-umaze, maze2d-medium, maze2d-large]
seeds: [0, 1, 2]
baselines:
  - {label: A, planner: diffuser}
  - {label: B, planner: hd}
rows:
  - {id: maze2d-umaze, envs: [maze2d-umaze]}
  - {id: maze2d-medium, envs: [maze2d-medium]}
  - {id: maze2d-large, envs: [maze2d-large]}
  - {id: all, label: All three, envs: [maze2d-umaze, maze2d-medium, maze2d-large]}
paper:
  maze2d-umaze: {A: 10, B: 20}
  maze2d-medium: {A: 30, B: 25}
  maze2d-large: {A: 5, B: 50}
  all: {A: 15, B: 31.7}
claims:
  - {better: B, worse: A}
aggregates:
  rows: [all]
  pairs: [[B, A]]
  reps: 500
  seed: 3
"""


def _suite(tmp_path: Path, extra: str = "", **replace: str):
    text = SUITE + extra
    for old, new in replace.items():
        text = text.replace(old, new)
    path = tmp_path / "agg_check.yaml"
    path.write_text(text)
    return load_suite(path)


def _final(seeds=(0, 1, 2), episodes: int = 2, drop: tuple[str, str] | None = None):
    """Final-budget episodes of the check suite with known scores: A's on env j, seed i and
    episode k is 10 j + i / 10 + k / 2 plus a small fixed wobble; B's is A's + 2 on the first
    two envs and A's - 1 on the third, so B > A on two datasets of three, episode by episode
    and run by run (a seed's runs differ by under 1)."""
    rows = []
    for j, env in enumerate(ENVS):
        for i in seeds:
            for k in range(episodes):
                a = 10 * j + i / 10 + k / 2 + ((7 * i + 3 * k + j) % 5) / 100
                for label, score in (("A", a), ("B", a + (2 if j < 2 else -1))):
                    if drop == (label, env):
                        continue
                    rows.append(
                        {
                            "label": label,
                            "env": env,
                            "seed": i,
                            "eval_episode_seed": k,
                            "episode": k,
                            "cell_key": f"{label}-{env}-{i}",
                            "score": score,
                        }
                    )
    return pd.DataFrame(rows)


# ---- the statistics: rliable's own, on a table small enough to check by hand


def test_iqm_and_improvement_of_a_known_table_are_rliables():
    scores = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 100.0], [6.0, 7.0]])
    # The middle half of 1 2 3 4 5 6 7 100 is 3 4 5 6.
    assert agg.iqm(scores, 200, 0)[0] == pytest.approx(4.5)
    assert agg.iqm(scores, 200, 0)[0] == metrics.aggregate_iqm(scores)
    x, y = np.array([[1.0, 5.0], [3.0, 6.0]]), np.array([[2.0, 1.0], [2.0, 2.0]])
    # Task 1: 1 < 2 twice, 3 > 2 twice: 0.5; task 2: every run of x above y's: 1.
    assert agg.improvement(x, y, 200, 0)[0] == pytest.approx(0.75)
    assert agg.improvement(x, y, 200, 0)[0] == metrics.probability_of_improvement(x, y)


def test_a_run_is_a_seeds_mean_over_its_episodes(tmp_path):
    final = _final()
    matrix, why = agg.run_matrix(final, "A", ENVS, "seed")
    assert why == "" and matrix.shape == (3, 3)
    expected = final[final["label"] == "A"].groupby(["seed", "env"])["score"].mean()
    for i in range(3):
        for j, env in enumerate(ENVS):
            assert matrix[i, j] == pytest.approx(expected[(i, env)])
    episodes, _ = agg.run_matrix(final, "A", ENVS, "episode")
    assert episodes.shape == (6, 3)
    assert np.mean(episodes) == pytest.approx(np.mean(matrix))


@pytest.fixture(scope="module")
def rliable_library():
    """rliable's own `library` module, to compare intervals with. It imports arch 7, which calls
    pandas' `deprecate_kwarg` with pandas 2's signature at import; under pandas 3 (whose
    decorator takes the warning class first) that call is adapted for this import only."""
    decorators = importlib.import_module("pandas.util._decorators")
    original = decorators.deprecate_kwarg
    if next(iter(inspect.signature(original).parameters)) == "klass":

        def compat(*args, **kwargs):
            if args and isinstance(args[0], str):
                return original(FutureWarning, *args, **kwargs)
            return original(*args, **kwargs)

        decorators.deprecate_kwarg = compat
    try:
        return importlib.import_module("rliable.library")
    finally:
        decorators.deprecate_kwarg = original


def test_intervals_are_rliables_draw_for_draw(rliable_library):
    rng = np.random.default_rng(5)
    x, y = rng.normal(10, 3, (4, 3)), rng.normal(9, 3, (3, 3))

    def iqm(m):
        return np.array([metrics.aggregate_iqm(m)])

    def poi(a, b):
        return np.array([metrics.probability_of_improvement(a, b)])

    state = np.random.get_state()
    for seed in (0, 7):
        np.random.seed(seed)
        _, ci = rliable_library.get_interval_estimates({"x": x}, iqm, reps=300)
        assert agg.iqm(x, 300, seed)[1:] == tuple(ci["x"][:, 0])
        np.random.seed(seed)
        _, ci = rliable_library.get_interval_estimates({"xy": [x, y]}, poi, reps=300)
        assert agg.improvement(x, y, 300, seed)[1:] == tuple(ci["xy"][:, 0])
    # ... and ours leaves numpy's global generator where it was.
    np.random.set_state(state)
    agg.iqm(x, 50, 1)
    after = np.random.get_state()
    assert after[0] == state[0] and (after[1] == state[1]).all() and after[2:] == state[2:]


# ---- the section: what the suite asks, on the table it reads


def test_the_section_computes_from_the_runs_beside_the_papers_mean(tmp_path):
    loaded = _suite(tmp_path)
    final = _final()
    table = agg.aggregates_table(loaded, final)
    ma = agg.run_matrix(final, "A", ENVS, "seed")[0]
    mb = agg.run_matrix(final, "B", ENVS, "seed")[0]
    by = {r["of"]: r for _, r in table.iterrows()}
    assert by["A"]["value"] == pytest.approx(metrics.aggregate_iqm(ma))
    assert by["A"]["value"] == pytest.approx(scipy.stats.trim_mean(ma, 0.25, axis=None))
    assert by["B > A"]["value"] == pytest.approx(metrics.probability_of_improvement(mb, ma))
    assert by["B > A"]["value"] == pytest.approx(2 / 3)  # B's runs all above on two of three
    assert by["A"]["ci_low"] <= by["A"]["value"] <= by["A"]["ci_high"]
    # The mean of the runs is the table's value for the row; the paper's beside it.
    scores = tables.score_table(loaded, final)
    table_mean = scores[(scores["row"] == "all") & (scores["column"] == "A")]["mean"].iloc[0]
    assert by["A"]["mean"] == pytest.approx(table_mean)
    assert by["A"]["paper"] == 15 and by["B > A"]["paper"] == pytest.approx(16.7)
    assert by["B > A"]["paper_wins"] == "2 of 3"  # 20 > 10, 25 < 30, 50 > 5

    section = agg.section(loaded, final, "the check scale")
    text = "\n".join(section.lines)
    assert "one training seed's mean score over its 2 evaluation episodes on one dataset" in text
    assert "500 replications" in text and "seeded 3" in text and "rliable 1.2.0" in text
    assert "| All three | A | 3 |" in text and "| All three | B > A | 3 / 3 |" in text
    # Re-rendered from the same results, byte for byte.
    again = agg.section(loaded, final, "the check scale")
    assert again.lines == section.lines and again.summary == section.summary
    assert again.files[0][1].equals(section.files[0][1])
    ((slot, line),) = section.summary
    assert slot == "aggregates" and "IQM A " in line and "(paper's mean 15.0)" in line
    assert "P(B > A) 0.67 [" in line and "the paper's B above its A on 2 of 3" in line


def test_a_planner_missing_a_dataset_or_with_one_run_gets_no_number_it_lacks(tmp_path):
    loaded = _suite(tmp_path)
    table = agg.aggregates_table(loaded, _final(drop=("B", "maze2d-large")))
    by = {r["of"]: r for _, r in table.iterrows()}
    assert by["B"]["missing"] == "no results on maze2d-large" and np.isnan(by["B"]["value"])
    assert by["B > A"]["missing"] == "B: no results on maze2d-large"
    assert by["A"]["missing"] == ""
    # One training seed: one run per dataset, nothing to resample, no interval.
    section = agg.section(loaded, _final(seeds=(0,)), "the check scale")
    text = "\n".join(section.lines)
    assert "[n/a: one run per dataset]" in text and "nothing to resample" in text
    assert "one run each (no intervals)" in section.summary[0][1]


def test_the_suite_key_is_checked(tmp_path):
    with pytest.raises(Exception, match="aggregates.rows names row"):
        _suite(tmp_path, **{"rows: [all]": "rows: [everything]"})
    with pytest.raises(Exception, match="aggregates names column"):
        _suite(tmp_path, **{"pairs: [[B, A]]": "pairs: [[B, C]]"})
    with pytest.raises(Exception, match="two different labels"):
        _suite(tmp_path, **{"pairs: [[B, A]]": "pairs: [[B, B]]"})


# ---- the minimum-episodes rule


def test_a_claim_on_too_few_episodes_is_inconclusive_whatever_its_interval(tmp_path):
    loaded = _suite(tmp_path)
    # 3 seeds x 2 episodes: 6 paired differences per env, each +2 or -1: a decided interval.
    few = claims_mod.claims_table(loaded, _final())
    umaze = few[few["row"] == "maze2d-umaze"].iloc[0]
    assert umaze["ci_low"] > 0 and umaze["verdict"] == "inconclusive"
    assert umaze["episodes"] == 6 and umaze["verdict_reason"] == "too few episodes (n = 6 < 20)"
    assert "| inconclusive: too few episodes (n = 6 < 20) |" in claims_mod.to_markdown(few)
    assert claims_mod.too_few_count(few) == len(few)
    text = sections._episodes_text(loaded, few)
    assert "at least 20 episodes per env on each side" in text and "4 of 4 claims" in text
    # 2 seeds x 10 episodes: 20 per env, decided by the interval; the columns of before.
    enough = claims_mod.claims_table(loaded, _final(seeds=(0, 1), episodes=10))
    assert list(enough["verdict"]) == ["reproduced", "reproduced", "not reproduced", "reproduced"]
    assert "episodes" not in enough.columns and "verdict_reason" not in enough.columns
    assert sections._episodes_text(loaded, enough) == ""  # the suite does not set the key
    # A suite may set its own minimum; setting it states the rule whatever the episodes.
    lower = _suite(tmp_path, "min_episodes: 6\n")
    assert set(claims_mod.claims_table(lower, _final())["verdict"]) != {"inconclusive"}
    stated = sections._episodes_text(lower, claims_mod.claims_table(lower, _final()))
    assert "at least 6 episodes" in stated and "0 of 4 claims" in stated


def test_unpaired_episodes_count_the_smaller_side(tmp_path):
    loaded = _suite(tmp_path)
    final = _final(seeds=(0, 1), episodes=10)
    # B's episodes on other env seeds: nothing pairs; A keeps 20, B keeps 12.
    b = final["label"] == "B"
    final.loc[b, "eval_episode_seed"] += 100
    final = final[~b | (final["episode"] < 6)]
    row = claims_mod.claims_table(loaded, final).iloc[0]
    assert not row["paired"] and row["episodes"] == 12 and row["verdict"] == "inconclusive"


# ---- caveats: every Gym report has one, and none says "none"


def _gym_suites() -> list[str]:
    out = []
    for path in sorted((ROOT / "suites").glob("*.yaml")):
        if path.stem == "tiers":
            continue
        suite = load_suite(path, missing_data_ok=True).suite
        if any(families.env_spec(e).family == "locomotion" for e in suite.envs):
            out.append(path.stem)
    return out


GYM = _gym_suites()


def test_the_gym_suites_are_found():
    assert {"table2_gym", "table3_gym", "table4_guidance", "table8_k_gym"} <= set(GYM)
    assert {"fig3_kernel_gym", "gym_guide_select", "gym_hopper_medium"} <= set(GYM)


@pytest.mark.parametrize("name", GYM)
def test_every_gym_suite_has_a_written_caveat(name):
    loaded = load_suite(ROOT / "suites" / f"{name}.yaml", missing_data_ok=True)
    assert any(n.startswith("Caveat:") for n in loaded.suite.notes)
    assert not caveat(loaded).lower().startswith(("none", "not written"))
    said = caveat(loaded)
    if loaded.suite.dataset_learner == "crossq":
        # D4RL's levels but not D4RL's data: the caveat says which data and that it is not it.
        assert "CrossQ datasets" in said and "not D4RL's data" in said.replace("not on ", "not ")
    elif (ROOT / "reports" / name).is_dir():
        # The committed cells are on the old data: the caveat says so and what it means.
        assert "old SAC-100k data" in said and "not the paper" in said


@pytest.mark.parametrize("name", [n for n in GYM if (ROOT / "reports" / n).is_dir()])
def test_every_rendered_gym_report_shows_its_caveat_and_rule(name):
    text = (ROOT / "reports" / name / "README.md").read_text()
    line = next(x for x in text.splitlines() if x.startswith("- **Caveat**: "))
    suite = load_suite(ROOT / "suites" / f"{name}.yaml", missing_data_ok=True).suite
    # The caveat names the data the cells are on: CrossQ's, or the old SAC-100k data.
    data = "CrossQ datasets" if suite.dataset_learner == "crossq" else "old SAC-100k data"
    assert "none" not in line.split(":", 1)[1][:12] and data in line
    if suite.claims:
        assert "Episodes: a verdict needs at least 20 episodes per env on each side" in text


def test_a_suite_without_a_caveat_note_is_not_told_none(tmp_path):
    loaded = _suite(tmp_path)
    assert not loaded.suite.notes
    said = caveat(loaded)
    assert "none" not in said.lower() and said.startswith("not written for this suite")
