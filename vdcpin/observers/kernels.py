r"""Compiled arithmetic of the EKF observers (numba), over work arrays allocated once.

Pinocchio computes the ABA derivatives; these kernels do everything else of one filter update:
the model's rates and Jacobians from Pinocchio's outputs, the two stages of the Nyström step
(:mod:`vdcpin.observers.discretization`), the covariance propagation :math:`F P F^T` in the
step's factored form, the process noise, and the correction (a Cholesky downdate, see
:mod:`vdcpin.observers.ekf`). They are compiled once and cached on disk.

State blocks (``nv`` entries each): 0 link position (:math:`\theta` direct, :math:`\tau`
indirect), 1 its rate (:math:`\dot q` or :math:`\dot\tau`), 2 :math:`\phi`, 3 :math:`\dot\phi`.
Blocks 0 and 2 are positions, 1 and 3 their velocities; the rates of the velocity blocks are
:math:`g = [g_l; g_m]`, link and motor.

Jacobians in factored form: the Jacobian of an ``nv``-block with respect to the state is

.. math::

    \sum_j \mathrm{diag}(s_j)\, E_j + \sum_r \mathrm{diag}(e_r)\, D_r

with :math:`E_j` the selection of state block :math:`j` and :math:`D_r` (``nv`` x ``4 nv``)
dense. Only the link rate :math:`g_l` has a dense Jacobian :math:`W = \partial g_l/\partial x`
(from the ABA derivatives); the motor rate is diagonal,
:math:`\partial g_m/\partial x = [\mathrm{diag}(c_0), \dots, \mathrm{diag}(c_3)]`. A step's
:math:`F = S + E D` then has the two dense factors :math:`D_0 = W(x)` and
:math:`D_1 = \partial g_l(x_2)/\partial x`, and :math:`F P F^T` costs :math:`O(n^2\,n_v)`
instead of :math:`O(n^3)`. The correction exploits that the measurement selects the last
``m = 2 nv`` states.

Work arrays (see :data:`VEC_ROWS`, :data:`MAT_UNITS`): ``vec`` (rows of ``nv``), ``mat`` (rows
of ``n = 4 nv`` padded, in units of ``nv`` rows), ``qs`` (2, nq) the configurations given to
Pinocchio, ``layout`` (2, nv) integers: where joint :math:`j`'s coordinate sits in :math:`q`
and whether the joint is continuous (it stores :math:`(\cos\theta, \sin\theta)`).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..addresses import address
from ..compilation import cache_by_content

cache_by_content(__file__)  # before the first kernel: numba picks its cache when decorating

DIRECT, INDIRECT = 0, 1

# the Nyström step's coefficients (discretization.py): stage node, stage position weight,
# position weights, velocity weights
C2, A21 = 2.0 / 3.0, 2.0 / 9.0
BETA1, BETA2 = 0.25, 0.25
GAMMA1, GAMMA2 = 0.25, 0.75

# rows of ``vec``
K_, J_INV, FRICTION, DAMPING = 0, 1, 2, 3  # the model's parameters
CM = 4  # 4 rows: motor rate Jacobian, d g_m / d x_j = diag(c_j)
BL, BM = 8, 9  # d g_l / d u = diag(bl) (plus the dense part through x), d g_m / d u = diag(bm)
X, X2, XN = 10, 14, 18  # 4 rows each: state, stage point, next state
G1, G2 = 22, 24  # 2 rows each: rates [g_l; g_m] at the state and at the stage point
LINK, LINK2 = 26, 30  # 4 rows each: theta, v, tau, dtau at the state and at the stage point
TJ, TJ2 = 34, 35  # joint torque tau - D v given to ABA, at the state and at the stage point
S = 36  # 16 rows: s[4 i + j], block i of the step's F on state block j
E = 52  # 8 rows: e[2 i + r], block i of F on dense factor r
S2 = 60  # 16 rows: the stage point's Jacobian, diagonal part
E2 = 76  # 4 rows: the stage point's Jacobian on D_0
SM2, EM2 = 80, 84  # 4 + 1 rows: d g_m(x_2) / d x in factored form
DU2 = 85  # 4 rows: d x_2 / d u (diagonal)
GU2M = 89  # d g_m(x_2) / d u (diagonal)
SIGMA2 = 90  # variances of the torque noise
NU = 91  # 2 rows: the whitened innovation C^-1 (y - x_b)
STEP = 93  # [h, 0, ...]: the step length
VEC_ROWS = 94

# entries of ``refs``, the integers :func:`fast_stage` and :func:`fast_update` take: the model's
# kind, whether there is torque noise, nv, nq, the columns of ``mat``, the addresses of the work
# arrays ``vec``, ``mat``, ``qs`` (float64) and ``layout`` (int64), then those of Pinocchio's
# outputs (float64, nv x nv or nv) at the state (1: dq, dv, Minv, ddq) and at the stage point
# (2); all C-ordered
KIND, TORQUE_NOISE, NV, NQ, WIDTH, VEC, MAT, QS, LAYOUT = range(9)
DQ1, DV1, MINV1, A1, DQ2, DV2, MINV2, A2 = range(9, 17)
REFS = 17

# row offsets of ``mat``, in units of nv rows (n = 4 nv columns, padded)
P_, QD, FP = 0, 4, 8  # covariance, process noise, F P
DC, Y_, YT = 12, 14, 16  # dense factors [D_0; D_1], Y = D P, Y^T (n x m)
ZT = 20  # F P D^T (n x m), then the correction's P H^T C^-T
W2, MX, GU2 = 24, 25, 26  # stage-2 link Jacobian, W_2 on the stage's D_0 part, d g_l(x_2)/du
GS, GA = 27, 31  # the step's d x_next / d u and its accumulation over substeps (n x nv)
SIN, CHOL, RD, CY = 35, 37, 39, 41  # S, its Cholesky factor C, R_d, D P D^T
MAT_UNITS = 43

FAST = {"reassoc", "contract", "nsz", "arcp"}  # vectorised sums; no finite-math assumptions
#: Options of the kernels of one update's chain (fast_update, update, advance, step) and of the
#: address helpers: inlined into their caller in numba's IR, so that LLVM optimises the chain
#: once instead of once a level (a caller's module holds its callees' code: 31 s of CPU to
#: compile the EKF instead of 23 s), and a helper called with constant arguments is not
#: compiled anew for each constant.
_INLINED = {"cache": True, "error_model": "numpy", "inline": "always"}
# status of an update: done, a measurement not finite, S not positive definite, a torque not
# finite
OK, NOT_FINITE, NOT_POSITIVE, TORQUE_NOT_FINITE = 0, 1, 2, 3


@nb.njit(cache=True, error_model="numpy")
def coefficients(kind, vec) -> None:
    """The constant rows: motor rate Jacobian ``c`` and input coefficients ``bl``, ``bm``.

    Direct: :math:`g_m = J^{-1}(u - f\\dot\\phi - K(\\phi - \\theta))`, so
    :math:`c = [J^{-1}K, 0, -J^{-1}K, -J^{-1}f]`, :math:`b_l = 0`. Indirect:
    :math:`g_m = J^{-1}(u - f\\dot\\phi - \\tau)`, :math:`c = [-J^{-1}, 0, 0, -J^{-1}f]`, and
    :math:`g_l = K(g_m - \\ddot q)` gives :math:`b_l = K J^{-1}`. Both: :math:`b_m = J^{-1}`.
    """
    nv = vec.shape[1]
    for j in range(nv):
        K, J_inv, f = vec[K_, j], vec[J_INV, j], vec[FRICTION, j]
        direct = kind == DIRECT
        vec[CM, j] = J_inv * K if direct else -J_inv
        vec[CM + 1, j] = 0.0
        vec[CM + 2, j] = -J_inv * K if direct else 0.0
        vec[CM + 3, j] = -J_inv * f
        vec[BL, j] = 0.0 if direct else K * J_inv
        vec[BM, j] = J_inv


@nb.njit(cache=True, error_model="numpy")
def link_state(kind, x, vec, out) -> None:
    """``out`` rows :math:`\\theta, \\dot q, \\tau, \\dot\\tau` of the state ``x`` (4, nv), by
    :math:`\\tau = K(\\phi - \\theta)` (eq. 17)."""
    for j in range(x.shape[1]):
        K = vec[K_, j]
        if kind == DIRECT:
            theta, v = x[0, j], x[1, j]
            tau, dtau = K * (x[2, j] - theta), K * (x[3, j] - v)
        else:
            tau, dtau = x[0, j], x[1, j]
            theta, v = x[2, j] - tau / K, x[3, j] - dtau / K
        out[0, j], out[1, j], out[2, j], out[3, j] = theta, v, tau, dtau


@nb.njit(cache=True, error_model="numpy")
def configuration(theta, layout, q) -> None:
    """``q = integrate(neutral, theta)`` for revolute, prismatic and continuous joints."""
    for j in range(theta.size):
        i = layout[0, j]
        if layout[1, j]:
            q[i], q[i + 1] = math.cos(theta[j]), math.sin(theta[j])
        else:
            q[i] = theta[j]


@nb.njit(cache=True, error_model="numpy")
def aba_inputs(kind, x, vec, layout, link, q, joint_torque) -> None:
    """Link state of ``x`` into ``link`` and ABA's inputs: ``q``, :math:`\\dot q` (``link[1]``)
    and the joint torque :math:`\\tau - D\\dot q`."""
    link_state(kind, x, vec, link)
    configuration(link[0], layout, q)
    for j in range(x.shape[1]):
        joint_torque[j] = link[2, j] - vec[DAMPING, j] * link[1, j]


@nb.njit(cache=True, error_model="numpy")
def rates(kind, x, u, a, vec, link, g) -> None:
    """Rates of the velocity blocks: :math:`g_m = \\ddot\\phi = J^{-1}(u - f\\dot\\phi - \\tau)`,
    :math:`g_l = \\ddot q = a` (direct) or :math:`\\ddot\\tau = K(\\ddot\\phi - a)` (indirect),
    with ``a`` ABA's link acceleration."""
    for j in range(x.shape[1]):
        ddphi = vec[J_INV, j] * (u[j] - vec[FRICTION, j] * x[3, j] - link[2, j])
        g[1, j] = ddphi
        g[0, j] = a[j] if kind == DIRECT else vec[K_, j] * (ddphi - a[j])


