"""Generate a local Minari dataset once, crash- and concurrency-safely (any env family).

A dataset is written under a hidden temporary name beside its final place
(`.<name>.partial-<pid>-<random>/`, Minari pointed at it) and renamed into place only when
complete, so a killed generation never leaves a dataset that later runs trip on. Generation holds
a file lock beside the dataset (`.<name>.lock`): a second process asking for the same dataset
waits, then finds it made; the lock holder first removes what killed generations left (temporary
folders, or an incomplete dataset written in place by an older hdbench).

The provenance block (`hdbench` in the dataset's metadata.json) is written last, with
`complete: True`; an existing dataset whose block disagrees with the settings asked for raises
HdbenchError and is never overwritten. `publish` is the rename; tests wrap it to kill a process
just before it.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from filelock import FileLock, Timeout

from hdbench.data.minari_io import local_dataset_path, read_local_metadata
from hdbench.errors import HdbenchError


@dataclass
class Built:
    """What a generation produced. `write()` writes the dataset with minari under its id (Minari
    points at the staging folder while it runs); `block`: provenance entries beyond the settings
    asked for (content hash, timings, reference scores...)."""

    write: Callable[[], None]
    block: dict[str, Any]


def generate_once(dataset_id: str, want: dict[str, Any], build: Callable[[], Built]) -> str:
    """Return `dataset_id`, generating it first unless a complete copy with provenance `want`
    exists. `build()` runs under the lock, with Minari still pointed at the real datasets, and
    only when the dataset must be made; the stored block is `{**want, "complete": True,
    **built.block}`."""
    path = local_dataset_path(dataset_id)
    if complete(dataset_id, path, want):
        return dataset_id
    path.parent.mkdir(parents=True, exist_ok=True)
    lock = FileLock(str(path.with_name(f".{path.name}.lock")))
    try:
        lock.acquire(timeout=0)
    except Timeout:
        say(f"{dataset_id}: another process is generating it; waiting for it ({lock.lock_file})")
        lock.acquire()
    try:
        if complete(dataset_id, path, want):
            return dataset_id  # made by the process this one waited for
        remove_interrupted(dataset_id, path)
        built = build()
        _stage_and_publish(dataset_id, path, {**want, "complete": True, **built.block}, built)
    finally:
        lock.release()
    return dataset_id


def say(text: str) -> None:
    """One progress or warning line on stderr."""
    print(text, file=sys.stderr, flush=True)


def complete(dataset_id: str, path: Path, want: dict[str, Any]) -> bool:
    """True for a finished dataset with provenance `want`; False when absent or incomplete (left
    by an interrupted generation of an older hdbench); HdbenchError for other settings."""
    if not path.exists():
        return False
    have = (read_local_metadata(dataset_id) or {}).get("hdbench")
    if not have or not have.get("complete"):
        return False
    diff = {k: (have.get(k), v) for k, v in want.items() if have.get(k) != v}
    if diff:
        raise HdbenchError(
            f"{dataset_id} exists at {path} with other settings {diff}; delete it to regenerate"
        )
    return True


def partial_prefix(path: Path) -> str:
    """Name prefix of the staging folders of the dataset at `path`."""
    return f".{path.name}.partial-"


def remove_interrupted(dataset_id: str, path: Path) -> None:
    """Remove what killed generations of `path` left. The caller holds the dataset's lock, so no
    live process is writing any of it."""
    for partial in path.parent.glob(f"{partial_prefix(path)}*"):
        say(f"{dataset_id}: removing {partial}, left by an interrupted generation")
        shutil.rmtree(partial, ignore_errors=True)
    if path.exists():
        say(f"{dataset_id}: removing incomplete {path} (interrupted generation); generating again")
        shutil.rmtree(path)


@contextmanager
def minari_root(root: Path) -> Iterator[None]:
    """Point Minari (which reads MINARI_DATASETS_PATH on every call) at `root` for a while."""
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(root)
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def _stage_and_publish(dataset_id: str, path: Path, block: dict[str, Any], built: Built) -> None:
    staging = path.parent / f"{partial_prefix(path)}{os.getpid()}-{uuid.uuid4().hex[:8]}"
    try:
        with minari_root(staging):
            built.write()
        written = staging / dataset_id
        finish(written, block)
        publish(written, path)
        # Minari's namespace file, for a namespace folder this generation created.
        src, dst = (p / "namespace_metadata.json" for p in (written.parent, path.parent))
        if src.exists() and not dst.exists():
            os.replace(src, dst)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def publish(written: Path, path: Path) -> None:
    """Move a complete dataset into its place: one rename, so it appears whole or not at all."""
    os.rename(written, path)


def finish(path: Path, block: dict[str, Any]) -> None:
    """Store `block` as the `hdbench` provenance of the dataset written at `path`."""
    # Written last: its `complete` flag marks a dataset whose write finished.
    meta_path = path / "data" / "metadata.json"
    meta = json.loads(meta_path.read_text())
    meta["hdbench"] = block
    tmp = meta_path.with_suffix(".tmp")
    tmp.write_text(json.dumps(meta))
    tmp.replace(meta_path)


@dataclass
class EpisodeArrays:
    """One episode as Minari stores it: observations (T+1, ...) or a dict of such arrays,
    actions (T, act_dim), rewards, terminations and truncations (T,)."""

    seed: int | None
    observations: Any
    actions: Any
    rewards: Any
    terminations: Any
    truncations: Any


def write_minari(
    dataset_id: str, episodes: list[EpisodeArrays], env: Any, eval_env: Any, **metadata: Any
) -> None:
    """Write `episodes` as the Minari dataset `dataset_id` (under whatever root Minari points
    at: `generate_once` stages it). `env` / `eval_env`: gymnasium EnvSpecs recorded so Minari
    can recover the environments; `metadata`: `create_dataset_from_buffers`' other fields
    (algorithm name, author, description, reference scores)."""
    import warnings

    import minari
    from minari.data_collector import EpisodeBuffer

    buffers = [
        EpisodeBuffer(
            id=i,
            seed=e.seed,
            observations=e.observations,
            actions=e.actions,
            rewards=e.rewards,
            terminations=e.terminations,
            truncations=e.truncations,
        )
        for i, e in enumerate(episodes)
    ]
    with warnings.catch_warnings():
        # Minari warns about unset author / permalink fields; the provenance block covers them.
        warnings.simplefilter("ignore", UserWarning)
        minari.create_dataset_from_buffers(
            dataset_id, buffers, env=env, eval_env=eval_env, **metadata
        )
