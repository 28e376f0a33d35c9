r"""Per-joint arithmetic of the flexible-joint plant, compiled with numba.

Pinocchio computes the link accelerations (ABA); these kernels do everything else of one
Runge-Kutta stage in one call over arrays allocated once: the spring torque, the motor
acceleration, the stage slopes, the next stage's state on the configuration manifold, and the
new state with its divergence check (and, for the error-controlled steps, the error estimate).
One tableau serves both of the plant's integrators: classical RK4 (:data:`PAIR_A`), whose
error-controlled steps add a fifth stage at the new state (:data:`PAIR_E`). They are compiled
once and cached on disk.

A step's kernels take the plant's two work arrays whole, ``w`` (``W_ROWS``, nv) and ``qs``
(``Q_ROWS``, nq), and slice them into the arrays below themselves: numba's dispatch costs per
argument. Rows of ``w``: ``y`` from ``W_Y``, ``torque`` from ``W_TORQUE``, ``params`` from
``W_PARAMS``, work space at ``W_SCRATCH``, the sane bounds of each joint's speed and deflection
at ``W_BOUNDS`` and ``W_BOUNDS + 1``, the step length at ``W_STEP``, the stages' ``slopes``
from ``W_PAIR_SLOPES``, the state of the stage to come from ``W_PAIR_STAGE``, the link
acceleration at the state at ``W_ACC`` and the tolerance at ``W_TOL``; rows of ``qs``: the
configuration ``Q`` and the stage's from ``Q_PAIR_STAGE``.

The plant calls them through :func:`pair_begin`, :func:`pair_next`, :func:`pair_error` and
:func:`pair_accept`, which take the work arrays, ``layout`` and Pinocchio's ``data.ddq`` by
address (``refs``, see :data:`REFS`): one to four arguments a call instead of six.

Arrays (``nv`` joints, ``nq`` configuration entries):

- ``params`` (5, nv): stiffness :math:`K`, link damping :math:`D`, motor friction :math:`f`,
  inverse motor inertia :math:`J^{-1}`, torque limit.
- ``layout`` (2, nv), integers: where joint :math:`j`'s coordinate sits in :math:`q`, and
  whether the joint is continuous (it then stores :math:`(\cos\theta, \sin\theta)` there).
- ``y`` (3, nv): :math:`\dot q`, :math:`\phi`, :math:`\dot\phi`.
- ``torque`` (3, nv): the spring torque :math:`K\delta`, the joint torque :math:`K\delta - D\dot q`
  given to ABA, and the applied motor torque :math:`u + u_d`.
- ``slopes`` (5, 4, nv): per stage, the rates of :math:`q` (tangent), :math:`\dot q`,
  :math:`\phi`, :math:`\dot\phi`.

Integration on the manifold is what ``pinocchio.integrate`` does for these joints: addition, or
a rotation of :math:`(\cos, \sin)` by the increment (the exponential map of SO(2)).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .addresses import address
from .compilation import cache_by_content

cache_by_content(__file__)  # before the first kernel: numba picks its cache when decorating

K_, D_, F_, J_INV, LIMIT = 0, 1, 2, 3, 4  # rows of params
V, PHI, DPHI = 0, 1, 2  # rows of y
SPRING, JOINT, U = 0, 1, 2  # rows of torque
# y and torque adjacent: the state and its spring torque are one block of 4 rows for a log
W_Y, W_TORQUE, W_PARAMS, W_SCRATCH, W_BOUNDS = 0, 3, 6, 11, 12
W_STEP = 14  # [h, ...]: the step length, which :func:`pair_begin` stores for the stages
# the slopes of the five stages (5 x 4 rows), the state of the stage to come (3 rows: v, phi,
# dphi), the link acceleration at the state (the first stage, kept across a rejected step),
# and the error tolerance (first entry) with the joint of the last step's worst error (second)
W_PAIR_SLOPES, W_PAIR_STAGE, W_ACC, W_TOL = 15, 35, 38, 39
W_ROWS = 40
Q, Q_PAIR_STAGE, Q_ROWS = 0, 1, 2
# The tableau of both integrators: classical RK4, with a fifth stage at the new state,
# first same as last (the next step's first stage: four ABA calls a step, as RK4), whose
# weights (1/6, 1/3, 1/3, 0, 1/6) make a third-order solution (they meet the four order
# conditions of order 3); the difference of the two is the error estimate, h (k_3 - k_4) / 6.
# Row i of PAIR_A gives stage i + 1 from stages 0..i; its last row is RK4's solution.
PAIR_A = np.array(
    [
        [0.5, 0.0, 0.0, 0.0],
        [0.0, 0.5, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
        [1 / 6, 1 / 3, 1 / 3, 1 / 6],
    ]
)
PAIR_E = np.array([0.0, 0.0, 0.0, 1 / 6, -1 / 6])
PAIR_STAGES = 5
PAIR_ORDER = 3  # of the error estimate's lower solution: the step adapts with 1 / (order + 1)
# entries of ``refs``, the integers the step kernels take: nv, nq, then the
# addresses of ``w``, ``qs`` (float64), ``layout`` (int64) and Pinocchio's ``data.ddq``
# (float64, nv), all C-ordered; the caller keeps them alive and in place
NV, NQ, W_ADDRESS, QS_ADDRESS, LAYOUT_ADDRESS, DDQ_ADDRESS = range(6)
REFS = 6


@nb.njit(cache=True)
def deflections(q, phi, layout, out) -> None:
    """:math:`\\delta = \\phi - \\theta(q)`, wrapped to :math:`[-\\pi, \\pi)` for continuous
    joints, rad (m)."""
    for j in range(phi.size):
        i = layout[0, j]
        if layout[1, j]:
            delta = phi[j] - math.atan2(q[i + 1], q[i])
            out[j] = (delta + math.pi) % (2.0 * math.pi) - math.pi
        else:
            out[j] = phi[j] - q[i]


@nb.njit(cache=True)
def torques(q, y, layout, params, torque) -> None:
    """Spring torque :math:`K\\delta` (eq. 17) and joint torque :math:`K\\delta - D\\dot q`."""
    deflections(q, y[PHI], layout, torque[SPRING])
    for j in range(y.shape[1]):
        torque[SPRING, j] *= params[K_, j]
        torque[JOINT, j] = torque[SPRING, j] - params[D_, j] * y[V, j]


@nb.njit(cache=True)
def integrate(q0, step, layout, out) -> None:
    """``out = integrate(q0, step)`` for revolute, prismatic and continuous joints."""
    for j in range(step.size):
        i = layout[0, j]
        if layout[1, j]:
            c, s = math.cos(step[j]), math.sin(step[j])
            out[i], out[i + 1] = q0[i] * c - q0[i + 1] * s, q0[i + 1] * c + q0[i] * s
        else:
            out[i] = q0[i] + step[j]


@nb.njit(cache=True)
def motor_torque(u, u_d, params, torque) -> int:
    """Applied torque :math:`\\mathrm{clip}(u, \\pm u_{max}) + u_d`; the first non-finite ``u``
    entry's index, or -1."""
    for j in range(u.size):
        if not math.isfinite(u[j]):
            return j
        torque[U, j] = min(max(u[j], -params[LIMIT, j]), params[LIMIT, j]) + u_d[j]
    return -1


