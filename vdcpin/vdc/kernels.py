r"""Numba kernels of :mod:`vdcpin.vdc`: every per-link and per-joint loop of a control tick.

All compiled code of :mod:`vdcpin.vdc` lives in this one module on purpose (the only outside
piece is the address cast of :mod:`vdcpin.addresses`): numba's on-disk cache (``cache=True``,
kept per user by :mod:`vdcpin.compilation`) is invalidated by the source file of each function
only, so a kernel compiled from a callee in another file would survive an edit of that callee.
The Python classes
(:class:`~vdcpin.vdc.RigidLinkChain`, :class:`~vdcpin.vdc.kinematics.ChainKinematics`,
:class:`~vdcpin.vdc.joints.FlexibleJoints`, :class:`~vdcpin.vdc.derivatives.ModelDerivatives`,
:class:`~vdcpin.vdc.controller.VDCController`) allocate the arrays once, fill the constant parts
from the Pinocchio model and expose their public attributes as views of them.

Data layout
-----------

One row per link ``k`` (Pinocchio joint ``k + 1``), so that a link's data are contiguous:

- ``table`` (int64, ``(n, 3)``): parent row (``n``, the base row, for a link on the fixed
  base), index of the joint's first configuration entry, joint kind (:data:`REVOLUTE`,
  :data:`CONTINUOUS`, :data:`PRISMATIC`). Joint ``k``'s velocity is ``v[k]``: Pinocchio numbers
  the velocities of one-degree-of-freedom joints in joint order.
- ``kin`` (``(n, KIN_WIDTH)``): motion subspace :math:`S`, fixed joint placement
  :math:`(R_0, p_0)`, and per tick :math:`{}^{p}M_{k} = (R, p)` (columns ``KIN_*``). The motion
  transform :math:`X = {}^kX_p` is applied from :math:`(R, p)` and never formed.
- ``links`` (``(n + 1, LINK_WIDTH)``): gains, parameter estimates and their bounds, and per
  tick the twists and wrenches with their first two time derivatives ("jets", columns
  ``LINK_*``; a jet is three 6-vectors: value, rate, second rate). Row ``n`` is the fixed base:
  zero twists, :math:`\dot V_r - g = [-g; 0]` with zero rates; it collects the wrench on the
  base.
- ``dyn`` (``(n + 1, DYN_WIDTH)``): the exact dynamics of the model for the link acceleration
  and jerk (:func:`link_motion`): parameters, armature, link damping and the per-tick
  articulated-body quantities (columns ``DYN_*``). Row ``n`` is the fixed base.
- ``law`` (``(nv, LAW_WIDTH)``): gains of the flexible-joint law and the joint's spring and
  motor (columns ``LAW_*``); ``joint_out`` (``(8, nv)``) the law's signals (rows ``OUT_*``, the
  fields of :class:`~vdcpin.vdc.joints.JointSignals`); ``rates`` (``(RATE_ROWS, nv)``) the
  motion of a tick (rows ``RATE_*``).

Small vectors are tuples (six floats for a twist or a wrench, ten for parameters, 21 for a
symmetric 6×6 matrix), kept in registers: no kernel allocates. Speed (one tick of a 64-link chain
about 4x ``pinocchio.rnea``; each measured on the tick):

- ``fastmath={"contract"}``: only the fusion of a product and a sum into one FMA instruction,
  which rounds once instead of twice; no reassociation, NaN and infinity semantics are kept
  (about 15 % of the tick).
- Every helper is compiled once and inlined into its callers by LLVM (``forceinline=True``):
  no call and no reference counting of the arrays passed remain inside a loop (a call left
  costs 15 % on ur5, 60 % on a 32-link chain). Inlining them in numba's IR instead
  (``inline="always"``) runs as fast but types and lowers a copy of a helper at each of its
  call sites: the tick took 58 s of CPU to compile instead of 28 s.
- The calls out (``sin``, ``cos``, ``atan2``) run in a loop of their own (:func:`joint_transforms`,
  the first loop of :func:`tick`): the compiler keeps a loop body's values in memory across a
  call, which slows the whole body even where the call is not taken (about 15 %).
- The controller's tick is one kernel call (each array argument costs about 50 ns to pass:
  :func:`fast_tick` takes the controller's own arrays by address, in ``refs``), the
  dynamics' passes share the placements and twists with the link recursion, and the motion
  transform is applied from :math:`(R, p)` without forming the 6×6 matrix.

Derivatives of :math:`\tau_{od}`
--------------------------------

:func:`recursion` propagates, besides each quantity, its first two time derivatives along the
motion (forward-mode differentiation of eq. 11-15, exact). With the joint twist
:math:`J = S \dot q` and :math:`\dot X = -J \times X`, a transformed twist :math:`y = X u` has

.. math::

    \dot y = X \dot u - J \times y, \qquad
    \ddot y = X \ddot u - 2 J \times \dot y - J \times (J \times y) - \dot J \times y,

and a wrench carried to the parent, :math:`z = X^T f`,

.. math::

    \dot z = X^T (\dot f + J \times^* f), \qquad
    \ddot z = X^T (\ddot f + 2 J \times^* \dot f + \dot J \times^* f
    + J \times^* J \times^* f).

(:math:`S \times y` may be taken as :math:`S \times (y + S\alpha)` for any :math:`\alpha`, so
the crosses are taken with the link's own twists.) The estimates move at the rate
:math:`\dot{\hat\theta}` of their step over the tick (:func:`step_rate`: :math:`\rho\kappa s`
of eq. 10, or less where the step stops at a bound), so
:math:`\dot M = M(\dot{\hat\theta})`, :math:`\ddot M = 0`.
"""

from __future__ import annotations

import functools
import math

import numba as nb
import numpy as np
from numba import njit, vectorize

from ..addresses import address
from ..compilation import cache_by_content
from ..state import as_vectors, input_error

cache_by_content(__file__)  # before the first kernel: numba picks its cache when decorating

#: Joint kinds of ``table[:, TABLE_KIND]``.
REVOLUTE, CONTINUOUS, PRISMATIC = 0, 1, 2
#: Columns of ``table``.
TABLE_PARENT, TABLE_IDX_Q, TABLE_KIND = 0, 1, 2

#: Columns of ``kin``: S (6), R_0 (9, row-major), p_0 (3), R (9), p (3).
KIN_S, KIN_R0, KIN_P0, KIN_R, KIN_P = 0, 6, 15, 18, 27
KIN_WIDTH = 30

#: Columns of ``links``: K_B diagonal (6); ρ, θ⁻, θ⁺, θ̂, θ̂ rate, s (10 each); jets of V, V_r
#: and A = dV_r − g (18 each); g and dV_r (6 each); F*_r (6); jet of F_r (18); τ_od and its two
#: rates (3).
LINK_KB, LINK_RHO, LINK_LO, LINK_HI, LINK_THETA, LINK_THETA_RATE, LINK_S = 0, 6, 16, 26, 36, 46, 56
LINK_V, LINK_VR, LINK_A, LINK_G, LINK_DVR, LINK_FS, LINK_FR, LINK_TAU = (
    66,
    84,
    102,
    120,
    126,
    132,
    138,
    156,
)
LINK_WIDTH = 159

#: Columns of ``dyn``: exact parameters θ (10), armature, link damping D; per tick the
#: articulated inertia I^A (21, symmetric), its bias force p^A, U = I^A S, 1/D_A, u/D_A
#: (articulated-body algorithm); the twist v, the velocity-product acceleration c, the
#: acceleration a (gravity included), v̇, ȧ, the wrench f and ḟ (Newton-Euler); the bias force
#: and u/D_A of the jerk solve and its acceleration.
DYN_THETA, DYN_ARMATURE, DYN_DAMPING, DYN_IA, DYN_PA, DYN_U, DYN_DINV, DYN_UD = (
    0,
    10,
    11,
    12,
    33,
    39,
    45,
    46,
)
DYN_V, DYN_C, DYN_ACC, DYN_DV, DYN_DACC, DYN_F, DYN_DF, DYN_PJ, DYN_UJ, DYN_AJ = (
    47,
    53,
    59,
    65,
    71,
    77,
    83,
    89,
    95,
    96,
)
DYN_WIDTH = 102

#: Columns of ``law``: the fields of :class:`~vdcpin.vdc.joints.JointGains`, then the spring
#: stiffness k, the motor inertia I and friction f, the motor's torque limit, and whether the
#: last tick's torque was beyond it (+1 above, -1 below, 0 within: the anti-windup's memory).
LAW_LAM, LAW_KP, LAW_KI, LAW_TS_LO, LAW_TS_HI, LAW_LAM_Q, LAW_LAM_PHI, LAW_LAM_TAU = range(8)
LAW_K_PHI, LAW_K_TAU, LAW_STIFFNESS, LAW_INERTIA, LAW_FRICTION = range(8, 13)
LAW_LIMIT, LAW_HELD = 13, 14
LAW_WIDTH = 15

