"""What determines one component's trained weights: its window kind, shapes, network, diffusion
and training settings (`ComponentSpec`), and the key that names its model folder.

Kept apart from `components` (which trains and samples) so the return model (`value_model`)
can name a spec's type without importing the component that owns it.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, fields

from hdbench.data import windows
from hdbench.models.trainer import TrainSettings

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
