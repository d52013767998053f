"""Where the project lives: the checkout with `suites/`, `results/`, `reports/`, `mlflow.db`."""

from __future__ import annotations

from pathlib import Path


def project_root() -> Path:
    """The checkout this package runs from, or the working directory for an installed copy."""
    here = Path(__file__).resolve().parent.parent
    if (here / "pyproject.toml").is_file():
        return here
    return Path.cwd()