#: Rows of ``joint_out``, the fields of :class:`~vdcpin.vdc.joints.JointSignals`.
OUT_TAU_R, OUT_DTAU_R, OUT_DDTAU_R, OUT_TS, OUT_PHI_D, OUT_DPHI_R, OUT_DDPHI_R, OUT_U = range(8)
OUT_ROWS = 8

#: Rows of ``rates``: e, q̇_r, q̈_r, q⃛_r, q⁗_r, s = q̇_r − q̇ and its two rates, the link
#: acceleration q̈ and jerk q⃛ the tick used.
RATE_E, RATE_VR, RATE_AR, RATE_JR, RATE_SR, RATE_S, RATE_DS, RATE_DDS, RATE_A, RATE_J = range(10)
RATE_ROWS = 10

#: Entries of ``refs``, the integers :func:`fast_tick` takes: the number of links ``n``,
#: ``nv`` and ``nq``, whether the dynamics' passes take the estimates (1) or their own
#: parameters (0), then the addresses of the controller's arrays (C-ordered; int64
#: ``table``, the rest float64) ``table``, ``kin``, ``links``, ``dyn``, ``law``, ``ts``,
#: ``joint_out``, ``rates``.
REF_N, REF_NV, REF_NQ, REF_ESTIMATED, REF_TABLE, REF_KIN, REF_LINKS, REF_DYN = range(8)
REF_LAW, REF_TS, REF_OUT, REF_RATES = 8, 9, 10, 11
REFS = 12

#: Number of a controller's input vectors :func:`check_inputs` checks, in the order of
#: :data:`vdcpin.state.CONTROLLER_INPUTS`.
N_INPUTS = 11

#: Compiler options of every kernel: see the module docstring.
_JIT = {"cache": True, "fastmath": {"contract"}}
#: Options of the helpers: inlined into their callers by LLVM, so that no call (and no
#: reference counting of the arrays passed) remains inside a kernel's loops.
_INLINE = {**_JIT, "forceinline": True}
#: Options of the array accessors, called with constant columns: inlined in numba's IR, as
#: LLVM would compile one version of each for every constant (numba types a constant
#: argument as its literal value: 90 versions).
_ACCESS = {**_JIT, "inline": "always"}


# --- small vectors ------------------------------------------------------------------------


@njit(**_ACCESS)
def _load6(a, i, o):
    return (a[i, o], a[i, o + 1], a[i, o + 2], a[i, o + 3], a[i, o + 4], a[i, o + 5])


@njit(**_ACCESS)
def _store6(a, i, o, x):
    a[i, o] = x[0]
    a[i, o + 1] = x[1]
    a[i, o + 2] = x[2]
    a[i, o + 3] = x[3]
    a[i, o + 4] = x[4]
    a[i, o + 5] = x[5]


@njit(**_ACCESS)
def _add6(a, i, o, x):
    a[i, o] += x[0]
    a[i, o + 1] += x[1]
    a[i, o + 2] += x[2]
    a[i, o + 3] += x[3]
    a[i, o + 4] += x[4]
    a[i, o + 5] += x[5]


@njit(**_ACCESS)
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


@njit(**_ACCESS)
def _store10(a, i, o, x):
    for m in range(10):
        a[i, o + m] = x[m]


@njit(**_INLINE)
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


@njit(**_INLINE)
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


@njit(**_INLINE)
def _dot6(x, y):
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2] + x[3] * y[3] + x[4] * y[4] + x[5] * y[5]


@njit(**_INLINE)
def _mul6(x, y):
    """Elementwise product (a diagonal gain times a vector)."""
    return (x[0] * y[0], x[1] * y[1], x[2] * y[2], x[3] * y[3], x[4] * y[4], x[5] * y[5])


@njit(**_INLINE)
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


@njit(**_INLINE)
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


@njit(**_INLINE)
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


@njit(**_INLINE)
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


@njit(**_INLINE)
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


@njit(**_JIT)
def motion_crosses(V, U, out):
    """``out[i] = V[i] × U[i]`` for rows of shape ``(m, 6)``."""
    for i in range(V.shape[0]):
        _store6(out, i, 0, motion_cross(_load6(V, i, 0), _load6(U, i, 0)))


@njit(**_JIT)
def inertia_regressors(a, out):
    r"""``out[i] = A(a[i])``, ``(m, 6, 10)``: column ``j`` is :math:`M(e_j) a`."""
    eye = np.eye(10)
    for i in range(a.shape[0]):
        x = _load6(a, i, 0)
        for j in range(10):
            col = _inertia(_load10(eye, j, 0), x)
            for r in range(6):
                out[i, r, j] = col[r]


@njit(**_JIT)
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


@njit(**_INLINE)
def _scale6(a, x):
    return (a * x[0], a * x[1], a * x[2], a * x[3], a * x[4], a * x[5])


# --- symmetric 6×6 matrices (articulated inertias) ----------------------------------------
#
# [[A, B], [Bᵀ, C]] as a 21-tuple: A (6: a00 a01 a02 a11 a12 a22), B (9, row-major), C (6, as A).


@njit(**_ACCESS)
def _load21(a, i, o):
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
        a[i, o + 10],
        a[i, o + 11],
        a[i, o + 12],
        a[i, o + 13],
        a[i, o + 14],
        a[i, o + 15],
        a[i, o + 16],
        a[i, o + 17],
        a[i, o + 18],
        a[i, o + 19],
        a[i, o + 20],
    )


@njit(**_ACCESS)
def _store21(a, i, o, x):
    for m in range(21):
        a[i, o + m] = x[m]


@njit(**_ACCESS)
def _add21(a, i, o, x):
    for m in range(21):
        a[i, o + m] += x[m]


@njit(**_INLINE)
def _sym_inertia(th):
    r"""The spatial inertia :math:`M(\theta) = [[m 1, -[h]_\times], [[h]_\times, I_o]]`."""
    m, h0, h1, h2, ixx, ixy, iyy, ixz, iyz, izz = th
    return (
        m,
        0.0,
        0.0,
        m,
        0.0,
        m,
        0.0,
        h2,
        -h1,
        -h2,
        0.0,
        h0,
        h1,
        -h0,
        0.0,
        ixx,
        ixy,
        ixz,
        iyy,
        iyz,
        izz,
    )


@njit(**_INLINE)
def _sym_mul(M, x):
    """:math:`M x = [A x_l + B x_a;\\ B^T x_l + C x_a]`."""
    a00, a01, a02, a11, a12, a22 = M[0], M[1], M[2], M[3], M[4], M[5]
    b00, b01, b02, b10, b11, b12, b20, b21, b22 = M[6:15]
    c00, c01, c02, c11, c12, c22 = M[15], M[16], M[17], M[18], M[19], M[20]
    x0, x1, x2, x3, x4, x5 = x
    return (
        a00 * x0 + a01 * x1 + a02 * x2 + b00 * x3 + b01 * x4 + b02 * x5,
        a01 * x0 + a11 * x1 + a12 * x2 + b10 * x3 + b11 * x4 + b12 * x5,
        a02 * x0 + a12 * x1 + a22 * x2 + b20 * x3 + b21 * x4 + b22 * x5,
        b00 * x0 + b10 * x1 + b20 * x2 + c00 * x3 + c01 * x4 + c02 * x5,
        b01 * x0 + b11 * x1 + b21 * x2 + c01 * x3 + c11 * x4 + c12 * x5,
        b02 * x0 + b12 * x1 + b22 * x2 + c02 * x3 + c12 * x4 + c22 * x5,
    )


@njit(**_INLINE)
def _sym_rank1(M, U, d):
    """:math:`M - d\\, U U^T`."""
    u0, u1, u2, u3, u4, u5 = U
    w0, w1, w2, w3, w4, w5 = d * u0, d * u1, d * u2, d * u3, d * u4, d * u5
    return (
        M[0] - w0 * u0,
        M[1] - w0 * u1,
        M[2] - w0 * u2,
        M[3] - w1 * u1,
        M[4] - w1 * u2,
        M[5] - w2 * u2,
        M[6] - w0 * u3,
        M[7] - w0 * u4,
        M[8] - w0 * u5,
        M[9] - w1 * u3,
        M[10] - w1 * u4,
        M[11] - w1 * u5,
        M[12] - w2 * u3,
        M[13] - w2 * u4,
        M[14] - w2 * u5,
        M[15] - w3 * u3,
        M[16] - w3 * u4,
        M[17] - w3 * u5,
        M[18] - w4 * u4,
        M[19] - w4 * u5,
        M[20] - w5 * u5,
    )


