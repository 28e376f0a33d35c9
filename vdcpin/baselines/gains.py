"""Baseline gains: one block per baseline in a baselines file, found as VDC's gains file is.

A baselines file (``<urdf stem>.baselines.yaml`` beside the URDF, else
``robots/<robot>.baselines.yaml``) holds a block per baseline, each key one number or one per
joint::

    robot: paper_2dof
    ct-pd: {K_p: [1900.0, 500.0], K_v: [500.0, 150.0], K_d: [110.0, 110.0]}
    fl: {poles: 20.0}
    torque-pd: {K_p: 400.0, B_ratio: 0.5}

The optional ``robot`` must be the robot's name or its URDF's. Keys a block leaves out take
the baseline's defaults (matched to the robot's bandwidth, :mod:`vdcpin.bandwidth`; see each
class); a baseline without a block takes its defaults. ``vdcpin init-gains --baselines``
writes a file.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from ..config_file import check_keys, check_robot, number, read_yaml
from ..exceptions import ConfigError
from ..robot import Robot
from ..robot_sources import bundled_robots_dir

#: Every baseline's name, as the blocks of a baselines file and the command line know it.
BASELINES = ("ct-pd", "ct-pd-stable", "ct", "pd-gravity", "fl", "sp", "torque-pd")


@dataclass(frozen=True)
class BaselineGains:
    """Gains of the rigid baselines, arrays of length ``nv``.

    Attributes:
        K_p: Position gain, N·m/rad.
        K_v: Velocity gain, N·m·s/rad.
        K_d: Gain of the flexible-joint corrective term, N·m·s²/rad (``ct-pd``) or
            N·m·s/rad (``ct-pd-stable``); unused by ``ct`` and ``pd-gravity``.
    """

    K_p: np.ndarray
    K_v: np.ndarray
    K_d: np.ndarray


def find_baselines_file(robot: Robot) -> Path | None:
    """``<stem>.baselines.yaml`` beside the robot's URDF, else ``robots/<name>.baselines.yaml``
    if vdcpin ships one, else ``None``."""
    candidates = [bundled_robots_dir() / f"{robot.name}.baselines.yaml"]
    if robot.urdf_path is not None:
        urdf = Path(robot.urdf_path)
        candidates.insert(0, urdf.with_name(f"{urdf.stem}.baselines.yaml"))
    return next((path for path in candidates if path.is_file()), None)


def read_baseline_gains(robot: Robot, baseline: type, path: str | Path | None = None):
    """The gains of ``baseline`` (a baseline class: its ``name``, ``Gains`` and
    ``default_gains``) from a baselines file, else its defaults.

    Args:
        robot: The robot.
        baseline: The baseline's class.
        path: A baselines file; by default :func:`find_baselines_file`.

    Raises:
        ConfigError: A file that cannot be read, written for another robot, an unknown block
            or key, a count of values that is not one or ``nv``, a value that is not a number
            or is negative (naming the file and key).
    """
    base = baseline.default_gains(robot)
    path = Path(path) if path is not None else find_baselines_file(robot)
    if path is None:
        return base
    file = str(path)
    top = check_keys(read_yaml(path, "baselines file"), file, None, ("robot", *BASELINES))
    check_robot(top, file, robot.file_names)
    block = top.get(baseline.name)
    keys = tuple(field.name for field in fields(baseline.Gains))
    entry = check_keys(block, file, None, keys)
    values = {}
    for key in keys:
        raw = entry.get(key)
        if raw is None:
            values[key] = getattr(base, key)
            continue
        raw = raw if isinstance(raw, list) else [raw] * robot.nv
        if len(raw) != robot.nv:
            raise ConfigError(f"needs {robot.nv} values, got {len(raw)}", file=file, key=key)
        values[key] = np.array([number(x, file, None, key) for x in raw])
        if np.any(values[key] < 0.0):
            raise ConfigError("must not be negative", file=file, key=key)
    return baseline.Gains(**values)


def baselines_template(robot: Robot, gains: dict[str, object]) -> str:
    """A baselines file with a block per baseline name of ``gains`` (its gains), every value
    written exactly."""
    lines = [
        f"# Baseline gains of {robot.name} for vdcpin (see vdcpin/baselines/ for each law).",
        "# Each key: one number, or one per joint in chain order "
        f"({', '.join(robot.joint_names)}).",
        f"robot: {robot.name}",
    ]
    for name, values in gains.items():
        lines.append(f"{name}:")
        for field in fields(values):
            numbers = ", ".join(repr(float(x)) for x in getattr(values, field.name))
            lines.append(f"  {field.name}: [{numbers}]")
    return "\n".join(lines) + "\n"
