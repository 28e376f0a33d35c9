"""``vdcpin bench``: costs beside Pinocchio's, measured in the same run."""

from __future__ import annotations

import argparse
import warnings

from vdcpin.benchmarks import (
    bench_observers,
    bench_plant,
    bench_vdc,
    chain_robot,
    first_call_seconds,
    format_observer_table,
    format_plant_table,
    format_vdc_table,
)
from vdcpin.robot import load_robot


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``bench`` sub-command."""
    parser = commands.add_parser("bench", help="print benchmark figures")
    parser.add_argument("what", choices=["plant", "vdc", "ekf"], nargs="?", default="plant")
    parser.add_argument(
        "--robots", default="paper_2dof,ur5,panda", help="comma-separated robot names"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the table."""
    names = tuple(args.robots.split(","))
    if args.what == "plant":
        print(f"first plant step (numba kernels loaded or compiled): {first_call_seconds():.2f} s")
        print(format_plant_table(bench_plant(names)))
        return 0
    if args.what == "ekf":
        print(format_observer_table(bench_observers(names)))
        return 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # robots without a sidecar: default elasticity is fine
        robots = [chain_robot(n) for n in (2, 4, 8, 16, 32, 64)] + [load_robot(n) for n in names]
    print(format_vdc_table(bench_vdc(robots)))
    return 0
