"""One exception family for the whole package.

User mistakes raise :class:`ConfigError`; the CLI prints ``error: FILE:FIELD: message`` and
exits with status 2.  Numerical trouble at run time raises :class:`NumericalError`.
"""
from __future__ import annotations

import re
import reprlib

_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f\u2028\u2029]")
MAX_WORD = 160       # an echoed value (a word without spaces) in a message longer than this is cut
MAX_PART = 600       # file, field and message each
_LONG_WORD = re.compile(r"\S{%d,}" % (MAX_WORD + 1))


def _short(text: str, limit: int) -> str:
    return text if len(text) <= limit else f"{text[:limit // 2 - 2]}...{text[-(limit // 2 - 1):]}"


def one_line(text: object, cut_words: bool = False) -> str:
    """``text`` as one printable line: control characters escaped, the whole (and with
    ``cut_words`` every long word) cut to a bounded length."""
    s = _CONTROL.sub(lambda m: repr(m.group())[1:-1], str(text))
    if cut_words:
        s = _LONG_WORD.sub(lambda m: _short(m.group(), MAX_WORD), s)
    return _short(s, MAX_PART)


_repr = reprlib.Repr()
_repr.maxstring = _repr.maxother = 60
_repr.maxlist = _repr.maxdict = _repr.maxtuple = _repr.maxset = 6
_repr.maxlevel = 3


def shown(value: object) -> str:
    """A short repr of a user's value for a message (never expands a huge or deep value)."""
    return _repr.repr(value)


class WmrSenseError(Exception):
    """Base class of every error wmr-sense raises on purpose."""


class ConfigError(WmrSenseError):
    """A bad input file or value: names the file and the dotted field path.  The line is always
    one line of bounded length, whatever the file, field or message hold."""

    def __init__(self, file: str, field: str, message: str):
        self.file = one_line(file)
        self.field = one_line(field)
        self.message = one_line(message, cut_words=True)
        super().__init__(self.line())

    def line(self) -> str:
        field = self.field if self.field else "-"
        return f"{self.file}:{field}: {self.message}"


class WmrSenseWarning(UserWarning):
    """A suspicious but usable input (the CLI prints it as one line ``warning: ...``)."""


class NumericalError(WmrSenseError):
    """A NaN, a diverging filter or another numerical failure detected at run time."""


class MissingSystemLibrary(WmrSenseError, ImportError):
    """A system library a module needs is not installed (the message names the package)."""
