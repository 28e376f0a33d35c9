"""``vdcpin bench``: costs beside Pinocchio's, measured in the same run, as one table."""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

from vdcpin.benchmarks import (
    PARTS,
    bench_robot,
    chain_growth,
    chain_robot,
    first_call_seconds,
    format_table,
    real_time_factor,
)
from vdcpin.exceptions import DefaultElasticityWarning
from vdcpin.robot import load_robot


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``bench`` sub-command."""
    parser = commands.add_parser(
        "bench",
        help="print benchmark figures",
        description="Cost of the VDC tick, the EKF updates and the plant step beside "
        "pinocchio.rnea and pinocchio.aba, measured in the same run; with no PART, also the "
        "real-time factor of the paper's case.",
    )
    parser.add_argument(
        "parts",
        nargs="*",
        choices=[[], *PARTS],
        metavar="PART",
        help=f"what to measure, among {', '.join(PARTS)} (default: all)",
    )
    parser.add_argument(
        "--robots", default="paper_2dof,ur5,panda", help="comma-separated robot names"
    )
    parser.add_argument(
        "--chains", default="2,4,8,16,32,64", help="comma-separated chain lengths (links)"
    )
    parser.add_argument("--budget", type=float, default=0.1, help="seconds per repeat")
    parser.add_argument(
        "--rtf-duration", type=float, default=10.0, help="simulated seconds of the paper's case"
    )
    parser.add_argument("--json", type=Path, help="also write the figures to this JSON file")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the table (and write the JSON)."""
    parts = tuple(args.parts) or tuple(PARTS)
    first = first_call_seconds()
    print(f"first calls (numba kernels loaded from the disk cache, or compiled): {first:.2f} s")
    with warnings.catch_warnings():
        # a robot without a sidecar is measured with the default elasticity: fine for speed
        warnings.simplefilter("ignore", DefaultElasticityWarning)
        robots = [chain_robot(int(n)) for n in args.chains.split(",") if n]
        robots += [load_robot(name) for name in args.robots.split(",") if name]
    rows = [bench_robot(robot, parts, budget=args.budget) for robot in robots]
    print(format_table(rows))
    report = {
        "first_call_s": first,
        "rows": [row.to_dict() for row in rows],
        "growth_exponent_16_plus": chain_growth(rows),
    }
    if not args.parts:
        rtf = real_time_factor(args.rtf_duration)
        report["paper_case"] = rtf
        print(
            f"paper's case, VDC + indirect EKF, {rtf['simulated_s']:g} s simulated "
            f"(control {rtf['control_dt']:g} s, plant {rtf['plant_dt']:g} s): "
            f"{rtf['wall_s']:.2f} s wall clock (fastest of {rtf['runs']} runs), "
            f"{rtf['real_time_factor']:.1f}x real time"
        )
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report, indent=2))
    return 0
