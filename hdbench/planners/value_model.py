"""A component's return model J: training it on the component's windows, loading it, scoring
samples with it, and its errors on held-out windows (Table 4's value errors).

J lives beside the diffusion model it guides (in `<component folder>/value`) and reads that
model's windows, normaliser and noise schedule, through `WindowModel`, so it is trained and
scored on exactly the x_t the guided sampler will hand it.

Shapes: windows x: (batch, length, feature_dim), unnormalised at this module's interface;
returns and J's outputs: (batch,), in raw return units unless a name says z-score.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict
from pathlib import Path
from typing import Protocol

import numpy as np
import torch

from hdbench.data import windows
from hdbench.models.conditioning import Conditioning
from hdbench.models.guidance import NoiseSchedule, ValueNet, value_loss
from hdbench.models.normalize import Normalizer
from hdbench.models.trainer import (
    Trainer,
    TrainSettings,
    completed_steps,
    extra_path,
    load_checkpoint,
    load_snapshot,
    snapshot_path,
)
from hdbench.planners.component_spec import ComponentSpec
from hdbench.planners.interfaces import MetricLogger

# J's validation loss reads at most this many held-out windows (evenly strided), in batches.
_VAL_WINDOWS = 20000
_VAL_BATCH = 1024
# J's return scale (mean, std) is fitted on at most about this many windows (evenly strided).
_SCALE_WINDOWS = 20000
# Beside J's snapshots: one row per scored held-out window (its start, J's squared error).
VALUE_ERRORS_FILE = "val_errors.csv"
# Beside J's snapshots: its held-out loss, so a later fit reads it instead of rescoring.
VALUE_LOSS_FILE = "val_loss.json"


class WindowModel(Protocol):
    """What J reads of the component it belongs to: its windows (`gather`: starts (B,) ->
    (x (B, length, feature_dim), returns (B,))), their training conditions, and the trained
    diffusion model's normaliser and noise schedule."""

    normalizer: Normalizer | None
    diffusion: NoiseSchedule

    def gather(
        self, flat: windows.FlatData, starts: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]: ...

    def condition(self, x_norm: torch.Tensor, goal: bool) -> Conditioning: ...


