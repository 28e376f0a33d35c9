"""``vdcpin init-elastic SOURCE``: write a commented template sidecar for any URDF."""

from __future__ import annotations

import argparse
from pathlib import Path

from vdcpin.elastic import sidecar_template
from vdcpin.exceptions import ConfigError
from vdcpin.robot import load_robot_with_defaults

from .help import DefaultsShown


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``init-elastic`` sub-command."""
    parser = commands.add_parser(
        "init-elastic", formatter_class=DefaultsShown, help="write a template elasticity sidecar"
    )
    add_template_arguments(parser, "elastic")
    parser.set_defaults(run=run)


def add_template_arguments(parser: argparse.ArgumentParser, kind: str) -> None:
    """The arguments of a command that writes a ``<name>.<kind>.yaml`` template."""
    parser.add_argument("source", help="robot name or path to a .urdf")
    parser.add_argument("--tip", help="end link of the chain, for branching trees")
    parser.add_argument(
        "-o", "--output", help=f"file to write (default: <name>.{kind}.yaml here; - for stdout)"
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing file")


def run(args: argparse.Namespace) -> int:
    """Write the template (an existing sidecar of the robot is neither read nor needed)."""
    robot = load_robot_with_defaults(args.source, tip=args.tip)
    text = sidecar_template(robot.name, robot.joint_names, robot.elasticity)
    return write_template(text, args.output, f"{robot.name}.elastic.yaml", args.force)


def write_template(text: str, output: str | None, default: str, force: bool) -> int:
    """Print ``text`` (``output`` ``-``) or write it to ``output`` (else ``default`` here),
    never over an existing file unless ``force``."""
    if output == "-":
        print(text, end="")
        return 0
    path = Path(output or default)
    if path.exists() and not force:
        raise ConfigError("exists already; pass --force to overwrite", file=str(path))
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as error:
        raise ConfigError(f"cannot write: {error.strerror}", file=str(path)) from error
    print(f"wrote {path}")
    return 0
