"""A resumable training loop for any module with a loss: EMA, grad accumulation, bf16, checkpoints.

Layout under `ckpt_dir`:
  latest.pt          model, EMA average(s), optimiser, RNG states and step (resume point,
                     replaced atomically)
  ema_<step>.pt      EMA weights at each checkpoint step (for evaluating along the budget)
  ema-<tag>_<step>.pt  the same for each average of `ema_tracked` when several are kept
                     (tag `<decay>x<every>`, e.g. ema-0.995x10_00008000.pt)
  extra.pt           whatever the caller must keep beside the weights (normalisers, config)
  <file>.sha256      beside each of them: the sha256 of its bytes (`load_checkpoint` checks it)
All are plain tensors and containers, loadable with `torch.load(weights_only=True)`. Every file is
written atomically (a temporary name in the same folder, flushed, then renamed), so a process
killed at any point leaves each file either whole or absent, never truncated; a temporary left by
a killed process is removed when training in that folder starts again. Two processes must not
train one folder at once: the runner holds a file lock per folder while it trains.

Digests. A snapshot is written once, so its digest always holds: changed or truncated bytes
raise CheckpointError. `latest.pt` and `extra.pt` are replaced as training goes on, also by
writers that keep no digest (an older hdbench still running): their digest records the file's
modification time and is checked only while it is unchanged (bit rot, a copy that kept times),
a file replaced since getting a digest anew. A file without a digest (written before digests)
loads as before and gets its digest then.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import re
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn
from tqdm.auto import tqdm

from hdbench.errors import HdbenchError
from hdbench.models.ema import EMA


@dataclass(frozen=True)
class TrainSettings:
    steps: int
    batch_size: int = 32
    lr: float = 2e-4
    grad_accumulate: int = 1
    ema_decay: float = 0.995
    ema_start: int = 2000
    ema_every: int = 10
    checkpoint_every: int = 1000
    bf16: bool = False
    seed: int = 0
    # Several weight averages of one run, (decay, every) each; empty keeps only
    # (ema_decay, ema_every). The averages never feed back into training, so one run serves
    # every choice among them: (ema_decay, ema_every) must be one of them and names the one
    # `Trainer.ema` (and a planner) uses.
    ema_tracked: tuple[tuple[float, int], ...] = ()

    @property
    def ema_tag(self) -> str | None:
        """The snapshot tag of the average in use; None when only one average is kept."""
        return ema_tag(self.ema_decay, self.ema_every) if self.ema_tracked else None

    def averages(self) -> dict[str | None, tuple[float, int]]:
        """snapshot tag -> (decay, every) of every average kept."""
        if not self.ema_tracked:
            return {None: (self.ema_decay, self.ema_every)}
        return {ema_tag(d, e): (float(d), int(e)) for d, e in self.ema_tracked}


def ema_tag(decay: float, every: int) -> str:
    """(0.995, 10) -> '0.995x10' (the raw weights are (0, 1) -> '0x1')."""
    return f"{float(decay):g}x{int(every)}"


class NonFiniteLossError(RuntimeError):
    """Training produced a NaN or infinite loss."""


class CheckpointError(HdbenchError):
    """A checkpoint file whose bytes are not the ones written, or that cannot be read."""


_TMP_MARK = ".tmp"
_DIGEST_SUFFIX = ".sha256"
# EMA snapshots (`snapshot_path`): written once, never replaced.
_SNAPSHOT = re.compile(r"ema(-.+)?_\d+\.pt$")


def digest_path(path: Path) -> Path:
    """The digest kept beside checkpoint file `path`."""
    return Path(path).with_name(Path(path).name + _DIGEST_SUFFIX)


def _write_atomic(path: Path, write: Callable, digest: bool = False) -> None:
    """`write(file)` into a temporary beside `path`, flushed to disk, then renamed over `path`;
    with `digest`, the bytes on disk get their digest before the rename."""
    tmp = path.with_name(f"{path.name}{_TMP_MARK}{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        if digest:
            _write_digest(path, hashlib.sha256(tmp.read_bytes()).hexdigest(), os.stat(tmp))
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _write_digest(path: Path, sha256: str, stat: os.stat_result) -> None:
    record = {"sha256": sha256, "size": stat.st_size, "mtime_ns": stat.st_mtime_ns}
    text = (json.dumps(record) + "\n").encode()
    _write_atomic(digest_path(path), lambda f: f.write(text))


def _atomic_save(obj: dict, path: Path) -> None:
    """torch.save to a temporary beside `path`, flushed to disk, its digest written, then renamed
    over `path` (a kill before the rename leaves a digest of another modification time)."""
    _write_atomic(Path(path), lambda f: torch.save(obj, f), digest=True)


def _recorded_digest(path: Path, stat: os.stat_result) -> dict | None:
    """The digest record that holds for this file (see the module's Digests), else None."""
    try:
        record = json.loads(digest_path(path).read_text())
        written_once = _SNAPSHOT.match(path.name) is not None
        if not isinstance(record["sha256"], str):
            return None
        return record if written_once or record["mtime_ns"] == stat.st_mtime_ns else None
    except (OSError, ValueError, KeyError, TypeError):
        return None  # no digest, or one damaged itself: the file is checked by loading it


def _remedy(path: Path) -> str:
    return (
        f"delete its folder {path.parent} and rerun to train that model again from update 0, "
        "or rerun with --force (retrains the models of every cell it runs)"
    )


def load_checkpoint(path: Path) -> dict:
    """`torch.load(path, weights_only=True)`, its bytes checked against their digest first;
    CheckpointError naming the file and the remedy when they differ or do not load. A file
    without a digest of its own gets one once it loads."""
    path = Path(path)
    stat = os.stat(path)
    data = path.read_bytes()
    actual = hashlib.sha256(data).hexdigest()
    recorded = _recorded_digest(path, stat)
    if recorded is not None and recorded["sha256"] != actual:
        size = int(recorded.get("size", 0))
        short = " (truncated?)" if len(data) < size else ""
        raise CheckpointError(
            f"{path}: checkpoint changed since it was saved: {len(data):,} bytes{short} with "
            f"sha256 {actual[:12]}..., written as {size:,} bytes with "
            f"{recorded['sha256'][:12]}...; " + _remedy(path)
        )
    try:
        obj = torch.load(io.BytesIO(data), weights_only=True)
    except Exception as err:  # noqa: BLE001 - any unreadable file is the same problem
        raise CheckpointError(
            f"{path}: cannot be read as a checkpoint ({type(err).__name__}: "
            f"{str(err).splitlines()[0] if str(err) else 'truncated?'}); " + _remedy(path)
        ) from None
    if recorded is None:
        try:
            _write_digest(path, actual, stat)
        except OSError:
            pass  # a read-only model store still loads
    return obj


def _remove_stale_temporaries(ckpt_dir: Path) -> None:
    # Left by a process killed inside _atomic_save (`*.tmp`: by hdbench before it named them by
    # pid); the caller holds the folder's lock, so no live writer owns them.
    for pattern in (f"*.pt{_TMP_MARK}*", f"*{_TMP_MARK}", f"*{_DIGEST_SUFFIX}{_TMP_MARK}*"):
        for tmp in Path(ckpt_dir).glob(pattern):
            tmp.unlink(missing_ok=True)


def extra_path(ckpt_dir: Path) -> Path:
    """What the caller keeps beside the weights (normalisers, return scales)."""
    return Path(ckpt_dir) / "extra.pt"


def _snapshot_prefix(tag: str | None) -> str:
    return "ema" if tag is None else f"ema-{tag}"


def snapshot_path(ckpt_dir: Path, step: int, tag: str | None = None) -> Path:
    """The EMA snapshot at `step` (`tag`: which of several averages, see `ema_tag`)."""
    return Path(ckpt_dir) / f"{_snapshot_prefix(tag)}_{step:08d}.pt"


def snapshot_steps(ckpt_dir: Path, tag: str | None = None, *, any_tag: bool = False) -> list[int]:
    """Steps of the saved EMA snapshots of `tag` (or of every average), ascending, read from
    the file names alone."""
    pattern = "ema*_*.pt" if any_tag else f"{_snapshot_prefix(tag)}_*.pt"
    return sorted({int(p.stem.rsplit("_", 1)[1]) for p in Path(ckpt_dir).glob(pattern)})


def load_snapshot(
    ckpt_dir: Path, step: int | None = None, tag: str | None = None
) -> tuple[dict, int]:
    """EMA weights at `step` (default: the last one saved) -> (state_dict, step)."""
    ckpt_dir = Path(ckpt_dir)
    what = "EMA" if tag is None else f"EMA {tag}"
    if step is None:
        steps = snapshot_steps(ckpt_dir, tag)
        if not steps:
            raise FileNotFoundError(f"no {what} snapshots in {ckpt_dir}")
        step = steps[-1]
    path = snapshot_path(ckpt_dir, step, tag)
    if not path.exists():
        raise FileNotFoundError(f"no {what} snapshot for step {step} in {ckpt_dir}")
    return load_checkpoint(path), step


def stored_report(ckpt_dir: Path) -> dict[str, float | None]:
    """What `latest.pt` recorded of the training behind it: `step`, `sec_per_100_updates` over
    every timed update of every process that trained it (NaN: none timed), and `final_loss`,
    the last update's (None: not on record, as in a checkpoint written before it was kept)."""
    path = Path(ckpt_dir) / "latest.pt"
    if not path.exists():
        return {"step": float("nan"), "sec_per_100_updates": float("nan"), "final_loss": None}
    state = load_checkpoint(path)
    steps, seconds = state.get("timed_steps", 0), state.get("timed_seconds", 0.0)
    return {
        "step": float(state["step"]),
        "sec_per_100_updates": 100 * seconds / steps if steps else float("nan"),
        "final_loss": state.get("loss"),
    }


def completed_steps(ckpt_dir: Path) -> int:
    """Updates recorded in `latest.pt`, 0 if training never checkpointed."""
    path = Path(ckpt_dir) / "latest.pt"
    if not path.exists():
        return 0
    return int(load_checkpoint(path)["step"])


class Trainer:
    """Trains `module` by minimising `loss_fn(module, batch)`, batches from `sample_batch`.

    `sample_batch(rng, batch_size)` returns the batch (any structure `loss_fn` understands);
    `rng` is a numpy Generator whose state is checkpointed, so a resumed run draws the same
    batches as an uninterrupted one.
    """

    def __init__(
        self,
        module: nn.Module,
        sample_batch: Callable[[np.random.Generator, int], object],
        loss_fn: Callable[[nn.Module, object], torch.Tensor],
        settings: TrainSettings,
        ckpt_dir: Path,
        extra: dict | None = None,
        snapshot_steps: Iterable[int] = (),
        desc: str = "train",
    ):
        self.module = module
        self.sample_batch = sample_batch
        self.loss_fn = loss_fn
        self.s = settings
        self.ckpt_dir = Path(ckpt_dir)
        self.extra = extra or {}
        self.snapshot_steps = {int(x) for x in snapshot_steps} | {settings.steps}
        self.desc = desc
        if settings.ema_tracked and settings.ema_tag not in settings.averages():
            raise ValueError(
                f"ema_decay {settings.ema_decay} / ema_every {settings.ema_every} is not among "
                f"ema_tracked {list(settings.ema_tracked)}"
            )
        self.averages = {
            tag: EMA(module, decay, settings.ema_start, every)
            for tag, (decay, every) in settings.averages().items()
        }
        self.ema = self.averages[settings.ema_tag]
        self.optimizer = torch.optim.Adam(module.parameters(), lr=settings.lr)
        # Carried in `latest.pt`, so a model trained across several processes (or killed after
        # its last update, before its caller kept the report) still reports its rate and loss.
        self.timed_steps, self.timed_seconds = 0, 0.0
        self.loss: float | None = None

    def _save_snapshots(self, step: int) -> None:
        for tag, ema in self.averages.items():
            _atomic_save(ema.shadow.state_dict(), snapshot_path(self.ckpt_dir, step, tag))

    def _save(self, step: int, rng: np.random.Generator) -> None:
        _atomic_save(
            {
                "step": step,
                "model": self.module.state_dict(),
                # Every average kept, by tag ("None" for a single one); Trainer.ema is one.
                "averages": {str(t): e.shadow.state_dict() for t, e in self.averages.items()},
                "optimizer": self.optimizer.state_dict(),
                "torch_rng": torch.get_rng_state(),
                "cuda_rng": torch.cuda.get_rng_state_all() if torch.cuda.is_available() else [],
                "numpy_rng": rng.bit_generator.state,
                "timed_steps": self.timed_steps,
                "timed_seconds": self.timed_seconds,
                "loss": self.loss,
            },
            self.ckpt_dir / "latest.pt",
        )

    def _resume(self, rng: np.random.Generator) -> int:
        path = self.ckpt_dir / "latest.pt"
        if not path.exists():
            return 0
        state = load_checkpoint(path)
        self.module.load_state_dict(state["model"])
        # Resume points written before several averages were kept hold one, as "ema".
        saved = state.get("averages") or {"None": state["ema"]}
        for tag, ema in self.averages.items():
            ema.shadow.load_state_dict(saved[str(tag)])
        self.optimizer.load_state_dict(state["optimizer"])
        torch.set_rng_state(state["torch_rng"])
        if state.get("cuda_rng") and torch.cuda.is_available():
            torch.cuda.set_rng_state_all(state["cuda_rng"])
        rng.bit_generator.state = state["numpy_rng"]
        self.timed_steps = int(state.get("timed_steps", 0))
        self.timed_seconds = float(state.get("timed_seconds", 0.0))
        self.loss = state.get("loss")
        return int(state["step"])

    def run(self, log: Callable[[str, float, int], None] | None = None) -> dict[str, float | None]:
        """Train to `settings.steps` updates, resuming from `latest.pt` if present.

        Returns {'updates', 'resumed_from', 'sec_per_100_updates', 'final_loss'}: the rate over
        every timed update since update 0 (this process's and those it resumed from), the loss
        of the last update (also when resumed at the end, with nothing left to train; None when
        that checkpoint kept none).
        """
        self.ckpt_dir.mkdir(parents=True, exist_ok=True)
        _remove_stale_temporaries(self.ckpt_dir)
        if self.extra:
            _atomic_save(self.extra, extra_path(self.ckpt_dir))
        torch.manual_seed(self.s.seed)
        rng = np.random.default_rng(self.s.seed)
        start = self._resume(rng)
        self.module.train()
        device_type = next(self.module.parameters()).device.type
        bar = tqdm(
            range(start, self.s.steps),
            desc=self.desc,
            initial=start,
            total=self.s.steps,
            leave=False,
            mininterval=2.0,
        )
        for step in bar:
            tick = time.perf_counter()
            total = 0.0
            for _ in range(self.s.grad_accumulate):
                batch = self.sample_batch(rng, self.s.batch_size)
                with torch.autocast(device_type, dtype=torch.bfloat16, enabled=self.s.bf16):
                    loss = self.loss_fn(self.module, batch) / self.s.grad_accumulate
                loss.backward()
                total += float(loss.detach())
            if not np.isfinite(total):
                raise NonFiniteLossError(f"{self.desc}: loss is {total} at update {step}")
            self.optimizer.step()
            self.optimizer.zero_grad(set_to_none=True)
            for ema in self.averages.values():
                ema.step(self.module, step)
            done = step + 1
            # The first updates pay for allocator warm-up; leave them out of the timing.
            if step - start >= 5:
                self.timed_steps += 1
                self.timed_seconds += time.perf_counter() - tick
            self.loss = total
            if log is not None and (done % 10 == 0 or done == self.s.steps):
                log("loss", total, done)
            if done % self.s.checkpoint_every == 0 or done in self.snapshot_steps:
                self._save_snapshots(done)
                self._save(done, rng)
            if done % 50 == 0:
                bar.set_postfix(loss=f"{total:.4f}")
        if (
            start >= self.s.steps
            and not snapshot_path(self.ckpt_dir, self.s.steps, self.s.ema_tag).exists()
        ):
            self._save_snapshots(self.s.steps)
        timed = self.timed_steps
        sec_per_100 = 100 * self.timed_seconds / timed if timed else float("nan")
        if log is not None and timed and start < self.s.steps:
            log("sec_per_100_updates", sec_per_100, self.s.steps)
        return {
            "updates": float(self.s.steps),
            "resumed_from": float(start),
            "sec_per_100_updates": sec_per_100,
            # Resumed past this budget (a longer run's checkpoint): its loss is of a later update.
            "final_loss": self.loss if start <= self.s.steps else None,
        }