@nb.njit(cache=True, error_model="numpy")
def link_jacobian(kind, dq, dv, minv, vec, W) -> None:
    """:math:`W = \\partial g_l/\\partial x` (nv x 4 nv) from ABA's derivatives.

    With :math:`a_v = \\partial\\ddot q/\\partial\\dot q - M^{-1}D` (the joint torque is
    :math:`\\tau - D\\dot q`). Direct (eq. 28): :math:`[a_q - M^{-1}K, a_v, M^{-1}K, 0]`.
    Indirect, through :math:`\\theta = \\phi - \\tau/K`, :math:`\\dot q = \\dot\\phi -
    \\dot\\tau/K`: :math:`K(\\partial g_m/\\partial x - [M^{-1} - a_q K^{-1}, -a_v K^{-1}, a_q,
    a_v])`.
    """
    nv = dq.shape[0]
    for i in range(nv):
        Ki = vec[K_, i]
        for k in range(nv):
            Kk, m = vec[K_, k], minv[i, k]
            a_q, a_v = dq[i, k], dv[i, k] - m * vec[DAMPING, k]
            if kind == DIRECT:
                W[i, k] = a_q - m * Kk
                W[i, nv + k] = a_v
                W[i, 2 * nv + k] = m * Kk
                W[i, 3 * nv + k] = 0.0
            else:
                W[i, k] = -Ki * (m - a_q / Kk)
                W[i, nv + k] = Ki * a_v / Kk
                W[i, 2 * nv + k] = -Ki * a_q
                W[i, 3 * nv + k] = -Ki * a_v
        if kind == INDIRECT:  # the motor acceleration's diagonal part
            W[i, i] -= Ki * vec[J_INV, i]
            W[i, 3 * nv + i] -= Ki * vec[J_INV, i] * vec[FRICTION, i]


