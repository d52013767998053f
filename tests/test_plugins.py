"""Plugin planners found by entry points: a temporary distribution on sys.path (a `*.dist-info`
folder and its module, as pip would install them), not a patched registry."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from hdbench import planners, plugins
from hdbench.errors import ConfigError
from hdbench.suites import expand, load_suite

ROOT = Path(__file__).parent.parent
DIST, MODULE, NAME = "hdb-fakeplug", "hdb_fakeplug", "fakeplug"

# The plugin: the tests' fake planner (it "trains" by counting updates), built as a plugin is.
PLUGIN = """
from tests.fixtures.fakes import FakePlanner


class FakePlug(FakePlanner):
    structure = "flat"
    tasks = ("goal",)

    def __init__(self, config, obs_dim, act_dim, device="cpu"):
        super().__init__(config, obs_dim, act_dim)
"""

SUITE = """
name: plug
tier: smoke
envs: [maze2d-umaze]
seeds: [0]
episodes: 2
eval_checkpoints: [1.0]
baselines:
  - {label: Diffuser, planner: diffuser, overrides: {train_steps: 20, checkpoint_every: 10}}
  - {label: Plug, planner: PLANNER, overrides: {train_steps: 20, checkpoint_every: 10}}
references: [expert]
claims:
  - {better: Plug, worse: Diffuser}
