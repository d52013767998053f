"""Publish a report folder whole: render into a hidden sibling, then swap it in.

A render writes every file into a fresh folder beside the report (`.<name>.rendering-<pid>-*`),
then exchanges the two folders in one `renameat2(RENAME_EXCHANGE)` (two renames where the file
system lacks it; the next render puts back a report a kill left between them). A killed render
therefore leaves the previous report as it was, never a README linking a plot already deleted.

What a render wrote is listed in the folder's hidden manifest (`MANIFEST`). The next render
drops those files (what it still writes, it writes again) and copies every other entry of the
folder into the new one: files a person put beside a report survive every re-render. A folder
rendered before manifests existed counts as rendered the files its README links and the fixed
outputs; anything else in it is kept. A non-empty folder that is no report at all (no manifest,
no rendered README: `--out .`, say) is refused rather than swapped away.
"""

from __future__ import annotations

import ctypes
import glob
import json
import os
import re
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from hdbench.errors import ConfigError

MANIFEST = ".hdbench-report.json"
# What every render before manifests wrote under fixed names, or by these patterns.
_FIXED = {
    "README.md",
    "table.tex",
    "table.csv",
    "claims.csv",
    "floors.csv",
    "time_to_score.csv",
    "claims_budget.csv",
}
_LEGACY_PATTERNS = ("table_*.csv",)
# A README this renderer wrote starts with its title, then this line.
_RENDERED = re.compile(r"# [^\n]*\n\n_Rendered by `hdbench report`")
_LINK = re.compile(r"\]\(([^)/:]+)\)")
_STAGE, _OLD = "rendering", "old"


@contextmanager
def staged(out_dir: Path) -> Iterator[Path]:
    """A fresh folder to render `out_dir`'s report into; on a clean exit it replaces
    `out_dir` (the files a person put there copied over), on an exception it is removed and
    `out_dir` is left as it was."""
    out_dir = Path(out_dir).absolute()
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    _recover(out_dir)
    rendered = previous_outputs(out_dir)
    stage = Path(tempfile.mkdtemp(prefix=_prefix(out_dir, _STAGE), dir=out_dir.parent))
    try:
        yield stage
        written = sorted(p.name for p in stage.iterdir())
        (stage / MANIFEST).write_text(json.dumps({"written": written}, indent=1) + "\n")
        _carry_over(out_dir, stage, rendered | set(written))
        _swap(stage, out_dir)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def previous_outputs(out_dir: Path) -> set[str]:
    """Names of the entries of `out_dir` that its last render wrote (ConfigError for a
    non-empty folder that holds no report)."""
    if not out_dir.exists():
        return set()
    if not out_dir.is_dir():
        raise ConfigError(f"report folder {out_dir} is a file; remove it or pass another --out")
    manifest = out_dir / MANIFEST
    if manifest.is_file():
        try:
            return {str(n) for n in json.loads(manifest.read_text())["written"]} | {MANIFEST}
        except (ValueError, KeyError, TypeError):
            pass  # a damaged manifest: read the folder as one from before manifests
    return _legacy_outputs(out_dir)


def _legacy_outputs(out_dir: Path) -> set[str]:
    readme = out_dir / "README.md"
    text = readme.read_text(errors="replace") if readme.is_file() else ""
    if not _RENDERED.match(text):
        others = sorted(p.name for p in out_dir.iterdir())
        if others:
            raise ConfigError(
                f"{out_dir} holds files no report wrote ({', '.join(others[:3])}"
                f"{', ...' if len(others) > 3 else ''}): a report replaces its whole folder, "
                "so render into a new or empty folder, or an earlier report's"
            )
        return set()
    names = set(_FIXED) | set(_LINK.findall(text))
    for pattern in _LEGACY_PATTERNS:
        names |= {p.name for p in out_dir.glob(pattern)}
    return names


def _carry_over(out_dir: Path, stage: Path, rendered: set[str]) -> None:
    # Copied, not moved: until the swap the old folder must stay whole.
    if not out_dir.is_dir():
        return
    for entry in out_dir.iterdir():
        if entry.name in rendered or (stage / entry.name).exists():
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.copytree(entry, stage / entry.name, symlinks=True)
        else:
            shutil.copy2(entry, stage / entry.name, follow_symlinks=False)


def _prefix(out_dir: Path, kind: str) -> str:
    return f".{out_dir.name}.{kind}-{os.getpid()}-"


def _swap(stage: Path, out_dir: Path) -> None:
    """Put `stage` at `out_dir`; the old report ends up at `stage` (removed by the caller)."""
    if not out_dir.exists():
        stage.rename(out_dir)
        return
    if _exchange(stage, out_dir):
        return
    old = Path(tempfile.mkdtemp(prefix=_prefix(out_dir, _OLD), dir=out_dir.parent))
    old.rmdir()
    out_dir.rename(old)
    # A kill here leaves no report but `old`: the next render (`_recover`) puts it back.
    stage.rename(out_dir)
    shutil.rmtree(old, ignore_errors=True)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two folders in one step (Linux renameat2); False where that is not available."""
    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    rc = renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange)
    return rc == 0


def _recover(out_dir: Path) -> None:
    """Clear what killed renders left beside `out_dir`: their half-written folders, and an old
    report parked between the two renames of a swap (restored when no report replaced it)."""
    for kind in (_OLD, _STAGE):
        for leftover in sorted(out_dir.parent.glob(f".{glob.escape(out_dir.name)}.{kind}-*")):
            pid = leftover.name.removeprefix(f".{out_dir.name}.{kind}-").split("-", 1)[0]
            if not pid.isdigit() or _alive(int(pid)):
                continue
            if kind == _OLD and not out_dir.exists():
                leftover.rename(out_dir)
            else:
                shutil.rmtree(leftover, ignore_errors=True)


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return False  # this process renders one report at a time
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
