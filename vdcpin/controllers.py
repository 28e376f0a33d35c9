"""Controllers by name: what ``vdcpin reproduce`` and ``vdcpin compare`` run.

========================  =====================================================================
name                      controller (observer)
========================  =====================================================================
``vdc-ekf``               VDC (:class:`~vdcpin.vdc.controller.VDCController`) on the indirect EKF
``vdc-direct-ekf``        VDC on the direct EKF
``vdc``                   VDC with full state feedback
``ct-pd``                 the paper's CT+PD, eq. (60), literally (:mod:`vdcpin.baselines`)
``ct-pd-stable``          our stabilised CT+PD
``ct``                    rigid computed torque with the motor inertia as armature
``pd-gravity``            motor PD with on-line gravity compensation
``fl``                    exact feedback linearisation of the flexible-joint model
``sp``                    singular-perturbation composite control
``torque-pd``             motor PD with joint-torque feedback (Albu-Schäffer et al. 2007)
========================  =====================================================================

Baselines read the full state; ``+ekf`` after a baseline's name (``ct-pd-stable+ekf``) feeds
it the indirect EKF's estimate instead.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .baselines import BASELINE_CLASSES, read_baseline_gains
from .exceptions import ConfigError
from .observers import DirectEKF, IndirectEKF
from .robot import Robot
from .vdc.controller import VDCController

CONTROLLER_NAMES = ("vdc-ekf", "vdc-direct-ekf", "vdc", *BASELINE_CLASSES)


@dataclass
class ControlSetup:
    """A controller block and the observer that feeds it (``None``: full state)."""

    name: str
    controller: object
    observer: object | None


def require_distinct(names: tuple[str, ...]) -> None:
    """A ConfigError (key ``controllers``) if a name is listed twice: runs are kept by name."""
    repeated = sorted({name for name in names if names.count(name) > 1})
    if repeated:
        raise ConfigError(f"listed more than once: {', '.join(repeated)}", key="controllers")


def require_known(name: str, *, file: str | None = None, key: str | None = None) -> None:
    """A ConfigError (naming ``file`` and ``key`` if given) unless ``name`` is a name of
    :data:`CONTROLLER_NAMES` or a baseline's with ``+ekf``."""
    base, _, suffix = name.partition("+")
    if not (name in CONTROLLER_NAMES or (suffix == "ekf" and base in BASELINE_CLASSES)):
        raise ConfigError(
            f"unknown controller {name!r}; choose from {', '.join(CONTROLLER_NAMES)}",
            file=file,
            key=key,
        )


def uses_observer(controller: str) -> bool:
    """Whether ``controller`` (a known name) runs on the EKF."""
    return controller.partition("+")[2] == "ekf" or controller in ("vdc-ekf", "vdc-direct-ekf")


def make_controller(
    name: str,
    robot: Robot,
    *,
    dt: float,
    observer_options: dict | None = None,
    baseline_gains: object | None = None,
    **vdc_options,
) -> ControlSetup:
    """Build the controller called ``name`` (see the module docstring).

    Args:
        name: A name of :data:`CONTROLLER_NAMES`, or a baseline's with ``+ekf``.
        robot: The robot the controller and observer know.
        dt: Control period, s.
        observer_options: Passed to the observer, if the controller has one (``motor_side``,
            ``Q``, ...).
        baseline_gains: A baseline's gains (its ``Gains``), or a baselines file to read them
            from; by default the file found for the robot, else its defaults.
        **vdc_options: Passed to :class:`VDCController` (``derivatives``, ``cutoff_hz``, ...).
    """
    require_known(name)
    observer_options = observer_options or {}
    base, _, suffix = name.partition("+")
    if base in BASELINE_CLASSES:
        observer = IndirectEKF(robot, dt=dt, **observer_options) if suffix else None
        baseline = BASELINE_CLASSES[base]
        gains = baseline_gains
        if isinstance(gains, (str, Path)):
            gains = read_baseline_gains(robot, baseline, gains)
        return ControlSetup(name, baseline(robot, gains, dt=dt), observer)
    observer = {"vdc-ekf": IndirectEKF, "vdc-direct-ekf": DirectEKF}.get(base)
    return ControlSetup(
        name,
        VDCController(robot, dt=dt, **vdc_options),
        observer(robot, dt=dt, **observer_options) if observer is not None else None,
    )
