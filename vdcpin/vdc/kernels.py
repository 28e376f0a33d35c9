r"""Numba kernels of :mod:`vdcpin.vdc`: every per-link and per-joint loop of a control tick.

All compiled code of the package lives in this one module on purpose: numba's on-disk cache
(``cache=True``) is invalidated by the source file of each function only, so a kernel compiled
from a callee in another file would survive an edit of that callee. The Python classes
(:class:`~vdcpin.vdc.RigidLinkChain`, :class:`~vdcpin.vdc.kinematics.ChainKinematics`,
:class:`~vdcpin.vdc.joints.FlexibleJoints`, :class:`~vdcpin.vdc.controller.VDCController`)
allocate the arrays once, fill the constant parts from the Pinocchio model and expose
their public attributes as views of them.

Data layout
-----------

One row per link ``k`` (Pinocchio joint ``k + 1``), so that a link's data are contiguous:

- ``table`` (int64, ``(n, 3)``): parent row (``n``, the base row, for a link on the fixed
  base), index of the joint's first configuration entry, joint kind (:data:`REVOLUTE`,
  :data:`CONTINUOUS`, :data:`PRISMATIC`). Joint ``k``'s velocity is ``v[k]``: Pinocchio numbers
  the velocities of one-degree-of-freedom joints in joint order.
- ``kin`` (``(n, KIN_WIDTH)``): motion subspace :math:`S`, fixed joint placement
  :math:`(R_0, p_0)`, and per tick :math:`{}^{p}M_{k} = (R, p)` and the motion transform
  :math:`X = {}^kX_p` (columns ``KIN_*``).
- ``links`` (``(n + 1, LINK_WIDTH)``): gains, parameter estimates and their bounds, and per
  tick the twists and wrenches with their first two time derivatives ("jets", columns
  ``LINK_*``; a jet is three 6-vectors: value, rate, second rate). Row ``n`` is the fixed base:
  zero twists, gravity ``[g; 0]`` with zero rates; it collects the wrench on the base.
- ``law`` (``(nv, LAW_WIDTH)``): gains of the flexible-joint law and the joint's spring and
  motor (columns ``LAW_*``); ``joint_out`` (``(8, nv)``) the law's signals (rows ``OUT_*``, the
  fields of :class:`~vdcpin.vdc.joints.JointSignals`); ``rates`` (``(8, nv)``) the required
  motion of a tick (rows ``RATE_*``).

Small vectors are tuples (six floats for a twist or a wrench, ten for parameters), kept in
registers: no kernel allocates.

Derivatives of :math:`\tau_{od}`
--------------------------------

:func:`recursion` propagates, besides each quantity, its first two time derivatives along the
motion (forward-mode differentiation of eq. 11-15, exact). With the joint twist
:math:`J = S \dot q` and :math:`\dot X = -J \times X`, a transformed twist :math:`y = X u` has

.. math::

    \dot y = X \dot u - J \times X u, \qquad
    \ddot y = X \ddot u - J \times X \dot u - \dot J \times X u - J \times (X \dot u
    - J \times X u),

and a wrench carried to the parent, :math:`z = X^T f`,

.. math::

    \dot z = X^T (\dot f + J \times^* f), \qquad
    \ddot z = X^T (\ddot f + 2 J \times^* \dot f + \dot J \times^* f
    + J \times^* J \times^* f).

The estimates move at the rate :math:`\dot{\hat\theta} = \rho\kappa s` of eq. (10) held over
the tick, so :math:`\dot M = M(\dot{\hat\theta})`, :math:`\ddot M = 0`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, vectorize

#: Joint kinds of ``table[:, TABLE_KIND]``.
REVOLUTE, CONTINUOUS, PRISMATIC = 0, 1, 2
#: Columns of ``table``.
TABLE_PARENT, TABLE_IDX_Q, TABLE_KIND = 0, 1, 2

#: Columns of ``kin``: S (6), R_0 (9, row-major), p_0 (3), R (9), p (3), X (36, row-major).
KIN_S, KIN_R0, KIN_P0, KIN_R, KIN_P, KIN_X = 0, 6, 15, 18, 27, 30
KIN_WIDTH = 66

#: Columns of ``links``: K_B diagonal (6); ρ, θ⁻, θ⁺, θ̂, θ̂ rate, s (10 each); jets of V, V_r,
#: dV_r and g (18 each); F*_r (6); jet of F_r (18); τ_od and its two rates (3).
LINK_KB, LINK_RHO, LINK_LO, LINK_HI, LINK_THETA, LINK_THETA_RATE, LINK_S = 0, 6, 16, 26, 36, 46, 56
LINK_V, LINK_VR, LINK_DVR, LINK_G, LINK_FS, LINK_FR, LINK_TAU = 66, 84, 102, 120, 138, 144, 162
LINK_WIDTH = 165

#: Columns of ``law``: the fields of :class:`~vdcpin.vdc.joints.JointGains`, then the spring
#: stiffness k, the motor inertia I and friction f.
LAW_LAM, LAW_KP, LAW_KI, LAW_TS_LO, LAW_TS_HI, LAW_LAM_Q, LAW_LAM_PHI, LAW_LAM_TAU = range(8)
LAW_K_PHI, LAW_K_TAU, LAW_STIFFNESS, LAW_INERTIA, LAW_FRICTION = range(8, 13)
LAW_WIDTH = 13

#: Rows of ``joint_out``, the fields of :class:`~vdcpin.vdc.joints.JointSignals`.
OUT_TAU_R, OUT_DTAU_R, OUT_DDTAU_R, OUT_TS, OUT_PHI_D, OUT_DPHI_R, OUT_DDPHI_R, OUT_U = range(8)
OUT_ROWS = 8

#: Rows of ``rates``: e, q̇_r, q̈_r, q⃛_r, q⁗_r, s = q̇_r − q̇ and its two rates.
RATE_E, RATE_VR, RATE_AR, RATE_JR, RATE_SR, RATE_S, RATE_DS, RATE_DDS = range(8)
RATE_ROWS = 8


# --- small vectors ------------------------------------------------------------------------


@njit(cache=True)
def _load6(a, i, o):
    return (a[i, o], a[i, o + 1], a[i, o + 2], a[i, o + 3], a[i, o + 4], a[i, o + 5])


@njit(cache=True)
def _store6(a, i, o, x):
    a[i, o] = x[0]
    a[i, o + 1] = x[1]
    a[i, o + 2] = x[2]
    a[i, o + 3] = x[3]
    a[i, o + 4] = x[4]
    a[i, o + 5] = x[5]


@njit(cache=True)
def _add6(a, i, o, x):
    a[i, o] += x[0]
    a[i, o + 1] += x[1]
    a[i, o + 2] += x[2]
    a[i, o + 3] += x[3]
    a[i, o + 4] += x[4]
    a[i, o + 5] += x[5]


@njit(cache=True)
def _load10(a, i, o):
    return (
        a[i, o],
        a[i, o + 1],
        a[i, o + 2],
        a[i, o + 3],
        a[i, o + 4],
        a[i, o + 5],
        a[i, o + 6],
        a[i, o + 7],
        a[i, o + 8],
        a[i, o + 9],
    )


@njit(cache=True)
def _store10(a, i, o, x):
    for m in range(10):
        a[i, o + m] = x[m]


@njit(cache=True)
def _comb(a, x, b, y):
    """a x + b y."""
    return (
        a * x[0] + b * y[0],
        a * x[1] + b * y[1],
        a * x[2] + b * y[2],
        a * x[3] + b * y[3],
        a * x[4] + b * y[4],
        a * x[5] + b * y[5],
    )


@njit(cache=True)
def _comb3(a, x, b, y, c, z):
    """a x + b y + c z."""
    return (
        a * x[0] + b * y[0] + c * z[0],
        a * x[1] + b * y[1] + c * z[1],
        a * x[2] + b * y[2] + c * z[2],
        a * x[3] + b * y[3] + c * z[3],
        a * x[4] + b * y[4] + c * z[4],
        a * x[5] + b * y[5] + c * z[5],
    )


@njit(cache=True)
def _dot6(x, y):
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2] + x[3] * y[3] + x[4] * y[4] + x[5] * y[5]


@njit(cache=True)
def _mul6(x, y):
    """Elementwise product (a diagonal gain times a vector)."""
    return (x[0] * y[0], x[1] * y[1], x[2] * y[2], x[3] * y[3], x[4] * y[4], x[5] * y[5])


@njit(cache=True)
def motion_cross(V, U):
    r"""Twist cross product :math:`V \times U = [\omega \times u + v \times \upsilon;\
    \omega \times \upsilon]` of 6-tuples ``[v; ω]``, ``[u; υ]``."""
    return (
        V[4] * U[2] - V[5] * U[1] + V[1] * U[5] - V[2] * U[4],
        V[5] * U[0] - V[3] * U[2] + V[2] * U[3] - V[0] * U[5],
        V[3] * U[1] - V[4] * U[0] + V[0] * U[4] - V[1] * U[3],
        V[4] * U[5] - V[5] * U[4],
        V[5] * U[3] - V[3] * U[5],
        V[3] * U[4] - V[4] * U[3],
    )


@njit(cache=True)
def _force_cross(V, F):
    r""":math:`V \times^* F = [\omega \times f; \omega \times n + v \times f]`."""
    return (
        V[4] * F[2] - V[5] * F[1],
        V[5] * F[0] - V[3] * F[2],
        V[3] * F[1] - V[4] * F[0],
        V[4] * F[5] - V[5] * F[4] + V[1] * F[2] - V[2] * F[1],
        V[5] * F[3] - V[3] * F[5] + V[2] * F[0] - V[0] * F[2],
        V[3] * F[4] - V[4] * F[3] + V[0] * F[1] - V[1] * F[0],
    )


@njit(cache=True)
def _inertia(th, x):
    r""":math:`M(\theta) x = [m x_l - h \times x_a;\ h \times x_l + I_o x_a]`, :math:`h = m c`."""
    m, h0, h1, h2, ixx, ixy, iyy, ixz, iyz, izz = th
    return (
        m * x[0] - (h1 * x[5] - h2 * x[4]),
        m * x[1] - (h2 * x[3] - h0 * x[5]),
        m * x[2] - (h0 * x[4] - h1 * x[3]),
        h1 * x[2] - h2 * x[1] + ixx * x[3] + ixy * x[4] + ixz * x[5],
        h2 * x[0] - h0 * x[2] + ixy * x[3] + iyy * x[4] + iyz * x[5],
        h0 * x[1] - h1 * x[0] + ixz * x[3] + iyz * x[4] + izz * x[5],
    )


@njit(cache=True)
def _inertia_regressor_t(x, w, scale, out):
    r"""``out += scale * A(x)^T w``, with :math:`A(x)\theta = M(\theta) x` (10-tuple)."""
    return (
        out[0] + scale * (x[0] * w[0] + x[1] * w[1] + x[2] * w[2]),
        out[1] + scale * (w[1] * x[5] - w[2] * x[4] + x[1] * w[5] - x[2] * w[4]),
        out[2] + scale * (w[2] * x[3] - w[0] * x[5] + x[2] * w[3] - x[0] * w[5]),
        out[3] + scale * (w[0] * x[4] - w[1] * x[3] + x[0] * w[4] - x[1] * w[3]),
        out[4] + scale * (x[3] * w[3]),
        out[5] + scale * (x[4] * w[3] + x[3] * w[4]),
        out[6] + scale * (x[4] * w[4]),
        out[7] + scale * (x[5] * w[3] + x[3] * w[5]),
        out[8] + scale * (x[5] * w[4] + x[4] * w[5]),
        out[9] + scale * (x[5] * w[5]),
    )


@njit(cache=True)
def required_wrench(th, V, V_r, a):
    r"""Eq. (8) by parameters: :math:`M a + \tfrac12 [V \times^* (M V_r) + V_r \times^* (M V)]`.

    With :math:`a = \dot V_r - g + \tfrac12 V \times V_r` this is
    :math:`Y_B \theta = M \dot V_r + C_B(V) V_r + G_B`; with :math:`\theta = e_j` it is column
    ``j`` of :math:`Y_B` (see :mod:`vdcpin.vdc.spatial`).
    """
    Ma = _inertia(th, a)
    c1 = _force_cross(V, _inertia(th, V_r))
    c2 = _force_cross(V_r, _inertia(th, V))
    return (
        Ma[0] + 0.5 * (c1[0] + c2[0]),
        Ma[1] + 0.5 * (c1[1] + c2[1]),
        Ma[2] + 0.5 * (c1[2] + c2[2]),
        Ma[3] + 0.5 * (c1[3] + c2[3]),
        Ma[4] + 0.5 * (c1[4] + c2[4]),
        Ma[5] + 0.5 * (c1[5] + c2[5]),
    )


# --- batched spatial algebra (the public functions of vdcpin.vdc.spatial) -----------------


@njit(cache=True)
def motion_crosses(V, U, out):
    """``out[i] = V[i] × U[i]`` for rows of shape ``(m, 6)``."""
    for i in range(V.shape[0]):
        _store6(out, i, 0, motion_cross(_load6(V, i, 0), _load6(U, i, 0)))


@njit(cache=True)
def inertia_regressors(a, out):
    r"""``out[i] = A(a[i])``, ``(m, 6, 10)``: column ``j`` is :math:`M(e_j) a`."""
    eye = np.eye(10)
    for i in range(a.shape[0]):
        x = _load6(a, i, 0)
        for j in range(10):
            col = _inertia(_load10(eye, j, 0), x)
            for r in range(6):
                out[i, r, j] = col[r]


@njit(cache=True)
def link_regressors(V, V_r, dV_r, gravity, out):
    r"""``out[i] = Y_B`` of eq. (8), ``(m, 6, 10)``: column ``j`` is :func:`required_wrench`
    at :math:`\theta = e_j`."""
    eye = np.eye(10)
    for i in range(V.shape[0]):
        v = _load6(V, i, 0)
        vr = _load6(V_r, i, 0)
        a = _comb3(1.0, _load6(dV_r, i, 0), -1.0, _load6(gravity, i, 0), 0.5, motion_cross(v, vr))
        for j in range(10):
            col = required_wrench(_load10(eye, j, 0), v, vr, a)
            for r in range(6):
                out[i, r, j] = col[r]


# --- joint transforms ---------------------------------------------------------------------


@njit(cache=True)
def _joint_transform(table, kin, k, q):
    r"""Fill row ``k`` of ``kin`` with :math:`(R, p) = M_0 M_J(q_k)` and :math:`X`.

    :math:`M_J` is a rotation :math:`c 1 + s [a]_\times + (1 - c) a a^T` about the axis
    :math:`a` of :math:`S` (:math:`(c, s) = (\cos q, \sin q)`, or the pair stored in ``q`` for
    a continuous joint, as Pinocchio does) or a translation :math:`q a`. Returns ``(R, p)`` as
    a 9-tuple (row-major) and a 3-tuple.
    """
    kind = table[k, TABLE_KIND]
    iq = table[k, TABLE_IDX_Q]
    x = 0.0
    if kind == PRISMATIC:
        c, s = 1.0, 0.0
        x = q[iq]
        a0, a1, a2 = kin[k, KIN_S], kin[k, KIN_S + 1], kin[k, KIN_S + 2]
    else:
        if kind == CONTINUOUS:
            c, s = q[iq], q[iq + 1]
        else:
            c, s = math.cos(q[iq]), math.sin(q[iq])
        a0, a1, a2 = kin[k, KIN_S + 3], kin[k, KIN_S + 4], kin[k, KIN_S + 5]
    t = 1.0 - c
    j00, j01, j02 = c + t * a0 * a0, t * a0 * a1 - s * a2, t * a0 * a2 + s * a1
    j10, j11, j12 = t * a0 * a1 + s * a2, c + t * a1 * a1, t * a1 * a2 - s * a0
    j20, j21, j22 = t * a0 * a2 - s * a1, t * a1 * a2 + s * a0, c + t * a2 * a2
    o = KIN_R0
    b00, b01, b02 = kin[k, o], kin[k, o + 1], kin[k, o + 2]
    b10, b11, b12 = kin[k, o + 3], kin[k, o + 4], kin[k, o + 5]
    b20, b21, b22 = kin[k, o + 6], kin[k, o + 7], kin[k, o + 8]
    R = (
        b00 * j00 + b01 * j10 + b02 * j20,
        b00 * j01 + b01 * j11 + b02 * j21,
        b00 * j02 + b01 * j12 + b02 * j22,
        b10 * j00 + b11 * j10 + b12 * j20,
        b10 * j01 + b11 * j11 + b12 * j21,
        b10 * j02 + b11 * j12 + b12 * j22,
        b20 * j00 + b21 * j10 + b22 * j20,
        b20 * j01 + b21 * j11 + b22 * j21,
        b20 * j02 + b21 * j12 + b22 * j22,
    )
    P = (
        kin[k, KIN_P0] + x * (b00 * a0 + b01 * a1 + b02 * a2),
        kin[k, KIN_P0 + 1] + x * (b10 * a0 + b11 * a1 + b12 * a2),
        kin[k, KIN_P0 + 2] + x * (b20 * a0 + b21 * a1 + b22 * a2),
    )
    for m in range(9):
        kin[k, KIN_R + m] = R[m]
    for m in range(3):
        kin[k, KIN_P + m] = P[m]
    # X = [[Rᵀ, −Rᵀ[p]×], [0, Rᵀ]]; row i of −Rᵀ[p]× is p × (column i of R).
    o = KIN_X
    for i in range(3):
        r0, r1, r2 = R[i], R[3 + i], R[6 + i]  # column i of R, row i of Rᵀ
        c0, c1, c2 = P[1] * r2 - P[2] * r1, P[2] * r0 - P[0] * r2, P[0] * r1 - P[1] * r0
        kin[k, o + 6 * i] = r0
        kin[k, o + 6 * i + 1] = r1
        kin[k, o + 6 * i + 2] = r2
        kin[k, o + 6 * i + 3] = c0
        kin[k, o + 6 * i + 4] = c1
        kin[k, o + 6 * i + 5] = c2
        kin[k, o + 6 * (i + 3)] = 0.0
        kin[k, o + 6 * (i + 3) + 1] = 0.0
        kin[k, o + 6 * (i + 3) + 2] = 0.0
        kin[k, o + 6 * (i + 3) + 3] = r0
        kin[k, o + 6 * (i + 3) + 4] = r1
        kin[k, o + 6 * (i + 3) + 5] = r2
    return R, P


@njit(cache=True)
def joint_transforms(table, kin, q):
    """Fill ``kin`` with the placements and motion transforms of every link at ``q``."""
    for k in range(kin.shape[0]):
        _joint_transform(table, kin, k, q)


@njit(cache=True)
def _to_child(R, P, u):
    r""":math:`X u = [R^T (u_l - p \times u_a);\ R^T u_a]`."""
    l0 = u[0] - (P[1] * u[5] - P[2] * u[4])
    l1 = u[1] - (P[2] * u[3] - P[0] * u[5])
    l2 = u[2] - (P[0] * u[4] - P[1] * u[3])
    return (
        R[0] * l0 + R[3] * l1 + R[6] * l2,
        R[1] * l0 + R[4] * l1 + R[7] * l2,
        R[2] * l0 + R[5] * l1 + R[8] * l2,
        R[0] * u[3] + R[3] * u[4] + R[6] * u[5],
        R[1] * u[3] + R[4] * u[4] + R[7] * u[5],
        R[2] * u[3] + R[5] * u[4] + R[8] * u[5],
    )


@njit(cache=True)
def _to_parent(R, P, f):
    r""":math:`X^T f = [R f_l;\ p \times R f_l + R f_a]`."""
    l0 = R[0] * f[0] + R[1] * f[1] + R[2] * f[2]
    l1 = R[3] * f[0] + R[4] * f[1] + R[5] * f[2]
    l2 = R[6] * f[0] + R[7] * f[1] + R[8] * f[2]
    return (
        l0,
        l1,
        l2,
        P[1] * l2 - P[2] * l1 + R[0] * f[3] + R[1] * f[4] + R[2] * f[5],
        P[2] * l0 - P[0] * l2 + R[3] * f[3] + R[4] * f[4] + R[5] * f[5],
        P[0] * l1 - P[1] * l0 + R[6] * f[3] + R[7] * f[4] + R[8] * f[5],
    )


@njit(cache=True)
def _transform_jet(links, p, k, col, R, P, S, qd, qdd, order):
    r"""Row ``k``, columns ``col``: the jet of :math:`X u` for the parent's jet of ``u``.

    :math:`\dot y = X\dot u - \dot q\, S \times X u`, :math:`\ddot y = X \ddot u
    - \dot q\, S \times X \dot u - \ddot q\, S \times X u - \dot q\, S \times \dot y`.
    Returns the three 6-tuples (zero beyond ``order``).
    """
    b0 = _to_child(R, P, _load6(links, p, col))
    y1 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    y2 = y1
    if order >= 1:
        b1 = _to_child(R, P, _load6(links, p, col + 6))
        y1 = _comb(1.0, b1, -qd, motion_cross(S, b0))
        if order >= 2:
            b2 = _to_child(R, P, _load6(links, p, col + 12))
            y2 = _comb3(1.0, b2, -qd, motion_cross(S, b1), -qdd, motion_cross(S, b0))
            y2 = _comb(1.0, y2, -qd, motion_cross(S, y1))
    return b0, y1, y2


@njit(cache=True)
def _store_jet(links, k, col, y0, y1, y2, order):
    _store6(links, k, col, y0)
    if order >= 1:
        _store6(links, k, col + 6, y1)
    if order >= 2:
        _store6(links, k, col + 12, y2)


# --- the P function (eq. 10, 21) ----------------------------------------------------------


@njit(cache=True)
def gate(value, s, lower, upper):
    r"""The gate :math:`\kappa \in \{0, 1\}` of the P function (see :mod:`.projection`)."""
    if (value <= lower and s <= 0.0) or (value >= upper and s >= 0.0):
        return 0.0
    return 1.0


@njit(cache=True)
def projected_rate(value, s, rate, lower, upper):
    r""":math:`\rho \kappa s`, per second."""
    return rate * gate(value, s, lower, upper) * s


@njit(cache=True)
def projected_step(value, s, rate, lower, upper, dt):
    r""":math:`\mathrm{clip}(\hat\theta + \rho\kappa s\,\Delta t, \theta^-, \theta^+)`."""
    return min(max(value + projected_rate(value, s, rate, lower, upper) * dt, lower), upper)


_SCALAR4 = ["float64(float64, float64, float64, float64)"]
_SCALAR5 = ["float64(float64, float64, float64, float64, float64)"]
_SCALAR6 = ["float64(float64, float64, float64, float64, float64, float64)"]


@vectorize(_SCALAR4, cache=True)
def gate_ufunc(value, s, lower, upper):
    """:func:`gate` as a broadcasting NumPy ufunc."""
    return gate(value, s, lower, upper)


@vectorize(_SCALAR5, cache=True)
def projected_rate_ufunc(value, s, rate, lower, upper):
    """:func:`projected_rate` as a broadcasting NumPy ufunc."""
    return projected_rate(value, s, rate, lower, upper)


@vectorize(_SCALAR6, cache=True)
def projected_step_ufunc(value, s, rate, lower, upper, dt):
    """:func:`projected_step` as a broadcasting NumPy ufunc."""
    return projected_step(value, s, rate, lower, upper, dt)


# --- the rigid links (eq. 7-15) -----------------------------------------------------------


@njit(cache=True)
def recursion(table, kin, links, q, v, v_r, a_r, a, j_r, j, snap_r, order):
    r"""The VDC recursion of the rigid links (eq. 8-15) and its time derivatives to ``order``.

    Inputs, joint space (size ``nv``): :math:`\dot q` = ``v``, :math:`\dot q_r` = ``v_r``,
    :math:`\ddot q_r` = ``a_r``; for ``order >= 1`` their rates :math:`\ddot q` = ``a`` and
    :math:`q_r^{(3)}` = ``j_r``; for ``order >= 2`` :math:`q^{(3)}` = ``j`` and
    :math:`q_r^{(4)}` = ``snap_r`` (unused inputs may be any array of the size).

    Fills ``kin`` (R, p, X) and ``links``: the jets of V, V_r, dV_r, g, F_r, τ_od to ``order``,
    F*_r, s and the rate :math:`\rho\kappa s` of the estimates (eq. 10).
    """
    n = kin.shape[0]
    for c in range(18):
        links[n, LINK_FR + c] = 0.0
    # Base to tip: twists (eq. 11-13), required wrenches (eq. 8-9), adaptation signals (10).
    for k in range(n):
        p = table[k, TABLE_PARENT]
        R, P = _joint_transform(table, kin, k, q)
        S = _load6(kin, k, KIN_S)
        qd, qdd, qddd = v[k], 0.0, 0.0
        if order >= 1:
            qdd = a[k]
        if order >= 2:
            qddd = j[k]
        # V = X V_p + S q̇ (eq. 11-12)
        y0, y1, y2 = _transform_jet(links, p, k, LINK_V, R, P, S, qd, qdd, order)
        V0, V1, V2 = _comb(1.0, y0, qd, S), _comb(1.0, y1, qdd, S), _comb(1.0, y2, qddd, S)
        _store_jet(links, k, LINK_V, V0, V1, V2, order)
        # V_r = X V_p,r + S q̇_r (eq. 13)
        y0, y1, y2 = _transform_jet(links, p, k, LINK_VR, R, P, S, qd, qdd, order)
        Vr0 = _comb(1.0, y0, v_r[k], S)
        Vr1, Vr2 = y1, y2
        if order >= 1:
            Vr1 = _comb(1.0, y1, a_r[k], S)
        if order >= 2:
            Vr2 = _comb(1.0, y2, j_r[k], S)
        _store_jet(links, k, LINK_VR, Vr0, Vr1, Vr2, order)
        # dV_r = X dV_p,r + S q̈_r + V_r × S q̇ (d/dt of eq. 13, frames at the actual rate)
        y0, y1, y2 = _transform_jet(links, p, k, LINK_DVR, R, P, S, qd, qdd, order)
        c0 = motion_cross(Vr0, S)
        D0 = _comb3(1.0, y0, a_r[k], S, qd, c0)
        D1, D2, c1 = y1, y2, c0
        if order >= 1:
            c1 = motion_cross(Vr1, S)
            D1 = _comb3(1.0, y1, j_r[k], S, qd, c1)
            D1 = _comb(1.0, D1, qdd, c0)
        if order >= 2:
            D2 = _comb3(1.0, y2, snap_r[k], S, qd, motion_cross(Vr2, S))
            D2 = _comb3(1.0, D2, 2.0 * qdd, c1, qddd, c0)
        _store_jet(links, k, LINK_DVR, D0, D1, D2, order)
        # gravity acceleration [g; 0] in the link frame
        g0, g1, g2 = _transform_jet(links, p, k, LINK_G, R, P, S, qd, qdd, order)
        _store_jet(links, k, LINK_G, g0, g1, g2, order)
        # eq. (8)-(9): F*_r = Y θ̂ + K_B (V_r − V), Y θ̂ by required_wrench
        th = _load10(links, k, LINK_THETA)
        kb = _load6(links, k, LINK_KB)
        e0 = _comb(1.0, Vr0, -1.0, V0)
        A0 = _comb3(1.0, D0, -1.0, g0, 0.5, motion_cross(V0, Vr0))
        F0 = _comb(1.0, required_wrench(th, V0, Vr0, A0), 1.0, _mul6(kb, e0))
        _store6(links, k, LINK_FS, F0)
        _store6(links, k, LINK_FR, F0)
        # eq. (10): s = Yᵀ (V_r − V) = A(A0)ᵀ e − ½ [A(V_r)ᵀ (V × e) + A(V)ᵀ (V_r × e)]
        s = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        s = _inertia_regressor_t(A0, e0, 1.0, s)
        s = _inertia_regressor_t(Vr0, motion_cross(V0, e0), -0.5, s)
        s = _inertia_regressor_t(V0, motion_cross(Vr0, e0), -0.5, s)
        _store10(links, k, LINK_S, s)
        for m in range(10):
            links[k, LINK_THETA_RATE + m] = projected_rate(
                th[m], s[m], links[k, LINK_RHO + m], links[k, LINK_LO + m], links[k, LINK_HI + m]
            )
        if order >= 1:
            # jets of F*_r: M moves with θ̂ (Ṁ = M(ρκs)); products differentiated term by term
            thd = _load10(links, k, LINK_THETA_RATE)
            A1 = _comb3(1.0, D1, -1.0, g1, 0.5, motion_cross(V1, Vr0))
            A1 = _comb(1.0, A1, 0.5, motion_cross(V0, Vr1))
            mv0, mr0 = _inertia(th, V0), _inertia(th, Vr0)
            mv1 = _comb(1.0, _inertia(th, V1), 1.0, _inertia(thd, V0))
            mr1 = _comb(1.0, _inertia(th, Vr1), 1.0, _inertia(thd, Vr0))
            W1 = _comb(1.0, _inertia(th, A1), 1.0, _inertia(thd, A0))
            W1 = _comb3(1.0, W1, 0.5, _force_cross(V1, mr0), 0.5, _force_cross(V0, mr1))
            W1 = _comb3(1.0, W1, 0.5, _force_cross(Vr1, mv0), 0.5, _force_cross(Vr0, mv1))
            F1 = _comb(1.0, W1, 1.0, _mul6(kb, _comb(1.0, Vr1, -1.0, V1)))
            _store6(links, k, LINK_FR + 6, F1)
            if order >= 2:
                A2 = _comb3(1.0, D2, -1.0, g2, 0.5, motion_cross(V2, Vr0))
                A2 = _comb3(1.0, A2, 1.0, motion_cross(V1, Vr1), 0.5, motion_cross(V0, Vr2))
                mv2 = _comb(1.0, _inertia(th, V2), 2.0, _inertia(thd, V1))
                mr2 = _comb(1.0, _inertia(th, Vr2), 2.0, _inertia(thd, Vr1))
                W2 = _comb(1.0, _inertia(th, A2), 2.0, _inertia(thd, A1))
                W2 = _comb3(1.0, W2, 0.5, _force_cross(V2, mr0), 1.0, _force_cross(V1, mr1))
                W2 = _comb3(1.0, W2, 0.5, _force_cross(V0, mr2), 0.5, _force_cross(Vr2, mv0))
                W2 = _comb3(1.0, W2, 1.0, _force_cross(Vr1, mv1), 0.5, _force_cross(Vr0, mv2))
                F2 = _comb(1.0, W2, 1.0, _mul6(kb, _comb(1.0, Vr2, -1.0, V2)))
                _store6(links, k, LINK_FR + 12, F2)
    # Tip to base: F_r = F*_r + Σ_children Xᵀ F_r,c (eq. 15) and τ_od = Sᵀ F_r.
    for k in range(n - 1, -1, -1):
        p = table[k, TABLE_PARENT]
        S = _load6(kin, k, KIN_S)
        R = (
            kin[k, KIN_R],
            kin[k, KIN_R + 1],
            kin[k, KIN_R + 2],
            kin[k, KIN_R + 3],
            kin[k, KIN_R + 4],
            kin[k, KIN_R + 5],
            kin[k, KIN_R + 6],
            kin[k, KIN_R + 7],
            kin[k, KIN_R + 8],
        )
        P = (kin[k, KIN_P], kin[k, KIN_P + 1], kin[k, KIN_P + 2])
        f0 = _load6(links, k, LINK_FR)
        links[k, LINK_TAU] = _dot6(S, f0)
        _add6(links, p, LINK_FR, _to_parent(R, P, f0))
        if order >= 1:
            qd = v[k]
            f1 = _load6(links, k, LINK_FR + 6)
            links[k, LINK_TAU + 1] = _dot6(S, f1)
            w0 = _force_cross(S, f0)
            _add6(links, p, LINK_FR + 6, _to_parent(R, P, _comb(1.0, f1, qd, w0)))
            if order >= 2:
                f2 = _load6(links, k, LINK_FR + 12)
                links[k, LINK_TAU + 2] = _dot6(S, f2)
                g2 = _comb3(1.0, f2, a[k], w0, 2.0 * qd, _force_cross(S, f1))
                g2 = _comb(1.0, g2, qd * qd, _force_cross(S, w0))
                _add6(links, p, LINK_FR + 12, _to_parent(R, P, g2))


@njit(cache=True)
def adapt(links, dt):
    r"""One step of the P function (eq. 10) for every estimate, with the last signals ``s``."""
    for k in range(links.shape[0] - 1):
        for m in range(10):
            links[k, LINK_THETA + m] = projected_step(
                links[k, LINK_THETA + m],
                links[k, LINK_S + m],
                links[k, LINK_RHO + m],
                links[k, LINK_LO + m],
                links[k, LINK_HI + m],
                dt,
            )


@njit(cache=True)
def power_flows(table, kin, links, F, parent_side, link_side):
    r"""Virtual power flows (eq. 1): :math:`p_{B_k} = (V_r - V)_k^T (F_r - F)_k`,
    :math:`p_{T_k} = (X_k (V_r - V)_p)^T (F_r - F)_k` (zero on the fixed base)."""
    n = kin.shape[0]
    for k in range(n):
        p = table[k, TABLE_PARENT]
        ef = _comb(1.0, _load6(links, k, LINK_FR), -1.0, _load6(F, k, 0))
        link_side[k] = _dot6(
            _comb(1.0, _load6(links, k, LINK_VR), -1.0, _load6(links, k, LINK_V)), ef
        )
        ev = _comb(1.0, _load6(links, p, LINK_VR), -1.0, _load6(links, p, LINK_V))
        X = kin[k, KIN_X : KIN_X + 36]
        total = 0.0
        for i in range(6):
            row = 0.0
            for m in range(6):
                row += X[6 * i + m] * ev[m]
            total += row * ef[i]
        parent_side[k] = total


@njit(cache=True)
def rnea_jerk_torque(table, kin, links, q, v, ddq, dtau, damping, zero, out):
    r"""The torque :math:`M(q) q^{(3)} = \dot\tau - D \ddot q - \tfrac{d}{dt}[M(q)\ddot q + h(q,
    \dot q)]_{\ddot q\ \mathrm{held}}` of the differentiated dynamics.

    ``links`` holds the exact parameters and :math:`K_B = 0`, so :func:`recursion` with
    :math:`\dot q_r = \dot q`, :math:`\ddot q_r = \ddot q` is the recursive Newton-Euler
    algorithm; its first rate along :math:`\dot q \to \ddot q`, :math:`\ddot q` held
    (``zero``), is the bracket.
    """
    recursion(table, kin, links, q, v, v, ddq, ddq, zero, zero, zero, 1)
    for i in range(out.shape[0]):
        out[i] = dtau[i] - damping[i] * ddq[i] - links[i, LINK_TAU + 1]


# --- the flexible joints (eq. 18-23) and the controller tick ------------------------------


@njit(cache=True)
def flexible_law(
    law, ts, out, s, ds, dds, tau_od, dtau_od, ddtau_od, dq, ddq, phi, dphi, tau, dtau
):
    r"""Law (18)-(23) of every joint, into the rows ``OUT_*`` of ``out`` (see
    :mod:`vdcpin.vdc.joints`); ``ts`` is the bounded integral :math:`t_s`, not advanced."""
    for i in range(out.shape[1]):
        k_I = law[i, LAW_KI]
        k = law[i, LAW_STIFFNESS]
        value = ts[i]
        dts = projected_rate(value, s[i], k_I, law[i, LAW_TS_LO], law[i, LAW_TS_HI])
        ddts = k_I * ds[i] if dts != 0.0 else 0.0  # the P gate holds over the tick
        k_p = law[i, LAW_KP]
        tau_r = tau_od[i] + k_p * s[i] + value  # (20)
        dtau_r = dtau_od[i] + k_p * ds[i] + dts
        ddtau_r = ddtau_od[i] + k_p * dds[i] + ddts
        error = tau_r - tau[i]
        phi_d = phi[i] + error / k  # (22), written with (42)
        dphi_d = dq[i] + dtau_r / k
        ddphi_d = ddq[i] + ddtau_r / k
        lam_q, lam_phi, lam_tau = law[i, LAW_LAM_Q], law[i, LAW_LAM_PHI], law[i, LAW_LAM_TAU]
        dphi_r = dphi_d + lam_q * s[i] + lam_phi * (phi_d - phi[i]) + lam_tau * error  # (23)
        ddphi_r = (  # d/dt (23)
            ddphi_d + lam_q * ds[i] + lam_phi * (dphi_d - dphi[i]) + lam_tau * (dtau_r - dtau[i])
        )
        out[OUT_TAU_R, i] = tau_r
        out[OUT_DTAU_R, i] = dtau_r
        out[OUT_DDTAU_R, i] = ddtau_r
        out[OUT_TS, i] = value
        out[OUT_PHI_D, i] = phi_d
        out[OUT_DPHI_R, i] = dphi_r
        out[OUT_DDPHI_R, i] = ddphi_r
        out[OUT_U, i] = (  # (18)
            law[i, LAW_INERTIA] * ddphi_r
            + law[i, LAW_FRICTION] * dphi_r
            + law[i, LAW_K_PHI] * (dphi_r - dphi[i])
            + tau_r
            + law[i, LAW_K_TAU] * error
        )


@njit(cache=True)
def tick_links(
    table, kin, links, law, rates, q, q_d, dq_d, ddq_d, dddq_d, ddddq_d, v, ddq, dddq, wraps, order
):
    r"""First half of a controller tick: the required motion (19) and its rates, then
    :func:`recursion`. ``rates[RATE_E]`` is :math:`q_d - q`, or, if ``wraps``, given."""
    for i in range(rates.shape[1]):
        lam = law[i, LAW_LAM]
        if not wraps:
            rates[RATE_E, i] = q_d[i] - q[i]
        rates[RATE_VR, i] = dq_d[i] + lam * rates[RATE_E, i]  # (19)
        rates[RATE_AR, i] = ddq_d[i] + lam * (dq_d[i] - v[i])
        rates[RATE_JR, i] = dddq_d[i] + lam * (ddq_d[i] - ddq[i])
        rates[RATE_SR, i] = ddddq_d[i] + lam * (dddq_d[i] - dddq[i])
        rates[RATE_S, i] = rates[RATE_VR, i] - v[i]
        rates[RATE_DS, i] = rates[RATE_AR, i] - ddq[i]
        rates[RATE_DDS, i] = rates[RATE_JR, i] - dddq[i]
    recursion(
        table,
        kin,
        links,
        q,
        v,
        rates[RATE_VR],
        rates[RATE_AR],
        ddq,
        rates[RATE_JR],
        dddq,
        rates[RATE_SR],
        order,
    )


@njit(cache=True)
def tick_joints(links, law, ts, out, rates, v, ddq, phi, dphi, tau, dtau, dt):
    r"""Second half of a controller tick: law (18)-(23) with the rates of :math:`\tau_{od}` in
    ``links``, then the estimates (10) and the integral term (21) advance over ``dt``."""
    n = links.shape[0] - 1
    flexible_law(
        law,
        ts,
        out,
        rates[RATE_S],
        rates[RATE_DS],
        rates[RATE_DDS],
        links[:n, LINK_TAU],
        links[:n, LINK_TAU + 1],
        links[:n, LINK_TAU + 2],
        v,
        ddq,
        phi,
        dphi,
        tau,
        dtau,
    )
    adapt(links, dt)
    for i in range(ts.shape[0]):
        ts[i] = projected_step(
            ts[i], rates[RATE_S, i], law[i, LAW_KI], law[i, LAW_TS_LO], law[i, LAW_TS_HI], dt
        )


@njit(cache=True)
def tick(
    table,
    kin,
    links,
    law,
    ts,
    out,
    rates,
    q,
    q_d,
    dq_d,
    ddq_d,
    dddq_d,
    ddddq_d,
    v,
    ddq,
    dddq,
    phi,
    dphi,
    tau,
    dtau,
    wraps,
    dt,
):
    """A whole controller tick with the exact rates of τ_od: :func:`tick_links` to second
    order, then :func:`tick_joints`."""
    tick_links(
        table, kin, links, law, rates, q, q_d, dq_d, ddq_d, dddq_d, ddddq_d, v, ddq, dddq, wraps, 2
    )
    tick_joints(links, law, ts, out, rates, v, ddq, phi, dphi, tau, dtau, dt)
