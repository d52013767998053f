"""The command line: help without arguments, one set of flags on every command that trains."""

from __future__ import annotations

import pytest

from hdbench.cli import build_parser, main


def test_bare_hdbench_prints_help(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert "usage: hdbench" in out and "run" in out and "demo" in out


@pytest.mark.parametrize("command", [["run", "demo"], ["sweep", "demo"], ["demo"]])
def test_every_training_command_takes_the_same_flags(command):
    args = build_parser().parse_args(
        [*command, "--force", "--reeval", "--no-mlflow", "--threads", "1"]
    )
    assert (args.force, args.reeval, args.no_mlflow, args.threads) == (True, True, True, 1)


def test_every_command_has_a_description():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():
        assert p.description, name


def test_results_prune_lists_then_removes_only_stale_cells(tmp_path, capsys):
    from pathlib import Path

    from hdbench.results import ResultStore, load_cell_records
    from hdbench.suites import expand, load_suite

    suite = Path(__file__).parent / "fixtures" / "fake_suite.yaml"
    current = expand(load_suite(suite))[0]
    store = ResultStore(tmp_path)
    for key in (current.key, "0123456789abcdef"):
        store.write_record({"key": key, "status": "finished", "label": "x", "env": "e"})
        (tmp_path / "plans" / key).mkdir(parents=True)
    args = ["results", "prune", str(suite), "--results-dir", str(tmp_path)]
    assert main(args) == 0
    assert "would remove 0123456789abcdef" in capsys.readouterr().out
    assert len(load_cell_records(tmp_path)) == 2, "listing removes nothing"
    assert main([*args, "--yes"]) == 0
    assert [r["key"] for r in load_cell_records(tmp_path)] == [current.key]
    assert not (tmp_path / "plans" / "0123456789abcdef").exists()
    assert (tmp_path / "plans" / current.key).exists()


def test_results_status_says_where_each_cell_stands(tmp_path, capsys, monkeypatch):
    import json
    from pathlib import Path

    from hdbench.results import ResultStore
    from hdbench.suites import expand, load_suite

    suite = Path(__file__).parent / "fixtures" / "fake_suite.yaml"
    cells = expand(load_suite(suite))
    mine, sibling = ResultStore(tmp_path / "fake"), ResultStore(tmp_path / "other")
    x = {"dataset_id": "hdbench/x-v0"}
    mine.write_record(
        {"key": cells[0].key, "status": "finished", "label": "A", **x, "dataset_hash": "c" * 16}
    )
    mine.write_record({"key": cells[1].key, "status": "running", "started": "2026-12-13T01:02"})
    mine.write_record({"key": cells[2].key, "status": "failed", "error": "ValueError: boom"})
    sibling.write_record({"key": cells[3].key, "status": "finished"})
    # A sibling's cell on other contents of a dataset than this machine's copy is not copied.
    sibling.write_record({"key": cells[4].key, "status": "finished", **x, "dataset_hash": "a" * 16})
    # ... nor one on this machine's contents when this suite's own cells used others.
    sibling.write_record({"key": cells[5].key, "status": "finished", **x, "dataset_hash": "b" * 16})
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    meta = tmp_path / "minari" / "hdbench" / "x-v0" / "data" / "metadata.json"
    meta.parent.mkdir(parents=True)
    meta.write_text(json.dumps({"hdbench": {"complete": True, "content_sha256": "b" * 64}}))
    assert main(["results", "status", str(suite), "--results-dir", str(tmp_path / "fake")]) == 0
    lines = capsys.readouterr().out.splitlines()
    name = [f"{c.label} / {c.env} / seed {c.seed}" for c in cells]
    assert lines[0] == f"{name[0]}: finished"
    assert lines[1].startswith(f"{name[1]}: running since 2026-12-13T01:02")
    assert lines[2] == f"{name[2]}: failed: ValueError: boom"
    assert lines[3] == f"{name[3]}: copyable from other"
    assert lines[4] == (
        f"{name[4]}: not run (finished in other, but its cell used hdbench/x-v0 with content "
        f"hash {'a' * 16}, this machine's copy has {'b' * 16}: not copyable)"
    )
    assert lines[5] == (
        f"{name[5]}: not run (finished in other, but its cell used hdbench/x-v0 with content "
        f"hash {'b' * 16}, this suite's finished cells used other contents (A on {'c' * 16}): "
        "not copyable)"
    )
    assert lines[6] == f"{name[6]}: not run"
    rest = len(cells) - 4
    assert lines[-2].startswith(
        f"fake: {len(cells)} cells: 1 copyable, 1 failed, 1 finished, {rest} not run, 1 running"
    )
    # Last, whether this machine's data can extend the finished cells (a new machine's check).
    assert lines[-1] == (
        f"data hdbench/x-v0: finished cells used {'c' * 16}; this machine's copy has other "
        f"contents ({'b' * 16}): new cells on it fail until the suite is redone on it (`--force`) "
        "or those contents are restored"
    )
    meta.write_text(json.dumps({"hdbench": {"complete": True, "content_sha256": "c" * 64}}))
    assert main(["results", "status", str(suite), "--results-dir", str(tmp_path / "fake")]) == 0
    last = capsys.readouterr().out.splitlines()[-1]
    assert last.endswith("this machine's copy has the same contents: new cells can join them")
    meta.unlink()
    assert main(["results", "status", str(suite), "--results-dir", str(tmp_path / "fake")]) == 0
    assert "not generated on this machine" in capsys.readouterr().out.splitlines()[-1]


def test_results_value_errors_skips_cells_it_cannot_score(tmp_path, capsys):
    """Every cell gets one line saying why nothing was scored: not finished, or finished with
    no J loss in its record (it loads no data or model for those); a suite that keeps no J
    errors is refused."""
    from pathlib import Path

    from hdbench.results import ResultStore
    from hdbench.suites import expand, load_suite

    fake = Path(__file__).parent / "fixtures" / "fake_suite.yaml"
    # Only a suite whose guidance figure compares J losses keeps the errors.
    args = ["results", "value-errors", str(fake), "--results-dir", str(tmp_path)]
    assert main(args) == 2
    assert "no figure reads J's held-out errors" in capsys.readouterr().err
    suite = tmp_path / "guided.yaml"
    suite.write_text(
        fake.read_text().replace(
            "  - {kind: plans}", "  - {kind: plans}\n  - {kind: guidance, lower: [[HD, Diffuser]]}"
        )
    )
    cells = expand(load_suite(suite))
    store = ResultStore(tmp_path)
    store.write_record({"key": cells[0].key, "status": "finished", "train_report": {"m": {}}})
    args = ["results", "value-errors", str(suite), "--results-dir", str(tmp_path)]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "no J held-out loss in its record, nothing to score" in out
    assert out.count("not a finished planner cell, skipped") == len(cells) - 1
    assert "stored for 0 cell(s)" in out


def test_every_command_has_a_handler() -> None:
    # Each leaf command of the parser sets `func`: a command without one parses and then fails
    # with an AttributeError instead of running.
    import argparse

    from hdbench.cli import build_parser

    def leaves(parser: argparse.ArgumentParser, path: tuple[str, ...]):
        subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        if not subs:
            yield path, parser
        for action in subs:
            for name, child in action.choices.items():
                yield from leaves(child, (*path, name))

    found = list(leaves(build_parser(), ()))
    assert len(found) > 10
    assert [" ".join(p) for p, parser in found if parser.get_default("func") is None] == []


def test_data_rebuild_names_the_table_and_the_dataset_it_lacks(tmp_path, capsys) -> None:
    table = tmp_path / "locomotion-cpu-s0.csv"
    table.write_text(
        "dataset_id,content_hash,medium_candidates,sac_final_return\n"
        "hdbench/hopper-medium-cpu-crossq-s0-v0,eb0a93c55f46ebb0,40000 918/1139*,3348.37\n"
    )
    assert main(["data", "rebuild", "walker2d-medium-replay", "--table", str(table)]) == 2
    err = capsys.readouterr().err
    assert str(table) in err and "no row for 'hdbench/walker2d-medium-replay-cpu-crossq" in err
    assert main(["data", "rebuild", "hopper-expert", "--table", str(table)]) == 2
    assert "expert needs the whole run" in capsys.readouterr().err
