"""Episode time limits that code outside a family needs (a report's cost estimate), kept below
the families so such code never imports a family's modules (and its simulator's)."""

from __future__ import annotations

# Gym-MuJoCo locomotion: gymnasium's (and D4RL's) 1000-step episodes.
LOCOMOTION_MAX_STEPS = 1000