@nb.njit(cache=True)
def stage_slopes(k, ys, a, params, torque, slopes) -> None:
    """Rates of :math:`q, \\dot q, \\phi, \\dot\\phi` at stage ``k``, with eq. (16):
    :math:`\\ddot\\phi = J^{-1}(u + u_d - f\\dot\\phi - K\\delta)`."""
    for j in range(a.size):
        slopes[k, 0, j] = ys[V, j]
        slopes[k, 1, j] = a[j]
        slopes[k, 2, j] = ys[DPHI, j]
        slopes[k, 3, j] = (
            torque[U, j] - params[F_, j] * ys[DPHI, j] - torque[SPRING, j]
        ) * params[J_INV, j]  # (16)


@nb.njit(cache=True)
def _parts(w):
    """Views of the work array: ``torque``, ``params``, ``scratch``."""
    return w[W_TORQUE : W_TORQUE + 3], w[W_PARAMS : W_PARAMS + 5], w[W_SCRATCH]


@nb.njit(cache=True)
def _check(w, y, torque, params) -> int:
    """-1 if the state's speeds and deflections are finite and within their bounds, else the
    flat index ``row * nv + j`` of the first offending value (rows: v, dphi, deflection)."""
    n = y.shape[1]
    speed, deflection = w[W_BOUNDS], w[W_BOUNDS + 1]
    for j in range(n):
        if not abs(y[V, j]) <= speed[j]:
            return j
    for j in range(n):
        if not abs(y[DPHI, j]) <= speed[j]:
            return n + j
    for j in range(n):
        if not abs(torque[SPRING, j] / params[K_, j]) <= deflection[j]:
            return 2 * n + j
    return -1


@nb.njit(cache=True)
def _work(refs):
    """``w``, ``qs`` and ``layout`` of ``refs``."""
    nv = refs[NV]
    w = nb.carray(address(refs[W_ADDRESS]), (W_ROWS, nv), np.float64)
    qs = nb.carray(address(refs[QS_ADDRESS]), (Q_ROWS, refs[NQ]), np.float64)
    layout = nb.carray(address(refs[LAYOUT_ADDRESS]), (2, nv), np.int64)
    return w, qs, layout


# --- the steps: RK4 (PAIR_A), with an error estimate (PAIR_E) ---------------------------


@nb.njit(cache=True)
def _pair_parts(w, qs):
    """Views of the pair's arrays: slopes (5, 4, nv), stage state (3, nv), its configuration."""
    slopes = w[W_PAIR_SLOPES : W_PAIR_SLOPES + 4 * PAIR_STAGES].reshape(
        (PAIR_STAGES, 4, w.shape[1])
    )
    return slopes, w[W_PAIR_STAGE : W_PAIR_STAGE + 3], qs[Q_PAIR_STAGE]


