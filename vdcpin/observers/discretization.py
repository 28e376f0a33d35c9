r"""The discrete-time model of an observer: RK4 steps and their exact Jacobians.

Over one control period :math:`\Delta t`, split into ``substeps`` RK4 steps of length :math:`h`
with :math:`u` held, the map :math:`x_{k+1} = \Phi(x_k, u_k)` and its Jacobians
:math:`F = \partial\Phi/\partial x`, :math:`G = \partial\Phi/\partial u` follow the stages by
the chain rule (with :math:`A = \partial f/\partial x`, :math:`B = \partial f/\partial u`):

.. math::

    k_1 &= f(x), \quad \partial k_1 = A(x)\,[I, 0] + [0, B] \\
    k_2 &= f(x + \tfrac h2 k_1), \quad
        \partial k_2 = A(x_2)\,([I, 0] + \tfrac h2 \partial k_1) + [0, B] \\
    &\ \ \vdots \\
    \Phi &= x + \tfrac h6 (k_1 + 2k_2 + 2k_3 + k_4), \quad
    \partial\Phi = [I, 0] + \tfrac h6 (\partial k_1 + 2\partial k_2 + 2\partial k_3
        + \partial k_4)

so the Jacobians are those of the discrete model itself, not of the continuous one.
"""

from __future__ import annotations

import numpy as np

from .models import FlexibleJointModel


def rk4_map(
    model: FlexibleJointModel, x: np.ndarray, u: np.ndarray, dt: float, substeps: int = 1
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One control period of the discrete model.

    Args:
        model: Continuous-time model (``derivative(x, u) -> (f, A)``, ``input_matrix()``).
        x: State at the start of the period.
        u: Motor torque held over the period, N·m.
        dt: Control period, s.
        substeps: RK4 steps per period.

    Returns:
        ``(x_next, F, G)``: the state at the end of the period and the Jacobians of the map
        with respect to ``x`` and ``u``.
    """
    n, m = x.size, u.size
    B = model.input_matrix()
    h = dt / substeps
    F = np.eye(n)
    G = np.zeros((n, m))
    for _ in range(substeps):
        x, F_step, G_step = _rk4_step(model, x, u, h, B)
        F, G = F_step @ F, F_step @ G + G_step
    return x, F, G


def _rk4_step(model, x, u, h, B):
    n = x.size
    identity = np.hstack([np.eye(n), np.zeros((n, B.shape[1]))])
    k, A = model.derivative(x, u)
    dk = A @ identity + np.hstack([np.zeros_like(A), B])
    total, dtotal = k.copy(), dk.copy()
    for weight, c in ((2.0, 0.5), (2.0, 0.5), (1.0, 1.0)):
        stage_d = identity + c * h * dk
        k, A = model.derivative(x + c * h * k, u)
        dk = A @ stage_d + np.hstack([np.zeros_like(A), B])
        total += weight * k
        dtotal += weight * dk
    jacobian = identity + h / 6.0 * dtotal
    return x + h / 6.0 * total, jacobian[:, :n], jacobian[:, n:]
