"""Errors that reach the user as one message (the CLI prints them without a traceback), and the
helpers that keep such a message short and helpful."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class HdbenchError(Exception):
    """Base class for errors caused by user input or missing resources."""


class DatasetNotFoundError(HdbenchError):
    """A dataset id has no local copy."""


class ConfigError(HdbenchError):
    """A suite file or config value is invalid."""


# A value quoted in an error message is cut to about this many characters.
SHORT = 80


def short(value: object, n: int = SHORT) -> str:
    """`repr(value)` cut to about `n` characters (and how long it was): a message quoting a user's
    value stays one short line whatever the value's size."""
    text = repr(value)
    if len(text) <= n:
        return text
    return f"{text[: max(n - 3, 1)]}... ({len(text)} characters)"


def suggest(name: object, choices: Iterable[str]) -> str:
    """`; did you mean 'x'?` for the closest of `choices` to a misspelt `name` (whatever their
    case), else ''."""
    if not isinstance(name, str):
        return ""
    folded = {c.casefold(): c for c in choices}
    close = difflib.get_close_matches(name[:200].casefold(), list(folded), n=1)
    return f"; did you mean {folded[close[0]]!r}?" if close else ""
