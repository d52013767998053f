"""The `hdbench` command line: data, run, report, ui, demo."""

from __future__ import annotations

import argparse
import sys


def _cmd_data_generate(args: argparse.Namespace) -> int:
    from hdbench.data.generate import generate_dataset

    dataset_id = generate_dataset(args.name, tier=args.tier, seed=args.seed, steps=args.steps)
    print(f"wrote {dataset_id}")
    return 0


def _cmd_data_info(args: argparse.Namespace) -> int:
    from hdbench.data.minari_io import dataset_info

    print(dataset_info(args.dataset_id))
    return 0


def _cmd_data_refs(args: argparse.Namespace) -> int:
    from hdbench.data.generate import NAMES, dataset_id_for
    from hdbench.data.minari_io import reference_scores
    from hdbench.eval.scores import reference_table

    refs = {
        name.split("-", 1)[1]: reference_scores(dataset_id_for(name, args.tier, args.seed))
        for name in NAMES
    }
    print(reference_table(refs))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hdbench",
        description="Benchmark harness for Hierarchical Diffuser (ICLR 2024).",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    data = sub.add_parser("data", help="generate and inspect Minari datasets")
    data_sub = data.add_subparsers(dest="data_command", required=True)
    gen = data_sub.add_parser("generate", help="generate a D4RL-style maze dataset offline")
    gen.add_argument("name", help="maze2d-umaze | maze2d-medium | maze2d-large")
    gen.add_argument("--tier", default="cpu", help="smoke | cpu | paper (sets the step count)")
    gen.add_argument("--seed", type=int, default=0)
    gen.add_argument("--steps", type=int, default=None, help="override the tier's step count")
    gen.set_defaults(func=_cmd_data_generate)
    info = data_sub.add_parser("info", help="print a dataset's size, reference scores, provenance")
    info.add_argument("dataset_id")
    info.set_defaults(func=_cmd_data_info)
    refs = data_sub.add_parser(
        "refs", help="print the generated mazes' reference scores beside D4RL's"
    )
    refs.add_argument("--tier", default="cpu")
    refs.add_argument("--seed", type=int, default=0)
    refs.set_defaults(func=_cmd_data_refs)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from hdbench.errors import HdbenchError

    try:
        return args.func(args)
    except HdbenchError as err:
        # User-facing errors are one clear message, never a traceback.
        print(f"hdbench: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