@njit(**_INLINE)
def _rotate_sym(R, s00, s01, s02, s11, s12, s22):
    """Upper triangle of :math:`R S R^T` for a symmetric :math:`S`."""
    # T = S Rᵀ, column j of T is S times row j of R
    t00 = s00 * R[0] + s01 * R[1] + s02 * R[2]
    t10 = s01 * R[0] + s11 * R[1] + s12 * R[2]
    t20 = s02 * R[0] + s12 * R[1] + s22 * R[2]
    t01 = s00 * R[3] + s01 * R[4] + s02 * R[5]
    t11 = s01 * R[3] + s11 * R[4] + s12 * R[5]
    t21 = s02 * R[3] + s12 * R[4] + s22 * R[5]
    t02 = s00 * R[6] + s01 * R[7] + s02 * R[8]
    t12 = s01 * R[6] + s11 * R[7] + s12 * R[8]
    t22 = s02 * R[6] + s12 * R[7] + s22 * R[8]
    return (
        R[0] * t00 + R[1] * t10 + R[2] * t20,
        R[0] * t01 + R[1] * t11 + R[2] * t21,
        R[0] * t02 + R[1] * t12 + R[2] * t22,
        R[3] * t01 + R[4] * t11 + R[5] * t21,
        R[3] * t02 + R[4] * t12 + R[5] * t22,
        R[6] * t02 + R[7] * t12 + R[8] * t22,
    )


@njit(**_INLINE)
def _sym_to_parent(R, P, M):
    r""":math:`X^T M X` for :math:`X = {}^kX_p`: the inertia :math:`M` of the link frame seen in
    the parent's.

    With :math:`X = \mathrm{diag}(R^T, R^T) [[1, -[p]_\times], [0, 1]]` and the rotated blocks
    :math:`A' = R A R^T`, :math:`B' = R B R^T`, :math:`C' = R C R^T`: :math:`A' ,\
    B' - A' [p]_\times,\ C' + [p]_\times B' + ([p]_\times B')^T - [p]_\times A' [p]_\times`.
    """
    a00, a01, a02, a11, a12, a22 = _rotate_sym(R, M[0], M[1], M[2], M[3], M[4], M[5])
    c00, c01, c02, c11, c12, c22 = _rotate_sym(R, M[15], M[16], M[17], M[18], M[19], M[20])
    b00, b01, b02, b10, b11, b12, b20, b21, b22 = M[6:15]
    # B' = R B Rᵀ: T = B Rᵀ, then R T
    t00 = b00 * R[0] + b01 * R[1] + b02 * R[2]
    t01 = b00 * R[3] + b01 * R[4] + b02 * R[5]
    t02 = b00 * R[6] + b01 * R[7] + b02 * R[8]
    t10 = b10 * R[0] + b11 * R[1] + b12 * R[2]
    t11 = b10 * R[3] + b11 * R[4] + b12 * R[5]
    t12 = b10 * R[6] + b11 * R[7] + b12 * R[8]
    t20 = b20 * R[0] + b21 * R[1] + b22 * R[2]
    t21 = b20 * R[3] + b21 * R[4] + b22 * R[5]
    t22 = b20 * R[6] + b21 * R[7] + b22 * R[8]
    e00 = R[0] * t00 + R[1] * t10 + R[2] * t20
    e01 = R[0] * t01 + R[1] * t11 + R[2] * t21
    e02 = R[0] * t02 + R[1] * t12 + R[2] * t22
    e10 = R[3] * t00 + R[4] * t10 + R[5] * t20
    e11 = R[3] * t01 + R[4] * t11 + R[5] * t21
    e12 = R[3] * t02 + R[4] * t12 + R[5] * t22
    e20 = R[6] * t00 + R[7] * t10 + R[8] * t20
    e21 = R[6] * t01 + R[7] * t11 + R[8] * t21
    e22 = R[6] * t02 + R[7] * t12 + R[8] * t22
    p0, p1, p2 = P
    # W = A' [p]×, [p]× = [[0, -p2, p1], [p2, 0, -p0], [-p1, p0, 0]]
    w00, w01, w02 = a01 * p2 - a02 * p1, a02 * p0 - a00 * p2, a00 * p1 - a01 * p0
    w10, w11, w12 = a11 * p2 - a12 * p1, a12 * p0 - a01 * p2, a01 * p1 - a11 * p0
    w20, w21, w22 = a12 * p2 - a22 * p1, a22 * p0 - a02 * p2, a02 * p1 - a12 * p0
    # Z = [p]× B' (row i of Z is p × column ... written out), then C += Z + Zᵀ − [p]× W
    z00, z01, z02 = p1 * e20 - p2 * e10, p1 * e21 - p2 * e11, p1 * e22 - p2 * e12
    z10, z11, z12 = p2 * e00 - p0 * e20, p2 * e01 - p0 * e21, p2 * e02 - p0 * e22
    z20, z21, z22 = p0 * e10 - p1 * e00, p0 * e11 - p1 * e01, p0 * e12 - p1 * e02
    y00 = p1 * w20 - p2 * w10
    y01 = p1 * w21 - p2 * w11
    y02 = p1 * w22 - p2 * w12
    y11 = p2 * w01 - p0 * w21
    y12 = p2 * w02 - p0 * w22
    y22 = p0 * w12 - p1 * w02
    return (
        a00,
        a01,
        a02,
        a11,
        a12,
        a22,
        e00 - w00,
        e01 - w01,
        e02 - w02,
        e10 - w10,
        e11 - w11,
        e12 - w12,
        e20 - w20,
        e21 - w21,
        e22 - w22,
        c00 + 2.0 * z00 - y00,
        c01 + z01 + z10 - y01,
        c02 + z02 + z20 - y02,
        c11 + 2.0 * z11 - y11,
        c12 + z12 + z21 - y12,
        c22 + 2.0 * z22 - y22,
    )


# --- joint placements ---------------------------------------------------------------------


@njit(**_INLINE)
def _joint_placement(table, kin, k, q):
    r"""Fill row ``k`` of ``kin`` with :math:`(R, p) = M_0 M_J(q_k)`.

    :math:`M_J` is a rotation :math:`c 1 + s [a]_\times + (1 - c) a a^T` about the axis
    :math:`a` of :math:`S` (:math:`(c, s) = (\cos q, \sin q)`, or the pair stored in ``q`` for
    a continuous joint, as Pinocchio does) or a translation :math:`q a`.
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


@njit(**_INLINE)
def _placement(kin, k):
    """The :math:`(R, p)` last stored in row ``k`` of ``kin``."""
    o = KIN_R
    R = (
        kin[k, o],
        kin[k, o + 1],
        kin[k, o + 2],
        kin[k, o + 3],
        kin[k, o + 4],
        kin[k, o + 5],
        kin[k, o + 6],
        kin[k, o + 7],
        kin[k, o + 8],
    )
    return R, (kin[k, KIN_P], kin[k, KIN_P + 1], kin[k, KIN_P + 2])


@njit(**_JIT)
def joint_transforms(table, kin, q):
    """Fill ``kin`` with the placements of every link at ``q``.

    The kernels place the links in a loop of their own: a loop whose body calls out (``sin``,
    ``cos``) keeps its values in memory across the call, which slows the whole body, even where
    the call is not taken.
    """
    for k in range(kin.shape[0]):
        _joint_placement(table, kin, k, q)


@njit(**_INLINE)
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


@njit(**_INLINE)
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


@njit(**_INLINE)
def _second_rate(xu2, S, qd, qdd, y0, y1):
    r""":math:`\ddot y = X \ddot u - 2 \dot q\, S \times \dot y - \dot q^2 S \times (S \times y)
    - \ddot q\, S \times y` from ``xu2`` :math:`= X \ddot u` (``y0``, ``y1`` may carry any
    multiple of :math:`S`)."""
    c0 = motion_cross(S, y0)
    y2 = _comb3(1.0, xu2, -2.0 * qd, motion_cross(S, y1), -qdd, c0)
    return _comb(1.0, y2, -qd * qd, motion_cross(S, c0))


# --- the exact dynamics: link acceleration and jerk ----------------------------------------


@njit(**_INLINE)
def _dyn_velocity(table, kin, dyn, k, v):
    r"""Base to tip, link ``k`` (placement done): twist :math:`v = X v_p + S \dot q`,
    :math:`c = v \times S \dot q`, and the articulated inertia and bias force of the link alone,
    :math:`I^A = M`, :math:`p^A = v \times^* M v`."""
    p = table[k, TABLE_PARENT]
    R, P = _placement(kin, k)
    S = _load6(kin, k, KIN_S)
    qd = v[k]
    V = _comb(1.0, _to_child(R, P, _load6(dyn, p, DYN_V)), qd, S)
    _store6(dyn, k, DYN_V, V)
    _store6(dyn, k, DYN_C, _scale6(qd, motion_cross(V, S)))
    th = _load10(dyn, k, DYN_THETA)
    _store21(dyn, k, DYN_IA, _sym_inertia(th))
    _store6(dyn, k, DYN_PA, _force_cross(V, _inertia(th, V)))


@njit(**_INLINE)
def _dyn_articulate(table, kin, dyn, k, torque):
    r"""Tip to base, link ``k`` (children done): :math:`U = I^A S`,
    :math:`D_A = S^T U + I_a`, :math:`u = \tau - S^T p^A`, then the link's articulated inertia
    :math:`I^a = I^A - U U^T / D_A` and bias :math:`p^a = p^A + I^a c + U u / D_A` added to its
    parent's."""
    p = table[k, TABLE_PARENT]
    S = _load6(kin, k, KIN_S)
    IA = _load21(dyn, k, DYN_IA)
    pA = _load6(dyn, k, DYN_PA)
    U = _sym_mul(IA, S)
    dinv = 1.0 / (_dot6(S, U) + dyn[k, DYN_ARMATURE])
    ud = (torque - _dot6(S, pA)) * dinv
    _store6(dyn, k, DYN_U, U)
    dyn[k, DYN_DINV] = dinv
    dyn[k, DYN_UD] = ud
    if p < kin.shape[0]:
        R, P = _placement(kin, k)
        Ia = _sym_rank1(IA, U, dinv)
        pa = _comb3(1.0, pA, 1.0, _sym_mul(Ia, _load6(dyn, k, DYN_C)), ud, U)
        _add21(dyn, p, DYN_IA, _sym_to_parent(R, P, Ia))
        _add6(dyn, p, DYN_PA, _to_parent(R, P, pa))


