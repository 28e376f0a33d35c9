r"""Spatial algebra of one rigid link in its own (body) frame, as used by VDC.

Conventions are Pinocchio's: a twist is :math:`V = [v; \omega]` (linear first, m/s and rad/s), a
wrench :math:`F = [f; n]` (N and N·m), both expressed in the link frame. Every function accepts
arrays with leading batch dimensions (one row per link) and works on them at once. The matrices
are built with NumPy; the products the link recursion uses (:func:`motion_cross_vector`,
:func:`inertia_regressor`, :func:`link_regressor`) run the compiled code of
:mod:`vdcpin.vdc.kernels`, the same the recursion runs.

- :math:`V \times` and :math:`V \times^*` are the motion and force cross-product matrices:
  :math:`(V \times^*) = -(V \times)^T`.
- :math:`\bar f` is the 6×6 matrix with :math:`\bar f\, V = V \times^* f` (Pinocchio's
  ``addForceCrossMatrix``); it is skew-symmetric.
- :math:`M(\theta)` is the link's spatial inertia at the frame origin, linear in Pinocchio's ten
  dynamic parameters (:meth:`pinocchio.Inertia.toDynamicParameters`)

  .. math::

      \theta = [m,\; m c_x,\; m c_y,\; m c_z,\; I_{xx},\; I_{xy},\; I_{yy},\; I_{xz},\; I_{yz},
      \; I_{zz}],
      \qquad
      M(\theta) = \begin{bmatrix} m 1_3 & -[m c]_\times \\ [m c]_\times & I_o \end{bmatrix},

  with :math:`c` the centre of mass (m) and :math:`I_o` the rotational inertia about the frame
  origin (kg·m²). Ten parameters are the smallest set in which the link's dynamics is linear; the
  paper's thirteen (its eq. 8) are redundant combinations of the same quantities, and the ten
  are those Pinocchio stores, so ``theta`` round-trips with :class:`pinocchio.Inertia`.

The link dynamics, eq. (7) of the paper, is :math:`M \dot V + C_B(V) V + G_B = F^*` with
:math:`\dot V` the time derivative of the body-frame components and :math:`G_B = -M g` for the
gravity acceleration :math:`g = [g_{lin}; 0]` in the link frame.

Choice of :math:`C_B`
---------------------

Newton-Euler fixes only the product :math:`C_B(V) V = V \times^* M V`; VDC multiplies
:math:`C_B` by the *required* twist :math:`V_r \ne V`, so the factorisation matters. vdcpin
uses

.. math::

    C_B(V) = \tfrac12 \left[ (V \times^*) M + M (V \times) + \overline{M V} \right].

- It is skew-symmetric: with :math:`A = M (V\times)`, :math:`(V\times^*) M = -A^T`, and
  :math:`\overline{MV}` is skew, so :math:`C_B = \tfrac12 (A - A^T + \overline{MV})`. The
  virtual-stability proof (eq. 39) needs exactly this.
- :math:`C_B(V) V = \tfrac12 [V \times^* M V + M (V \times V) + V \times^* M V] =
  V \times^* M V`.
- It is Pinocchio's factorisation: ``computeCoriolisMatrix`` builds, per body in the world frame,
  :math:`B = \tfrac12 [(v \times^*) I - I (v \times) + \overline{I v}]`; moving to body
  coordinates adds :math:`M (V \times)` from the world-frame rate of the Jacobian and gives the
  expression above. Summed over the links by the VDC recursion, with :math:`\dot V_r` computed in
  body coordinates, it yields :math:`\tau = M(q) \ddot q_r + C(q, \dot q) \dot q_r + g(q)` with
  Pinocchio's ``crba``, ``computeCoriolisMatrix`` and ``computeGeneralizedGravity``, also when
  :math:`\dot q_r \ne \dot q` (checked in ``tests/vdc``). Zhu's factorisation, which uses only
  :math:`\omega`, is skew-symmetric too but yields another joint-space :math:`C`, which no
  Pinocchio algorithm can check.
"""

from __future__ import annotations

