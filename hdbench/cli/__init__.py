"""The `hdbench` command line: data, results, run, report, ui, sweep, demo, estimate, planners
(one module per group of commands; each imports what its command needs when it runs, so
`hdbench --help` and a refused suite stay quick)."""

from __future__ import annotations

import argparse
import sys

from hdbench.cli.data import add_data_commands
from hdbench.cli.planners import add_planners_command
from hdbench.cli.report import add_report_commands
from hdbench.cli.results import add_results_commands
from hdbench.cli.run import add_run_commands
from hdbench.estimate import add_parser as add_estimate_command


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("hdbench")
    except PackageNotFoundError:  # a checkout run without installing it
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hdbench",
        description="Benchmark harness for Hierarchical Diffuser (ICLR 2024).",
    )
    parser.add_argument("--version", action="version", version=f"hdbench {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    add_data_commands(sub)
    add_results_commands(sub)
    add_run_commands(sub)
    add_report_commands(sub)
    add_estimate_command(sub)
    add_planners_command(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    from hdbench.errors import HdbenchError

    try:
        return args.func(args)
    except HdbenchError as err:
        # User-facing errors are one clear message, never a traceback.
        print(f"hdbench: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        # A read-only folder, a full disk, a file removed under us: the system's words, the
        # path, and what to do, not a traceback.
        print(f"hdbench: error: {_os_error_line(err)}", file=sys.stderr)
        return 2


def _os_error_line(err: OSError) -> str:
    """`<path>: <strerror>` and a hint, for an OSError that reached the command line."""
    import errno

    where = next((str(f) for f in (err.filename, err.filename2) if f is not None), "")
    what = err.strerror or str(err) or type(err).__name__
    hints = {
        errno.EACCES: "check that folder's permissions (or run somewhere writable)",
        errno.EPERM: "check that folder's permissions (or run somewhere writable)",
        errno.EROFS: "the file system is read-only; run where you can write",
        errno.ENOSPC: "free some disk space and rerun; finished cells are kept",
        errno.EDQUOT: "free some disk space and rerun; finished cells are kept",
        errno.ENOENT: "it is missing: check the path, or rerun to write it again",
    }
    hint = hints.get(err.errno or 0, "fix that and rerun; finished cells are kept")
    return f"{where + ': ' if where else ''}{what} ({hint})"


__all__ = ["build_parser", "main"]