@njit(**_INLINE)
def _dyn_accelerate(table, kin, dyn, k, v):
    r"""Base to tip, link ``k``: :math:`\ddot q = (u - U^T a')/D_A` with
    :math:`a' = X a_p + c`, the acceleration :math:`a = a' + S \ddot q` (gravity included:
    :math:`a_{base} = -[g; 0]`), and the Newton-Euler wrench :math:`f = M a + v \times^* M v`
    with its rate along the motion at :math:`\ddot q` held,

    .. math::

        \dot a = X \dot a_p - \dot q\, S \times X a_p - \ddot q\, S \times v
        - \dot q\, S \times \dot v, \qquad
        \dot f = M \dot a + \dot v \times^* M v + v \times^* M \dot v

    (:math:`\dot v = X \dot v_p + c + S \ddot q`). Returns :math:`\ddot q`.
    """
    p = table[k, TABLE_PARENT]
    R, P = _placement(kin, k)
    S = _load6(kin, k, KIN_S)
    qd = v[k]
    V = _load6(dyn, k, DYN_V)
    c = _load6(dyn, k, DYN_C)
    xa = _to_child(R, P, _load6(dyn, p, DYN_ACC))
    ap = _comb(1.0, xa, 1.0, c)
    qdd = dyn[k, DYN_UD] - dyn[k, DYN_DINV] * _dot6(_load6(dyn, k, DYN_U), ap)
    a = _comb(1.0, ap, qdd, S)
    dv = _comb3(1.0, _to_child(R, P, _load6(dyn, p, DYN_DV)), 1.0, c, qdd, S)
    da = _comb3(
        1.0,
        _to_child(R, P, _load6(dyn, p, DYN_DACC)),
        -qd,
        motion_cross(S, xa),
        -qdd,
        motion_cross(S, V),
    )
    da = _comb(1.0, da, -qd, motion_cross(S, dv))
    th = _load10(dyn, k, DYN_THETA)
    mv = _inertia(th, V)
    f = _comb(1.0, _inertia(th, a), 1.0, _force_cross(V, mv))
    df = _comb3(
        1.0, _inertia(th, da), 1.0, _force_cross(dv, mv), 1.0, _force_cross(V, _inertia(th, dv))
    )
    _store6(dyn, k, DYN_ACC, a)
    _store6(dyn, k, DYN_DV, dv)
    _store6(dyn, k, DYN_DACC, da)
    _store6(dyn, k, DYN_F, f)
    _store6(dyn, k, DYN_DF, df)
    _store6(dyn, k, DYN_PJ, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    return qdd


@njit(**_INLINE)
def _dyn_jerk_torque(table, kin, dyn, k, qd, qdd, dtau):
    r"""Tip to base, link ``k`` (children done): the torque of the jerk,
    :math:`\dot\tau - D \ddot q - S^T \dot f`, with :math:`\dot f` the rate of the Newton-Euler
    wrench through the joint (the bracket of :func:`link_motion`), and the articulated solve of
    :math:`M q^{(3)}` = that torque: the ABA backward pass at zero velocity and gravity, whose
    articulated inertias are those of :func:`_dyn_articulate`."""
    p = table[k, TABLE_PARENT]
    S = _load6(kin, k, KIN_S)
    f = _load6(dyn, k, DYN_F)
    df = _load6(dyn, k, DYN_DF)
    pj = _load6(dyn, k, DYN_PJ)
    U = _load6(dyn, k, DYN_U)
    torque = dtau - dyn[k, DYN_DAMPING] * qdd - _dot6(S, df)
    uj = (torque - _dot6(S, pj)) * dyn[k, DYN_DINV]
    dyn[k, DYN_UJ] = uj
    if p < kin.shape[0]:
        R, P = _placement(kin, k)
        _add6(dyn, p, DYN_F, _to_parent(R, P, f))
        _add6(dyn, p, DYN_DF, _to_parent(R, P, _comb(1.0, df, qd, _force_cross(S, f))))
        _add6(dyn, p, DYN_PJ, _to_parent(R, P, _comb(1.0, pj, uj, U)))


@njit(**_INLINE)
def _dyn_jerk(table, kin, dyn, k):
    r"""Base to tip, link ``k``: :math:`q^{(3)} = (u_j - U^T a_j')/D_A`,
    :math:`a_j' = X a_{j,p}`, :math:`a_j = a_j' + S q^{(3)}`. Returns :math:`q^{(3)}`."""
    p = table[k, TABLE_PARENT]
    R, P = _placement(kin, k)
    xa = _to_child(R, P, _load6(dyn, p, DYN_AJ))
    jerk = dyn[k, DYN_UJ] - dyn[k, DYN_DINV] * _dot6(_load6(dyn, k, DYN_U), xa)
    _store6(dyn, k, DYN_AJ, _comb(1.0, xa, jerk, _load6(kin, k, KIN_S)))
    return jerk


@njit(**_INLINE)
def _dyn_passes(table, kin, dyn, v, tau, dtau, ddq):
    """The passes of :func:`link_motion` up to the jerk's articulated solve, the placements
    done; fills ``ddq``."""
    n = kin.shape[0]
    for k in range(n):
        _dyn_velocity(table, kin, dyn, k, v)
    for k in range(n - 1, -1, -1):
        _dyn_articulate(table, kin, dyn, k, tau[k] - dyn[k, DYN_DAMPING] * v[k])
    for k in range(n):
        ddq[k] = _dyn_accelerate(table, kin, dyn, k, v)
    for k in range(n - 1, -1, -1):
        _dyn_jerk_torque(table, kin, dyn, k, v[k], ddq[k], dtau[k])


@njit(**_JIT)
def link_motion(table, kin, dyn, q, v, tau, dtau, ddq, dddq):
    r"""Link acceleration and jerk of the model, into ``ddq`` and ``dddq`` (rad/s², rad/s³).

    :math:`\ddot q = \mathrm{ABA}(q, \dot q, \tau - D \dot q)` (Featherstone's articulated-body
    algorithm, as ``pinocchio.aba``, armature included) and

    .. math::

        M(q)\, q^{(3)} = \dot\tau - D\ddot q
            - \frac{d}{dt}\Big[M(q)\ddot q + h(q, \dot q)\Big]_{\ddot q\ \mathrm{held}},

    the time derivative of the dynamics. The bracket is the first rate of the recursive
    Newton-Euler algorithm at the actual motion, whose accelerations the ABA's last pass gives;
    :math:`M^{-1}` is applied by the ABA at zero velocity and gravity, with the articulated
    inertias already formed (they do not depend on the velocity). Five O(n) passes.
    """
    joint_transforms(table, kin, q)
    _dyn_passes(table, kin, dyn, v, tau, dtau, ddq)
    for k in range(kin.shape[0]):
        dddq[k] = _dyn_jerk(table, kin, dyn, k)


# --- the P function (eq. 10, 21) ----------------------------------------------------------


@njit(**_INLINE)
def gate(value, s, lower, upper):
    r"""The gate :math:`\kappa \in \{0, 1\}` of the P function (see :mod:`.projection`)."""
    if (value <= lower and s <= 0.0) or (value >= upper and s >= 0.0):
        return 0.0
    return 1.0


@njit(**_INLINE)
def projected_rate(value, s, rate, lower, upper):
    r""":math:`\rho \kappa s`, per second."""
    return rate * gate(value, s, lower, upper) * s


@njit(**_INLINE)
def projected_step(value, s, rate, lower, upper, dt):
    r""":math:`\mathrm{clip}(\hat\theta + \rho\kappa s\,\Delta t, \theta^-, \theta^+)`."""
    return min(max(value + projected_rate(value, s, rate, lower, upper) * dt, lower), upper)


@njit(**_INLINE)
def step_rate(value, s, rate, lower, upper, dt):
    r"""The rate of the estimate over one step of :func:`projected_step`: :math:`\rho\kappa s`
    where the step stays inside the bounds, else :math:`(\theta^\pm - \hat\theta)/\Delta t`
    towards the bound it reaches (``dt = 0``: the rate at the instant), per second. Fed
    forward, it is the derivative of the estimate the tick goes on with."""
    return _rate_to_bound(value, projected_rate(value, s, rate, lower, upper), lower, upper, dt)


@njit(**_INLINE)
def _rate_to_bound(value, rate, lower, upper, dt):
    r"""``rate`` (:math:`\rho\kappa s`), or, where a step of ``dt`` at it leaves the bounds,
    the rate that reaches the bound."""
    reached = value + rate * dt
    if reached > upper:
        return (upper - value) / dt
    if reached < lower:
        return (lower - value) / dt
    return rate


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


@njit(**_ACCESS)
def _store_jet(links, k, col, y0, y1, y2, order):
    _store6(links, k, col, y0)
    if order >= 1:
        _store6(links, k, col + 6, y1)
    if order >= 2:
        _store6(links, k, col + 12, y2)


@njit(**_INLINE)
def _twist_jet(links, p, R, P, S, qd, qdd, qddd, order):
    r"""The jet of :math:`V = X V_p + S \dot q` (eq. 11-12) from the parent's (zero beyond
    ``order``)."""
    V0 = _comb(1.0, _to_child(R, P, _load6(links, p, LINK_V)), qd, S)
    V1 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    V2 = V1
    if order >= 1:
        V1 = _comb3(
            1.0, _to_child(R, P, _load6(links, p, LINK_V + 6)), -qd, motion_cross(S, V0), qdd, S
        )
    if order >= 2:
        xu2 = _to_child(R, P, _load6(links, p, LINK_V + 12))
        V2 = _comb(1.0, _second_rate(xu2, S, qd, qdd, V0, V1), qddd, S)
    return V0, V1, V2


@njit(**_INLINE)
def _link_forward(
    links, k, p, R, P, S, V0, V1, V2, qd, qdd, qddd, vr, ar, jr, sr, order, dt, frozen
):
    r"""Base to tip, link ``k``, given its twist jet ``V0, V1, V2``: the required twist (13),
    the required acceleration, the required net wrench (8-9) and the adaptation signals (10),
    with their rates to ``order`` (:math:`\dot q_r` = ``vr``, its rates ``ar``, ``jr``, ``sr``);
    the estimates move at the rate of their step over ``dt`` (:func:`step_rate`), or not at
    all if ``frozen`` (the anti-windup: a motor was saturated).

    Gravity is folded into the required acceleration as in the recursive Newton-Euler
    algorithm: :math:`A = \dot V_r - g = X A_p + S \ddot q_r - \dot q\, S \times V_r` from
    :math:`A_{base} = [-g; 0]` (:math:`\dot V_r` as d/dt of eq. 13 with the frames at the
    actual rate: :math:`\dot X V_{r,p} = V_r \times S \dot q`); :math:`g` and
    :math:`\dot V_r` themselves are stored for the attributes only.
    """
    _store_jet(links, k, LINK_V, V0, V1, V2, order)
    # V_r = X V_p,r + S q̇_r (eq. 13)
    Vr0 = _comb(1.0, _to_child(R, P, _load6(links, p, LINK_VR)), vr, S)
    cr0 = motion_cross(S, Vr0)
    xa0 = _to_child(R, P, _load6(links, p, LINK_A))
    A0 = _comb3(1.0, xa0, ar, S, -qd, cr0)
    gp = _load6(links, p, LINK_G)
    g0 = _to_child(R, P, (gp[0], gp[1], gp[2], 0.0, 0.0, 0.0))
    _store6(links, k, LINK_G, g0)
    _store6(links, k, LINK_DVR, _comb(1.0, A0, 1.0, g0))
    Vr1, Vr2, A1, A2 = A0, A0, A0, A0  # defined beyond order (unused there)
    if order >= 1:
        Vr1 = _comb3(1.0, _to_child(R, P, _load6(links, p, LINK_VR + 6)), -qd, cr0, ar, S)
        cr1 = motion_cross(S, Vr1)
        ya1 = _comb(1.0, _to_child(R, P, _load6(links, p, LINK_A + 6)), -qd, motion_cross(S, xa0))
        A1 = _comb3(1.0, ya1, jr, S, -qdd, cr0)
        A1 = _comb(1.0, A1, -qd, cr1)
        if order >= 2:
            xu2 = _to_child(R, P, _load6(links, p, LINK_VR + 12))
            Vr2 = _comb(1.0, _second_rate(xu2, S, qd, qdd, Vr0, Vr1), jr, S)
            cr2 = motion_cross(S, Vr2)
            ya2 = _second_rate(
                _to_child(R, P, _load6(links, p, LINK_A + 12)), S, qd, qdd, xa0, ya1
            )
            A2 = _comb3(1.0, ya2, sr, S, -qddd, cr0)
            A2 = _comb3(1.0, A2, -2.0 * qdd, cr1, -qd, cr2)
    _store_jet(links, k, LINK_VR, Vr0, Vr1, Vr2, order)
    _store_jet(links, k, LINK_A, A0, A1, A2, order)
    # eq. (8)-(9): F*_r = Y θ̂ + K_B (V_r − V), Y θ̂ by required_wrench
    th = _load10(links, k, LINK_THETA)
    kb = _load6(links, k, LINK_KB)
    e0 = _comb(1.0, Vr0, -1.0, V0)
    B0 = _comb(1.0, A0, 0.5, motion_cross(V0, Vr0))
    F0 = _comb(1.0, required_wrench(th, V0, Vr0, B0), 1.0, _mul6(kb, e0))
    _store6(links, k, LINK_FS, F0)
    _store6(links, k, LINK_FR, F0)
    # eq. (10): s = Yᵀ (V_r − V) = A(B0)ᵀ e − ½ [A(V_r)ᵀ (V × e) + A(V)ᵀ (V_r × e)]
    s = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    s = _inertia_regressor_t(B0, e0, 1.0, s)
    s = _inertia_regressor_t(Vr0, motion_cross(V0, e0), -0.5, s)
    s = _inertia_regressor_t(V0, motion_cross(Vr0, e0), -0.5, s)
    _store10(links, k, LINK_S, s)
    for m in range(10):
        rho = 0.0 if frozen else links[k, LINK_RHO + m]
        links[k, LINK_THETA_RATE + m] = step_rate(  # eq. (10), as the step takes it
            th[m], s[m], rho, links[k, LINK_LO + m], links[k, LINK_HI + m], dt
        )
    if order >= 1:
        # jets of F*_r: M moves with θ̂ (Ṁ = M(dθ̂/dt)); products differentiated term by term
        thd = _load10(links, k, LINK_THETA_RATE)
        B1 = _comb3(1.0, A1, 0.5, motion_cross(V1, Vr0), 0.5, motion_cross(V0, Vr1))
        mv0, mr0 = _inertia(th, V0), _inertia(th, Vr0)
        mv1 = _comb(1.0, _inertia(th, V1), 1.0, _inertia(thd, V0))
        mr1 = _comb(1.0, _inertia(th, Vr1), 1.0, _inertia(thd, Vr0))
        W1 = _comb(1.0, _inertia(th, B1), 1.0, _inertia(thd, B0))
        W1 = _comb3(1.0, W1, 0.5, _force_cross(V1, mr0), 0.5, _force_cross(V0, mr1))
        W1 = _comb3(1.0, W1, 0.5, _force_cross(Vr1, mv0), 0.5, _force_cross(Vr0, mv1))
        F1 = _comb(1.0, W1, 1.0, _mul6(kb, _comb(1.0, Vr1, -1.0, V1)))
        _store6(links, k, LINK_FR + 6, F1)
        if order >= 2:
            B2 = _comb3(1.0, A2, 0.5, motion_cross(V2, Vr0), 1.0, motion_cross(V1, Vr1))
            B2 = _comb(1.0, B2, 0.5, motion_cross(V0, Vr2))
            mv2 = _comb(1.0, _inertia(th, V2), 2.0, _inertia(thd, V1))
            mr2 = _comb(1.0, _inertia(th, Vr2), 2.0, _inertia(thd, Vr1))
            W2 = _comb(1.0, _inertia(th, B2), 2.0, _inertia(thd, B1))
            W2 = _comb3(1.0, W2, 0.5, _force_cross(V2, mr0), 1.0, _force_cross(V1, mr1))
            W2 = _comb3(1.0, W2, 0.5, _force_cross(V0, mr2), 0.5, _force_cross(Vr2, mv0))
            W2 = _comb3(1.0, W2, 1.0, _force_cross(Vr1, mv1), 0.5, _force_cross(Vr0, mv2))
            F2 = _comb(1.0, W2, 1.0, _mul6(kb, _comb(1.0, Vr2, -1.0, V2)))
            _store6(links, k, LINK_FR + 12, F2)


@njit(**_INLINE)
def _link_backward(links, k, p, R, P, S, qd, qdd, order):
    r"""Tip to base, link ``k`` (children done): :math:`\tau_{od} = S^T F_r` and its rates, and
    :math:`X^T F_r` with its rates added to the parent's :math:`F_r` (eq. 15)."""
    f0 = _load6(links, k, LINK_FR)
    links[k, LINK_TAU] = _dot6(S, f0)
    _add6(links, p, LINK_FR, _to_parent(R, P, f0))
    if order >= 1:
        f1 = _load6(links, k, LINK_FR + 6)
        links[k, LINK_TAU + 1] = _dot6(S, f1)
        w0 = _force_cross(S, f0)
        _add6(links, p, LINK_FR + 6, _to_parent(R, P, _comb(1.0, f1, qd, w0)))
        if order >= 2:
            f2 = _load6(links, k, LINK_FR + 12)
            links[k, LINK_TAU + 2] = _dot6(S, f2)
            g2 = _comb3(1.0, f2, qdd, w0, 2.0 * qd, _force_cross(S, f1))
            g2 = _comb(1.0, g2, qd * qd, _force_cross(S, w0))
            _add6(links, p, LINK_FR + 12, _to_parent(R, P, g2))


@njit(**_INLINE)
def _clear_base_wrench(links):
    n = links.shape[0] - 1
    for c in range(18):
        links[n, LINK_FR + c] = 0.0


@njit(**_JIT)
def recursion(table, kin, links, q, v, v_r, a_r, a, j_r, j, snap_r, order, dt, frozen):
    r"""The VDC recursion of the rigid links (eq. 8-15) and its time derivatives to ``order``.

    Inputs, joint space (size ``nv``): :math:`\dot q` = ``v``, :math:`\dot q_r` = ``v_r``,
    :math:`\ddot q_r` = ``a_r``; for ``order >= 1`` their rates :math:`\ddot q` = ``a`` and
    :math:`q_r^{(3)}` = ``j_r``; for ``order >= 2`` :math:`q^{(3)}` = ``j`` and
    :math:`q_r^{(4)}` = ``snap_r`` (unused inputs may be any array of the size).

    Fills ``kin`` (R, p) and ``links``: the jets of V, V_r, A = dV_r − g, F_r, τ_od to
    ``order``, g, dV_r, F*_r, s and the rate of the estimates (eq. 10) over a step of ``dt``
    (:func:`step_rate`; ``dt = 0``: :math:`\rho\kappa s`; zero if ``frozen``).
    """
    n = kin.shape[0]
    _clear_base_wrench(links)
    joint_transforms(table, kin, q)
    for k in range(n):
        p = table[k, TABLE_PARENT]
        R, P = _placement(kin, k)
        S = _load6(kin, k, KIN_S)
        qd, qdd, qddd = v[k], 0.0, 0.0
        if order >= 1:
            qdd = a[k]
        if order >= 2:
            qddd = j[k]
        V0, V1, V2 = _twist_jet(links, p, R, P, S, qd, qdd, qddd, order)
        _link_forward(
            links,
            k,
            p,
            R,
            P,
            S,
            V0,
            V1,
            V2,
            qd,
            qdd,
            qddd,
            v_r[k],
            a_r[k],
            j_r[k],
            snap_r[k],
            order,
            dt,
            frozen,
        )
    for k in range(n - 1, -1, -1):
        R, P = _placement(kin, k)
        qdd = a[k] if order >= 1 else 0.0
        _link_backward(
            links, k, table[k, TABLE_PARENT], R, P, _load6(kin, k, KIN_S), v[k], qdd, order
        )


@njit(**_INLINE)
def _adapt_link(links, k, dt):
    for m in range(10):
        links[k, LINK_THETA + m] = projected_step(
            links[k, LINK_THETA + m],
            links[k, LINK_S + m],
            links[k, LINK_RHO + m],
            links[k, LINK_LO + m],
            links[k, LINK_HI + m],
            dt,
        )


@njit(**_JIT)
def adapt(links, dt):
    r"""One step of the P function (eq. 10) for every estimate, with the last signals ``s``."""
    for k in range(links.shape[0] - 1):
        _adapt_link(links, k, dt)


@njit(**_JIT)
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
        R, P = _placement(kin, k)
        parent_side[k] = _dot6(_to_child(R, P, ev), ef)


# --- the flexible joints (eq. 18-23) and the controller tick ------------------------------


@njit(**_ACCESS)
def _input_status(x, size, field):
    """0 if ``x`` holds ``size`` finite numbers; else ``-(1 + field)`` for a wrong size, or
    ``1 + field + N_INPUTS * i`` for its first entry ``i`` that is not finite."""
    if x.shape[0] != size:
        return -(1 + field)
    for i in range(size):
        if not math.isfinite(x[i]):
            return 1 + field + N_INPUTS * i
    return 0


@njit(**_INLINE)
def _inputs_status(nq, nv, q, v, phi, dphi, tau, dtau, q_d, dq_d, ddq_d, dddq_d, ddddq_d):
    # one call per input: they may differ in layout, so a tuple of them could not be iterated
    status = _input_status(q, nq, 0)
    status = status or _input_status(v, nv, 1)
    status = status or _input_status(phi, nv, 2)
    status = status or _input_status(dphi, nv, 3)
    status = status or _input_status(tau, nv, 4)
    status = status or _input_status(dtau, nv, 5)
    status = status or _input_status(q_d, nv, 6)
    status = status or _input_status(dq_d, nv, 7)
    status = status or _input_status(ddq_d, nv, 8)
    status = status or _input_status(dddq_d, nv, 9)
    return status or _input_status(ddddq_d, nv, 10)


@njit(**_JIT)
def check_inputs(nq, nv, q, v, phi, dphi, tau, dtau, q_d, dq_d, ddq_d, dddq_d, ddddq_d):
    """A controller's inputs checked before they reach any state: the first wrong size or
    non-finite entry as a status code (0: all well; decoded by
    :func:`vdcpin.state.input_error`), in the order of :data:`vdcpin.state.CONTROLLER_INPUTS`.
    """
    return _inputs_status(nq, nv, q, v, phi, dphi, tau, dtau, q_d, dq_d, ddq_d, dddq_d, ddddq_d)


@njit(**_INLINE)
def _joint_law(
    law, i, out, ts, s, ds, dds, tau_od, dtau_od, ddtau_od, dq, ddq, phi, dphi, tau, dtau, dt,
    frozen,
):  # fmt: skip
    r"""Law (18)-(23) of joint ``i`` (scalars of the joint), into column ``i`` of ``out``;
    :math:`t_s` moves at the rate of its step over ``dt`` (:func:`step_rate`), or not at all
    if ``frozen`` (the anti-windup, :func:`_winds_up`)."""
    k_I = 0.0 if frozen else law[i, LAW_KI]
    k = law[i, LAW_STIFFNESS]
    lower, upper = law[i, LAW_TS_LO], law[i, LAW_TS_HI]
    free = projected_rate(ts, s, k_I, lower, upper)
    dts = _rate_to_bound(ts, free, lower, upper, dt)  # as step_rate, the free rate kept
    # (21) runs on while the P gate is open and the step stays inside the bounds
    ddts = k_I * ds if free != 0.0 and dts == free else 0.0
    k_p = law[i, LAW_KP]
    tau_r = tau_od + k_p * s + ts  # (20)
    dtau_r = dtau_od + k_p * ds + dts
    ddtau_r = ddtau_od + k_p * dds + ddts
    error = tau_r - tau
    phi_d = phi + error / k  # (22), written with (42)
    dphi_d = dq + dtau_r / k
    ddphi_d = ddq + ddtau_r / k
    lam_q, lam_phi, lam_tau = law[i, LAW_LAM_Q], law[i, LAW_LAM_PHI], law[i, LAW_LAM_TAU]
    dphi_r = dphi_d + lam_q * s + lam_phi * (phi_d - phi) + lam_tau * error  # (23)
    ddphi_r = (  # d/dt (23)
        ddphi_d + lam_q * ds + lam_phi * (dphi_d - dphi) + lam_tau * (dtau_r - dtau)
    )
    out[OUT_TAU_R, i] = tau_r
    out[OUT_DTAU_R, i] = dtau_r
    out[OUT_DDTAU_R, i] = ddtau_r
    out[OUT_TS, i] = ts
    out[OUT_PHI_D, i] = phi_d
    out[OUT_DPHI_R, i] = dphi_r
    out[OUT_DDPHI_R, i] = ddphi_r
    out[OUT_U, i] = (  # (18)
        law[i, LAW_INERTIA] * ddphi_r
        + law[i, LAW_FRICTION] * dphi_r
        + law[i, LAW_K_PHI] * (dphi_r - dphi)
        + tau_r
        + law[i, LAW_K_TAU] * error
    )


@njit(**_INLINE)
def _winds_up(law, i, s):
    r"""Whether the integral term (21) of joint ``i`` stops this tick: its motor torque was
    beyond its limit at the last tick and :math:`k_I s` pushes further that way (conditional
    integration)."""
    return law[i, LAW_HELD] * s > 0.0


@njit(**_INLINE)
def _any_held(law):
    """Whether any motor torque was beyond its limit at the last tick: the estimates stop."""
    for i in range(law.shape[0]):
        if law[i, LAW_HELD] != 0.0:
            return True
    return False


@njit(**_INLINE)
def _hold(law, i, u):
    """Remember for the next tick whether ``u`` is beyond joint ``i``'s torque limit."""
    limit = law[i, LAW_LIMIT]
    law[i, LAW_HELD] = 1.0 if u > limit else (-1.0 if u < -limit else 0.0)


@njit(**_JIT)
def flexible_law(
    law, ts, out, s, ds, dds, tau_od, dtau_od, ddtau_od, dq, ddq, phi, dphi, tau, dtau, dt
):
    r"""Law (18)-(23) of every joint, into the rows ``OUT_*`` of ``out`` (see
    :mod:`vdcpin.vdc.joints`); ``ts`` is the bounded integral :math:`t_s`, not advanced here,
    moving at the rate of its step over ``dt`` (the law at an instant: no saturation is
    remembered)."""
    for i in range(out.shape[1]):
        _joint_law(
            law,
            i,
            out,
            ts[i],
            s[i],
            ds[i],
            dds[i],
            tau_od[i],
            dtau_od[i],
            ddtau_od[i],
            dq[i],
            ddq[i],
            phi[i],
            dphi[i],
            tau[i],
            dtau[i],
            dt,
            False,
        )


@njit(**_INLINE)
def _position_error(table, i, q, q_d):
    r""":math:`e = q_d \ominus q` of joint ``i``: for a continuous joint the angle from
    :math:`(\cos, \sin) = (q_0, q_1)` to :math:`q_d`, as ``pinocchio.difference``."""
    iq = table[i, TABLE_IDX_Q]
    if table[i, TABLE_KIND] == CONTINUOUS:
        c, s = q[iq], q[iq + 1]
        cd, sd = math.cos(q_d[i]), math.sin(q_d[i])
        return math.atan2(c * sd - s * cd, c * cd + s * sd)
    return q_d[i] - q[iq]


@njit(**_INLINE)
def _required_motion(law, rates, i, dq_d, ddq_d, dddq_d, ddddq_d, v):
    r"""Required velocity (19) of joint ``i`` and its three rates from the error
    ``rates[RATE_E]``, and :math:`s = \dot q_r - \dot q` with its rates; the link acceleration
    and jerk are ``rates[RATE_A]`` and ``rates[RATE_J]``."""
    lam = law[i, LAW_LAM]
    ddq, dddq, e = rates[RATE_A, i], rates[RATE_J, i], rates[RATE_E, i]
    rates[RATE_VR, i] = dq_d[i] + lam * e  # (19)
    rates[RATE_AR, i] = ddq_d[i] + lam * (dq_d[i] - v[i])
    rates[RATE_JR, i] = dddq_d[i] + lam * (ddq_d[i] - ddq)
    rates[RATE_SR, i] = ddddq_d[i] + lam * (dddq_d[i] - dddq)
    rates[RATE_S, i] = rates[RATE_VR, i] - v[i]
    rates[RATE_DS, i] = rates[RATE_AR, i] - ddq
    rates[RATE_DDS, i] = rates[RATE_JR, i] - dddq


@njit(**_JIT)
def tick_links(table, kin, links, law, rates, q, q_d, dq_d, ddq_d, dddq_d, ddddq_d, v, order, dt):
    r"""First half of a tick with the link acceleration and jerk given in ``rates``: the
    required motion (19) and its rates, then :func:`recursion` to ``order`` for a tick of
    ``dt`` (the estimates frozen while a motor is saturated, :func:`_any_held`)."""
    for i in range(rates.shape[1]):
        rates[RATE_E, i] = _position_error(table, i, q, q_d)
    for i in range(rates.shape[1]):
        _required_motion(law, rates, i, dq_d, ddq_d, dddq_d, ddddq_d, v)
    recursion(
        table,
        kin,
        links,
        q,
        v,
        rates[RATE_VR],
        rates[RATE_AR],
        rates[RATE_A],
        rates[RATE_JR],
        rates[RATE_J],
        rates[RATE_SR],
        order,
        dt,
        _any_held(law),
    )


@njit(**_INLINE)
def _advance_joint(law, ts, rates, i, dt):
    """The bounded integral (21) of joint ``i`` over ``dt``."""
    ts[i] = projected_step(
        ts[i], rates[RATE_S, i], law[i, LAW_KI], law[i, LAW_TS_LO], law[i, LAW_TS_HI], dt
    )


@njit(**_JIT)
def tick_joints(links, law, ts, out, rates, v, phi, dphi, tau, dtau, dt):
    r"""Second half of a tick: law (18)-(23) with the rates of :math:`\tau_{od}` in ``links``,
    then the estimates (10) and the integral term (21) advance over ``dt``, each unless its
    anti-windup stops it (:func:`_any_held`, :func:`_winds_up`)."""
    frozen = _any_held(law)
    for i in range(ts.shape[0]):
        winds_up = _winds_up(law, i, rates[RATE_S, i])
        _joint_law(
            law,
            i,
            out,
            ts[i],
            rates[RATE_S, i],
            rates[RATE_DS, i],
            rates[RATE_DDS, i],
            links[i, LINK_TAU],
            links[i, LINK_TAU + 1],
            links[i, LINK_TAU + 2],
            v[i],
            rates[RATE_A, i],
            phi[i],
            dphi[i],
            tau[i],
            dtau[i],
            dt,
            winds_up,
        )
        _hold(law, i, out[OUT_U, i])
        if not winds_up:
            _advance_joint(law, ts, rates, i, dt)
    if not frozen:
        adapt(links, dt)


@njit(**_JIT)
def tick(
    table,
    kin,
    links,
    dyn,
    law,
    ts,
    out,
    rates,
    nq,
    estimated,
    q,
    v,
    phi,
    dphi,
    tau,
    dtau,
    q_d,
    dq_d,
    ddq_d,
    dddq_d,
    ddddq_d,
    dt,
):
    r"""One tick of :class:`~vdcpin.vdc.controller.VDCController` with the model's
    derivatives, in one call: no Python step in between. With ``estimated`` the dynamics'
    passes take the current estimates :math:`\hat\theta` as their parameters (copied into
    ``dyn``), else the parameters ``dyn`` holds.

    Inputs: the state :math:`q` (size ``nq``), :math:`\dot q, \phi, \dot\phi, \tau,
    \dot\tau` (``v`` ... ``dtau``, size ``nv``), the reference :math:`q_d` to
    :math:`q_d^{(4)}` (joint coordinates) and the control period ``dt``, s. Fills ``rates``
    (the required motion, :math:`\ddot q`, :math:`q^{(3)}`), ``links`` (the recursion),
    ``out`` (the law's signals; ``out[OUT_U]`` the motor torques) and advances the estimates
    (10) and ``ts`` (21) over ``dt``:

    1. placements and position errors (the calls out, in a loop of their own);
    2. the passes of :func:`link_motion` up to the jerk's articulated solve;
    3. base to tip, per link: its jerk (the last pass of :func:`link_motion`), the required
       motion (19), the rigid-link recursion with the twist and its rate of the dynamics'
       passes, and the link's estimates advance once its wrench is formed;
    4. tip to base, per joint: the force recursion, law (18)-(23), the integral term (21).

    Returns 0, or without touching any array the status of :func:`check_inputs` for inputs of
    a wrong size (``q`` of size ``nq``) or not finite.
    """
    status = _inputs_status(
        nq, ts.shape[0], q, v, phi, dphi, tau, dtau, q_d, dq_d, ddq_d, dddq_d, ddddq_d
    )
    if status != 0:
        return status
    n = kin.shape[0]
    for k in range(n):  # the calls out (sin, cos) in a loop of their own
        _joint_placement(table, kin, k, q)
        rates[RATE_E, k] = _position_error(table, k, q, q_d)
    if estimated:
        for k in range(n):
            _store10(dyn, k, DYN_THETA, _load10(links, k, LINK_THETA))
    _dyn_passes(table, kin, dyn, v, tau, dtau, rates[RATE_A])
    _clear_base_wrench(links)
    frozen = _any_held(law)  # the anti-windup of the estimates
    for k in range(n):
        p = table[k, TABLE_PARENT]
        rates[RATE_J, k] = _dyn_jerk(table, kin, dyn, k)
        _required_motion(law, rates, k, dq_d, ddq_d, dddq_d, ddddq_d, v)
        R, P = _placement(kin, k)
        S = _load6(kin, k, KIN_S)
        qd, qdd, qddd = v[k], rates[RATE_A, k], rates[RATE_J, k]
        V0, V1 = _load6(dyn, k, DYN_V), _load6(dyn, k, DYN_DV)
        xu2 = _to_child(R, P, _load6(links, p, LINK_V + 12))
        V2 = _comb(1.0, _second_rate(xu2, S, qd, qdd, V0, V1), qddd, S)
        _link_forward(
            links,
            k,
            p,
            R,
            P,
            S,
            V0,
            V1,
            V2,
            qd,
            qdd,
            qddd,
            rates[RATE_VR, k],
            rates[RATE_AR, k],
            rates[RATE_JR, k],
            rates[RATE_SR, k],
            2,
            dt,
            frozen,
        )
        if not frozen:
            _adapt_link(links, k, dt)
    for k in range(n - 1, -1, -1):
        R, P = _placement(kin, k)
        qdd = rates[RATE_A, k]
        _link_backward(links, k, table[k, TABLE_PARENT], R, P, _load6(kin, k, KIN_S), v[k], qdd, 2)
        winds_up = _winds_up(law, k, rates[RATE_S, k])
        _joint_law(
            law,
            k,
            out,
            ts[k],
            rates[RATE_S, k],
            rates[RATE_DS, k],
            rates[RATE_DDS, k],
            links[k, LINK_TAU],
            links[k, LINK_TAU + 1],
            links[k, LINK_TAU + 2],
            v[k],
            qdd,
            phi[k],
            dphi[k],
            tau[k],
            dtau[k],
            dt,
            winds_up,
        )
        _hold(law, k, out[OUT_U, k])
        if not winds_up:
            _advance_joint(law, ts, rates, k, dt)
    return 0


@njit(**_ACCESS)
def _matrix(refs, entry, rows, cols):
    return nb.carray(address(refs[entry]), (rows, cols), np.float64)


@njit(**_JIT)
def fast_tick(refs, q, v, phi, dphi, tau, dtau, q_d, dq_d, ddq_d, dddq_d, ddddq_d, dt):
    """:func:`tick` with the controller's arrays from ``refs`` (by address, entries ``REF_*``:
    the caller keeps them alive and in place): eight arguments fewer, a cheaper call (numba
    checks the type of each argument, about 50 ns an array). Returns :func:`tick`'s status."""
    n, nv = refs[REF_N], refs[REF_NV]
    return tick(
        nb.carray(address(refs[REF_TABLE]), (n, 3), np.int64),
        _matrix(refs, REF_KIN, n, KIN_WIDTH),
        _matrix(refs, REF_LINKS, n + 1, LINK_WIDTH),
        _matrix(refs, REF_DYN, n + 1, DYN_WIDTH),
        _matrix(refs, REF_LAW, nv, LAW_WIDTH),
        nb.carray(address(refs[REF_TS]), nv, np.float64),
        _matrix(refs, REF_OUT, OUT_ROWS, nv),
        _matrix(refs, REF_RATES, RATE_ROWS, nv),
        refs[REF_NQ],
        refs[REF_ESTIMATED] != 0,
        q,
        v,
        phi,
        dphi,
        tau,
        dtau,
        q_d,
        dq_d,
        ddq_d,
        dddq_d,
        ddddq_d,
        dt,
    )


_INPUT_TYPES = ", ".join(["float64[::1]"] * N_INPUTS)  # C-ordered float vectors


def _declare(kernel, signature: str) -> None:
    kernel.compile(signature)
    kernel.disable_compile()


@functools.cache
def declare_input_types() -> None:
    """Compile (or load from the disk cache) :func:`check_inputs` for C-ordered float vectors,
    and no other version: other inputs raise a quick ``TypeError`` (the controllers then
    convert them with :func:`vdcpin.state.as_vectors`) instead of compiling anew. Every
    controller calls it when it is built, so that importing vdcpin compiles nothing."""
    _declare(check_inputs, f"int64(int64, int64, {_INPUT_TYPES})")


@functools.cache
def declare_tick_types() -> None:
    """:func:`declare_input_types`, and the same for :func:`fast_tick` (the longest compile of
    vdcpin, about half of it: only the VDC controller calls it, not the baselines)."""
    declare_input_types()
    _declare(fast_tick, f"int64(int64[::1], {_INPUT_TYPES}, float64)")


def _inputs_status_of(model, state, reference) -> int:
    r = reference
    return check_inputs(
        model.nq, model.nv, state.q, state.v, state.phi, state.dphi, state.tau, state.dtau,
        r.q, r.dq, r.ddq, r.dddq, r.ddddq,
    )  # fmt: skip


def require_inputs(model, state, reference):
    """:func:`check_inputs` for a controller of ``model``, inputs of other types converted by
    :func:`vdcpin.state.as_vectors`: raises the :class:`~vdcpin.exceptions.ConfigError` of
    :func:`vdcpin.state.input_error`, else returns ``(state, reference)`` (converted if
    needed)."""
    try:
        status = _inputs_status_of(model, state, reference)
    except TypeError:  # not C-ordered float vectors
        state, reference = as_vectors(state, reference)
        status = _inputs_status_of(model, state, reference)
    if status:
        raise input_error(status, model, state, reference)
    return state, reference


def tick_refs(
    nq: int,
    estimated: bool,
    table: np.ndarray,
    kin: np.ndarray,
    links: np.ndarray,
    dyn: np.ndarray,
    law: np.ndarray,
    ts: np.ndarray,
    out: np.ndarray,
    rates: np.ndarray,
) -> np.ndarray:
    """The ``refs`` of :func:`fast_tick` for these arrays of :func:`tick` (checked: C-ordered,
    of the dtypes and shapes :func:`tick` reads) and its flag ``estimated``. The caller must
    keep the arrays alive and never replace them (write into them) while it uses ``refs``."""
    n, nv = kin.shape[0], ts.shape[0]
    shapes = (
        (table, (n, 3), np.int64),
        (kin, (n, KIN_WIDTH), np.float64),
        (links, (n + 1, LINK_WIDTH), np.float64),
        (dyn, (n + 1, DYN_WIDTH), np.float64),
        (law, (nv, LAW_WIDTH), np.float64),
        (ts, (nv,), np.float64),
        (out, (OUT_ROWS, nv), np.float64),
        (rates, (RATE_ROWS, nv), np.float64),
    )
    for array, shape, dtype in shapes:
        if array.shape != shape or array.dtype != dtype or not array.flags.c_contiguous:
            raise ValueError(f"tick array of shape {shape} and dtype {dtype} expected")
    addresses = [a.ctypes.data for a, _, _ in shapes]
    return np.array([n, nv, nq, int(estimated), *addresses], dtype=np.int64)