@nb.njit(cache=True, error_model="numpy")
def finite(y) -> bool:
    """Whether every entry of ``y`` is finite."""
    for value in y:
        if not math.isfinite(value):
            return False
    return True


@nb.njit(cache=True, error_model="numpy")
def stage(kind, h, u, a1, vec, qs, layout) -> None:
    """The Nyström stage point from the state and ABA's acceleration ``a1`` there:
    :math:`p_2 = p + c_2 h w + a_{21} h^2 g_1`, :math:`w_2 = w + c_2 h g_1`, and ABA's inputs
    at it."""
    x, x2, g1 = vec[X : X + 4], vec[X2 : X2 + 4], vec[G1 : G1 + 2]
    rates(kind, x, u, a1, vec, vec[LINK : LINK + 4], g1)
    for j in range(x.shape[1]):
        for p in (0, 2):
            g = g1[p // 2, j]
            x2[p, j] = x[p, j] + C2 * h * x[p + 1, j] + A21 * h * h * g
            x2[p + 1, j] = x[p + 1, j] + C2 * h * g
    aba_inputs(kind, x2, vec, layout, vec[LINK2 : LINK2 + 4], qs[1], vec[TJ2])


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def multiply_add(A, B, out, rows, cols) -> None:
    """``out += A B`` over ``rows`` x ``cols`` (``A``: ``rows`` square), in a function of its
    own for the compiler's sake (see :func:`whiten`)."""
    for i in range(rows):
        for k in range(rows):
            a = A[i, k]
            for col in range(cols):
                out[i, col] += a * B[k, col]


@nb.njit(**_INLINED)
def step(kind, h, u, vec, mat, dq1, dv1, minv1, a2, dq2, dv2, minv2) -> None:
    """The step's next state ``XN``, its Jacobian in factored form (``S``, ``E``, ``DC``) and
    its input Jacobian ``GS``, from ABA's derivatives at the state (1) and stage point (2).

    With :math:`D_0 = W(x)`, the stage point's Jacobian is
    :math:`\\partial p_2 = [I, c_2 h I] + a_{21} h^2 \\partial g_1`,
    :math:`\\partial w_2 = I + c_2 h\\,\\partial g_1`; then
    :math:`D_1 = \\partial g_l(x_2)/\\partial x = W(x_2)\\,\\partial x_2` and

    .. math::

        \\partial p_+ = [I, hI] + h^2(\\beta_1 \\partial g_1 + \\beta_2 \\partial g_2), \\quad
        \\partial w_+ = I + h(\\gamma_1 \\partial g_1 + \\gamma_2 \\partial g_2)

    and likewise for :math:`u`.
    """
    nv = vec.shape[1]
    n = 4 * nv
    x, x2, xn = vec[X : X + 4], vec[X2 : X2 + 4], vec[XN : XN + 4]
    g1, g2 = vec[G1 : G1 + 2], vec[G2 : G2 + 2]
    cm, s, e = vec[CM : CM + 4], vec[S : S + 16], vec[E : E + 8]
    s2, e2, sm2, du2 = vec[S2 : S2 + 16], vec[E2 : E2 + 4], vec[SM2 : SM2 + 4], vec[DU2 : DU2 + 4]
    em2, gu2m, bl, bm = vec[EM2], vec[GU2M], vec[BL], vec[BM]
    D0, D1 = mat[DC * nv : (DC + 1) * nv], mat[(DC + 1) * nv : (DC + 2) * nv]
    w2, mx, gu2 = mat[W2 * nv : (W2 + 1) * nv], mat[MX * nv : (MX + 1) * nv], mat[GU2 * nv :]
    G = mat[GS * nv : (GS + 4) * nv]
    rates(kind, x2, u, a2, vec, vec[LINK2 : LINK2 + 4], g2)
    link_jacobian(kind, dq1, dv1, minv1, vec, D0)
    link_jacobian(kind, dq2, dv2, minv2, vec, w2)
    ch, ah2 = C2 * h, A21 * h * h
    for k in range(nv):
        for p in (0, 2):  # the next state
            r = p // 2
            xn[p, k] = x[p, k] + h * x[p + 1, k] + h * h * (BETA1 * g1[r, k] + BETA2 * g2[r, k])
            xn[p + 1, k] = x[p + 1, k] + h * (GAMMA1 * g1[r, k] + GAMMA2 * g2[r, k])
        for j in range(4):  # the stage point's Jacobian: link rows on D_0, motor rows diagonal
            s2[j, k] = 1.0 if j == 0 else (ch if j == 1 else 0.0)
            s2[4 + j, k] = 1.0 if j == 1 else 0.0
            s2[8 + j, k] = (1.0 if j == 2 else (ch if j == 3 else 0.0)) + ah2 * cm[j, k]
            s2[12 + j, k] = (1.0 if j == 3 else 0.0) + ch * cm[j, k]
        e2[0, k], e2[1, k], e2[2, k], e2[3, k] = ah2, ch, 0.0, 0.0
        du2[0, k], du2[1, k] = ah2 * bl[k], ch * bl[k]
        du2[2, k], du2[3, k] = ah2 * bm[k], ch * bm[k]
        em2[k], gu2m[k] = 0.0, bm[k]
        for j in range(4):  # d g_m(x_2): diag(c) times the stage point's Jacobian
            sm2[j, k] = 0.0
            for b in range(4):
                sm2[j, k] += cm[b, k] * s2[4 * b + j, k]
        for b in range(4):
            em2[k] += cm[b, k] * e2[b, k]
            gu2m[k] += cm[b, k] * du2[b, k]
    for i in range(nv):  # D_1 = W_2 (diagonal part) + (W_2 on e_2) D_0, and d g_l(x_2) / d u
        for k in range(nv):
            acc, du = 0.0, 0.0
            for b in range(4):
                acc += w2[i, b * nv + k] * e2[b, k]
                du += w2[i, b * nv + k] * du2[b, k]
            mx[i, k] = acc
            gu2[i, k] = du + (bl[i] if i == k else 0.0)
        for j in range(4):
            for k in range(nv):
                acc = 0.0
                for b in range(4):
                    acc += w2[i, b * nv + k] * s2[4 * b + j, k]
                D1[i, j * nv + k] = acc
    multiply_add(mx, D0, D1, nv, n)
    hh = h * h
    for k in range(nv):  # the step's F = S + E [D_0; D_1]
        for j in range(4):
            s[j, k] = 1.0 if j == 0 else (h if j == 1 else 0.0)
            s[4 + j, k] = 1.0 if j == 1 else 0.0
            motor = BETA1 * cm[j, k] + BETA2 * sm2[j, k]
            s[8 + j, k] = (1.0 if j == 2 else (h if j == 3 else 0.0)) + hh * motor
            s[12 + j, k] = (1.0 if j == 3 else 0.0) + h * (GAMMA1 * cm[j, k] + GAMMA2 * sm2[j, k])
        e[0, k], e[1, k] = hh * BETA1, hh * BETA2
        e[2, k], e[3, k] = h * GAMMA1, h * GAMMA2
        e[4, k], e[5, k] = hh * BETA2 * em2[k], 0.0
        e[6, k], e[7, k] = h * GAMMA2 * em2[k], 0.0
    for row in range(n):  # G = d x_next / d u: dense link rows, diagonal motor rows
        for col in range(nv):
            G[row, col] = 0.0
    for i in range(nv):
        for k in range(nv):
            G[i, k] = hh * BETA2 * gu2[i, k]
            G[nv + i, k] = h * GAMMA2 * gu2[i, k]
        G[i, i] += hh * BETA1 * bl[i]
        G[nv + i, i] += h * GAMMA1 * bl[i]
        G[2 * nv + i, i] = hh * (BETA1 * bm[i] + BETA2 * gu2m[i])
        G[3 * nv + i, i] = h * (GAMMA1 * bm[i] + GAMMA2 * gu2m[i])


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def whiten(P, Ch, Zt, m, width) -> None:
    """``Zt = C^{-1} H P``, the transpose of :math:`Z = P H^T C^{-T}`, by forward substitution
    with the lower Cholesky factor ``Ch``, over ``width`` columns.

    (Hot loops in small functions of their own, over whole contiguous rows: the compiler
    vectorises them far better than inside the correction kernel.)
    """
    for r in range(m):
        for c in range(width):
            Zt[r, c] = P[m + r, c]
        for k in range(r):
            coefficient = Ch[r, k]
            for c in range(width):
                Zt[r, c] -= coefficient * Zt[k, c]
        inverse = 1.0 / Ch[r, r]
        for c in range(width):
            Zt[r, c] *= inverse


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def downdate(P, Zt, n, m, width) -> None:
    """``P -= Zt^T Zt`` over ``width`` columns, four rows at a time (``n`` a multiple of 4),
    upper triangle mirrored (the update is symmetric anyway: the same products in the same
    order)."""
    for a in range(0, n, 4):
        for r in range(m):
            z0, z1, z2, z3 = Zt[r, a], Zt[r, a + 1], Zt[r, a + 2], Zt[r, a + 3]
            for c in range(width):
                t = Zt[r, c]
                P[a, c] -= z0 * t
                P[a + 1, c] -= z1 * t
                P[a + 2, c] -= z2 * t
                P[a + 3, c] -= z3 * t
    mirror(P, n)


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def combine(vec, M, Y, out, cols) -> None:
    """``out = S M + E Y`` (first ``cols`` columns): the factored :math:`F` applied to ``M``
    given :math:`Y = D M`.

    (Sums written out so that the loop over columns vectorises; whole-row arguments, not
    column slices, keep the arrays contiguous for the compiler.)
    """
    nv = vec.shape[1]
    s, e = vec[S : S + 16], vec[E : E + 8]
    for i in range(4):
        for k in range(nv):
            s0, s1, s2, s3 = s[4 * i, k], s[4 * i + 1, k], s[4 * i + 2, k], s[4 * i + 3, k]
            e0, e1 = e[2 * i, k], e[2 * i + 1, k]
            row = i * nv + k
            for c in range(cols):
                out[row, c] = (
                    s0 * M[k, c]
                    + s1 * M[nv + k, c]
                    + s2 * M[2 * nv + k, c]
                    + s3 * M[3 * nv + k, c]
                    + e0 * Y[k, c]
                    + e1 * Y[nv + k, c]
                )


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def left_multiply(vec, mat, M, out) -> None:
    """``out = F M`` with the step's factored :math:`F = S + E D`, for any ``M`` of n rows."""
    nv = vec.shape[1]
    Dc, Y = mat[DC * nv : (DC + 2) * nv], mat[Y_ * nv : (Y_ + 2) * nv]
    for r in range(2 * nv):
        for c in range(M.shape[1]):
            acc = 0.0
            for a in range(4 * nv):
                acc += Dc[r, a] * M[a, c]
            Y[r, c] = acc
    combine(vec, M, Y, out, M.shape[1])


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def factor_products(Dc, P, Y, Yt, C, m, n, width) -> None:
    """:math:`Y = D P` (and :math:`Y^T`), :math:`C = Y D^T`, over rows padded to ``width``."""
    for r in range(0, m, 2):  # two rows at a time: each row of P loaded once for both
        for a in range(n):
            acc0, acc1 = 0.0, 0.0
            for c in range(width):
                acc0 += Dc[r, c] * P[a, c]
                acc1 += Dc[r + 1, c] * P[a, c]
            Y[r, a], Y[r + 1, a] = acc0, acc1
            Yt[a, r], Yt[a, r + 1] = acc0, acc1
    for r in range(m):  # symmetric
        for q in range(r, m):
            acc = 0.0
            for a in range(width):
                acc += Y[r, a] * Dc[q, a]
            C[r, q] = acc
            C[q, r] = acc


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def congruence(vec, mat) -> None:
    """:math:`P \\leftarrow F P F^T` with :math:`F = S + E D`, in place and exactly symmetric.

    .. math::

        Y = D P, \\quad C = Y D^T, \\quad X = F P = S P + E Y, \\quad
        Z = F P D^T = S Y^T + E C, \\quad F P F^T = F X^T = S X^T + E Z^T

    (:math:`P` symmetric: the products are dot products of rows; the last one combines rows of
    the transposes :math:`X^T`, :math:`Z^T`, whole contiguous rows for the compiler.)
    """
    nv = vec.shape[1]
    n, m = 4 * nv, 2 * nv
    P, X_ = mat[P_ * nv : (P_ + 4) * nv], mat[FP * nv : (FP + 4) * nv]
    Dc, Y = mat[DC * nv : (DC + 2) * nv], mat[Y_ * nv : (Y_ + 2) * nv]
    Yt, Z, C = mat[YT * nv : (YT + 4) * nv], mat[ZT * nv : (ZT + 4) * nv], mat[CY * nv :]
    width = mat.shape[1]  # n padded with zero columns: whole vector iterations
    factor_products(Dc, P, Y, Yt, C, m, n, width)
    combine(vec, P, Y, X_, width)
    combine(vec, Yt, C, Z, m)
    # X^T over Y^T and Z^T over Y (both free now; their padded columns stay zero)
    transpose(X_, Yt, n, n)
    transpose(Z, Y, n, m)
    combine(vec, Yt, Y, P, width)
    mirror(P, n)


@nb.njit(cache=True, error_model="numpy")
def transpose(A, out, rows, cols) -> None:
    """``out[:cols, :rows] = A[:rows, :cols].T``."""
    for a in range(rows):
        for c in range(cols):
            out[c, a] = A[a, c]


@nb.njit(cache=True, error_model="numpy")
def mirror(P, n) -> None:
    """The upper triangle of ``P`` into the lower."""
    for a in range(n):
        for c in range(a + 1, n):
            P[c, a] = P[a, c]


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def add_noise(vec, mat, torque_noise) -> None:
    """:math:`P \\mathrel{+}= Q_d + G \\Sigma_u G^T` (the torque term if ``torque_noise``)."""
    nv = vec.shape[1]
    n = 4 * nv
    P, Q = mat[P_ * nv : (P_ + 4) * nv], mat[QD * nv : (QD + 4) * nv]
    G, sigma2 = mat[GA * nv : (GA + 4) * nv], vec[SIGMA2]
    for a in range(n):
        for b in range(a, n):
            acc = Q[a, b]
            if torque_noise:
                for k in range(nv):
                    acc += G[a, k] * sigma2[k] * G[b, k]
            P[a, b] += acc
            if b != a:
                P[b, a] = P[a, b]


@nb.njit(**_INLINED)
def advance(kind, h, first, u, vec, mat, qs, layout, dq1, dv1, minv1, a2, dq2, dv2, minv2):
    """One Nyström step of state and covariance (no noise), ``G`` accumulated over substeps,
    then ABA's inputs at the new state."""
    nv = vec.shape[1]
    step(kind, h, u, vec, mat, dq1, dv1, minv1, a2, dq2, dv2, minv2)
    G, Gacc = mat[GS * nv : (GS + 4) * nv], mat[GA * nv : (GA + 4) * nv]
    if first:
        Gacc[:, :nv] = G[:, :nv]
    else:  # G <- F G + G_step
        work = mat[FP * nv : (FP + 4) * nv]
        left_multiply(vec, mat, Gacc[:, :nv], work[:, :nv])
        for a in range(4 * nv):
            for k in range(nv):
                Gacc[a, k] = work[a, k] + G[a, k]
    congruence(vec, mat)
    vec[X : X + 4] = vec[XN : XN + 4]
    aba_inputs(kind, vec[X : X + 4], vec, layout, vec[LINK : LINK + 4], qs[0], vec[TJ])


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def correct(kind, y, vec, mat, qs, layout) -> int:
    """The correction with the measurement :math:`y = [\\phi; \\dot\\phi] = H x`, then ABA's
    inputs at the estimate.

    :math:`H` selects the last ``m = 2 nv`` states (``b``). With the Cholesky factor
    :math:`S = P_{bb} + R_d = C C^T` and :math:`Z = P_{:b} C^{-T}`:

    .. math::

        L = P_{:b} S^{-1} = Z C^{-1}, \\quad \\hat x = x + Z\\,C^{-1}(y - x_b), \\quad
        P - L S L^T = P - Z Z^T

    The covariance is a symmetric rank-``m`` downdate, symmetric by construction. (The Joseph
    form :math:`(I - LH) P (I - LH)^T + L R_d L^T` costs twice as much again; with the
    optimal gain it differs from this only by rounding, which matters when :math:`P_{bb}` is
    below :math:`\\epsilon |P|`.) Returns :data:`NOT_POSITIVE` if :math:`S` is not positive
    definite (nothing changed then), else :data:`OK`.
    """
    nv = vec.shape[1]
    n, m = 4 * nv, 2 * nv
    P, R, Z = mat[P_ * nv : (P_ + 4) * nv], mat[RD * nv :], mat[ZT * nv : (ZT + 4) * nv]
    Sm, Ch = mat[SIN * nv :], mat[CHOL * nv :]
    x, nu = vec[X : X + 4].reshape(n), vec[NU : NU + 2].reshape(m)
    for r in range(m):
        for c in range(m):
            Sm[r, c] = P[m + r, m + c] + R[r, c]
    for j in range(m):  # Cholesky S = C C^T, C lower
        for i in range(j, m):
            acc = Sm[i, j]
            for k in range(j):
                acc -= Ch[i, k] * Ch[j, k]
            if i == j:
                if not acc > 0.0:
                    return NOT_POSITIVE
                Ch[j, j] = math.sqrt(acc)
            else:
                Ch[i, j] = acc / Ch[j, j]
    for r in range(m):  # w = C^{-1} (y - x_b), forward substitution
        acc = y[r] - x[m + r]
        for k in range(r):
            acc -= Ch[r, k] * nu[k]
        nu[r] = acc / Ch[r, r]
    width = mat.shape[1]  # n padded with zero columns: whole vector iterations
    whiten(P, Ch, Z, m, width)  # Z^T (m x n) in the first m rows of Z's place
    for a in range(n):
        x[a] += Z[0, a] * nu[0]
    for r in range(1, m):
        for a in range(n):
            x[a] += Z[r, a] * nu[r]
    downdate(P, Z, n, m, width)
    aba_inputs(kind, vec[X : X + 4], vec, layout, vec[LINK : LINK + 4], qs[0], vec[TJ])
    return OK


@nb.njit(**_INLINED)
def update(
    kind, h, first, torque_noise, u, y, vec, mat, qs, layout, dq1, dv1, minv1, a2, dq2, dv2, minv2
) -> int:
    """The last substep of the prediction, the process noise and the correction: the rest of
    one filter update after the stages (ABA's outputs as in :func:`advance`). Checks ``y`` and
    ``u`` first: :data:`NOT_FINITE` or :data:`TORQUE_NOT_FINITE` leaves the state as it was
    (the stages wrote only their own work rows)."""
    if not finite(y):
        return NOT_FINITE
    if not finite(u):
        return TORQUE_NOT_FINITE
    advance(kind, h, first, u, vec, mat, qs, layout, dq1, dv1, minv1, a2, dq2, dv2, minv2)
    add_noise(vec, mat, torque_noise)
    return correct(kind, y, vec, mat, qs, layout)


@nb.njit(**_INLINED)
def _matrix(refs, entry, rows, cols):
    return nb.carray(address(refs[entry]), (rows, cols), np.float64)


@nb.njit(**_INLINED)
def _vector(refs, entry, size):
    return nb.carray(address(refs[entry]), size, np.float64)


@nb.njit(**_INLINED)
def _work(refs):
    """``vec``, ``qs`` and ``layout`` of ``refs``."""
    nv = refs[NV]
    vec = _matrix(refs, VEC, VEC_ROWS, nv)
    qs = _matrix(refs, QS, 2, refs[NQ])
    layout = nb.carray(address(refs[LAYOUT]), (2, nv), np.int64)
    return nv, vec, qs, layout


@nb.njit(cache=True, error_model="numpy")
def fast_stage(u, refs) -> None:
    """:func:`stage` with everything but the torque from ``refs``: fewer arguments, a cheaper
    call (numba checks the type of each argument, about 50 ns an array)."""
    nv, vec, qs, layout = _work(refs)
    stage(refs[KIND], vec[STEP, 0], u, _vector(refs, A1, nv), vec, qs, layout)


@nb.njit(cache=True, error_model="numpy")
def fast_update(u, y, refs) -> int:
    """:func:`update` of a single-step period with everything but the torque and the
    measurement from ``refs`` (by address: the caller keeps the arrays and Pinocchio's ``Data``
    alive and in place)."""
    nv, vec, qs, layout = _work(refs)
    mat = _matrix(refs, MAT, MAT_UNITS * nv, refs[WIDTH])
    return update(
        refs[KIND], vec[STEP, 0], True, refs[TORQUE_NOISE] != 0, u, y, vec, mat, qs, layout,
        _matrix(refs, DQ1, nv, nv), _matrix(refs, DV1, nv, nv), _matrix(refs, MINV1, nv, nv),
        _vector(refs, A2, nv),
        _matrix(refs, DQ2, nv, nv), _matrix(refs, DV2, nv, nv), _matrix(refs, MINV2, nv, nv),
    )  # fmt: skip


def _aligned_zeros(rows: int, cols: int) -> np.ndarray:
    """A zeroed C-ordered ``rows`` x ``cols`` array starting on a 64-byte boundary (a cache
    line: whole-row vector loads never straddle two when a row is a multiple of 64 bytes)."""
    buffer = np.zeros(rows * cols + 8)
    start = (-buffer.ctypes.data % 64) // 8
    return buffer[start : start + rows * cols].reshape(rows, cols)


def work_arrays(nv: int, nq: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Zeroed ``vec``, ``mat`` and ``qs`` for ``nv`` joints and ``nq`` configuration entries.

    ``mat`` has ``4 nv`` columns rounded up to a multiple of 8 (64 bytes, and ``mat`` starts on
    a cache line): the kernels keep the extra ones zero, so row operations and dot products
    may run over them in whole vector iterations.
    """
    return (
        np.zeros((VEC_ROWS, nv)),
        _aligned_zeros(MAT_UNITS * nv, 8 * ((4 * nv + 7) // 8)),
        np.zeros((2, nq)),
    )