import numpy as np

from . import kernels

#: Number of dynamic parameters per link.
NUM_PARAMETERS = 10


def _rows(x: np.ndarray) -> np.ndarray:
    """``x`` as contiguous rows of six, shape ``(m, 6)``."""
    return np.ascontiguousarray(x).reshape(-1, 6)


def skew(u: np.ndarray) -> np.ndarray:
    r"""Cross-product matrix :math:`[u]_\times` with :math:`[u]_\times w = u \times w`.

    Args:
        u: Vectors, shape ``(..., 3)``.

    Returns:
        Matrices, shape ``(..., 3, 3)``.
    """
    u = np.asarray(u, dtype=float)
    out = np.zeros(u.shape[:-1] + (3, 3))
    out[..., 0, 1] = -u[..., 2]
    out[..., 0, 2] = u[..., 1]
    out[..., 1, 0] = u[..., 2]
    out[..., 1, 2] = -u[..., 0]
    out[..., 2, 0] = -u[..., 1]
    out[..., 2, 1] = u[..., 0]
    return out


def motion_cross(V: np.ndarray) -> np.ndarray:
    r"""Motion cross-product matrix :math:`V \times`, shape ``(..., 6, 6)``.

    .. math::

        V \times = \begin{bmatrix} [\omega]_\times & [v]_\times \\ 0 & [\omega]_\times
        \end{bmatrix}

    Args:
        V: Twists ``[v; ω]``, shape ``(..., 6)``.

    Returns:
        The matrices, so that ``motion_cross(V) @ U`` is Pinocchio's ``V.cross(U)``.
    """
    V = np.asarray(V, dtype=float)
    out = np.zeros(V.shape[:-1] + (6, 6))
    w = skew(V[..., 3:])
    out[..., :3, :3] = w
    out[..., :3, 3:] = skew(V[..., :3])
    out[..., 3:, 3:] = w
    return out


def force_cross(V: np.ndarray) -> np.ndarray:
    r"""Force cross-product matrix :math:`V \times^* = -(V \times)^T`, shape ``(..., 6, 6)``.

    Args:
        V: Twists ``[v; ω]``, shape ``(..., 6)``.

    Returns:
        The matrices, so that ``force_cross(V) @ F`` is Pinocchio's ``V.cross(F)`` for a force.
    """
    return -np.swapaxes(motion_cross(V), -1, -2)


def force_bar(F: np.ndarray) -> np.ndarray:
    r"""The matrix :math:`\bar F` with :math:`\bar F V = V \times^* F`, shape ``(..., 6, 6)``.

    .. math::

        \bar F = -\begin{bmatrix} 0 & [f]_\times \\ [f]_\times & [n]_\times \end{bmatrix}

    Args:
        F: Wrenches ``[f; n]``, shape ``(..., 6)``.

    Returns:
        The skew-symmetric matrices.
    """
    F = np.asarray(F, dtype=float)
    out = np.zeros(F.shape[:-1] + (6, 6))
    f = skew(F[..., :3])
    out[..., :3, 3:] = -f
    out[..., 3:, :3] = -f
    out[..., 3:, 3:] = -skew(F[..., 3:])
    return out


def motion_cross_vector(V: np.ndarray, U: np.ndarray) -> np.ndarray:
    r"""Cross product of twists :math:`V \times U`, shape ``(..., 6)``.

    Args:
        V: Twists ``[v; ω]``, shape ``(..., 6)``.
        U: Twists, shape ``(..., 6)``.

    Returns:
        :math:`[\omega \times u + v \times \upsilon;\ \omega \times \upsilon]` for
        :math:`U = [u; \upsilon]`.
    """
    V, U = np.broadcast_arrays(np.asarray(V, dtype=float), np.asarray(U, dtype=float))
    out = np.empty(V.shape)
    kernels.motion_crosses(_rows(V), _rows(U), out.reshape(-1, 6))
    return out


