"""One trainable diffusion model (plus an optional return model) over one kind of training window.

A planner is a composition of components: Diffuser has one dense component, SD one sparse
component, HD a sparse high level and a K+1-step low level. Each component's weights are
determined by its own key (data, window kind, shape, network, budget, seed), so HD's high level
and SD share one trained model on disk.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Iterable
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np
import torch

from hdbench.data import windows
from hdbench.models.conditioning import Conditioning
from hdbench.models.diffusion import GaussianDiffusion, make_loss_weights
from hdbench.models.guidance import Guidance, ValueNet, value_loss
from hdbench.models.normalize import Normalizer, fit_normalizer
from hdbench.models.trainer import (
    Trainer,
    TrainSettings,
    completed_steps,
    extra_path,
    load_checkpoint,
    load_snapshot,
    snapshot_path,
    snapshot_steps,
    stored_report,
)
from hdbench.models.unet import TemporalUnet
from hdbench.planners.interfaces import MetricLogger

# Window kinds: what one training example x: (length, feature) holds.
DENSE = "dense"  # s_t, a_t for H consecutive steps
SPARSE = "sparse"  # every K-th state s_0, s_K, ... (optionally with a_0, a_K, ...)
SPARSE_DA = "sparse_da"  # every K-th state with the K dense actions of each jump

# Spec fields added after keys were first stored: left out of the key at their default value, so
# every existing key (and the trained folder it names) stays what it was.
_KEYED_ONLY_OFF_DEFAULT = (
    "terminal_padding",
    "termination_penalty",
    "value_val_fraction",
    "val_fraction",
)

# J's validation loss reads at most this many held-out windows (evenly strided), in batches.
_VAL_WINDOWS = 20000
_VAL_BATCH = 1024
# The diffusion model's held-out loss: at most this many windows (evenly strided; a k25 H248
# U-Net scores ~50 windows/s on one core), in batches.
_DIFFUSION_VAL_WINDOWS = 1024
_DIFFUSION_VAL_BATCH = 128
# Beside J's snapshots: one row per scored held-out window (its start, J's squared error).
VALUE_ERRORS_FILE = "val_errors.csv"


@dataclass(frozen=True)
class ComponentSpec:
    """Everything that determines one component's trained weights (with the data key)."""

    kind: str
    length: int  # points in x (H for dense, n_points for sparse kinds, K + 1 for segments)
    K: int  # stride between points (1 for dense)
    obs_dim: int
    act_dim: int
    with_actions: bool  # dense/sparse: append a_t to each point
    dim: int
    dim_mults: tuple[int, ...]
    kernel_size: int
    n_diffusion_steps: int
    predict_epsilon: bool
    clip_denoised: bool
    action_weight: float
    loss_discount: float
    normalizer: str
    train: TrainSettings
    value_steps: int = 0  # updates of the return model J; 0 = no J
    discount: float = 0.99
    condition_goal: bool = True  # mazes pin the last point to the goal; reward tasks do not
    # J's target: False = discounted return-to-go of the whole trajectory from the window's start
    # (Diffuser; SD's "return of the full trajectory"), True = the return inside the window (HD's
    # low-level segments).
    value_in_window: bool = False
    # Windows of terminated episodes run into absorbing padding (`windows.FlatData`); the flat
    # data must then carry at least span - 1 padding steps.
    terminal_padding: bool = False
    # Added to a terminated episode's last reward in J's targets.
    termination_penalty: float = 0.0
    # Fraction of window starts held out from J's training to measure its validation loss.
    value_val_fraction: float = 0.0
    # Fraction of every episode's last steps held out from training (`windows.holdout_starts`);
    # the diffusion model reports its loss there at each snapshot.
    val_fraction: float = 0.0

    @property
    def feature_dim(self) -> int:
        if self.kind == SPARSE_DA:
            return self.obs_dim + self.K * self.act_dim
        return self.obs_dim + (self.act_dim if self.with_actions else 0)

    @property
    def span(self) -> int:
        """Dense steps one window covers in the data."""
        if self.kind == DENSE:
            return self.length
        # Sparse kinds need states up to s_{(n-1)K}; SD-DA's last actions are zero-padded past
        # an episode's end, so it uses the same windows as SD.
        return windows.sparse_span(self.length, self.K)

    def key(self, data_key: str) -> str:
        """Hash of everything but the number of updates: with a constant learning rate and
        checkpointed RNG state, a shorter budget is a prefix of a longer one, so a longer run
        resumes from a shorter one's checkpoint and budget curves read snapshots of one run."""
        values = asdict(self)
        train = values["train"]
        train.pop("steps")
        train.pop("checkpoint_every")
        if train["ema_tracked"]:
            # Which of the tracked averages plans is not part of the weights: configs that
            # differ only in that choice read one run.
            train.pop("ema_decay")
            train.pop("ema_every")
            train["ema_tracked"] = sorted([float(d), int(e)] for d, e in train["ema_tracked"])
        else:
            train.pop("ema_tracked")
        defaults = {f.name: f.default for f in fields(self)}
        for name in _KEYED_ONLY_OFF_DEFAULT:
            if values[name] == defaults[name]:
                values.pop(name)
        blob = json.dumps({"data": data_key, **values}, sort_keys=True, default=list)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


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
        self.value_net: ValueNet | None = None
        self.value_scale = (0.0, 1.0)  # (mean, std) of training returns, J predicts z-scores
        self.step: int | None = None
        # Sampling only, so not part of the spec or its key: DDIM over this many of the
        # training timesteps (capped at T); None samples DDPM over all T.
        self.sample_steps: int | None = None

    def _build_diffusion(self) -> GaussianDiffusion:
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
        ).to(self.device)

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
        return bool(s.value_steps) and completed_steps(ckpt_dir / "value") < s.value_steps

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
            value_dir = ckpt_dir / "value"
            train_starts, val_starts = self.value_split(starts_all)
            if completed_steps(value_dir) >= s.value_steps:
                self._load_value(value_dir)
            else:
                report.update(self._fit_value(flat, train_starts, value_dir, log))
            if len(val_starts):
                val_loss = self._value_val_loss(flat, val_starts, value_dir)
                report["value_val_loss"] = val_loss
                log(f"{self.name}/value_val_loss", val_loss, s.value_steps)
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

    def _fit_value(
        self, flat: windows.FlatData, starts_all: np.ndarray, ckpt_dir: Path, log: MetricLogger
    ) -> dict[str, float]:
        s = self.spec
        _, returns = self.gather(flat, starts_all[:: max(1, len(starts_all) // 20000)])
        self.value_scale = (float(returns.mean()), float(returns.std() + 1e-6))
        mean, std = self.value_scale
        norm = self.normalizer
        diffusion = self.diffusion

        def sample_batch(rng: np.random.Generator, batch: int):
            x, ret = self.gather(flat, rng.choice(starts_all, batch))
            x = torch.as_tensor(norm.normalize(x), device=self.device)
            return x, torch.as_tensor((ret - mean) / std, device=self.device)

        def loss_fn(net: ValueNet, batch) -> torch.Tensor:
            x, target = batch
            return value_loss(net, diffusion, x, target, self.condition(x, goal=False))

        settings = TrainSettings(**{**asdict(s.train), "steps": s.value_steps})
        torch.manual_seed(s.train.seed)
        trainer = Trainer(
            self._build_value_net(),
            sample_batch,
            loss_fn,
            settings,
            ckpt_dir,
            extra={"value_scale": torch.tensor(self.value_scale)},
            desc=f"{self.name}-J",
        )
        report = trainer.run(lambda k, v, step: log(f"{self.name}/value_{k}", v, step))
        self.value_net = trainer.ema.shadow
        return {f"value_{k}": v for k, v in report.items()}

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

    def _value_val_loss(
        self, flat: windows.FlatData, val_starts: np.ndarray, value_dir: Path
    ) -> float:
        """J's MSE on the held-out windows in raw return units, read from `value_dir` when an
        earlier fit stored it (J's weights are fixed once trained, so is the number).

        As in training, each window is noised to a random diffusion step t and J scores x_t; t
        and the noise come from a generator of the seed, so the number is reproducible. J
        regresses z-scores, so its z-score MSE is multiplied back by std^2. Each scored
        window's squared error goes to `val_errors.csv` beside it (window start, error), so a
        report can pair two planners' J on the same windows; a J scored before that file
        existed gets it here, recomputed (the same draws, so the same errors).
        """
        path = value_dir / "val_loss.json"
        stored = json.loads(path.read_text()) if path.is_file() else None
        if stored is not None and (value_dir / VALUE_ERRORS_FILE).is_file():
            return float(stored["value_val_loss"])
        picked, errors = self._value_errors(flat, val_starts)
        val_loss = float(errors.astype(np.float64).mean())
        if stored is not None and not math.isclose(
            val_loss, float(stored["value_val_loss"]), rel_tol=1e-4
        ):
            raise ValueError(
                f"{self.name}: J's held-out loss recomputed in {value_dir} is {val_loss:.6g}, "
                f"but val_loss.json there holds {stored['value_val_loss']:.6g}: the weights "
                "or the data changed since it was scored"
            )
        _write_value_errors(value_dir / VALUE_ERRORS_FILE, picked, errors)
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

    def _value_errors(
        self, flat: windows.FlatData, val_starts: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """-> (scored window starts (n,), J's squared error on each (n,), in return units)."""
        s = self.spec
        mean, std = self.value_scale
        norm, diffusion = self.normalizer, self.diffusion
        picked = val_starts[:: max(1, -(-len(val_starts) // _VAL_WINDOWS))]
        generator = torch.Generator(device=self.device).manual_seed(s.train.seed)
        chunks = []
        for lo in range(0, len(picked), _VAL_BATCH):
            x, ret = self.gather(flat, picked[lo : lo + _VAL_BATCH])
            x = torch.as_tensor(norm.normalize(x), device=self.device)
            target = torch.as_tensor((ret - mean) / std, device=self.device)
            cond = self.condition(x, goal=False)
            with torch.no_grad():
                z_sq = value_loss(
                    self.value_net, diffusion, x, target, cond, generator, reduce=False
                )
            chunks.append(z_sq.double().cpu().numpy() * std**2)
        return np.asarray(picked), np.concatenate(chunks) if chunks else np.zeros(0)

    def value_val_errors(self, ckpt_dir: Path) -> tuple[np.ndarray, np.ndarray] | None:
        """(window starts (n,), J's squared errors (n,)) on its held-out windows, as the last fit
        scored them, or None (no J, no held-out windows, or not scored yet)."""
        path = Path(ckpt_dir) / "value" / VALUE_ERRORS_FILE
        if not self.spec.value_steps or not path.is_file():
            return None
        table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        return table[:, 0].astype(np.int64), table[:, 1]

    def _build_value_net(self) -> ValueNet:
        s = self.spec
        return ValueNet(s.feature_dim, s.dim, s.dim_mults, s.kernel_size).to(self.device)

    def _load_diffusion(self, ckpt_dir: Path, step: int | None) -> int:
        state, step = load_snapshot(ckpt_dir, step, self.spec.train.ema_tag)
        self.diffusion.load_state_dict(state)
        extra = load_checkpoint(extra_path(ckpt_dir))
        self.normalizer = Normalizer.from_state_dict(extra["normalizer"])
        self.diffusion.eval()
        self.step = step
        return step

    def _load_value(self, value_dir: Path) -> None:
        """J has its own budget (`value_steps`), independent of the diffusion model's step."""
        self.value_net = self._build_value_net()
        state, _ = load_snapshot(value_dir, self.spec.value_steps, self.spec.train.ema_tag)
        self.value_net.load_state_dict(state)
        self.value_net.eval()
        scale = load_checkpoint(extra_path(value_dir))["value_scale"]
        self.value_scale = (float(scale[0]), float(scale[1]))

    def checkpoint_files(self, ckpt_dir: Path, step: int) -> list[Path]:
        """The EMA snapshot at `step`, the extras beside it and J's final snapshot, where they
        exist. The folder is shared across budgets, so its last snapshot may be a longer run's."""
        ckpt_dir = Path(ckpt_dir)
        tag = self.spec.train.ema_tag
        files = [snapshot_path(ckpt_dir, step, tag), extra_path(ckpt_dir)]
        if self.spec.value_steps:
            value_dir = ckpt_dir / "value"
            files += [
                snapshot_path(value_dir, self.spec.value_steps, tag),
                extra_path(value_dir),
                value_dir / "val_loss.json",
                value_dir / VALUE_ERRORS_FILE,
            ]
        return [p for p in files if p.is_file()]

    def load(self, ckpt_dir: Path, step: int | None = None) -> int:
        """Load EMA weights at `step` (default: the last), the normaliser and J; -> the step."""
        ckpt_dir = Path(ckpt_dir)
        step = self._load_diffusion(ckpt_dir, step)
        if self.spec.value_steps:
            self._load_value(ckpt_dir / "value")
        return step

    # ---- sampling -----------------------------------------------------------------------------
    def score(self, x: np.ndarray) -> np.ndarray:
        """x: (batch, length, feature_dim) unnormalised samples -> (batch,) J's return estimate
        at t = 0 (a finished sample), in raw return units."""
        if self.value_net is None:
            raise RuntimeError(f"{self.name}: no return model J (value_steps 0 or not loaded)")
        if self.normalizer is None:
            raise RuntimeError(f"{self.name}: not trained or loaded")
        x_norm = torch.as_tensor(
            np.asarray(self.normalizer.normalize(x), dtype=np.float32), device=self.device
        )
        t = torch.zeros(len(x_norm), dtype=torch.long, device=self.device)
        with torch.no_grad():
            z = self.value_net(x_norm, t).float().cpu().numpy()
        mean, std = self.value_scale
        return z * std + mean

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


def _write_value_errors(path: Path, starts: np.ndarray, errors: np.ndarray) -> None:
    """One row per window (start, squared error), written atomically."""
    tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")
    lines = ["window_start,squared_error"]
    lines += [f"{int(a)},{float(b):.9g}" for a, b in zip(starts, errors, strict=True)]
    tmp.write_text("\n".join(lines) + "\n")
    os.replace(tmp, path)
