"""The command reference, ``docs/commands.md``: every sub-command's help, as ``--help`` prints
it. ``python -m vdcpin.apps.reference > docs/commands.md`` writes it again; a test checks that
the file is current."""

from __future__ import annotations

import argparse
import functools

from .cli import build_parser

WIDTH = 100
"""Width of the help text, characters (a terminal's would make the file depend on it)."""


def reference() -> str:
    """The reference in Markdown: the top-level help, then one section per sub-command."""
    parser = build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    parts = [
        "# vdcpin: command reference\n",
        "Every sub-command's `--help`, as it prints it. Written by "
        "`python -m vdcpin.apps.reference > docs/commands.md`.\n",
    ]
    for name, sub in [("vdcpin", parser), *commands.choices.items()]:
        sub.formatter_class = functools.partial(sub.formatter_class, width=WIDTH)
        title = name if sub is parser else f"vdcpin {name}"
        parts.append(f"## {title}\n\n```text\n{sub.format_help().rstrip()}\n```\n")
    return "\n".join(parts)


if __name__ == "__main__":
    print(reference(), end="")
