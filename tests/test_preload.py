"""A long command imports all of hdbench before it starts, so an edit or a `git pull` during
the run cannot mix two versions of the code into its results."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import hdbench

PACKAGE = Path(hdbench.__file__).parent


def _module_names() -> set[str]:
    names = set()
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        names.add(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


@pytest.mark.slow
def test_every_module_is_imported_but_rays_executor():
    script = (
        "import sys; from hdbench.preload import import_all; import_all(); "
        "print('\\n'.join(m for m in sys.modules if m.startswith('hdbench')))"
    )
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True
    ).stdout
    expected = _module_names() - {"hdbench.executors.ray_executor"}
    assert expected - set(out.split()) == set()
    # A family's internals, which its family module imports only when first needed:
    assert "hdbench.families.common.rollout" in expected


@pytest.mark.slow
@pytest.mark.parametrize(
    "argv",
    [
        # A valid suite, then a flag refused once the run is set up (Ray's flags without Ray).
        ["run", "suites/demo.yaml", "--no-mlflow", "--gpus-per-cell", "1"],
        ["sweep", "suites/sweep_smoke.yaml", "--no-mlflow", "--gpus-per-cell", "1"],
        ["data", "generate", "no-such-data"],
    ],
)
def test_long_commands_import_everything_before_they_start(argv):
    script = (
        "import sys; from hdbench import cli; "
        f"code = cli.main({argv!r}); "
        "print(code, 'hdbench.families.common.rollout' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, cwd=PACKAGE.parent
    )
    assert out.stdout.split()[-2:] == ["2", "True"], out.stderr


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_a_bad_suite_is_refused_before_the_imports(command):
    script = (
        "import sys; from hdbench import cli; "
        f"code = cli.main([{command!r}, 'no-such-suite']); "
        "print(code, 'torch' in sys.modules, 'hdbench.families.common.rollout' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert out.stdout.split() == ["2", "False", "False"], out.stderr
