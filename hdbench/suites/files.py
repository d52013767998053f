"""Reading YAML files and turning pydantic's errors into messages that name file, key, allowed.

A suite or tiers file is user input: it is read under a size cap, and its aliases may not expand
past a node budget (a few hundred bytes of nested aliases otherwise grow into billions of nodes
once anything walks the loaded data). Every value an error message quotes is cut to a short form,
so a huge value never turns into a huge message.
"""

from __future__ import annotations

import typing
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from hdbench.errors import ConfigError, short, suggest

# The largest committed file (tiers.yaml) is ~20 KB; a suite file is never near a megabyte.
MAX_BYTES = 1_000_000
# Nodes of a document with every alias expanded where it is used. tiers.yaml, which shares
# per-group settings by alias, expands to ~1,200.
MAX_NODES = 200_000


class _TooBig(yaml.YAMLError):
    """The document expands past MAX_NODES (or refers to itself)."""


def _expanded_size(root: yaml.Node) -> int:
    """Nodes of `root` with each alias counted at every use, stopping past MAX_NODES.

    The composer hands an alias back as the very node its anchor named, so sizes are memoised
    per node: the walk costs the document's own size, not its expansion's."""
    sizes: dict[int, int] = {}
    open_nodes: set[int] = set()

    def size(node: yaml.Node) -> int:
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in open_nodes:
            raise _TooBig("an alias refers to a node that contains it (a recursive document)")
        open_nodes.add(key)
        total = 1
        if isinstance(node, yaml.SequenceNode):
            total += sum(size(child) for child in node.value)
        elif isinstance(node, yaml.MappingNode):
            total += sum(size(k) + size(v) for k, v in node.value)
        if total > MAX_NODES:
            raise _TooBig(
                f"its aliases expand to more than {MAX_NODES} values (nested aliases multiply: "
                "share settings with fewer levels of aliases)"
            )
        open_nodes.discard(key)
        sizes[key] = total
        return total

    return size(root)


class _BoundedLoader(yaml.SafeLoader):
    """SafeLoader that refuses a document whose aliases expand past MAX_NODES, after composing
    it (aliases cost nothing there) and before anything is constructed from it."""

    def compose_document(self) -> yaml.Node | None:
        node = super().compose_document()
        if node is not None:
            _expanded_size(node)
        return node


def _read_text(path: Path) -> str:
    """The file's text, read no further than MAX_BYTES + 1 (a device or a huge file is refused
    without reading it all)."""
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_BYTES + 1)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: a folder, not a YAML file") from None
    except OSError as err:
        raise ConfigError(f"{path}: cannot read it: {err.strerror or err}") from None
    if len(data) > MAX_BYTES:
        raise ConfigError(f"{path}: larger than {MAX_BYTES} bytes; allowed: files up to that size")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ConfigError(f"{path}: not UTF-8 text (byte {err.start}); allowed: UTF-8") from None


def _yaml_problem(err: yaml.YAMLError) -> str:
    """A YAML error on one line: what is wrong and where (PyYAML's own spans several)."""
    if isinstance(err, yaml.MarkedYAMLError) and err.problem:
        where = err.problem_mark
        at = f" (line {where.line + 1}, column {where.column + 1})" if where else ""
        return f"{' '.join(str(err.problem).split())}{at}"
    return " ".join(str(err).split())


def read_yaml(path: Path) -> dict:
    """A YAML mapping (safe-loaded, size- and alias-capped), or ConfigError naming the file."""
    text = _read_text(Path(path))
    try:
        data = yaml.load(text, Loader=_BoundedLoader)  # noqa: S506 - a SafeLoader subclass
    except _TooBig as err:
        raise ConfigError(f"{path}: refused: {err}") from None
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: not valid YAML: {_yaml_problem(err)}") from None
    except RecursionError:
        raise ConfigError(f"{path}: refused: nested too deeply to read") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of keys at the top level")
    return data


# A message line is cut here too: our validators quote values through `short`, but a pydantic
# message or a list of allowed names must not turn one error into pages.
MAX_MESSAGE = 1200


# Errors whose message is our own (it quotes the value where that helps) or has no value.
_SAYS_WHAT_IT_GOT = ("value_error", "assertion_error", "extra_forbidden", "missing")


def _one_line(text: str, n: int = MAX_MESSAGE) -> str:
    text = " ".join(text.split())
    return text if len(text) <= n else f"{text[: n - 3]}..."


def _loc(parts: tuple) -> str:
    # A location part may be a user's mapping key (a paper row, an override's env): cut it too.
    return ".".join(str(p) if isinstance(p, int) else short(str(p), 40).strip("'\"") for p in parts)


def _model_at(model: type[BaseModel], loc: tuple) -> type[BaseModel] | None:
    """The model whose keys sit at `loc` inside `model` (list indices and mapping keys are
    stepped over), or None where the path leaves models."""
    current: type[BaseModel] | None = model
    mapping_key = False  # the next part is a key of a mapping of models, not a field
    for part in loc:
        if isinstance(part, int) or mapping_key:
            mapping_key = False
            continue
        field = current.model_fields.get(str(part)) if current is not None else None
        if field is None:
            return None
        mapping_key = "dict[" in str(field.annotation)
        current = _inner_model(field.annotation)
    return current


def _inner_model(annotation: Any) -> Any:
    """The model inside an annotation such as `list[Baseline]`, `dict[str, FamilyTier]` or
    `EvalOverride | None`, else None."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _inner_model(arg)
        if found is not None:
            return found
    return None


def format_validation(err: ValidationError, path: Path, model: type[BaseModel]) -> str:
    """One line per error: `file: key.path: message`; an unknown top-level key lists the
    allowed ones of `model` (and the closest one to it)."""
    lines = []
    errors = err.errors()
    for e in errors:
        loc = _loc(e["loc"])
        msg = e["msg"].removeprefix("Value error, ")
        if e["type"] == "extra_forbidden":
            owner = _model_at(model, e["loc"][:-1])
            msg = "unknown key"
            if owner is not None and len(e["loc"]) > 1:
                msg += f"; allowed: {', '.join(owner.model_fields)}"
            if owner is not None:
                msg += suggest(e["loc"][-1], owner.model_fields)
        elif "input" in e and e["type"] not in _SAYS_WHAT_IT_GOT:
            msg = f"{msg} (got {short(e['input'])})"
        line = f"{path}: {loc}: {msg}" if loc else f"{path}: {msg}"
        lines.append(_one_line(line))
    if any(e["type"] == "extra_forbidden" and len(e["loc"]) == 1 for e in errors):
        lines.append(f"{path}: allowed top-level keys: {', '.join(model.model_fields)}")
    return "\n".join(lines)
