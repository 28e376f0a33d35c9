"""``vdcpin bench``: costs beside Pinocchio's, measured in the same run."""

from __future__ import annotations

import argparse

from vdcpin.benchmarks import bench_plant, format_plant_table


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``bench`` sub-command."""
    parser = commands.add_parser("bench", help="print benchmark figures")
    parser.add_argument("what", choices=["plant"], nargs="?", default="plant")
    parser.add_argument(
        "--robots", default="paper_2dof,ur5,panda", help="comma-separated robot names"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the table."""
    print(format_plant_table(bench_plant(tuple(args.robots.split(",")))))
    return 0
