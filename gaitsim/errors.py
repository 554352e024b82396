"""Errors that reach the user as one line, naming the file and the problem."""

from __future__ import annotations

from pathlib import Path


class GaitsimError(Exception):
    """A problem the user can fix (bad file, bad option); printed as one line, never a traceback."""

    def __init__(self, message: str, path: str | Path | None = None) -> None:
        self.path = None if path is None else str(path)
        self.problem = message
        super().__init__(f"{self.path}: {message}" if self.path else message)


class InputFileError(GaitsimError):
    """An input file is missing, unreadable, malformed or of an unsupported version."""


class ConfigError(GaitsimError):
    """A scenario, option or parameter value is invalid."""
