"""``vdcpin init-elastic SOURCE``: write a commented template sidecar for any URDF."""

from __future__ import annotations

import argparse
from pathlib import Path

from vdcpin.elastic import sidecar_template
from vdcpin.exceptions import ConfigError
from vdcpin.robot import load_robot_with_defaults


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``init-elastic`` sub-command."""
    parser = commands.add_parser("init-elastic", help="write a template elasticity sidecar")
    parser.add_argument("source", help="robot name or path to a .urdf")
    parser.add_argument("--tip", help="end link of the chain, for branching trees")
    parser.add_argument(
        "-o", "--output", help="file to write (default: <name>.elastic.yaml here; - for stdout)"
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing file")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Write the template (an existing sidecar of the robot is neither read nor needed)."""
    robot = load_robot_with_defaults(args.source, tip=args.tip)
    text = sidecar_template(robot.name, robot.joint_names, robot.elasticity)
    if args.output == "-":
        print(text, end="")
        return 0
    path = Path(args.output or f"{robot.name}.elastic.yaml")
    if path.exists() and not args.force:
        raise ConfigError("exists already; pass --force to overwrite", file=str(path))
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as error:
        raise ConfigError(f"cannot write: {error.strerror}", file=str(path)) from error
    print(f"wrote {path}")
    return 0
