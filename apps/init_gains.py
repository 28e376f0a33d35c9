"""``vdcpin init-gains SOURCE``: write the default VDC gains of a robot as a gains file to tune
(``--baselines``: the baselines' gains, a block each)."""

from __future__ import annotations

import argparse

from vdcpin.baselines import BASELINE_CLASSES, baselines_template
from vdcpin.robot import load_robot
from vdcpin.vdc.gains import default_gains, gains_template

from .help import DefaultsShown
from .init_elastic import add_template_arguments, write_template


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``init-gains`` sub-command."""
    parser = commands.add_parser(
        "init-gains", formatter_class=DefaultsShown, help="write the default VDC gains as a file"
    )
    add_template_arguments(parser, "gains (or baselines)")
    parser.add_argument(
        "--baselines",
        action="store_true",
        help="write the baselines' default gains instead (<name>.baselines.yaml), a block each",
    )
    parser.add_argument("--elastic", help="elasticity sidecar (default: found, or defaults)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Write :func:`~vdcpin.vdc.gains.default_gains` of the robot with its springs and motors
    (they set ``lambda_tau`` and ``k_phi``)."""
    robot = load_robot(args.source, elastic=args.elastic, tip=args.tip)
    if args.baselines:
        defaults = {name: cls.default_gains(robot) for name, cls in BASELINE_CLASSES.items()}
        text = baselines_template(robot, defaults)
        return write_template(text, args.output, f"{robot.name}.baselines.yaml", args.force)
    text = gains_template(robot, default_gains(robot))
    return write_template(text, args.output, f"{robot.name}.gains.yaml", args.force)
