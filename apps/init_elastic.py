"""``vdcpin init-elastic SOURCE``: write a commented template sidecar for any URDF."""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

from vdcpin.elastic import sidecar_template
from vdcpin.exceptions import ConfigError
from vdcpin.robot import load_robot, model_default_elasticity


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
    """Write the template."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the template is the answer to "no sidecar found"
        robot = load_robot(args.source, tip=args.tip, elastic=None)
    text = sidecar_template(robot.name, robot.joint_names, model_default_elasticity(robot.model))
    if args.output == "-":
        print(text, end="")
        return 0
    path = Path(args.output or f"{robot.name}.elastic.yaml")
    if path.exists() and not args.force:
        raise ConfigError("exists already; pass --force to overwrite", file=str(path))
    path.write_text(text)
    print(f"wrote {path}")
    return 0
