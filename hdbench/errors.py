"""Errors that reach the user as one message (the CLI prints them without a traceback)."""


class HdbenchError(Exception):
    """Base class for errors caused by user input or missing resources."""


class DatasetNotFoundError(HdbenchError):
    """A dataset id has no local copy."""


class ConfigError(HdbenchError):
    """A suite file or config value is invalid."""