@nb.njit(cache=True)
def _pair_stage(k, a, qs, w, layout) -> None:
    """Slopes of stage ``k`` from its link acceleration ``a``; for all but the last the state
    of stage ``k + 1``, :math:`y_0 + h \\sum_j a_{k+1,j} \\kappa_j` (on the manifold for
    :math:`q`), and its torques."""
    torque, params, scratch = _parts(w)
    slopes, ys, q_stage = _pair_parts(w, qs)
    y0 = w[W_Y : W_Y + 3]
    stage_slopes(k, y0 if k == 0 else ys, a, params, torque, slopes)
    if k == PAIR_STAGES - 1:
        return
    h = w[W_STEP, 0]
    for j in range(a.size):
        for row in range(3):  # y rows v, phi, dphi have the slopes 1, 2, 3
            total = 0.0
            for m in range(k + 1):
                total += PAIR_A[k, m] * slopes[m, row + 1, j]
            ys[row, j] = y0[row, j] + h * total
        total = 0.0
        for m in range(k + 1):
            total += PAIR_A[k, m] * slopes[m, 0, j]
        scratch[j] = h * total
    integrate(qs[Q], scratch, layout, q_stage)
    torques(q_stage, ys, layout, params, torque)


@nb.njit(cache=True)
def pair_begin(u, u_d, h, refs) -> int:
    """A step of the pair over ``h``: the motor torque (:func:`motor_torque`), the torques at
    the state, stage 0 from the link acceleration kept at ``W_ACC``, the state of stage 1.

    Returns:
        -1, or the index of the first non-finite ``u`` entry (nothing else changed).
    """
    w, qs, layout = _work(refs)
    torque, params = w[W_TORQUE : W_TORQUE + 3], w[W_PARAMS : W_PARAMS + 5]
    bad = motor_torque(u, u_d, params, torque)
    if bad >= 0:
        return bad
    w[W_STEP, 0] = h
    torques(qs[Q], w[W_Y : W_Y + 3], layout, params, torque)
    # int64, not the literal 0: numba would compile _pair_stage anew for a constant stage
    _pair_stage(np.int64(0), w[W_ACC], qs, w, layout)
    return -1


@nb.njit(cache=True)
def pair_next(k, refs) -> None:
    """Stage ``k`` (1 to the last but one) from the link acceleration Pinocchio last wrote to
    ``data.ddq``."""
    w, qs, layout = _work(refs)
    _pair_stage(k, nb.carray(address(refs[DDQ_ADDRESS]), refs[NV], np.float64), qs, w, layout)


@nb.njit(cache=True)
def pair_error(refs) -> float:
    """The last stage (at the new state) and the error norm of the step,
    :math:`\\max_i |h \\sum_k e_k \\kappa_{k,i}| / (\\epsilon (1 + |y_i|))` over every component
    :math:`i` of :math:`q` (its scale :math:`|\\phi|`), :math:`\\dot q, \\phi, \\dot\\phi`, with
    :math:`\\epsilon` the tolerance and :math:`|y_i|` the larger of its start and end values:
    at most 1 for a step to accept; NaN if a value is not finite. The joint of the worst
    component goes to ``w[W_TOL, 1]``."""
    w, qs, layout = _work(refs)
    a = nb.carray(address(refs[DDQ_ADDRESS]), refs[NV], np.float64)
    _pair_stage(PAIR_STAGES - 1, a, qs, w, layout)
    slopes, ys, _ = _pair_parts(w, qs)
    y0, h, tol = w[W_Y : W_Y + 3], w[W_STEP, 0], w[W_TOL, 0]
    worst = 0.0
    for j in range(a.size):
        for row in range(4):  # q (tangent), v, phi, dphi
            total = 0.0
            for m in range(PAIR_STAGES):
                total += PAIR_E[m] * slopes[m, row, j]
            y_row = PHI if row == 0 else row - 1
            size = max(abs(y0[y_row, j]), abs(ys[y_row, j]))
            ratio = abs(h * total) / (tol * (1.0 + size))
            if not ratio <= worst:  # NaN propagates
                worst = ratio
                w[W_TOL, 1] = j
    return worst


@nb.njit(cache=True)
def pair_accept(refs) -> int:
    """Take the new state (RK4's solution), its link acceleration (Pinocchio's last result) as
    the next step's first stage; then check it (:func:`_check`: -1, or the offending index)."""
    w, qs, layout = _work(refs)
    _, ys, q_stage = _pair_parts(w, qs)
    y, torque, params = w[W_Y : W_Y + 3], w[W_TORQUE : W_TORQUE + 3], w[W_PARAMS : W_PARAMS + 5]
    y[:] = ys
    qs[Q] = q_stage
    w[W_ACC] = nb.carray(address(refs[DDQ_ADDRESS]), refs[NV], np.float64)
    torques(qs[Q], y, layout, params, torque)
    return _check(w, y, torque, params)
