"""An error in one line: a sweep's row, a tuning trial, or the part of a report page that
could not be built says it in place of what it would have shown."""

from __future__ import annotations

import warnings

#: The longest error text kept, characters: its first line, cut there.
ERROR_CHARS = 300


def first_line(text: str) -> str:
    """The first line of ``text``, at most :data:`ERROR_CHARS` characters (never a whole
    file's text, never a traceback)."""
    line = text.strip().partition("\n")[0]
    return line if len(line) <= ERROR_CHARS else line[: ERROR_CHARS - 1] + "…"


def error_text(error: BaseException) -> str:
    """``error``'s class and the :func:`first_line` of its message."""
    message = first_line(str(error))
    return first_line(f"{type(error).__name__}: {message}" if message else type(error).__name__)


def not_shown(what: str, error: BaseException) -> str:
    """``"<what> not shown: <error_text>"``, also said as a warning (the page is still
    written)."""
    text = f"{what} not shown: {error_text(error)}"
    warnings.warn(text, stacklevel=3)
    return text
