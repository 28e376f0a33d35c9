r"""How a run starts: the plant's state and the observer's initial estimate at :math:`t = 0`.

A run from rest at a posture the reference does not start from opens with a large tracking
error; where the observer starts is a second, separate choice (the paper states neither). Three
starts are named (:data:`STARTS`), with :math:`q_0` the run's initial configuration (neutral by
default) and :math:`\theta` joint coordinates:

=================  ===========================================  ===========================
start              plant at :math:`t = 0`                       observer's initial estimate
=================  ===========================================  ===========================
``rest``           at rest at :math:`q_0`, the springs holding  from the first measurement
                   gravity (:func:`resting_state`)
``paper``          at :math:`q_0` moving at :math:`\dot q_d(0)`,  on the trajectory
                   the springs holding gravity                  (:func:`trajectory_state`)
``on-trajectory``  on the trajectory (:func:`trajectory_state`)  the same state: the truth
=================  ===========================================  ===========================

``paper`` is the reading of the paper's section 6 that reproduces its Table 4 (docs/paper.md):
the arm starts at :math:`q = 0` at the reference's speed while the EKF is told it is on the
reference, so the controller sees no error at :math:`t = 0` and the error it sees grows as the
filter converges to the truth. A :class:`Start` gives any other pair.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .exceptions import ConfigError
from .robot import Robot
from .state import JointState
from .trajectories import Reference

#: The named starts of :func:`initial_state` (module docstring).
STARTS = ("rest", "paper", "on-trajectory")


@dataclass(frozen=True)
class Start:
    """The state a run starts from.

    Attributes:
        plant: The plant's state at :math:`t = 0` (``q`` a configuration, size ``nq``).
        estimate: The observer's initial estimate; ``None``: from its first measurement.
    """

    plant: JointState
    estimate: JointState | None


def resting_state(robot: Robot, q: np.ndarray, v: np.ndarray | None = None) -> JointState:
    """The links at ``q`` moving at ``v`` (rad/s, zero by default), the springs holding
    gravity, the motors moving with the links:

    .. math::

        \\tau = g(q), \\quad \\phi = \\theta(q) + K^{-1} \\tau, \\quad \\dot\\phi = \\dot q,
        \\quad \\dot\\tau = 0.
    """
    model = robot.model
    v = np.zeros(model.nv) if v is None else np.asarray(v, dtype=float)
    tau = pin.computeGeneralizedGravity(model, model.createData(), q)
    theta = pin.difference(model, pin.neutral(model), q)
    return JointState(q, v, theta + tau / robot.stiffness, v.copy(), tau, np.zeros(model.nv))


def trajectory_state(robot: Robot, reference: Reference) -> JointState:
    """The state on the reference: the links at :math:`q_d, \\dot q_d`, the springs giving
    the torque of the reference's motion and its rate (the plant's link dynamics, eq. 24,
    solved for :math:`\\tau`; :math:`D` the link damping):

    .. math::

        \\tau &= \\mathrm{RNEA}(q_d, \\dot q_d, \\ddot q_d) + D \\dot q_d, \\\\
        \\dot\\tau &= \\frac{\\partial \\mathrm{RNEA}}{\\partial q} \\dot q_d
            + \\frac{\\partial \\mathrm{RNEA}}{\\partial \\dot q} \\ddot q_d
            + M(q_d)\\, q_d^{(3)} + D \\ddot q_d, \\\\
        \\phi &= \\theta_d + K^{-1} \\tau, \\qquad \\dot\\phi = \\dot q_d + K^{-1} \\dot\\tau

    (N·m, N·m/s, rad), with Pinocchio's RNEA and its derivatives; the plant started there has
    the reference's acceleration and jerk at :math:`t = 0`.

    Args:
        robot: The robot.
        reference: The reference at :math:`t = 0` (joint coordinates and their derivatives).
    """
    model, data = robot.model, robot.model.createData()
    fields = (reference.q, reference.dq, reference.ddq, reference.dddq)
    theta, v, a, j = (np.asarray(x, dtype=float) for x in fields)
    q = pin.integrate(model, pin.neutral(model), theta)
    damping = robot.link_damping
    tau = pin.rnea(model, data, q, v, a) + damping * v
    dtau_dq, dtau_dv, mass = pin.computeRNEADerivatives(model, data, q, v, a)
    dtau = dtau_dq @ v + dtau_dv @ a + mass @ j + damping * a
    K = robot.stiffness
    return JointState(q, v, theta + tau / K, v + dtau / K, tau, dtau)


def initial_state(
    robot: Robot, start: str | Start, reference: Reference, q0: np.ndarray | None = None
) -> Start:
    """The plant's state and the observer's estimate at :math:`t = 0` for ``start``.

    Args:
        robot: The robot (the plant's).
        start: A name of :data:`STARTS` (module docstring), or a :class:`Start` (returned as
            it is).
        reference: The reference at :math:`t = 0`.
        q0: The configuration of the ``rest`` and ``paper`` starts (size ``nq``), neutral by
            default; the ``on-trajectory`` start takes none.

    Raises:
        ConfigError: An unknown start, a ``q0`` that is not a finite configuration, or a
            ``q0`` given to the ``on-trajectory`` start (``key`` names the field).
    """
    if isinstance(start, Start):
        return start
    if start not in STARTS:
        raise ConfigError(f"must be one of {', '.join(STARTS)}, got {start!r}", key="start")
    model = robot.model
    if start == "on-trajectory":
        if q0 is not None:
            raise ConfigError(
                "the on-trajectory start begins at q_d(0): give no initial_q", key="initial_q"
            )
        state = trajectory_state(robot, reference)
        return Start(state, state)
    q = pin.neutral(model) if q0 is None else np.asarray(q0, dtype=float)
    if q.shape != (model.nq,) or not np.all(np.isfinite(q)):
        raise ConfigError(
            f"must be {model.nq} finite numbers (a configuration), got {q0!r}", key="initial_q"
        )
    if start == "rest":
        return Start(resting_state(robot, q), None)
    moving = resting_state(robot, q, np.asarray(reference.dq, dtype=float))
    return Start(moving, trajectory_state(robot, reference))
