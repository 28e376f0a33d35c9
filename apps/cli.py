"""``vdcpin``: the command-line entry point; each sub-command lives in its own module."""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from importlib.metadata import version

from vdcpin.exceptions import VdcpinError

from . import (
    bandwidth,
    bench,
    compare,
    demo,
    init_elastic,
    init_gains,
    reproduce,
    sweep,
    tune,
    view,
)
from .help import OneLineErrors
from .launch import INTERRUPTED

DESCRIPTION = (
    "Virtual Decomposition Control of flexible-joint robot arms, on Pinocchio: reproduce the "
    "paper's case, compare controllers on any serial URDF, tune them, sweep them over model "
    "error, watch them in the browser. 'vdcpin COMMAND --help' tells each command's options."
)


def build_parser() -> argparse.ArgumentParser:
    """The ``vdcpin`` parser, every sub-command registered; no option is read from a prefix of
    its name (``--plant`` is not ``--plant-dt``)."""
    parser = OneLineErrors(prog="vdcpin", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"vdcpin {version('vdcpin')}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in (
        reproduce,
        compare,
        tune,
        sweep,
        demo,
        init_elastic,
        init_gains,
        bandwidth,
        bench,
        view,
    ):
        module.register(commands)
    return parser


@contextmanager
def _one_line_warnings(prefix: str) -> Iterator[None]:
    """Warnings printed as ``PREFIX: warning: MESSAGE``, without their source line, until the
    block ends (main may run inside a process that prints its own). Only the format changes:
    whoever records warnings (``pytest.warns``, ``catch_warnings(record=True)``) still does."""
    formatwarning = warnings.formatwarning
    warnings.formatwarning = lambda message, *_, **__: f"{prefix}: warning: {message}\n"
    try:
        yield
    finally:
        warnings.formatwarning = formatwarning


def main(argv: list[str] | None = None) -> int:
    """Run ``vdcpin COMMAND ...``: a user error prints one line and exits with status 2, Ctrl-C
    one line and status 130, a warning one line."""
    args = build_parser().parse_args(argv)
    prefix = f"vdcpin {args.command}"
    with _one_line_warnings(prefix):
        try:
            return int(args.run(args) or 0)
        except VdcpinError as error:
            print(f"{prefix}: error: {error}", file=sys.stderr)
            return 2
        except OSError as error:  # an output directory or file that cannot be written
            where = f"{error.filename}: " if error.filename else ""
            print(f"{prefix}: error: {where}{error.strerror or error}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print(f"{prefix}: interrupted", file=sys.stderr)
            return INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
