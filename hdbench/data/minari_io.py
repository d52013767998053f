"""Load local Minari datasets (hdbench's generated ones and real `D4RL/pointmaze/*` ids) as
stitched episodes, describe them, and read their reference scores.

A missing id fails at once with DatasetNotFoundError, before minari is imported: the local path
is checked first, and nothing is ever downloaded or retried.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hdbench.errors import DatasetNotFoundError, HdbenchError


@dataclass
class Episode:
    """One physical trajectory. observations: (T+1, obs_dim) float32 ([x, y, vx, vy] in mazes),
    actions: (T, act_dim) float32, rewards: (T,) float32, goals: (T+1, 2) float32 or None."""

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    goals: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.actions)


def datasets_root() -> Path:
    """Minari's dataset folder: $MINARI_DATASETS_PATH or ~/.minari/datasets (minari's rule)."""
    env = os.environ.get("MINARI_DATASETS_PATH")
    return Path(env) if env else Path.home() / ".minari" / "datasets"


def local_dataset_path(dataset_id: str) -> Path:
    """Where `dataset_id` lives (or would live) locally."""
    return datasets_root() / dataset_id


def read_local_metadata(dataset_id: str) -> dict | None:
    """The dataset's metadata.json as a dict, or None when there is no local copy."""
    meta = local_dataset_path(dataset_id) / "data" / "metadata.json"
    if not meta.is_file():
        return None
    return json.loads(meta.read_text())


def _generate_hint(dataset_id: str) -> str:
    m = re.match(r"hdbench/(maze2d-\w+)-(\w+?)(?:-n\d+)?-s(\d+)-v\d+$", dataset_id)
    if m:
        return f"hdbench data generate {m.group(1)} --tier {m.group(2)} --seed {m.group(3)}"
    for maze in ("umaze", "medium", "large"):
        if maze in dataset_id.lower():
            return f"hdbench data generate maze2d-{maze}"
    return "hdbench data generate <maze2d-umaze|maze2d-medium|maze2d-large>"


def require_local(dataset_id: str) -> dict:
    """Metadata of a local dataset, or DatasetNotFoundError naming both ways to get it."""
    meta = read_local_metadata(dataset_id)
    if meta is None:
        raise DatasetNotFoundError(
            f"dataset {dataset_id!r} is not available locally (looked in "
            f"{local_dataset_path(dataset_id)}). Download it with `minari download {dataset_id}` "
            f"(needs network and minari[hf]), or build an offline D4RL-style equivalent with "
            f"`{_generate_hint(dataset_id)}`."
        )
    block = meta.get("hdbench")
    if block is not None and not block.get("complete"):
        raise HdbenchError(
            f"dataset {dataset_id!r} is incomplete (interrupted generation?); delete "
            f"{local_dataset_path(dataset_id)} and generate it again"
        )
    return meta


def _to_episode(ep) -> Episode:
    obs = ep.observations
    goals = None
    if isinstance(obs, dict):
        goals = obs.get("desired_goal")
        obs = obs["observation"]
    return Episode(
        observations=np.asarray(obs, dtype=np.float32),
        actions=np.asarray(ep.actions, dtype=np.float32).reshape(len(ep.actions), -1),
        rewards=np.asarray(ep.rewards, dtype=np.float32),
        goals=None if goals is None else np.asarray(goals, dtype=np.float32),
    )


