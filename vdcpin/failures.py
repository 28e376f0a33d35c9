"""Why a part of a report could not be built, in one line: what the page shows in its place."""

from __future__ import annotations

import warnings

from .exceptions import VdcpinError


def failure_reason(error: Exception) -> str:
    """The error's message; its class's name first unless it is vdcpin's own."""
    text = str(error).splitlines()[0] if str(error) else ""
    if isinstance(error, VdcpinError):
        return text
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


def not_shown(what: str, error: Exception) -> str:
    """``"<what> not shown: <reason>"``, also said as a warning (the page is still written)."""
    text = f"{what} not shown: {failure_reason(error)}"
    warnings.warn(text, stacklevel=3)
    return text
