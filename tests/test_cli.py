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
