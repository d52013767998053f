"""Gym-MuJoCo locomotion (Hopper, Walker2d, HalfCheetah) with D4RL-style offline datasets."""
