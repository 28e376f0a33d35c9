"""``vdcpin compare --robot NAME_OR_URDF``: every controller on the same task, side by side."""

from __future__ import annotations

import argparse
from pathlib import Path

from vdcpin.comparison import (
    TRAJECTORIES,
    ComparisonSettings,
    compare,
    controller_names,
    format_comparison_table,
    write_comparison,
)
from vdcpin.exceptions import ConfigError
from vdcpin.robot import load_robot


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``compare`` sub-command."""
    defaults = ComparisonSettings()
    parser = commands.add_parser("compare", help="compare controllers on a robot")
    parser.add_argument("--robot", required=True, help="robot name or path to a .urdf")
    parser.add_argument("--elastic", help="elasticity sidecar (default: found, or defaults)")
    parser.add_argument("--tip", help="end link of the chain, for branching trees")
    parser.add_argument(
        "--gains", help="VDC gains file (default: <urdf stem>.gains.yaml beside the URDF, or ours)"
    )
    parser.add_argument(
        "--controllers", default=",".join(defaults.controllers), help=controller_names()
    )
    parser.add_argument("--trajectory", default=defaults.trajectory, choices=TRAJECTORIES)
    parser.add_argument("--duration", type=float, default=defaults.duration, help="s")
    parser.add_argument("--control-dt", type=float, default=defaults.control_dt, help="s")
    parser.add_argument(
        "--plant-dt",
        type=float,
        default=defaults.plant_dt,
        help="fixed plant step, s (default: the plant chooses its steps to its tolerance)",
    )
    parser.add_argument(
        "--after",
        type=float,
        default=defaults.after,
        help="start of the after-transient window, s (default: 1, or half a run of 2 s or less)",
    )
    parser.add_argument("--phi-noise", type=float, default=0.0, help="encoder noise, rad")
    parser.add_argument("--dphi-noise", type=float, default=0.0, help="velocity noise, rad/s")
    parser.add_argument(
        "--torque-limit",
        help="motor torque limits, N·m: one number, or one per joint comma-separated "
        "(default: the robot's); applied by the drives and told to the controllers",
    )
    parser.add_argument("--out", default="out/compare", help="directory of the results")
    parser.add_argument("--html", help="also write the 3-D playback as one HTML file")
    parser.add_argument(
        "--view", action="store_true", help="play the runs back in the browser (127.0.0.1)"
    )
    parser.set_defaults(run=run)


def _numbers(text: str | None) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        return tuple(float(item) for item in text.split(","))
    except ValueError:
        raise ConfigError(f"not numbers: {text!r}", key="torque_limit") from None


def run(args: argparse.Namespace) -> int:
    """Run, print the table, write the files, optionally show the playback."""
    robot = load_robot(args.robot, elastic=args.elastic, tip=args.tip)
    settings = ComparisonSettings(
        controllers=tuple(name.strip() for name in args.controllers.split(",")),
        trajectory=args.trajectory,
        duration=args.duration,
        control_dt=args.control_dt,
        plant_dt=args.plant_dt,
        after=args.after,
        gains=args.gains,
        phi_noise=args.phi_noise,
        dphi_noise=args.dphi_noise,
        torque_limit=_numbers(args.torque_limit),
    )
    comparison = compare(robot, settings, out=Path(args.out))  # each run kept as it ends
    print(f"{robot.name}: {len(settings.controllers)} controllers, {settings.duration:g} s")
    print(format_comparison_table(comparison.report))
    for path in write_comparison(comparison, Path(args.out)):
        print(f"wrote {path}")
    if args.html or args.view:
        from vdcpin.visualization.playback import serve, write_html  # meshcat only when asked

        if args.html:
            print(f"wrote {write_html(robot, comparison.results, Path(args.html))}")
        if args.view:
            serve(robot, comparison.results)
    return 0
