r"""Linearisation of a closed loop: why a controller diverges, in eigenvalues.

For a controller without internal state, the closed loop
:math:`\dot z = F(z) = f_{plant}(z, u(z))` with :math:`z = [\theta; \dot q; \phi; \dot\phi]` is
linearised by central differences about a rest posture held by the motors (the reference is
that posture, constant); an eigenvalue with a positive real part means the loop leaves any
neighbourhood of it. The control is taken continuous (no zero-order hold), so the result does
not depend on the control rate.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .plant import FlexibleJointPlant
from .robot import Robot
from .state import JointState
from .trajectories import Reference


def closed_loop_jacobian(
    robot: Robot, controller, theta: np.ndarray, step: float = 1e-7
) -> np.ndarray:
    """:math:`\\partial F / \\partial z` of the closed loop at rest at joint coordinates ``theta``.

    Args:
        robot: The robot.
        controller: A stateless controller block (``update(t, reference, state)``).
        theta: The rest posture, joint coordinates (rad), size ``nv``.
        step: Finite-difference step.

    Returns:
        The ``4 nv`` square Jacobian.
    """
    plant = FlexibleJointPlant(robot)
    model = robot.model
    nv = robot.nv
    zero = np.zeros(nv)
    reference = Reference(np.asarray(theta, dtype=float), zero, zero, zero, zero)
    neutral = pin.neutral(model)
    q0 = pin.integrate(model, neutral, reference.q)
    g = pin.computeGeneralizedGravity(model, model.createData(), q0)
    z0 = np.concatenate([reference.q, zero, reference.q + g / robot.stiffness, zero])
    K = robot.stiffness

    def closed_loop(z: np.ndarray) -> np.ndarray:
        th, v, phi, dphi = np.split(z, 4)
        q = pin.integrate(model, neutral, th)
        state = JointState(q, v, phi, dphi, K * (phi - th), K * (dphi - v))
        u = controller.update(0.0, reference, state)
        a, ddphi = plant.dynamics(q, v, phi, dphi, u)
        return np.concatenate([v, a, dphi, ddphi])

    jacobian = np.zeros((4 * nv, 4 * nv))
    for i in range(4 * nv):
        e = np.zeros(4 * nv)
        e[i] = step
        jacobian[:, i] = (closed_loop(z0 + e) - closed_loop(z0 - e)) / (2 * step)
    return jacobian


def closed_loop_eigenvalues(robot: Robot, controller, theta: np.ndarray) -> np.ndarray:
    """Eigenvalues of :func:`closed_loop_jacobian`, sorted by decreasing real part (1/s)."""
    eigenvalues = np.linalg.eigvals(closed_loop_jacobian(robot, controller, theta))
    return eigenvalues[np.argsort(-eigenvalues.real)]
