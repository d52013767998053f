"""Suite schema, tier resolution, cell expansion and keys."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pandas as pd
import pytest
import yaml

from hdbench import families
from hdbench.errors import ConfigError
from hdbench.paths import project_root
from hdbench.suites import expand, load_suite

FIXTURES = Path(__file__).parent / "fixtures"
SHIPPED = ["demo", "table1_maze2d", "table3_variants", "fig3_kernel", "table7_k_maze"]


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_suites_load_and_expand(name):
    loaded = load_suite(name)
    cells = expand(loaded)
    assert cells, name
    assert len({c.key for c in cells}) == len(cells), "cell keys must be unique"
    planners = [c for c in cells if c.kind == "planner"]
    s = loaded.suite
    assert len(planners) == len(s.baselines) * len(s.envs) * len(s.seeds)
    for cell in planners:
        assert cell.eval_steps[-1] == cell.config.train_steps


@pytest.mark.parametrize(
    "fixture, expected",
    [
        ("unknown_key", ["episodez", "unknown key", "allowed top-level keys", "episodes"]),
        ("wrong_type", ["seeds", "valid list"]),
        ("unknown_env", ["envs", "maze2d-tiny", "allowed", "maze2d-umaze"]),
        ("unknown_planner", ["planner", "difuser", "allowed", "diffuser, hd"]),
        ("k_not_fit", ["baselines[HD]", "K=7", "horizon=120", "15"]),
        ("unknown_override", ["overrides", "kernal_size", "allowed", "kernel_size"]),
        ("unknown_tier", ["tier", "fast", "'smoke', 'cpu' or 'paper'"]),
        ("paper_column", ["paper", "'HD'", "allowed", "'D'"]),
        ("override_type", ["baselines[D]", "dim", "integer", "eight"]),
        ("floor_kind", ["floors", "exactly one of `min`", "`above`"]),
        ("floor_column", ["floor names column", "'Straight-to-goal'", "allowed", "'D'"]),
        # Every planner (an installed plugin, e.g. `make example-plugin`'s, among them).
        ("empty_baselines", ["baselines", "no baselines", "planners: bc, ", "diffuser, hd, hd_da"]),
        ("even_kernel", ["baselines[D]", "kernel_size: 4", "allowed: odd sizes from 3 to 63"]),
        ("huge_kernel", ["baselines[D]", "kernel_size: 65", "allowed: odd sizes"]),
        ("bad_label", ["baselines.0.label", '"Diffuser\'s"', "allowed are"]),
        ("bad_dim", ["baselines[D]", "key dim: 12", "multiples of 8"]),
        ("bad_eval", ["eval.mode", "'open' or 'closed'", "sideways"]),
        ("real_data_ood", ["real_data", "'maze2d-ood'", "allowed with real_data: maze2d-umaze"]),
        ("real_data_type", ["real_data", "valid boolean", "yes please"]),
    ],
)
def test_bad_suite_files_name_file_key_and_allowed(fixture, expected):
    path = FIXTURES / "bad" / f"{fixture}.yaml"
    with pytest.raises(ConfigError) as info:
        load_suite(path)
    msg = str(info.value)
    assert str(path) in msg
    for fragment in expected:
        assert fragment in msg, (fragment, msg)


def test_missing_suite_lists_known_ones():
    with pytest.raises(ConfigError, match="known suites.*demo"):
        load_suite("no_such_suite")


def test_keys_are_stable_and_track_what_matters(tmp_path):
    base = (FIXTURES / "fake_suite.yaml").read_text()
    a = tmp_path / "a.yaml"
    a.write_text(base)
    keys_a = [c.key for c in expand(load_suite(a))]
    assert keys_a == [c.key for c in expand(load_suite(a))]
    # Renaming the suite does not change results' identity; changing a hyperparameter does.
    b = tmp_path / "b.yaml"
    b.write_text(base.replace("name: fake", "name: other"))
    assert [c.key for c in expand(load_suite(b))] == keys_a
    c = tmp_path / "c.yaml"
    c.write_text(
        base.replace(
            "checkpoint_every: 10}}\n  - {label: HD",
            "checkpoint_every: 10, kernel_size: 7}}\n  - {label: HD",
        )
    )
    keys_c = {x.label + x.env + str(x.seed): x.key for x in expand(load_suite(c))}
    keys_a_named = {x.label + x.env + str(x.seed): x.key for x in expand(load_suite(a))}
    changed = {k for k in keys_a_named if keys_a_named[k] != keys_c[k]}
    assert changed and all(k.startswith("Diffuser") for k in changed)
    # More episodes is a different evaluation, hence a different cell.
    d = tmp_path / "d.yaml"
    d.write_text(base.replace("episodes: 6", "episodes: 7"))
    assert not set(keys_a) & {x.key for x in expand(load_suite(d))}


def test_expansion_order_and_shared_models():
    cells = expand(load_suite(FIXTURES / "fake_suite.yaml"))
    planners = [c for c in cells if c.kind == "planner"]
    assert [(c.label, c.env, c.seed) for c in planners[:4]] == [
        ("Diffuser", "maze2d-umaze", 0),
        ("Diffuser", "maze2d-umaze", 1),
        ("HD", "maze2d-umaze", 0),
        ("HD", "maze2d-umaze", 1),
    ]
    refs = [c for c in cells if c.kind == "reference"]
    assert len(refs) == 2 * 2  # expert, random per env, once (no training seed)
    # Maze2D and Multi2D on one maze are different cells (different goals)...
    by = {(c.label, c.env, c.seed): c for c in planners}
    m, u = by[("HD", "maze2d-umaze", 0)], by[("HD", "multi2d-umaze", 0)]
    assert m.key != u.key
    assert m.dataset == u.dataset


@pytest.mark.parametrize("label", ["Diffuser", "HD"])
def test_maze2d_and_multi2d_share_trained_models(label):
    # ...but the real planners built from their configs train the very same models (component
    # keys), while another training seed does not.
    from hdbench import planners

    cells = expand(load_suite(FIXTURES / "fake_suite.yaml"))
    by = {(c.label, c.env, c.seed): c for c in cells if c.kind == "planner"}

    def keys(env: str, seed: int) -> dict[str, str]:
        return planners.build(by[(label, env, seed)].config, 4, 2).component_keys("data")

    assert keys("maze2d-umaze", 0) == keys("multi2d-umaze", 0)
    assert keys("maze2d-umaze", 0) != keys("maze2d-umaze", 1)


def test_per_maze_overrides_resolve(tmp_path):
    cells = expand(load_suite("table7_k_maze"))
    k7 = {c.env: c.config for c in cells if c.label == "HD-K7"}
    assert (k7["maze2d-umaze"].horizon, k7["multi2d-large"].horizon) == (119, 392)
    assert all(cfg.K == 7 and cfg.horizon % 7 == 0 for cfg in k7.values())


# DESIGN.md section 4 / the official configs: (Diffuser H, T), (HD H, T) per maze.
PAPER_TABLE = {
    "umaze": ((128, 64), (120, 64)),
    "medium": ((256, 256), (255, 256)),
    "large": ((384, 256), (390, 256)),
}


def test_paper_tier_matches_official_hyperparameters(tmp_path):
    # D4RL's mazes (the experiment mazes have no official recipe: their suites set horizons).
    envs = ", ".join(
        e
        for e, s in families.catalogue().items()
        if s.family == "maze2d" and s.group in PAPER_TABLE
    )
    suite = tmp_path / "paper.yaml"
    suite.write_text(
        f"name: paper\ntier: paper\nenvs: [{envs}]\nbaselines:\n"
        "  - {label: Diffuser, planner: diffuser}\n  - {label: HD, planner: hd}\n"
        "  - {label: SD, planner: sd}\n"
    )
    for cell in expand(load_suite(suite, tiers_path=project_root() / "suites" / "tiers.yaml")):
        cfg = cell.config
        maze = families.env_spec(cell.env).group
        (dh, dt), (hh, ht) = PAPER_TABLE[maze]
        assert (cfg.dim, tuple(cfg.dim_mults), cfg.kernel_size) == (32, (1, 4, 8), 5)
        assert (cfg.batch_size, cfg.lr, cfg.grad_accumulate) == (32, 2e-4, 2)
        assert (cfg.ema_decay, cfg.ema_start, cfg.ema_every) == (0.995, 2000, 10)
        assert cfg.train_steps == 2_000_000
        assert cfg.predict_epsilon is False
        if cell.planner == "diffuser":
            assert (cfg.horizon, cfg.n_diffusion_steps) == (dh, dt), cell.env
        else:
            assert (cfg.horizon, cfg.n_diffusion_steps, cfg.K) == (hh, ht, 15), cell.env
            assert cfg.horizon // cfg.K in (8, 17, 26)
            # Low level: K + 1 = 16 dense steps, T = 128.
            assert cfg.low_n_diffusion_steps == 128
        assert cell.episodes == 100


def test_paper_values_parse():
    loaded = load_suite("table1_maze2d")
    v = loaded.suite.paper["maze2d-large"]["HD"]
    assert (v.mean, v.se) == (155.8, 2.5)
    assert loaded.suite.paper["multi2d-large"]["Diffuser"].se == 5.8


def _defaults(cls) -> dict:
    return {
        k: list(f.default) if isinstance(f.default, tuple) else f.default
        for k, f in cls.model_fields.items()
        if not f.is_required()
    }


def test_defaults_that_cell_keys_leave_out_are_pinned():
    # Cell keys leave out fields at their default, so a new field with a default keeps every
    # stored result valid. Changing an existing default would silently change what old keys
    # mean: if this fails, write a migration in hdbench/migrate.py, then update the fixture.
    from hdbench.families.base import DatasetSpec, EvalSpec
    from hdbench.planners.config import PlannerConfig

    pinned = json.loads((FIXTURES / "key_defaults.json").read_text())
    for cls in (PlannerConfig, EvalSpec, DatasetSpec):
        current = _defaults(cls)
        changed = {
            k: (pinned[cls.__name__][k], v)
            for k, v in current.items()
            if k in pinned[cls.__name__] and pinned[cls.__name__][k] != v
        }
        assert not changed, f"{cls.__name__}: defaults changed {changed}"


def test_writing_out_a_default_keeps_keys(tmp_path):
    # A suite that spells out default values (here the maze protocol) names the same cells as
    # one that leaves them out; a value that differs is a different cell.
    base = (FIXTURES / "fake_suite.yaml").read_text()
    keys = [c.key for c in expand(load_suite(FIXTURES / "fake_suite.yaml"))]
    explicit = tmp_path / "explicit.yaml"
    explicit.write_text(base + "eval: {mode: open, replan_every: 1}\n")
    assert [c.key for c in expand(load_suite(explicit))] == keys
    longer = tmp_path / "longer.yaml"
    longer.write_text(base + "eval: {max_steps: 200}\n")
    assert not set(keys) & {c.key for c in expand(load_suite(longer)) if c.kind == "planner"}


SUBSET_AVERAGE = """
name: subset_avg
tier: smoke
envs: [maze2d-umaze, maze2d-medium, maze2d-large]
baselines:
  - {label: Diffuser, planner: diffuser}
  - {label: HD, planner: hd}
