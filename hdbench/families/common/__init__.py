"""Helpers two or more families share (closed-loop rollouts, grid mazes, reference policies), so
no family imports a sibling family."""