class ValueModel:
    """The return model J of one component. `net` is None until trained or loaded (or when
    the component has none); `scale` is (mean, std) of the training returns: J predicts
    z-scores."""

    def __init__(self, spec: ComponentSpec, name: str, owner: WindowModel, device: str = "cpu"):
        self.spec = spec
        self.name = name
        self.owner = owner
        self.device = device
        self.net: torch.nn.Module | None = None
        self.scale = (0.0, 1.0)

    # ---- data ---------------------------------------------------------------------------------
    def split(self, starts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """starts: (M,) -> (J's training starts, held-out starts), both ascending.

        A fixed fraction (`value_val_fraction`) of the starts, drawn by a generator of the seed
        alone, so a resumed run holds out the same windows. Windows overlap, so a held-out
        window shares most of its steps with training ones: the loss measures fit to the
        data's windows, not generalisation to unseen trajectories.
        """
        s = self.spec
        if not s.value_val_fraction or len(starts) < 2:
            return starts, starts[:0]
        n_val = min(len(starts) - 1, max(1, round(s.value_val_fraction * len(starts))))
        # Its own stream (seed, tag), apart from the trainer's batch draws.
        order = np.random.default_rng([s.train.seed, 0x7A1]).permutation(len(starts))
        return np.sort(starts[order[n_val:]]), np.sort(starts[order[:n_val]])

    # ---- training -----------------------------------------------------------------------------
    def needs_training(self, value_dir: Path) -> bool:
        return bool(self.spec.value_steps) and completed_steps(value_dir) < self.spec.value_steps

    def fit(
        self, flat: windows.FlatData, starts_all: np.ndarray, value_dir: Path, log: MetricLogger
    ) -> dict[str, float]:
        """Train J (resuming from `value_dir`) on its share of `starts_all`, or load it where it
        was trained, then score its held-out windows; the owner's diffusion model and
        normaliser must be loaded. -> the report's `value_*` entries."""
        s = self.spec
        train_starts, val_starts = self.split(starts_all)
        report: dict[str, float] = {}
        if completed_steps(value_dir) >= s.value_steps:
            self.load(value_dir)
        else:
            report.update(self._train(flat, train_starts, value_dir, log))
        if len(val_starts):
            val_loss = self.val_loss(flat, val_starts, value_dir)
            report["value_val_loss"] = val_loss
            log(f"{self.name}/value_val_loss", val_loss, s.value_steps)
        return report

    def _train(
        self, flat: windows.FlatData, starts_all: np.ndarray, ckpt_dir: Path, log: MetricLogger
    ) -> dict[str, float]:
        s, owner = self.spec, self.owner
        _, returns = owner.gather(flat, starts_all[:: max(1, len(starts_all) // _SCALE_WINDOWS)])
        self.scale = (float(returns.mean()), float(returns.std() + 1e-6))
        mean, std = self.scale
        norm = owner.normalizer
        diffusion = owner.diffusion

        def sample_batch(rng: np.random.Generator, batch: int):
            x, ret = owner.gather(flat, rng.choice(starts_all, batch))
            x = torch.as_tensor(norm.normalize(x), device=self.device)
            return x, torch.as_tensor((ret - mean) / std, device=self.device)

        def loss_fn(net: ValueNet, batch) -> torch.Tensor:
            x, target = batch
            return value_loss(net, diffusion, x, target, owner.condition(x, goal=False))

        settings = TrainSettings(**{**asdict(s.train), "steps": s.value_steps})
        torch.manual_seed(s.train.seed)
        trainer = Trainer(
            self.build(),
            sample_batch,
            loss_fn,
            settings,
            ckpt_dir,
            extra={"value_scale": torch.tensor(self.scale, device="cpu")},
            desc=f"{self.name}-J",
        )
        report = trainer.run(lambda k, v, step: log(f"{self.name}/value_{k}", v, step))
        self.net = trainer.ema.shadow
        return {f"value_{k}": v for k, v in report.items()}

    def build(self) -> ValueNet:
        """A fresh (random-init) J on this model's device."""
        s = self.spec
        # On the CPU first, whatever the default device: the same initial weights everywhere.
        with torch.device("cpu"):
            net = ValueNet(s.feature_dim, s.dim, s.dim_mults, s.kernel_size)
        return net.to(self.device)

    def load(self, value_dir: Path) -> None:
        """J has its own budget (`value_steps`), independent of the diffusion model's step."""
        self.net = self.build()
        state, _ = load_snapshot(value_dir, self.spec.value_steps, self.spec.train.ema_tag)
        self.net.load_state_dict(state)
        self.net.eval()
        scale = load_checkpoint(extra_path(value_dir))["value_scale"]
        self.scale = (float(scale[0]), float(scale[1]))

    def files(self, value_dir: Path) -> list[Path]:
        """J's final snapshot, its extras and its held-out scores (whether or not they exist)."""
        return [
            snapshot_path(value_dir, self.spec.value_steps, self.spec.train.ema_tag),
            extra_path(value_dir),
            value_dir / VALUE_LOSS_FILE,
            value_dir / VALUE_ERRORS_FILE,
        ]

    # ---- held-out errors ----------------------------------------------------------------------
    def val_loss(self, flat: windows.FlatData, val_starts: np.ndarray, value_dir: Path) -> float:
        """J's MSE on the held-out windows in raw return units, read from `value_dir` when an
        earlier fit stored it (J's weights are fixed once trained, so is the number).

        As in training, each window is noised to a random diffusion step t and J scores x_t; t
        and the noise come from a generator of the seed, so the number is reproducible. J
        regresses z-scores, so its z-score MSE is multiplied back by std^2. Each scored
        window's squared error goes to `val_errors.csv` beside it (window start, error), so a
        report can pair two planners' J on the same windows; a J scored before that file
        existed gets it here, recomputed (the same draws, so the same errors).
        """
        path = value_dir / VALUE_LOSS_FILE
        stored = json.loads(path.read_text()) if path.is_file() else None
        if stored is not None and (value_dir / VALUE_ERRORS_FILE).is_file():
            return float(stored["value_val_loss"])
        picked, errors = self.errors(flat, val_starts)
        val_loss = float(errors.astype(np.float64).mean())
        if stored is not None and not math.isclose(
            val_loss, float(stored["value_val_loss"]), rel_tol=1e-4
        ):
            raise ValueError(
                f"{self.name}: J's held-out loss recomputed in {value_dir} is {val_loss:.6g}, "
                f"but val_loss.json there holds {stored['value_val_loss']:.6g}: the weights "
                "or the data changed since it was scored"
            )
        _write_errors(value_dir / VALUE_ERRORS_FILE, picked, errors)
        if stored is not None:
            return float(stored["value_val_loss"])
        tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")
        tmp.write_text(
            json.dumps(
                {"value_val_loss": val_loss, "held_out": len(val_starts), "scored": len(picked)}
            )
        )
        os.replace(tmp, path)
        return val_loss

    def errors(
        self, flat: windows.FlatData, val_starts: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """-> (scored window starts (n,), J's squared error on each (n,), in return units)."""
        s, owner = self.spec, self.owner
        mean, std = self.scale
        norm, diffusion = owner.normalizer, owner.diffusion
        picked = val_starts[:: max(1, -(-len(val_starts) // _VAL_WINDOWS))]
        generator = torch.Generator(device=self.device).manual_seed(s.train.seed)
        chunks = []
        for lo in range(0, len(picked), _VAL_BATCH):
            x, ret = owner.gather(flat, picked[lo : lo + _VAL_BATCH])
            x = torch.as_tensor(norm.normalize(x), device=self.device)
            target = torch.as_tensor((ret - mean) / std, device=self.device)
            cond = owner.condition(x, goal=False)
            with torch.no_grad():
                z_sq = value_loss(self.net, diffusion, x, target, cond, generator, reduce=False)
            chunks.append(z_sq.double().cpu().numpy() * std**2)
        return np.asarray(picked), np.concatenate(chunks) if chunks else np.zeros(0)

    def stored_errors(self, value_dir: Path) -> tuple[np.ndarray, np.ndarray] | None:
        """(window starts (n,), J's squared errors (n,)) on its held-out windows, as the last fit
        scored them, or None (no J, no held-out windows, or not scored yet)."""
        path = Path(value_dir) / VALUE_ERRORS_FILE
        if not self.spec.value_steps or not path.is_file():
            return None
        table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        return table[:, 0].astype(np.int64), table[:, 1]

    # ---- scoring samples ----------------------------------------------------------------------
    def score(self, x: np.ndarray) -> np.ndarray:
        """x: (batch, length, feature_dim) unnormalised samples -> (batch,) J's return estimate
        at t = 0 (a finished sample), in raw return units."""
        norm = self.owner.normalizer
        if self.net is None:
            raise RuntimeError(f"{self.name}: no return model J (value_steps 0 or not loaded)")
        if norm is None:
            raise RuntimeError(f"{self.name}: not trained or loaded")
        x_norm = torch.as_tensor(
            np.asarray(norm.normalize(x), dtype=np.float32), device=self.device
        )
        t = torch.zeros(len(x_norm), dtype=torch.long, device=self.device)
        with torch.no_grad():
            z = self.net(x_norm, t).float().cpu().numpy()
        mean, std = self.scale
        return z * std + mean


def _write_errors(path: Path, starts: np.ndarray, errors: np.ndarray) -> None:
    """One row per window (start, squared error), written atomically."""
    tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")
    lines = ["window_start,squared_error"]
    lines += [f"{int(a)},{float(b):.9g}" for a, b in zip(starts, errors, strict=True)]
    tmp.write_text("\n".join(lines) + "\n")
    os.replace(tmp, path)