rows:
  - {id: maze2d-umaze, envs: [maze2d-umaze]}
  - {id: maze2d-medium, envs: [maze2d-medium]}
  - {id: maze2d-large, envs: [maze2d-large]}
  - id: two-run
    label: Average of 2 run
    envs: [maze2d-umaze, maze2d-medium]
    paper_mean_of_envs: true
paper:
  maze2d-umaze: {Diffuser: "113.9 ± 3.1", HD: "128.4 ± 3.6"}
  maze2d-medium: {HD: 135.6}
  maze2d-large: {Diffuser: 123.0, HD: 155.8}
claims:
  - {better: HD, worse: Diffuser}
"""


def test_a_subset_average_takes_the_paper_mean_of_its_envs_only(tmp_path):
    from hdbench.report.claims import claims_table

    path = tmp_path / "subset_avg.yaml"
    path.write_text(SUBSET_AVERAGE)
    loaded = load_suite(path)
    hd = loaded.suite.paper_value("two-run", "HD")
    # The large maze is not in the row, so its 155.8 stays out; the derived value has no s.e.
    assert hd.mean == pytest.approx((128.4 + 135.6) / 2) and hd.se is None
    # The medium maze has no Diffuser value in the paper, so neither has the average.
    assert loaded.suite.paper_value("two-run", "Diffuser") is None
    assert loaded.suite.paper_value("maze2d-umaze", "Diffuser").se == 3.1
    claims = claims_table(loaded, pd.DataFrame(columns=["label", "env", "seed", "score"]))
    row = claims.set_index("row").loc["two-run"]
    assert row.verdict == "missing" and math.isnan(row.paper_difference)
    umaze = claims.set_index("row").loc["maze2d-umaze"]
    assert umaze.paper_difference == pytest.approx(128.4 - 113.9)


def test_a_subset_average_with_typed_paper_values_is_refused(tmp_path):
    path = tmp_path / "subset_avg.yaml"
    path.write_text(
        SUBSET_AVERAGE.replace("  maze2d-large: {", "  two-run: {HD: 1.0}\n  maze2d-large: {")
    )
    with pytest.raises(ConfigError, match="two-run.*paper_mean_of_envs"):
        load_suite(path)


def test_a_baseline_limited_to_some_envs_has_cells_on_those_only(tmp_path):
    raw = {
        "name": "envs_probe",
        "tier": "smoke",
        "envs": ["maze2d-umaze", "maze2d-medium"],
        "baselines": [
            {"label": "HD", "planner": "hd"},
            {"label": "HD g2", "planner": "hd", "overrides": {"horizon": 60}},
        ],
    }
    path = tmp_path / "envs_probe.yaml"
    raw["baselines"][1]["envs"] = ["maze2d-umaze"]
    path.write_text(yaml.safe_dump(raw))
    cells = expand(load_suite(path))
    assert sorted((c.label, c.env) for c in cells) == [
        ("HD", "maze2d-medium"),
        ("HD", "maze2d-umaze"),
        ("HD g2", "maze2d-umaze"),
    ]
    raw["baselines"][1]["envs"] = ["maze2d-large"]
    path.write_text(yaml.safe_dump(raw))
    with pytest.raises(
        ConfigError, match=r"baselines\[HD g2\]\.envs: 'maze2d-large' is not one of"
    ):
        load_suite(path)
    raw["baselines"][1]["envs"] = []
    path.write_text(yaml.safe_dump(raw))
    with pytest.raises(ConfigError, match=r"envs: List should have at least 1 item"):
        load_suite(path)
