"""Behaviour cloning: the reference row of the offline-RL tables (the paper's BC column), not a
method of the paper. An MLP maps the normalised observation to the normalised action and is
trained by mean squared error on every (observation, action) of the data, with the same
resumable trainer, EMA and snapshots as the diffusion planners, so it runs as an ordinary
baseline (`planner: bc`): cached, resumed, evaluated along the budget, in closed loop.

Of the config it reads the training numbers (`train_steps`, `batch_size`, `lr`, EMA,
checkpoints, `seed`) and `normalizer`; horizons, diffusion and guidance do not apply. The net
is D4RL's BC baseline's: two hidden layers of 256 ReLU units.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import torch
from torch import nn

from hdbench.data import windows
from hdbench.models.normalize import Normalizer, fit_normalizer
from hdbench.models.trainer import (
    Trainer,
    extra_path,
    load_checkpoint,
    load_snapshot,
    snapshot_path,
)
from hdbench.planners import check
from hdbench.planners.base import PlannerDefaults, data_key_of, train_settings
from hdbench.planners.config import PlannerConfig
from hdbench.planners.interfaces import MetricLogger, TrainReport, no_log

HIDDEN = (256, 256)
# In every model key: a change to what BC trains makes new keys, never reuses old weights.
BC_VERSION = 1


def _mlp(obs_dim: int, act_dim: int) -> nn.Sequential:
    layers: list[nn.Module] = []
    width = obs_dim
    for h in HIDDEN:
        layers += [nn.Linear(width, h), nn.ReLU()]
        width = h
    layers.append(nn.Linear(width, act_dim))
    return nn.Sequential(*layers)


class BCPlanner(PlannerDefaults):
    """See the module docstring. One component, `policy`, under `model_root/<its key>/`."""

    name = "bc"

    def __init__(self, config: PlannerConfig, obs_dim: int, act_dim: int, device: str = "cpu"):
        check(config)
        self.config = config
        self.obs_dim = obs_dim
        self.act_dim = act_dim
        self.device = device
        # The acting net: it takes the EMA weights (`load`); training has a trainee of its own.
        self.net = _mlp(obs_dim, act_dim).to(device)
        self.obs_norm: Normalizer | None = None
        self.act_norm: Normalizer | None = None
        self.data_key: str | None = None

    def component_keys(self, data_key: str) -> dict[str, str]:
        """{'policy': hash of what determines the weights}; like the diffusion models' keys it
        leaves out `train_steps`, so a longer budget continues a shorter one."""
        c = self.config
        what = {
            "bc_version": BC_VERSION,
            "data": data_key,
            "dims": [self.obs_dim, self.act_dim],
            "hidden": list(HIDDEN),
            "normalizer": c.normalizer,
            "batch_size": c.batch_size,
            "lr": c.lr,
            "grad_accumulate": c.grad_accumulate,
            "ema": [c.ema_decay, c.ema_start, c.ema_every],
            "ema_tracked": [list(x) for x in c.ema_tracked],
            "bf16": c.bf16,
            "seed": c.seed,
        }
        blob = json.dumps(what, sort_keys=True).encode()
        return {"policy": "bc-" + hashlib.sha256(blob).hexdigest()[:16]}

    def _ckpt(self, model_root: Path, data_key: str) -> Path:
        return Path(model_root) / self.component_keys(data_key)["policy"]

    def fit(
        self,
        episodes: list,
        model_root: Path,
        log: MetricLogger = no_log,
        data_key: str | None = None,
        snapshot_steps: tuple[int, ...] = (),
        parallel: bool = False,
    ) -> TrainReport:
        """Train (resuming) on every real step of `episodes`, then load the final weights."""
        flat = windows.FlatData.from_episodes(episodes, terminal_pad=0)
        self.data_key = data_key or data_key_of(flat)
        obs = flat.obs[flat.real].astype(np.float32)
        act = flat.act[flat.real].astype(np.float32)
        self.obs_norm = fit_normalizer(self.config.normalizer, obs)
        self.act_norm = fit_normalizer(self.config.normalizer, act)
        x = torch.as_tensor(self.obs_norm.normalize(obs), device=self.device)
        y = torch.as_tensor(self.act_norm.normalize(act), device=self.device)

        def sample_batch(rng: np.random.Generator, batch: int):
            idx = torch.as_tensor(rng.integers(0, len(x), batch), device=self.device)
            return x[idx], y[idx]

        def loss_fn(net: nn.Module, batch) -> torch.Tensor:
            inputs, target = batch
            return ((net(inputs) - target) ** 2).mean()

        ckpt = self._ckpt(model_root, self.data_key)
        settings = train_settings(self.config)
        # A fresh trainee per fit, so the initial weights depend on the seed alone (as the
        # diffusion components do).
        torch.manual_seed(self.config.seed)
        trainee = _mlp(self.obs_dim, self.act_dim).to(self.device)
        result = Trainer(
            trainee,
            sample_batch,
            loss_fn,
            settings,
            ckpt,
            extra={"obs_norm": self.obs_norm.state_dict(), "act_norm": self.act_norm.state_dict()},
            snapshot_steps=snapshot_steps,
            desc="bc",
        ).run(log=lambda k, v, s: log(f"policy/{k}", v, s))
        self.load(model_root, self.data_key)
        return TrainReport(components={"policy": result})

    def load(self, model_root: Path, data_key: str, step: int | None = None) -> int:
        """Load the EMA weights at `step` (default: `config.train_steps`); returns the step."""
        self.data_key = data_key
        ckpt = self._ckpt(model_root, data_key)
        step = self.config.train_steps if step is None else step
        weights, step = load_snapshot(ckpt, step, train_settings(self.config).ema_tag)
        self.net.load_state_dict(weights)
        self.net.eval()
        extra = load_checkpoint(extra_path(ckpt))
        self.obs_norm = Normalizer.from_state_dict(extra["obs_norm"])
        self.act_norm = Normalizer.from_state_dict(extra["act_norm"])
        return step

    def checkpoint_files(self, model_root: Path, data_key: str, step: int) -> dict[str, list[Path]]:
        """The EMA snapshot at `step` and the normalisers beside it (for MLflow)."""
        ckpt = self._ckpt(model_root, data_key)
        tag = train_settings(self.config).ema_tag
        return {"policy": [snapshot_path(ckpt, step, tag), extra_path(ckpt)]}

    @torch.no_grad()
    def act(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """obs: (N, obs_dim) -> actions (N, act_dim); goals are ignored (reward tasks)."""
        if self.obs_norm is None or self.act_norm is None:
            raise RuntimeError("BC has no weights: fit or load it first")
        x = torch.as_tensor(self.obs_norm.normalize(np.asarray(obs, dtype=np.float32)))
        return self.act_norm.unnormalize(self.net(x.to(self.device)).cpu().numpy())

    def plan_actions(self, obs: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        """(N, 1, act_dim): BC plans no further than its next action."""
        return self.act(obs, goals)[:, None]

    def plan(self, starts: np.ndarray, goals: np.ndarray | None) -> np.ndarray:
        raise ValueError(
            "BC has no state plans: evaluate it in closed loop (`eval: {mode: closed}`)"
        )

    def get_state(self) -> dict:
        """Nothing random: a rollout may save and resume it as it is."""
        return {}

    def set_state(self, state: dict) -> None:
        pass