def spatial_inertia(theta: np.ndarray) -> np.ndarray:
    r"""Spatial inertia :math:`M(\theta)` at the frame origin, shape ``(..., 6, 6)``.

    Args:
        theta: Dynamic parameters in Pinocchio's order (see the module docstring), shape
            ``(..., 10)``; kg, kg·m, kg·m².

    Returns:
        The symmetric matrices, equal to ``pinocchio.Inertia.FromDynamicParameters(theta)
        .matrix()``.
    """
    theta = np.asarray(theta, dtype=float)
    out = np.zeros(theta.shape[:-1] + (6, 6))
    h = skew(theta[..., 1:4])
    for k in range(3):
        out[..., k, k] = theta[..., 0]
    out[..., :3, 3:] = -h
    out[..., 3:, :3] = h
    out[..., 3, 3] = theta[..., 4]
    out[..., 3, 4] = out[..., 4, 3] = theta[..., 5]
    out[..., 4, 4] = theta[..., 6]
    out[..., 3, 5] = out[..., 5, 3] = theta[..., 7]
    out[..., 4, 5] = out[..., 5, 4] = theta[..., 8]
    out[..., 5, 5] = theta[..., 9]
    return out


def coriolis_matrix(M: np.ndarray, V: np.ndarray) -> np.ndarray:
    r"""Skew-symmetric :math:`C_B(V) = \tfrac12 [(V\times^*) M + M (V\times) + \overline{MV}]`.

    See the module docstring for why this factorisation.

    Args:
        M: Spatial inertias, shape ``(..., 6, 6)``.
        V: Actual twists, shape ``(..., 6)``.

    Returns:
        The matrices, shape ``(..., 6, 6)``; :math:`C_B(V) V = V \times^* M V`.
    """
    M = np.asarray(M, dtype=float)
    V = np.asarray(V, dtype=float)
    MV = np.einsum("...ij,...j->...i", M, V)
    return 0.5 * (force_cross(V) @ M + M @ motion_cross(V) + force_bar(MV))


def inertia_regressor(a: np.ndarray) -> np.ndarray:
    r"""Regressor :math:`A(a)` of the product :math:`A(a)\theta = M(\theta) a`.

    Args:
        a: Twists or spatial accelerations ``[a_lin; a_ang]``, shape ``(..., 6)``.

    Returns:
        Matrices, shape ``(..., 6, 10)``.
    """
    a = np.asarray(a, dtype=float)
    out = np.empty(a.shape[:-1] + (6, NUM_PARAMETERS))
    kernels.inertia_regressors(_rows(a), out.reshape(-1, 6, NUM_PARAMETERS))
    return out


def link_regressor(
    V: np.ndarray, V_r: np.ndarray, dV_r: np.ndarray, gravity: np.ndarray
) -> np.ndarray:
    r"""Regressor :math:`Y_B` of the required net wrench of a link, eq. (8).

    .. math::

        Y_B \theta = M \dot V_r + C_B(V) V_r + G_B
        = M (\dot V_r - g + \tfrac12 V \times V_r)
          + \tfrac12 \left[ V \times^* (M V_r) + V_r \times^* (M V) \right],

    hence :math:`Y_B = A(\dot V_r - g + \tfrac12 V \times V_r) + \tfrac12 [(V\times^*) A(V_r)
    + (V_r \times^*) A(V)]` with :func:`inertia_regressor` :math:`A`.

    Args:
        V: Actual twists of the links, shape ``(..., 6)``, m/s and rad/s.
        V_r: Required twists, shape ``(..., 6)``.
        dV_r: Time derivatives of the body-frame components of the required twists,
            shape ``(..., 6)``, m/s² and rad/s².
        gravity: Gravity acceleration in the link frames ``[g; 0]``, shape ``(..., 6)``, m/s².

    Returns:
        :math:`Y_B`, shape ``(..., 6, 10)``.
    """
    arrays = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (V, V_r, dV_r, gravity)))
    out = np.empty(arrays[0].shape[:-1] + (6, NUM_PARAMETERS))
    kernels.link_regressors(*(_rows(x) for x in arrays), out.reshape(-1, 6, NUM_PARAMETERS))
    return out
