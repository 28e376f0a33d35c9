"""``vdcpin init-gains SOURCE``: write the default VDC gains of a robot as a gains file to tune
(``--baselines``: the baselines' gains, a block each)."""

from __future__ import annotations

import argparse
from dataclasses import fields, is_dataclass, replace

import numpy as np

from vdcpin.baselines import BASELINE_CLASSES, baselines_template
from vdcpin.robot import load_robot
from vdcpin.vdc.gains import default_gains, gains_template

from .help import DefaultsShown
from .init_elastic import add_template_arguments, write_template

SIGNIFICANT_DIGITS = 6
"""Digits each written gain keeps: the defaults are rules of thumb (vdcpin/vdc/gains.py), and
6.027 reads better than the 6.026999999999999 of its arithmetic (a relative change of 5e-6 at
most; 4.9e-6 measured on paper_2dof, ur5, kinova and panda)."""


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
    (they set ``lambda_tau`` and ``k_phi``), :func:`rounded`."""
    robot = load_robot(args.source, elastic=args.elastic, tip=args.tip)
    if args.baselines:
        defaults = {
            name: rounded(cls.default_gains(robot)) for name, cls in BASELINE_CLASSES.items()
        }
        text = baselines_template(robot, defaults)
        return write_template(text, args.output, f"{robot.name}.baselines.yaml", args.force)
    text = gains_template(robot, rounded(default_gains(robot)))
    return write_template(text, args.output, f"{robot.name}.gains.yaml", args.force)


def rounded(gains: object) -> object:
    """``gains`` (a dataclass of arrays and numbers, nested or not) with every number rounded to
    :data:`SIGNIFICANT_DIGITS`."""
    if is_dataclass(gains):
        return replace(gains, **{f.name: rounded(getattr(gains, f.name)) for f in fields(gains)})
    round_one = np.vectorize(lambda x: float(f"{x:.{SIGNIFICANT_DIGITS}g}"), otypes=[float])
    return float(round_one(gains)) if np.ndim(gains) == 0 else round_one(gains)
