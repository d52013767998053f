"""Reading YAML files and turning pydantic's errors into messages that name file, key, allowed."""

from __future__ import annotations

from pathlib import Path

import yaml
from pydantic import BaseModel, ValidationError

from hdbench.errors import ConfigError


def read_yaml(path: Path) -> dict:
    """A YAML mapping (safe-loaded), or ConfigError naming the file."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: not valid YAML: {err}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of keys at the top level")
    return data


def format_validation(err: ValidationError, path: Path, model: type[BaseModel]) -> str:
    """One line per error: `file: key.path: message`; an unknown top-level key lists the
    allowed ones of `model`."""
    lines = []
    for e in err.errors():
        loc = ".".join(str(p) for p in e["loc"])
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        elif e["type"] == "literal_error":
            msg = f"{msg} (got {e.get('input')!r})"
        lines.append(f"{path}: {loc}: {msg}" if loc else f"{path}: {msg}")
    if any(e["type"] == "extra_forbidden" and len(e["loc"]) == 1 for e in err.errors()):
        lines.append(f"{path}: allowed top-level keys: {', '.join(model.model_fields)}")
    return "\n".join(lines)
