"""``vdcpin``: the command-line entry point; each sub-command lives in its own module."""

from __future__ import annotations

import argparse
import sys
from importlib.metadata import version

from vdcpin.exceptions import VdcpinError

from . import bench, compare, demo, init_elastic, init_gains, reproduce, sweep, tune, view

DESCRIPTION = (
    "Virtual Decomposition Control of flexible-joint robot arms, on Pinocchio: reproduce the "
    "paper's case, compare controllers on any serial URDF, tune them, sweep them over model "
    "error, watch them in the browser. 'vdcpin COMMAND --help' tells each command's options."
)


def build_parser() -> argparse.ArgumentParser:
    """The ``vdcpin`` parser, every sub-command registered."""
    parser = argparse.ArgumentParser(prog="vdcpin", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"vdcpin {version('vdcpin')}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in (reproduce, compare, tune, sweep, demo, init_elastic, init_gains, bench, view):
        module.register(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``vdcpin COMMAND ...``; a user error prints one line and exits with status 2."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except VdcpinError as error:
        print(f"vdcpin {args.command}: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:  # an output directory or file that cannot be written
        where = f"{error.filename}: " if error.filename else ""
        print(f"vdcpin {args.command}: error: {where}{error.strerror or error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
