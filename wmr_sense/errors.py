"""One exception family for the whole package.

User mistakes raise :class:`ConfigError`; the CLI prints ``error: FILE:FIELD: message`` and
exits with status 2.  Numerical trouble at run time raises :class:`NumericalError`.
"""
from __future__ import annotations


class WmrSenseError(Exception):
    """Base class of every error wmr-sense raises on purpose."""


class ConfigError(WmrSenseError):
    """A bad input file or value: names the file and the dotted field path."""

    def __init__(self, file: str, field: str, message: str):
        self.file = str(file)
        self.field = str(field)
        self.message = message
        super().__init__(self.line())

    def line(self) -> str:
        field = self.field if self.field else "-"
        return f"{self.file}:{field}: {self.message}"


class NumericalError(WmrSenseError):
    """A NaN, a diverging filter or another numerical failure detected at run time."""
