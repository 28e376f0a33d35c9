"""The EKF's noise as a file: what ``vdcpin tune`` writes beside tuned gains
(``ROBOT.observer.yaml``), and what ``vdcpin compare --observer`` and a sweep's ``observer``
read::

    # The EKF's noise for vdc-ekf on ur5, tuned by vdcpin tune
    Q: 153.3
    R: 0.143

``Q`` and ``R`` are scalars times the identity, as the paper's (:class:`~vdcpin.observers.ekf.
FlexibleJointEKF`: its ``Q`` and ``R``, the spectral densities of the process and measurement
noise).
"""

from __future__ import annotations

import inspect
from pathlib import Path

import yaml

from ..config_file import check_keys, number, read_yaml
from ..exceptions import ConfigError
from ..robot import Robot
from .ekf import FlexibleJointEKF

#: The EKF's default ``Q`` and ``R`` (the paper's: 4 and 0.1).
EKF_DEFAULTS = {
    option: inspect.signature(FlexibleJointEKF).parameters[option].default for option in ("Q", "R")
}


def observer_template(robot: Robot, controller: str, options: dict) -> str:
    """The observer's options (``Q``, ``R``: :meth:`SearchSpace.observer`) as a file that
    :func:`read_observer` reads back."""
    header = (
        f"# The EKF's noise for {controller} on {robot.name}, tuned by vdcpin tune: scalars "
        "times the identity (the paper's Q = 4, R = 0.1; vdcpin/observers/ekf.py)\n"
    )
    return header + yaml.safe_dump({key: float(value) for key, value in options.items()})


def read_observer(path: str | Path) -> dict:
    """The observer's options of a file :func:`observer_template` wrote: ``Q`` and ``R``,
    positive numbers.

    Raises:
        ConfigError: A missing or unreadable file, an unknown or missing key, a value that is
            not a positive number (naming the file and key).
    """
    file = str(path)
    entry = check_keys(read_yaml(path, "observer file"), file, None, tuple(EKF_DEFAULTS))
    options = {}
    for key in EKF_DEFAULTS:
        if key not in entry:
            raise ConfigError("missing", file=file, key=key)
        options[key] = number(entry[key], file, None, key)
        if not options[key] > 0.0:
            raise ConfigError(f"must be positive, got {options[key]}", file=file, key=key)
    return options