def stitch(episodes: list[Episode], atol: float = 1e-6) -> list[Episode]:
    """Join consecutive episodes that continue each other (next first observation equals the
    previous last one), as Minari's pointmaze data cuts its one stream at every goal change.
    Episodes that start from a reset are never joined."""
    out: list[Episode] = []
    group: list[Episode] = []

    def flush() -> None:
        if not group:
            return
        if len(group) == 1:
            out.append(group[0])
        else:
            has_goals = all(e.goals is not None for e in group)
            out.append(
                Episode(
                    # Each continuation repeats its predecessor's last observation: drop it.
                    observations=np.concatenate(
                        [group[0].observations] + [e.observations[1:] for e in group[1:]]
                    ),
                    actions=np.concatenate([e.actions for e in group]),
                    rewards=np.concatenate([e.rewards for e in group]),
                    goals=np.concatenate([group[0].goals] + [e.goals[1:] for e in group[1:]])
                    if has_goals
                    else None,
                )
            )
        group.clear()

    for ep in episodes:
        if group and not np.allclose(group[-1].observations[-1], ep.observations[0], atol=atol):
            flush()
        group.append(ep)
    flush()
    return out


def load_episodes(dataset_id: str, *, stitched: bool = True) -> list[Episode]:
    """All episodes of a local Minari dataset, stitched into physical trajectories by default."""
    require_local(dataset_id)
    import minari

    dataset = minari.load_dataset(dataset_id)
    episodes = [_to_episode(ep) for ep in dataset.iterate_episodes()]
    return stitch(episodes) if stitched else episodes


def reference_scores(dataset_id: str):
    """The dataset's ReferenceScores. hdbench datasets store them; for others (e.g. Minari's
    `D4RL/pointmaze/*`) they are computed here with hdbench's recipe (~10-30 s)."""
    from hdbench.envs.maze2d import MAZES
    from hdbench.eval.scores import ReferenceScores, compute_reference_scores

    meta = require_local(dataset_id)
    block = meta.get("hdbench")
    if block is not None:
        return ReferenceScores.from_dict(block["reference_scores"])
    env_id = _env_id(meta)
    for spec in MAZES.values():
        if env_id and env_id.startswith(spec.env_id.rsplit("-", 1)[0] + "-"):
            return compute_reference_scores(spec)
    raise HdbenchError(f"no reference-score recipe for {dataset_id!r} (env {env_id!r})")


def _env_id(meta: dict) -> str | None:
    spec = meta.get("env_spec")
    if isinstance(spec, str):
        spec = json.loads(spec)
    return spec.get("id") if isinstance(spec, dict) else None


def dataset_info(dataset_id: str) -> str:
    """A short text: episodes (stored and stitched), steps, reference scores, provenance."""
    meta = require_local(dataset_id)
    episodes = load_episodes(dataset_id, stitched=True)
    lengths = np.array([len(e) for e in episodes])
    lines = [
        f"dataset      {dataset_id}",
        f"path         {local_dataset_path(dataset_id)}",
        f"env          {_env_id(meta)}",
        f"episodes     {meta.get('total_episodes')} stored, {len(episodes)} after stitching "
        f"(length min/median/max {lengths.min()}/{int(np.median(lengths))}/{lengths.max()})",
        f"steps        {meta.get('total_steps')}",
    ]
    block = meta.get("hdbench")
    if block is not None:
        r = block["reference_scores"]
        lines += [
            f"ref maze2d   min {r['maze2d_min']:.2f}  max {r['maze2d_max']:.2f}  "
            f"({r['n_episodes']} episodes each; max = noise-free expert)",
            f"ref multi2d  min {r['multi2d_min']:.2f}  max {r['multi2d_max']:.2f}",
            f"provenance   {block['generator']} v{block['generator_version']}, tier "
            f"{block['tier']}, seed {block['seed']}, {block['n_streams']} streams, gains "
            f"P {block['p_gain']} D {block['d_gain']}, noise N(0, {block['noise_std']}^2)",
            f"sha256       {block['content_sha256']}",
            f"generated at {block['steps_per_second']} steps/s ({block['collect_seconds']} s)",
        ]
    else:
        lines += [
            f"ref (minari) min {meta.get('ref_min_score')}  max {meta.get('ref_max_score')}",
            f"provenance   {meta.get('algorithm_name')}; minari {meta.get('minari_version')}",
        ]
    return "\n".join(lines)
