"""`hdbench data`: generate and inspect Minari datasets and reference scores."""

from __future__ import annotations

import argparse
from pathlib import Path


def _family_for_dataset(name: str):
    from hdbench import families
    from hdbench.errors import ConfigError

    known = {}
    for fam_name in families.available():
        family = families.create(fam_name)
        for dataset in family.dataset_names():
            known[dataset] = family
    if name not in known:
        raise ConfigError(f"unknown dataset {name!r}; allowed: {', '.join(sorted(known))}")
    return known[name]


def _cmd_data_generate(args: argparse.Namespace) -> int:
    from hdbench import families

    family = _family_for_dataset(args.name)
    families.pin([family.name])  # a SAC run takes hours: it computes with the code it starts with
    dataset_id = family.generate(
        args.name, tier=args.tier, seed=args.seed, steps=args.steps, learner=args.learner
    )
    print(f"wrote {dataset_id}")
    return 0


def _cmd_data_rebuild(args: argparse.Namespace) -> int:
    from hdbench import families
    from hdbench.families.locomotion import rebuild

    _family_for_dataset(args.name)  # an unknown name fails here, naming the allowed ones
    families.pin(["locomotion"])  # the cut learner run takes minutes to an hour
    dataset_id = rebuild.rebuild_dataset(
        args.name, args.table, tier=args.tier, seed=args.seed, learner=args.learner
    )
    print(f"wrote {dataset_id} (content hash as {args.table} records)")
    return 0


def _cmd_data_info(args: argparse.Namespace) -> int:
    from hdbench.data.minari_io import dataset_info

    print(dataset_info(args.dataset_id))
    return 0


def _cmd_data_refs(args: argparse.Namespace) -> int:
    from hdbench import families
    from hdbench.errors import ConfigError

    family = families.create(args.family)
    print(family.describe_references(args.tier, args.seed))
    if args.csv is not None:
        rows = getattr(family, "level_rows", None)
        if rows is None:
            raise ConfigError(f"--csv: family {args.family!r} has no per-dataset table")
        from hdbench.data.level_table import merge_rows

        fill = getattr(family, "level_row_fill", None)
        table, changes = merge_rows(args.csv, rows(args.tier, args.seed), fill)
        for line in changes:
            print(line)
        args.csv.parent.mkdir(parents=True, exist_ok=True)
        table.to_csv(args.csv, index=False)
        print(f"wrote {len(table)} datasets to {args.csv}")
    return 0


def add_data_commands(sub: argparse._SubParsersAction) -> None:
    """`data generate | rebuild | info | refs`."""
    data = sub.add_parser(
        "data",
        help="generate and inspect Minari datasets",
        description="Offline D4RL-style datasets (written as local Minari datasets) and the "
        "reference scores that normalise evaluation returns.",
    )
    data_sub = data.add_subparsers(dest="data_command", required=True)
    gen = data_sub.add_parser("generate", help="generate a D4RL-style dataset offline")
    gen.add_argument("name", help="a family's dataset name, e.g. maze2d-umaze")
    gen.add_argument("--tier", default="cpu", help="smoke | cpu | paper (sets the step count)")
    gen.add_argument("--seed", type=int, default=0)
    gen.add_argument("--steps", type=int, default=None, help="override the tier's step count")
    gen.add_argument(
        "--learner",
        default="",
        help="the online learner whose policies make the data, where a family trains one "
        "(locomotion: crossq, D4RL's levels; default: the family's own, SAC)",
    )
    gen.set_defaults(func=_cmd_data_generate)
    reb = data_sub.add_parser(
        "rebuild",
        help="remake a committed locomotion medium / medium-replay level from the start of its "
        "learner run",
        description="Remake a locomotion medium or medium-replay dataset that the committed "
        "dataset table records, training the learner only up to the medium snapshot the table "
        "names as picked (minutes instead of the whole run's hours), and publish it only if its "
        "content hash is the table's.",
    )
    reb.add_argument("name", help="e.g. walker2d-medium-replay")
    reb.add_argument(
        "--table",
        type=Path,
        default=Path("results/datasets/locomotion-cpu-s0.csv"),
        help="the committed dataset table holding the level's row (default: %(default)s)",
    )
    reb.add_argument("--tier", default="cpu")
    reb.add_argument("--seed", type=int, default=0)
    reb.add_argument("--learner", default="crossq", help="the learner whose run made the data")
    reb.set_defaults(func=_cmd_data_rebuild)
    info = data_sub.add_parser("info", help="print a dataset's size, reference scores, provenance")
    info.add_argument("dataset_id")
    info.set_defaults(func=_cmd_data_info)
    refs = data_sub.add_parser(
        "refs", help="print a family's reference scores (mazes: beside D4RL's)"
    )
    refs.add_argument("--family", default="maze2d")
    refs.add_argument("--tier", default="cpu")
    refs.add_argument("--seed", type=int, default=0)
    refs.add_argument(
        "--csv",
        type=Path,
        default=None,
        help="also write one row per generated dataset (locomotion: size, falls, returns on "
        "D4RL's scale, content hash) into this CSV, e.g. results/datasets/locomotion-cpu-s0.csv; "
        "merged by dataset_id: rows of datasets not on this machine are kept, and each row "
        "whose contents changed is listed",
    )
    refs.set_defaults(func=_cmd_data_refs)
