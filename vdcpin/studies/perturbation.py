r"""A plant that differs from the robot the controllers know: the cases of a robustness sweep.

A case draws, independently per link or joint (uniform unless said):

=================  ==========================================  ================================
parameter          the plant's value                            spec key (default: no change)
=================  ==========================================  ================================
link mass          :math:`m (1 + \delta_m)`, :math:`|\delta_m| \le` ``mass``      ``mass``
link inertia       :math:`I_c (1 + \delta_I)` about the centre   ``inertia``
                   of mass (and times the mass factor)
payload            a point mass :math:`p\, m_n` at the last      ``payload: [low, high]``
                   link's centre of mass, :math:`p` in
                   ``[low, high]``
stiffness          :math:`K (1 + \delta_K)`                      ``stiffness``
motor inertia      :math:`J (1 + \delta_J)`                      ``motor_inertia``
motor friction     :math:`f c`, :math:`c` log-uniform in         ``motor_friction: [low, high]``
                   ``[low, high]``
encoder noise      standard deviations, rad and rad/s, and      ``phi_noise``, ``dphi_noise``,
                   the quantisation step, rad (default: real    ``phi_resolution``
                   encoders, :mod:`vdcpin.sensors`)
=================  ==========================================  ================================

Only the plant changes: the controllers and their observers keep the nominal robot (its model,
inertias, springs and motors), as a controller on a real robot does.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from ..config_file import check_keys, number
from ..exceptions import ConfigError
from ..robot import Robot
from ..sensors import ENCODER_RESOLUTION, VELOCITY_NOISE

#: Symmetric relative ranges: ``±x`` of the nominal value.
RELATIVE = ("mass", "inertia", "stiffness", "motor_inertia")
#: Ranges given as ``[low, high]``.
INTERVALS = ("payload", "motor_friction")
NOISE = ("phi_noise", "dphi_noise", "phi_resolution")


@dataclass(frozen=True)
class Perturbation:
    """The ranges a case is drawn from (see the module docstring).

    Attributes:
        mass: Largest relative change of each link's mass (0 to below 1).
        inertia: Largest relative change of each link's rotational inertia.
        payload: Payload range, as multiples of the last link's mass.
        stiffness: Largest relative change of each spring.
        motor_inertia: Largest relative change of each motor's inertia.
        motor_friction: Range of the factor on each motor's friction (log-uniform).
        phi_noise: Motor encoder noise, rad, before quantisation.
        dphi_noise: Motor velocity noise, rad/s (:data:`~vdcpin.sensors.VELOCITY_NOISE`).
        phi_resolution: Encoder quantisation step, rad
            (:data:`~vdcpin.sensors.ENCODER_RESOLUTION`).
    """

    mass: float = 0.0
    inertia: float = 0.0
    payload: tuple[float, float] = (0.0, 0.0)
    stiffness: float = 0.0
    motor_inertia: float = 0.0
    motor_friction: tuple[float, float] = (1.0, 1.0)
    phi_noise: float = 0.0
    dphi_noise: float = VELOCITY_NOISE
    phi_resolution: float = ENCODER_RESOLUTION

    @classmethod
    def parse(cls, data: object, file: str) -> Perturbation:
        """From a spec's ``perturbation`` mapping, every value checked.

        Raises:
            ConfigError: An unknown key, a relative range outside ``[0, 1)``, an interval that
                is not ``[low, high]`` with ``0 <= low <= high`` (``0 < low`` for the friction
                factor), a negative noise (naming the file and key).
        """
        entry = check_keys(data, file, None, (*RELATIVE, *INTERVALS, *NOISE))
        values = {}
        for key in RELATIVE:
            if key in entry:
                values[key] = number(entry[key], file, None, f"perturbation.{key}")
                if not 0.0 <= values[key] < 1.0:
                    raise ConfigError(
                        f"must be in [0, 1), got {values[key]}",
                        file=file,
                        key=f"perturbation.{key}",
                    )
        for key in INTERVALS:
            if key in entry:
                raw = entry[key]
                if not (isinstance(raw, list) and len(raw) == 2):
                    raise ConfigError(
                        f"must be [low, high], got {raw!r}", file=file, key=f"perturbation.{key}"
                    )
                low, high = (number(x, file, None, f"perturbation.{key}") for x in raw)
                floor = 0.0 if key == "payload" else 1e-12
                if not floor <= low <= high:
                    raise ConfigError(
                        f"needs {'0' if key == 'payload' else '0 <'} <= low <= high, got "
                        f"[{low}, {high}]",
                        file=file,
                        key=f"perturbation.{key}",
                    )
                values[key] = (low, high)
        for key in NOISE:
            if key in entry:
                values[key] = number(entry[key], file, None, f"perturbation.{key}")
                if not values[key] >= 0.0:
                    raise ConfigError(
                        f"must not be negative, got {values[key]}",
                        file=file,
                        key=f"perturbation.{key}",
                    )
        return cls(**values)


@dataclass(frozen=True)
class Case:
    """One drawn plant: factors per link or joint, the payload as a multiple of the last
    link's mass, and the encoders' noise and quantisation."""

    mass: np.ndarray
    inertia: np.ndarray
    payload: float
    stiffness: np.ndarray
    motor_inertia: np.ndarray
    motor_friction: np.ndarray
    phi_noise: float
    dphi_noise: float
    phi_resolution: float

    def error_size(self, robot: Robot) -> float:
        """The size of the model error: the RMS of every relative deviation (the factors' from
        1, the friction factor's logarithm, the payload over the robot's mass)."""
        total = sum(inertia.mass for inertia in robot.model.inertias[1:])
        last = robot.model.inertias[robot.model.njoints - 1].mass
        deviations = np.concatenate(
            [
                self.mass - 1.0,
                self.inertia - 1.0,
                self.stiffness - 1.0,
                self.motor_inertia - 1.0,
                np.log(self.motor_friction),
                [self.payload * last / total],
            ]
        )
        return float(np.sqrt(np.mean(deviations**2)))


def draw_case(perturbation: Perturbation, nv: int, rng: np.random.Generator) -> Case:
    """A case drawn from ``perturbation`` for a robot of ``nv`` joints."""
    p = perturbation

    def around(width: float) -> np.ndarray:
        return 1.0 + rng.uniform(-width, width, nv)

    low, high = p.motor_friction
    return Case(
        mass=around(p.mass),
        inertia=around(p.inertia),
        payload=float(rng.uniform(*p.payload)),
        stiffness=around(p.stiffness),
        motor_inertia=around(p.motor_inertia),
        motor_friction=np.exp(rng.uniform(np.log(low), np.log(high), nv)),
        phi_noise=p.phi_noise,
        dphi_noise=p.dphi_noise,
        phi_resolution=p.phi_resolution,
    )


def perturbed_robot(robot: Robot, case: Case) -> Robot:
    """The plant of ``case``: ``robot`` with its links, payload, springs and motors changed."""
    model = robot.model.copy()
    for j in range(1, model.njoints):
        body = model.inertias[j]
        k = model.joints[j].idx_v
        rotational = body.inertia * case.inertia[k] * case.mass[k]
        model.inertias[j] = pin.Inertia(body.mass * case.mass[k], body.lever, rotational)
    last = model.njoints - 1
    if case.payload > 0.0:
        nominal = robot.model.inertias[last]
        point = pin.Inertia(case.payload * nominal.mass, nominal.lever, np.zeros((3, 3)))
        model.inertias[last] = model.inertias[last] + point
    e = robot.elasticity
    elasticity = replace(
        e,
        stiffness=e.stiffness * case.stiffness,
        motor_inertia=e.motor_inertia * case.motor_inertia,
        motor_friction=e.motor_friction * case.motor_friction,
        source=f"{e.source} (perturbed)",
    )
    return replace(robot, model=model, elasticity=elasticity)