"""


def install(site: Path, version: str = "0.1.0", code: str = PLUGIN) -> None:
    """Write (or rewrite) the distribution `hdb-fakeplug` at `version` into `site`."""
    for old in site.glob(f"{MODULE}-*.dist-info"):
        for f in old.iterdir():
            f.unlink()
        old.rmdir()
    info = site / f"{MODULE}-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {DIST}\nVersion: {version}\n")
    (info / "entry_points.txt").write_text(f"[hdbench.planners]\n{NAME} = {MODULE}:FakePlug\n")
    (site / f"{MODULE}.py").write_text(code)
    sys.modules.pop(MODULE, None)
    plugins.refresh()


@pytest.fixture
def site(tmp_path, monkeypatch):
    path = tmp_path / "site"
    path.mkdir()
    monkeypatch.syspath_prepend(str(path))
    install(path)
    yield path
    sys.modules.pop(MODULE, None)
    plugins.refresh()


def suite_file(tmp_path: Path, planner: str = NAME) -> Path:
    path = tmp_path / "plug.yaml"
    path.write_text(SUITE.replace("PLANNER", planner))
    return path


def test_a_plugin_is_listed_with_its_source(site, capsys):
    from hdbench.cli import main

    assert NAME in planners.available() and "diffuser" in planners.available()
    assert planners.source(NAME) == f"{DIST} 0.1.0" and planners.source("hd") == ""
    assert planners.structure(NAME) == "flat" and planners.tasks(NAME) == ("goal",)
    assert main(["planners"]) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.startswith(NAME))
    assert f"{DIST} 0.1.0 ({NAME} = {MODULE}:FakePlug)" in line
    assert "built-in" in next(x for x in out.splitlines() if x.startswith("hd "))


def test_plugin_cells_are_keyed_by_its_version(site, tmp_path):
    cells = {c.label: c for c in expand(load_suite(suite_file(tmp_path)))}
    assert cells["Plug"].identity()["planner_source"] == f"{DIST} 0.1.0"
    # Built-in cells name no source: their records, tags and keys are what they were.
    assert "planner_source" not in cells["Diffuser"].identity()
    install(site, version="0.2.0")
    again = {c.label: c for c in expand(load_suite(suite_file(tmp_path)))}
    assert again["Plug"].key != cells["Plug"].key
    assert again["Plug"].planner_source == f"{DIST} 0.2.0"
    assert again["Diffuser"].key == cells["Diffuser"].key


def test_a_plugin_that_fails_to_load_stops_the_suite_naming_it(site, tmp_path):
    install(site, code="raise RuntimeError('no GPU driver')\n")
    with pytest.raises(plugins.PluginError) as err:
        load_suite(suite_file(tmp_path))  # validation: nothing is run
    text = str(err.value)
    assert f"'{NAME}'" in text and f"{MODULE}:FakePlug" in text and f"{DIST} 0.1.0" in text
    assert "RuntimeError: no GPU driver" in text


def test_a_factory_that_raises_is_one_error_naming_the_plugin(site):
    from hdbench.planners.config import PlannerConfig

    broken = PLUGIN.replace(
        "super().__init__", "raise ValueError('bad dims')\n        super().__init__"
    )
    install(site, code=broken)
    with pytest.raises(plugins.PluginError, match=f"'{NAME}'.*{MODULE}:FakePlug.*bad dims"):
        planners.build(PlannerConfig(planner=NAME), obs_dim=4, act_dim=2)


def test_an_unknown_planner_lists_the_installed_plugins(site, tmp_path):
    with pytest.raises(ConfigError) as err:
        load_suite(suite_file(tmp_path, planner="fakeplag"))
    assert NAME in str(err.value) and "did you mean 'fakeplug'" in str(err.value)


def test_discovery_imports_neither_the_plugin_nor_torch(site, tmp_path):
    # A refused suite stays fast: names are metadata; the plugin's module is never imported.
    code = textwrap.dedent(f"""
        import sys
        from hdbench import planners
        from hdbench.errors import ConfigError
        from hdbench.suites import load_suite
        assert {NAME!r} in planners.available()
        try:
            load_suite({str(suite_file(tmp_path, planner="nope"))!r})
        except ConfigError:
            pass
        assert {MODULE!r} not in sys.modules and "torch" not in sys.modules, sorted(sys.modules)
    """)
    env = {"PYTHONPATH": f"{site}:{ROOT}", "PATH": "/usr/bin:/bin"}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]


@pytest.mark.slow
def test_a_plugin_trains_evaluates_and_reports_beside_the_builtins(site, tmp_path):
    from hdbench.report.render import render_report
    from hdbench.results import load_cells
    from tests.fixtures.fakes import FakeBackend, fake_factory, quiet_runner

    def factory(config, obs_dim, act_dim):
        # The plugin through the real registry; the built-in column through the fake planner.
        if config.planner == NAME:
            return planners.build(config, obs_dim=obs_dim, act_dim=act_dim)
        return fake_factory(config, obs_dim, act_dim)

    suite = suite_file(tmp_path)
    results = tmp_path / "results"
    summary = quiet_runner(
        load_suite(suite),
        tmp_path,
        results_dir=results,
        families={"maze2d": FakeBackend()},
        planner_factory=factory,
    ).run()
    assert not summary.failed and len(summary.finished) == 3
    cells = load_cells(results)
    plug = cells[cells.label == "Plug"].iloc[0]
    assert plug.status == "finished" and plug.planner_source == f"{DIST} 0.1.0"
    text = render_report(suite, results_dir=results, out_dir=tmp_path / "report").read_text()
    header = next(x for x in text.splitlines() if x.startswith("|") and "Plug" in x)
    assert "Diffuser" in header


def test_a_family_plugin_is_found_and_built(tmp_path, monkeypatch):
    from hdbench import families

    site = tmp_path / "famsite"
    info = site / "hdb_fakefam-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: hdb-fakefam\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[hdbench.families]\nfakefam = hdb_fakefam:Fam\n")
    # A family with no envs of its own: the catalogue still holds together.
    (site / "hdb_fakefam.py").write_text(
        "from hdbench.families.maze.family import MazeFamily\n\n\n"
        "class Fam(MazeFamily):\n    def envs(self):\n        return {}\n"
    )
    monkeypatch.syspath_prepend(str(site))
    plugins.refresh()
    try:
        assert "fakefam" in families.available() and "maze2d" in families.available()
        assert type(families.create("fakefam")).__name__ == "Fam"
        assert "maze2d-umaze" in families.catalogue()
    finally:
        sys.modules.pop("hdb_fakefam", None)
        plugins.refresh()
