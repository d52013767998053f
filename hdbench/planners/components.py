"""One trainable diffusion model (plus an optional return model) over one kind of training window.

A planner is a composition of components: Diffuser has one dense component, SD one sparse
component, HD a sparse high level and a K+1-step low level. Each component's weights are
determined by its own key (data, window kind, shape, network, budget, seed), so HD's high level
and SD share one trained model on disk.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import torch

from hdbench.data import windows
from hdbench.models.conditioning import Conditioning
from hdbench.models.diffusion import GaussianDiffusion, make_loss_weights
from hdbench.models.guidance import Guidance
from hdbench.models.normalize import Normalizer, fit_normalizer
from hdbench.models.trainer import (
    Trainer,
    completed_steps,
    extra_path,
    load_checkpoint,
    load_snapshot,
    snapshot_path,
    snapshot_steps,
    stored_report,
)
from hdbench.models.unet import TemporalUnet
from hdbench.planners.component_spec import DENSE, SPARSE, SPARSE_DA, ComponentSpec
from hdbench.planners.interfaces import MetricLogger
from hdbench.planners.value_model import VALUE_ERRORS_FILE, ValueModel

# Re-exported: planners and tests import the spec and the window kinds from here.
__all__ = ["DENSE", "SPARSE", "SPARSE_DA", "VALUE_ERRORS_FILE", "Component", "ComponentSpec"]

# The diffusion model's held-out loss: at most this many windows (evenly strided; a k25 H248
# U-Net scores ~50 windows/s on one core), in batches.
_DIFFUSION_VAL_WINDOWS = 1024
_DIFFUSION_VAL_BATCH = 128


class Component:
    """A diffusion model over one window kind, in the data's units at its interface.

    Inputs and outputs of `sample` are unnormalised: x: (batch, length, feature_dim) with the
    observation in features [0, obs_dim).
    """

    def __init__(self, spec: ComponentSpec, name: str, device: str = "cpu"):
        self.spec = spec
        self.name = name
        self.device = device
        self.normalizer: Normalizer | None = None
        self.diffusion = self._build_diffusion()
        self.value = ValueModel(spec, name, self, device)
        self.step: int | None = None
        # Sampling only, so not part of the spec or its key: DDIM over this many of the
        # training timesteps (capped at T); None samples DDPM over all T.
        self.sample_steps: int | None = None

    def _build_diffusion(self) -> GaussianDiffusion:
        # Built on the CPU, whatever the default device, then moved: the weights' initial
        # values come from the CPU's random stream on every device, as they always have.
        with torch.device("cpu"):
            return self._new_diffusion().to(self.device)

    def _new_diffusion(self) -> GaussianDiffusion:
        s = self.spec
        net = TemporalUnet(s.feature_dim, s.dim, s.dim_mults, s.kernel_size)
        act_slice = (
            slice(s.obs_dim, s.obs_dim + s.act_dim)
            if s.act_dim and (s.with_actions or s.kind == SPARSE_DA)
            else None
        )
        weights = make_loss_weights(
            s.length, s.feature_dim, act_slice, s.action_weight, s.loss_discount
        )
        return GaussianDiffusion(
            net,
            s.length,
            s.feature_dim,
            s.n_diffusion_steps,
            s.predict_epsilon,
            s.clip_denoised,
            weights,
        )

    # ---- data ---------------------------------------------------------------------------------
    def gather(self, flat: windows.FlatData, starts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """starts: (B,) -> windows x: (B, length, feature_dim) and their returns (B,)."""
        s = self.spec
        if s.kind == DENSE:
            obs, act = windows.dense(flat, starts, s.length)
            x = np.concatenate([obs, act], axis=-1) if s.with_actions else obs
        elif s.kind == SPARSE:
            if s.with_actions:
                x = np.concatenate(
                    windows.sparse(flat, starts, s.length, s.K, with_actions=True), -1
                )
            else:
                x = windows.sparse(flat, starts, s.length, s.K)
        else:
            x = windows.sparse_dense_actions(flat, starts, s.length, s.K)
        span = s.span if s.value_in_window else None
        returns = windows.discounted_return(
            flat, starts, s.discount, span, termination_penalty=s.termination_penalty
        )
        return x.astype(np.float32), returns.astype(np.float32)

    def _fit_normalizer(self, flat: windows.FlatData) -> Normalizer:
        s = self.spec
        # Each distinct row once: P copies of a terminal state would skew a Gaussian fit.
        rows = flat.distinct_rows()
        obs, act = flat.obs[rows], flat.act[rows]
        parts = [obs]
        if s.kind == SPARSE_DA:
            parts += [act] * s.K
        elif s.with_actions:
            parts.append(act)
        return fit_normalizer(s.normalizer, np.concatenate(parts, axis=-1))

    def _check_padding(self, flat: windows.FlatData) -> None:
        s = self.spec
        if s.terminal_padding and flat.terminal_pad < s.span - 1:
            raise ValueError(
                f"{self.name}: windows of {s.span} steps need >= {s.span - 1} absorbing steps "
                f"after each termination; the data has {flat.terminal_pad}"
            )
        if not s.terminal_padding and flat.terminal_pad:
            raise ValueError(
                f"{self.name}: the data carries terminal padding but this component trains "
                "without it (terminal_padding false)"
            )

    def value_split(self, starts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """starts: (M,) -> (J's training starts, held-out starts) (`ValueModel.split`)."""
        return self.value.split(starts)

    # J's weights and return scale live on `self.value`; planners and tests read and set them
    # here.
    @property
    def value_net(self) -> torch.nn.Module | None:
        return self.value.net

    @value_net.setter
    def value_net(self, net: torch.nn.Module | None) -> None:
        self.value.net = net

    @property
    def value_scale(self) -> tuple[float, float]:
        """(mean, std) of J's training returns: J predicts z-scores."""
        return self.value.scale

    @value_scale.setter
    def value_scale(self, scale: tuple[float, float]) -> None:
        self.value.scale = scale

    def condition(self, x_norm: torch.Tensor, goal: bool) -> Conditioning:
        """Training-time conditions: the first (and with `goal` the last) observation."""
        s = self.spec
        steps = [0, -1] if goal else [0]
        return Conditioning.at_steps(
            x_norm.shape[0],
            s.length,
            s.feature_dim,
            steps,
            [x_norm[:, i, : s.obs_dim] for i in steps],
            slice(0, s.obs_dim),
        )

    # ---- training -----------------------------------------------------------------------------
    def needs_training(self, ckpt_dir: Path) -> bool:
        """Whether `fit` would train (rather than only load) the diffusion model or J."""
        s = self.spec
        ckpt_dir = Path(ckpt_dir)
        if completed_steps(ckpt_dir) < s.train.steps:
            return True
        return self.value.needs_training(ckpt_dir / "value")

    def snapshot_problem(self, ckpt_dir: Path, steps: Iterable[int] = ()) -> str:
        """Why `ckpt_dir` cannot give this component's weights at its budget and at `steps`
        ('' when it can). A folder shared across budgets keeps the snapshots its runs wrote
        (checkpoint_every multiples, their evaluation steps); training only goes forward, so a
        step it already passed without writing one never gets it."""
        s, ckpt_dir = self.spec, Path(ckpt_dir)
        tag = s.train.ema_tag
        wanted = {int(x) for x in steps if int(x) <= s.train.steps} | {s.train.steps}
        folders = [(ckpt_dir, "", sorted(wanted))]
        if s.value_steps:
            folders.append((ckpt_dir / "value", "J's ", [s.value_steps]))
        for folder, what, needed in folders:
            done = completed_steps(folder)
            missing = [
                x for x in needed if x <= done and not snapshot_path(folder, x, tag).is_file()
            ]
            if missing:
                held = snapshot_steps(folder, tag)
                return (
                    f"{self.name}: {what}model folder {folder} was trained to {done:,} updates "
                    "by a run with another budget or evaluation steps and holds snapshots at "
                    f"updates {held or 'none'}, not at "
                    f"{missing} (this cell's budget {s.train.steps:,} and evaluation steps). "
                    "Either ask for a budget and evaluation checkpoints among those, or rerun "
                    "with --force to retrain the folder from update 0"
                )
        return ""

    def fit(
        self,
        flat: windows.FlatData,
        ckpt_dir: Path,
        log: MetricLogger,
        snapshot_steps: tuple[int, ...] = (),
    ) -> dict[str, float]:
        """Train (resuming from `ckpt_dir`) and leave the final EMA weights loaded."""
        s = self.spec
        ckpt_dir = Path(ckpt_dir)
        starts_all, held_out = windows.holdout_starts(flat, s.span, s.val_fraction)
        if len(starts_all) == 0:
            raise ValueError(
                f"{self.name}: no training window of {s.span} steps fits inside any episode"
                + (f" before its held-out last {s.val_fraction:.0%}" if s.val_fraction else "")
            )
        if s.val_fraction and len(held_out) == 0:
            raise ValueError(
                f"{self.name}: val_fraction {s.val_fraction}: no window of {s.span} steps fits "
                "in the held-out part of any episode; allowed: a larger fraction, or 0"
            )
        self._check_padding(flat)
        # One read of `latest.pt` (the optimiser and every weight average) for both the step
        # and the training it kept.
        stored = stored_report(ckpt_dir)
        done = 0 if math.isnan(stored["step"]) else int(stored["step"])
        if done >= s.train.steps:
            # Trained before, perhaps by a run with a longer budget: read this budget's snapshot,
            # and the rate and last loss its checkpoint kept (the loss only if it is this
            # budget's last update).
            self._load_diffusion(ckpt_dir, s.train.steps)
            report = {
                "updates": float(s.train.steps),
                "resumed_from": float(done),
                "sec_per_100_updates": stored["sec_per_100_updates"],
                "final_loss": stored["final_loss"] if done == s.train.steps else None,
            }
        else:
            report = self._train_diffusion(flat, starts_all, ckpt_dir, log, snapshot_steps)
        if len(held_out):
            losses = self._diffusion_val_losses(flat, held_out, ckpt_dir, snapshot_steps)
            for step, loss in losses.items():
                log(f"{self.name}/val_loss", loss, step)
            report["val_loss"] = losses[s.train.steps]
            report["val_windows"] = float(len(held_out))
        if s.value_steps:
            report.update(self.value.fit(flat, starts_all, ckpt_dir / "value", log))
        return report

    def _train_diffusion(
        self,
        flat: windows.FlatData,
        starts_all: np.ndarray,
        ckpt_dir: Path,
        log: MetricLogger,
        snapshot_steps: tuple[int, ...],
    ) -> dict[str, float]:
        s = self.spec
        self.normalizer = self._fit_normalizer(flat)
        norm = self.normalizer

        def sample_batch(rng: np.random.Generator, batch: int) -> torch.Tensor:
            x, _ = self.gather(flat, rng.choice(starts_all, batch))
            return torch.as_tensor(norm.normalize(x), device=self.device)

        def loss_fn(diffusion: GaussianDiffusion, x: torch.Tensor) -> torch.Tensor:
            return diffusion.loss(x, self.condition(x, s.condition_goal))

        # A fresh module per fit, so the initial weights depend on the seed alone and the
        # sampling module (`self.diffusion`, EMA weights, no grads) never doubles as the trainee.
        torch.manual_seed(s.train.seed)
        trainer = Trainer(
            self._build_diffusion(),
            sample_batch,
            loss_fn,
            s.train,
            ckpt_dir,
            extra={"normalizer": norm.state_dict()},
            snapshot_steps=snapshot_steps,
            desc=self.name,
        )
        report = trainer.run(lambda k, v, step: log(f"{self.name}/{k}", v, step))
        self.diffusion.load_state_dict(trainer.ema.shadow.state_dict())
        self.diffusion.eval()
        self.step = s.train.steps
        return report

    def _diffusion_val_losses(
        self,
        flat: windows.FlatData,
        held_out: np.ndarray,
        ckpt_dir: Path,
        snapshot_steps: tuple[int, ...],
    ) -> dict[int, float]:
        """The diffusion loss on held-out windows at each snapshot step up to the budget (the
        budget's always), as in training but with t and the noise from a generator of the
        seed, so each number is reproducible; read from `val_loss.json` where an earlier fit
        stored it (a snapshot's weights never change). Leaves the budget's weights loaded."""
        s = self.spec
        path = Path(ckpt_dir) / "val_loss.json"
        stored = json.loads(path.read_text()) if path.is_file() else {}
        steps = sorted({int(x) for x in snapshot_steps if int(x) <= s.train.steps})
        steps = [x for x in steps if x != s.train.steps] + [s.train.steps]
        picked = held_out[:: max(1, -(-len(held_out) // _DIFFUSION_VAL_WINDOWS))]
        out: dict[int, float] = {}
        for step in steps:
            if str(step) in stored:
                out[step] = float(stored[str(step)])
                continue
            if not snapshot_path(ckpt_dir, step, s.train.ema_tag).is_file():
                continue
            self._load_diffusion(ckpt_dir, step)
            out[step] = stored[str(step)] = self._held_out_loss(flat, picked)
        self._load_diffusion(ckpt_dir, s.train.steps)
        tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")
        tmp.write_text(json.dumps(stored, sort_keys=True))
        os.replace(tmp, path)
        return out

    def _held_out_loss(self, flat: windows.FlatData, starts: np.ndarray) -> float:
        """The loaded diffusion model's mean training loss over the windows at `starts`."""
        s, norm = self.spec, self.normalizer
        generator = torch.Generator(device=self.device).manual_seed(s.train.seed)
        total = 0.0
        for lo in range(0, len(starts), _DIFFUSION_VAL_BATCH):
            x, _ = self.gather(flat, starts[lo : lo + _DIFFUSION_VAL_BATCH])
            x = torch.as_tensor(norm.normalize(x), device=self.device)
            with torch.inference_mode():
                loss = self.diffusion.loss(x, self.condition(x, s.condition_goal), generator)
            total += float(loss) * len(x)
        return total / len(starts)

    def value_val_errors(self, ckpt_dir: Path) -> tuple[np.ndarray, np.ndarray] | None:
        """(window starts (n,), J's squared errors (n,)) on its held-out windows, as the last fit
        scored them, or None (`ValueModel.stored_errors`)."""
        return self.value.stored_errors(Path(ckpt_dir) / "value")

    def _load_diffusion(self, ckpt_dir: Path, step: int | None) -> int:
        state, step = load_snapshot(ckpt_dir, step, self.spec.train.ema_tag)
        self.diffusion.load_state_dict(state)
        extra = load_checkpoint(extra_path(ckpt_dir))
        self.normalizer = Normalizer.from_state_dict(extra["normalizer"])
        self.diffusion.eval()
        self.step = step
        return step

    def checkpoint_files(self, ckpt_dir: Path, step: int) -> list[Path]:
        """The EMA snapshot at `step`, the extras beside it and J's final snapshot, where they
        exist. The folder is shared across budgets, so its last snapshot may be a longer run's."""
        ckpt_dir = Path(ckpt_dir)
        tag = self.spec.train.ema_tag
        files = [snapshot_path(ckpt_dir, step, tag), extra_path(ckpt_dir)]
        if self.spec.value_steps:
            files += self.value.files(ckpt_dir / "value")
        return [p for p in files if p.is_file()]

    def load(self, ckpt_dir: Path, step: int | None = None) -> int:
        """Load EMA weights at `step` (default: the last), the normaliser and J; -> the step."""
        ckpt_dir = Path(ckpt_dir)
        step = self._load_diffusion(ckpt_dir, step)
        if self.spec.value_steps:
            self.value.load(ckpt_dir / "value")
        return step

    # ---- sampling -----------------------------------------------------------------------------
    def score(self, x: np.ndarray) -> np.ndarray:
        """x: (batch, length, feature_dim) unnormalised samples -> (batch,) J's return estimate
        at t = 0, in raw return units (`ValueModel.score`)."""
        return self.value.score(x)

    def sample(
        self,
        pins: dict[int, np.ndarray],
        batch: int,
        generator: torch.Generator,
        guidance: Guidance | None = None,
    ) -> np.ndarray:
        """pins: point index -> observations (batch, obs_dim) to hold (unnormalised).

        `guidance`: value guidance built from this component's J (`guidance.return_guidance`),
        or None for plain sampling.

        Returns x: (batch, length, feature_dim), unnormalised; pinned observations exactly equal
        the normalised-then-unnormalised pins (float32 round trip).
        """
        if self.normalizer is None:
            raise RuntimeError(f"{self.name}: not trained or loaded")
        s = self.spec
        norm = self.normalizer
        steps = list(pins)
        values = []
        for step in steps:
            full = np.zeros((batch, s.feature_dim), dtype=np.float32)
            full[:, : s.obs_dim] = pins[step]
            values.append(torch.as_tensor(norm.normalize(full)[:, : s.obs_dim], device=self.device))
        cond = Conditioning.at_steps(
            batch, s.length, s.feature_dim, steps, values, slice(0, s.obs_dim)
        )
        if guidance is not None:
            x = self.diffusion.sample(cond, batch, guidance=guidance, generator=generator)
        else:
            # No gradient anywhere: inference mode drops autograd's per-op bookkeeping
            # (measured 2-5% per network call at batch 1 on the CPU).
            with torch.inference_mode():
                if self.sample_steps is not None:
                    steps_ddim = min(self.sample_steps, s.n_diffusion_steps)
                    x = self.diffusion.sample_ddim(cond, batch, steps_ddim, generator=generator)
                else:
                    x = self.diffusion.sample(cond, batch, generator=generator)
        out = norm.unnormalize(x.float().cpu().numpy())
        for step in steps:
            # Pins are held exactly in normalised space; restore the caller's values bit for bit.
            out[:, step, : s.obs_dim] = pins[step]
        return out
