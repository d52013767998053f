"""Figures say what they show: the param figures' titles name the suite's figure and what is
averaged, SD and HD stay apart, and the sweep curves have a log budget axis and one legend
entry per trial."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from hdbench.paths import project_root
from hdbench.report import plots, sweep, tables
from hdbench.results import SWEEP_CURVES_FILE, SWEEP_TRIALS_FILE, load_cells, load_episodes
from hdbench.suites import load_suite

FIXTURES = Path(__file__).parent / "fixtures"
ROOT = project_root()


def _fig3_kernel() -> plt.Figure:
    loaded = load_suite("fig3_kernel")
    results = ROOT / "results" / "fig3_kernel"
    sel = tables.select(loaded, load_cells(results), load_episodes(results))
    spec = next(f for f in loaded.suite.figures if f.kind == "param")
    fig = plots.param_plot(loaded, spec, sel)
    assert fig is not None
    return fig


def test_param_title_names_the_figure_and_the_papers_maze_averages():
    loaded = load_suite("fig3_kernel")
    spec = next(f for f in loaded.suite.figures if f.kind == "param")
    title = plots.param_title(loaded, spec)
    assert "paper Figure 3" in title and "score against kernel_size" in title
    assert "averages over U-Maze, Medium and Large" in title
    assert "Ours: mean ± s.e. of the score over each row's evaluation episodes" in title


def test_fig3_kernel_rows_say_the_paper_values_are_three_maze_averages():
    loaded = load_suite("fig3_kernel")
    labels = {row.id: row.label for row in loaded.suite.table_rows()}
    assert all("paper: 3-maze average" in label for label in labels.values())
    assert all("ours: U-Maze" in label for label in labels.values())


def test_sd_and_hd_lines_are_styled_apart():
    fig = _fig3_kernel()
    try:
        for ax in fig.axes:
            lines = {line.get_label(): line for line in ax.get_lines()}
            sd, hd = lines["SD (ours)"], lines["HD (ours)"]
            assert sd.get_marker() != hd.get_marker()
            assert sd.get_color() != hd.get_color()
            # Markers staggered: no two at the same x.
            assert not set(sd.get_xdata()[1:-1]) & set(hd.get_xdata()[1:-1])
        assert "averages over U-Maze, Medium and Large" in fig._suptitle.get_text().replace(
            "\n", " "
        )
    finally:
        plt.close(fig)


def _sweep_folder(tmp_path: Path) -> tuple[object, Path]:
    suite = tmp_path / "sw.yaml"
    suite.write_text(
        (FIXTURES / "fake_suite.yaml").read_text()
        + "sweep:\n  baseline: HD\n  env: maze2d-umaze\n  space: {K: [8, 10, 12, 15]}\n"
    )
    folder = tmp_path / "fake-sweep"
    folder.mkdir()
    pd.DataFrame(
        {
            "trial": [0, 1, 2, 3, 4],
            "state": ["COMPLETE", "FAIL", "PRUNED", "RUNNING", "COMPLETE"],
            "K": [8, 10, 12, 15, 8],
            "value": [1.0, None, 0.5, None, 1.0],
            "pruned_at": [None, None, 20, None, None],
            "cell_key": ["a", "b", "c", "d", "a"],
            "repeat_of": [None, None, None, None, 0],
        }
    ).to_csv(folder / SWEEP_TRIALS_FILE, index=False)
    pd.DataFrame(
        {"trial": [0, 0, 2, 4, 4], "updates": [20, 40, 20, 20, 40], "score_mean": [1, 2, 1, 1, 2]}
    ).to_csv(folder / SWEEP_CURVES_FILE, index=False)
    return load_suite(suite), folder


def test_sweep_legend_has_one_entry_per_trial_and_a_log_budget_axis(tmp_path):
    loaded, folder = _sweep_folder(tmp_path)
    table = sweep.trials_table(loaded, folder)
    fig = sweep.curves_plot(loaded, folder)
    assert fig is not None
    try:
        ax = fig.axes[0]
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        # Every row of the trials table, those without a curve included (the repeat is not one).
        assert len(texts) == len(table) == 4
        assert [t.split()[0] for t in texts] == [f"#{n}" for n in table["trial"]]
        assert texts[1] == "#1 K=10 (failed, no checkpoint scored)"
        assert texts[2] == "#2 K=12 (pruned)"
        assert texts[3] == "#3 K=15 (running when exported, no checkpoint scored)"
        assert ax.get_xscale() == "log"
    finally:
        plt.close(fig)
