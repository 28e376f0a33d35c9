"""``vdcpin bandwidth``: the bandwidth every controller's defaults are matched to, and what each
achieves, measured (:mod:`vdcpin.studies.bandwidth`), as one table."""

from __future__ import annotations

import argparse

from vdcpin.controllers import require_known
from vdcpin.robot import load_robot
from vdcpin.studies.bandwidth import recovery, recovery_table

from .help import DefaultsShown

#: The controllers measured by default: every full-state one.
CONTROLLERS = "vdc,fl,sp,torque-pd,ct-pd-stable,ct,pd-gravity,ct-pd"


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``bandwidth`` sub-command."""
    parser = commands.add_parser(
        "bandwidth",
        formatter_class=DefaultsShown,
        help="print the matched bandwidth and what each controller achieves",
        description="Each robot's bandwidth ω_b (30 %% of its lowest locked-motor link "
        "resonance), which every controller's default gains are matched to, and the bandwidth "
        "each achieves on the flexible plant: ln 10 / t_10, t_10 the time a joint takes to "
        "bring an initial error of 1 mrad below a tenth, from the slowest joint to the fastest "
        "(rad/s). The gains are those 'vdcpin compare' takes: the robot's files, else the "
        "defaults.",
    )
    parser.add_argument(
        "--robots", default="paper_2dof,ur5,panda", help="comma-separated robot names"
    )
    parser.add_argument(
        "--controllers", default=CONTROLLERS, help="comma-separated controller names"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print :func:`~vdcpin.studies.bandwidth.recovery_table` of the robots and controllers."""
    names = args.controllers.split(",")
    for name in names:
        require_known(name, key="controllers")
    robots = [load_robot(name) for name in args.robots.split(",")]
    print(recovery_table({r.name: [recovery(r, name) for name in names] for r in robots}))
    return 0
