"""Changing one baseline's overrides in a suite file in place, leaving every other line (and so
the comments, and the layout of the rest) as it was.

Suite files write a baseline as a one-line flow mapping (`  - {label: HD, planner: hd, ...}`);
that line is re-emitted with the new overrides and the file re-read to check it holds exactly
what was meant. A baseline written another way is not rewritten: the error says what to write.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

import yaml

from hdbench.errors import ConfigError


def _flow(mapping: dict[str, Any]) -> str:
    return yaml.safe_dump(mapping, default_flow_style=True, sort_keys=False, width=10**6).strip()


def _baseline_lines(lines: list[str], label: str) -> list[int]:
    """Indices of the lines that are a one-line flow mapping of a baseline labelled `label`."""
    out = []
    for i, line in enumerate(lines):
        m = re.match(r"^(\s*)-\s*(\{.*\})\s*(#.*)?$", line)
        if not m:
            continue
        try:
            item = yaml.safe_load(m.group(2))
        except yaml.YAMLError:
            continue
        if isinstance(item, dict) and item.get("label") == label and "planner" in item:
            out.append(i)
    return out


def set_override(path: Path, label: str, field: str, value: Any) -> tuple[Any, Any]:
    """Make `overrides.<field>` of baseline `label` in the suite file `path` equal `value`
    (None: remove the key; an empty `overrides` goes too). -> (old value, new value); the
    file is written only when they differ."""
    path = Path(path)
    lines = path.read_text().splitlines(keepends=True)
    found = _baseline_lines(lines, label)
    if len(found) != 1:
        want = _flow({"label": label, "overrides": {field: value}})
        raise ConfigError(
            f"{path}: baselines[{label}] is not one line `- {{label: {label}, planner: ...}}` "
            f"({len(found)} such lines), so it is not rewritten; set its overrides by hand: "
            f"{want}"
        )
    i = found[0]
    m = re.match(r"^(\s*-\s*)(\{.*\})(\s*#.*)?(\s*)$", lines[i])
    assert m is not None
    item = yaml.safe_load(m.group(2))
    overrides = dict(item.get("overrides") or {})
    old = overrides.get(field)
    if old == value:
        return old, value
    if value is None:
        overrides.pop(field, None)
    else:
        overrides[field] = value
    if overrides:
        item["overrides"] = overrides
    else:
        item.pop("overrides", None)
    lines[i] = f"{m.group(1)}{_flow(item)}{m.group(3) or ''}\n"
    text = "".join(lines)
    check = yaml.safe_load(text)
    held = next(b for b in check["baselines"] if b.get("label") == label)
    if (held.get("overrides") or {}).get(field) != value:
        raise ConfigError(f"{path}: rewriting baselines[{label}] did not give {field}: {value!r}")
    # Replaced whole: a run killed mid-write leaves the old suite, never half of one.
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
    return old, value
