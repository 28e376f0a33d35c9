"""How every sub-command's help reads: each option's default shown where its text does not say
it (``None`` and ``False``, an unset option or a flag, are not shown)."""

from __future__ import annotations

import argparse


class DefaultsShown(argparse.HelpFormatter):
    """Appends ``(default: X)`` to an option's help unless it already speaks of its default."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text or action.default in (None, False, argparse.SUPPRESS):
            return text
        if not action.option_strings:  # a positional argument has no default to show
            return text
        return f"{text} (default: %(default)s)"
