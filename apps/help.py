"""How every sub-command reads its options and explains them: each option's default shown where
its text does not say it (``None`` and ``False``, an unset option or a flag, are not shown), and
argument types that refuse a nonsense number (NaN, infinite, negative, huge) in argparse's one
line, naming the option."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable

FRAME_RATES = (1.0, 240.0)
"""Frames per second an animation may have, 1/s: a browser shows at most a few hundred."""


class OneLineErrors(argparse.ArgumentParser):
    """A parser whose errors are one line, naming the command (its sub-parsers too: they are
    made of the parser's class), without the usage block, and that reads no option from a
    prefix of its name (``--plant`` is not ``--plant-dt``)."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:
        """Print ``PROG: error: MESSAGE`` and exit with status 2."""
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


class DefaultsShown(argparse.HelpFormatter):
    """Appends ``(default: X)`` to an option's help unless it already speaks of its default."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text or action.default in (None, False, argparse.SUPPRESS):
            return text
        if not action.option_strings:  # a positional argument has no default to show
            return text
        return f"{text} (default: %(default)s)"


def number_in(
    low: float, high: float = math.inf, *, low_open: bool = False, kind: type = float
) -> Callable[[str], float]:
    """An argparse type: the text as a ``kind`` (``float`` or ``int``) in ``[low, high]``
    (``(low, high]`` if ``low_open``); NaN and infinities refused."""
    if high < math.inf:
        shown = f"in {'(' if low_open else '['}{low:g}, {high:g}]"
    else:
        shown = f"{'more than' if low_open else 'at least'} {low:g}"

    def read(text: str) -> float:
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not {kind.__name__}: {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
        if not ((low < value if low_open else low <= value) and value <= high):
            raise argparse.ArgumentTypeError(f"must be {shown}, got {text}")
        return value

    read.__name__ = kind.__name__  # argparse names the type by it in its messages
    return read


positive = number_in(0.0, low_open=True)
"""A positive finite number (a time, a period, a gain)."""

non_negative = number_in(0.0)
"""A finite number of zero or more (a noise level, a start time)."""

finite = number_in(-math.inf)
"""Any finite number (a constant torque)."""

count = number_in(1, kind=int)
"""A whole number of one or more (a number of runs, a decimation)."""

frame_rate = number_in(*FRAME_RATES)
"""Animation frames per second, within :data:`FRAME_RATES`."""


def counted(n: int, noun: str) -> str:
    """``n noun``, the noun in the plural (an ``s`` added) unless ``n`` is 1."""
    return f"{n} {noun}{'' if n == 1 else 's'}"
