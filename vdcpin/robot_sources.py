"""Where a robot description comes from: a bundled robot, example-robot-data, or a file."""

from __future__ import annotations

import importlib.resources
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from .exceptions import ConfigError


@dataclass(frozen=True)
class RobotSource:
    """A URDF on disk and what is needed to build it.

    Attributes:
        name: Short name of the robot (bundled or example-robot-data name, or file stem).
        urdf_path: Path to the URDF file.
        package_dirs: Directories searched to resolve ``package://`` mesh paths.
        default_tip: Tip link used when the caller gives none (``None``: the chain must be serial).
        named: Whether the robot was given by name (bundled or example-robot-data) rather than
            by path; only a named robot takes its sidecar from vdcpin's ``robots/``.
    """

    name: str
    urdf_path: Path
    package_dirs: tuple[Path, ...]
    default_tip: str | None = None
    named: bool = False


# example-robot-data robots usable as serial arms: name -> (URDF path below robots/, default tip).
# A default tip is given only where the arm is unambiguous (panda: its hand, fingers locked).
EXAMPLE_ROBOTS: dict[str, tuple[str, str | None]] = {
    "ur3": ("ur_description/urdf/ur3_robot.urdf", None),
    "ur5": ("ur_description/urdf/ur5_robot.urdf", None),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", None),
    "panda": ("panda_description/urdf/panda.urdf", "panda_hand"),
    "z1": ("z1_description/urdf/z1.urdf", None),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", None),
    "so101": ("so_arm_description/urdf/so101.urdf", None),
    "so100": ("so_arm_description/urdf/so100.urdf", None),
    "talos_left_arm": ("talos_data/robots/talos_left_arm.urdf", None),
    "kinova": ("kinova_description/robots/kinova.urdf", None),
    "double_pendulum": ("double_pendulum_description/urdf/double_pendulum.urdf", None),
    "double_pendulum_continuous": (
        "double_pendulum_description/urdf/double_pendulum_continuous.urdf",
        None,
    ),
    "baxter": ("baxter_description/urdf/baxter.urdf", None),
}


def bundled_robots_dir() -> Path:
    """Directory of the robots shipped with vdcpin (``robots/`` in the source tree)."""
    return Path(str(importlib.resources.files("vdcpin.robots")))


def example_robot_data_share() -> Path:
    """The ``share`` directory that holds ``example-robot-data/robots``.

    example-robot-data's wheel ships URDFs and meshes but no Python loader, so the files are
    found through the installed distribution. ``package://example-robot-data/...`` mesh paths
    resolve against this directory.
    """
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError as error:
        raise ConfigError(
            "example-robot-data is not installed; install vdcpin's dependencies"
        ) from error
    share = Path(str(dist.locate_file("cmeel.prefix/share")))
    if not (share / "example-robot-data" / "robots").is_dir():
        raise ConfigError(f"example-robot-data has no robots directory under {share}")
    return share


def available_robots() -> list[str]:
    """Names accepted by :func:`resolve_source` besides file paths."""
    bundled = sorted(p.stem for p in bundled_robots_dir().glob("*.urdf"))
    return bundled + sorted(EXAMPLE_ROBOTS)


def resolve_source(source: str | Path) -> RobotSource:
    """Find the URDF behind a robot name or path.

    Args:
        source: A bundled robot name (``"paper_2dof"``), an example-robot-data name
            (``"ur5"``, ``"panda"``, ...), or a path to a ``.urdf`` file.

    Returns:
        The URDF path, the mesh package directories and the default tip.
    """
    text = str(source)
    bundled = bundled_robots_dir() / f"{text}.urdf"
    if "/" not in text and bundled.is_file():
        return RobotSource(text, bundled, (bundled.parent,), named=True)
    if text in EXAMPLE_ROBOTS:
        relative, tip = EXAMPLE_ROBOTS[text]
        share = example_robot_data_share()
        path = share / "example-robot-data" / "robots" / relative
        return RobotSource(text, path, (share,), tip, named=True)
    path = Path(text).expanduser()
    if path.suffix.lower() == ".urdf" or path.exists():
        if not path.is_file():
            raise ConfigError("no such URDF file", file=str(path))
        path = path.resolve()
        # package://PKG/... resolves in any directory above the URDF that holds PKG
        return RobotSource(path.stem, path, tuple(path.parents))
    raise ConfigError(
        f"unknown robot '{text}': give a path to a .urdf file or one of "
        + ", ".join(available_robots())
    )
