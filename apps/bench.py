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
from vdcpin.loop_bench import bench_loop, format_loop_table
from vdcpin.robot import Robot, load_robot

from .help import DefaultsShown, count, positive

#: The closed-loop runs of ``vdcpin bench loop`` by default: robot (``chainN``: the benchmarks'
#: chain of N links) and controller.
LOOP_RUNS = "ur5:vdc-ekf,panda:vdc-ekf,paper_2dof:vdc-ekf,chain32:vdc"


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``bench`` sub-command."""
    parser = commands.add_parser(
        "bench",
        formatter_class=DefaultsShown,
        help="print benchmark figures",
        description="Cost of the VDC tick, the EKF updates and the plant step beside "
        "pinocchio.rnea and pinocchio.aba, measured in the same run; 'loop': closed-loop runs, "
        "where their time goes and how far the plant's default steps are from a fine fixed "
        "step; 'sweep': the CPU of every process of a sweep on Dask against the same runs in "
        "process, and two workers against one; with no PART, all but 'sweep' and the real-time "
        "factor of the paper's case.",
    )
    parser.add_argument(
        "parts",
        nargs="*",
        choices=[[], *PARTS, "loop", "sweep"],
        metavar="PART",
        help=f"what to measure, among {', '.join(PARTS)}, loop, sweep (default: all but sweep)",
    )
    parser.add_argument(
        "--loop",
        type=_loop_runs,
        default=LOOP_RUNS,
        help="closed-loop runs, comma-separated ROBOT:CONTROLLER (chainN: a chain of N links)",
    )
    parser.add_argument(
        "--loop-duration", type=positive, default=3.0, help="simulated seconds of each loop run"
    )
    parser.add_argument(
        "--robots", default="paper_2dof,ur5,panda", help="comma-separated robot names"
    )
    parser.add_argument(
        "--chains",
        type=_chain_lengths,
        default="2,4,8,16,32,64",
        help="comma-separated chain lengths (links)",
    )
    parser.add_argument(
        "--sweep-runs", type=count, default=40, help="runs of the sweep benchmark (default 40)"
    )
    parser.add_argument(
        "--sweep-duration",
        type=positive,
        default=3.0,
        help="simulated seconds of each run of the sweep benchmark (a sweep spec's default)",
    )
    parser.add_argument(
        "--sweep-repeats",
        type=count,
        default=3,
        help="times each sweep of the sweep benchmark runs, in turn (the least counts)",
    )
    parser.add_argument("--budget", type=positive, default=0.1, help="seconds per repeat")
    parser.add_argument(
        "--rtf-duration", type=positive, default=10.0, help="simulated seconds of the paper's case"
    )
    parser.add_argument("--json", type=Path, help="also write the figures to this JSON file")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the table (and write the JSON)."""
    parts = tuple(args.parts) or (*PARTS, "loop")
    report = {}
    tick_parts = tuple(part for part in parts if part in PARTS)
    if tick_parts:
        report.update(_bench_ticks(args, tick_parts))
    if "loop" in parts:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DefaultElasticityWarning)
            rows = [
                bench_loop(_robot(robot), controller, duration=args.loop_duration)
                for robot, controller in args.loop
            ]
        print(format_loop_table(rows))
        report["loop"] = [row.to_dict() for row in rows]
    if "sweep" in parts:
        from vdcpin.studies.throughput import bench_sweep  # Dask only when asked

        figures = bench_sweep(
            runs=args.sweep_runs, duration=args.sweep_duration, repeats=args.sweep_repeats
        )
        print(figures.text())
        report["sweep"] = figures.to_dict()
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(report, indent=2))
    return 0


def _chain_lengths(text: str) -> tuple[int, ...]:
    """The ``--chains`` option's lengths, each a count of links."""
    return tuple(count(item) for item in text.split(",") if item)


def _loop_runs(text: str) -> list[tuple[str, str]]:
    """The ``--loop`` option's runs, ``(robot, controller)``; a ``chainN``'s N a count."""
    runs = []
    for run in text.split(","):
        robot, colon, controller = run.partition(":")
        if not (robot and colon and controller):
            raise argparse.ArgumentTypeError(f"expected ROBOT:CONTROLLER, got {run!r}")
        if robot.startswith("chain"):
            count(robot[5:])  # the number of links, or the option's error
        runs.append((robot, controller))
    return runs


def _robot(name: str) -> Robot:
    return chain_robot(int(name[5:])) if name.startswith("chain") else load_robot(name)


def _bench_ticks(args: argparse.Namespace, parts: tuple[str, ...]) -> dict:
    """The table of the tick costs (and, for the whole bench, the paper case's speed)."""
    first = first_call_seconds()
    print(f"first calls (numba kernels loaded from the disk cache, or compiled): {first:.2f} s")
    with warnings.catch_warnings():
        # a robot without a sidecar is measured with the default elasticity: fine for speed
        warnings.simplefilter("ignore", DefaultElasticityWarning)
        robots = [chain_robot(n) for n in args.chains]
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
    return report
