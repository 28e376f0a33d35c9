r"""Time derivatives of the rigid-link dynamics along a motion, for model-based flexible-joint
laws (feedback linearisation needs the link snap the motors command through the springs).

Along a motion :math:`q(t)`, the torque the links need,
:math:`\tau(t) = \mathrm{RNEA}(q, \dot q, \ddot q) + D\dot q`, has the rates

.. math::

    \dot\tau = M(q)\, q^{(3)} + \ldots, \qquad
    \ddot\tau = M(q)\, q^{(4)} + h(q, \dot q, \ddot q, q^{(3)})

which :class:`RneaRates` computes exactly, by carrying every velocity, acceleration and force
of the Newton-Euler recursion with its first two time derivatives (a second-order Taylor jet;
Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 5, differentiated by the product
rule, with :math:`\dot X_i = -(S_i \dot q_i)\times X_i` for a joint's transform). The motion
itself, driven by the spring torque, follows from :func:`flow_rates`.
"""

from __future__ import annotations

import numba as nb
import numpy as np
import pinocchio as pin

from .compilation import cache_by_content

cache_by_content(__file__)  # before the first kernel: numba picks its cache when decorating


def motion_subspaces(model: pin.Model) -> list[np.ndarray]:
    """Each joint's motion subspace :math:`S_i` in its own frame, a 6-vector (1-DoF joints)."""
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    return [
        np.reshape(pin.getJointJacobian(model, data, i, pin.LOCAL), (6, model.nv))[
            :, model.joints[i].idx_v
        ].copy()
        for i in range(1, model.njoints)
    ]


class RneaRates:
    r""":math:`\tau = \mathrm{RNEA}(q, \dot q, \ddot q) + D\dot q` and its first two time
    derivatives along a motion, for one model (a chain of 1-DoF joints; its gravity and
    armature count).

    Args:
        model: The Pinocchio model.
        damping: Link-side viscous friction :math:`D`, N·m·s/rad; none by default.
    """

    def __init__(self, model: pin.Model, damping: np.ndarray | None = None) -> None:
        self.model = model
        self.data = model.createData()
        n = model.nv
        self.damping = np.zeros(n) if damping is None else np.asarray(damping, dtype=float)
        self._parents = np.array([p - 1 for p in model.parents[1:]], dtype=np.int64)
        self._subspaces = np.array(motion_subspaces(model))
        self._inertias = np.array([model.inertias[i].matrix() for i in range(1, n + 1)])
        self._base = np.concatenate([-model.gravity.linear, -model.gravity.angular])
        self._rotations = np.zeros((n, 3, 3))
        self._translations = np.zeros((n, 3))
        self._out = np.zeros((3, n))

    def __call__(
        self, q: np.ndarray, derivatives: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r"""The torque and its rates at ``q``.

        Args:
            q: Configuration (size ``nq``).
            derivatives: :math:`(\dot q, \ddot q, q^{(3)}, q^{(4)})`, rad/s ... rad/s⁴, size
                ``nv``.

        Returns:
            :math:`(\tau, \dot\tau, \ddot\tau)`, N·m, N·m/s, N·m/s² (new arrays). With
            :math:`q^{(4)} = 0`, :math:`\ddot\tau` is :math:`h`, the part of
            :math:`\ddot\tau` that the snap does not drive.
        """
        pin.forwardKinematics(self.model, self.data, q)
        for i in range(self.model.nv):
            placement = self.data.liMi[i + 1]
            self._rotations[i] = placement.rotation
            self._translations[i] = placement.translation
        rates = np.array(derivatives, dtype=float)
        _rnea_jets(
            self._rotations,
            self._translations,
            self._parents,
            self._subspaces,
            self._inertias,
            self._base,
            rates,
            self._out,
        )
        out = self._out + self.model.armature * rates[1:] + self.damping * rates[:3]
        return out[0].copy(), out[1].copy(), out[2].copy()


@nb.njit(cache=True)
def _cross(m: np.ndarray, x: np.ndarray) -> np.ndarray:
    """:math:`m \times x` of motions ([linear; angular])."""
    out = np.empty(6)
    out[:3] = np.cross(m[3:], x[:3]) + np.cross(m[:3], x[3:])
    out[3:] = np.cross(m[3:], x[3:])
    return out


@nb.njit(cache=True)
def _cross_force(m: np.ndarray, f: np.ndarray) -> np.ndarray:
    """:math:`m \times^* f`, a motion on a force."""
    out = np.empty(6)
    out[:3] = np.cross(m[3:], f[:3])
    out[3:] = np.cross(m[3:], f[3:]) + np.cross(m[:3], f[:3])
    return out


@nb.njit(cache=True)
def _to_child(R: np.ndarray, p: np.ndarray, y: np.ndarray) -> np.ndarray:
    """A parent-frame motion in the joint frame (``liMi = (R, p)``: joint to parent)."""
    out = np.empty(6)
    out[:3] = R.T @ (y[:3] - np.cross(p, y[3:]))
    out[3:] = R.T @ y[3:]
    return out


@nb.njit(cache=True)
def _to_parent(R: np.ndarray, p: np.ndarray, f: np.ndarray) -> np.ndarray:
    """A joint-frame force in the parent frame."""
    out = np.empty(6)
    out[:3] = R @ f[:3]
    out[3:] = np.cross(p, out[:3]) + R @ f[3:]
    return out


@nb.njit(cache=True)
def _rnea_jets(R, p, parents, S, inertia, base, rates, out):  # noqa: PLR0913
    """The Newton-Euler recursion on second-order jets (value, rate, second rate) of every
    velocity, acceleration and force; ``out`` gets the joint torques' jets, shape (3, n)."""
    n = parents.size
    vel = np.zeros((n, 3, 6))
    acc = np.zeros((n, 3, 6))
    force = np.zeros((n, 3, 6))
    for i in range(n):
        w = np.empty((4, 6))
        for order in range(4):
            w[order] = S[i] * rates[order, i]
        parent = parents[i]
        if parent < 0:
            pv, pa = np.zeros((3, 6)), np.zeros((3, 6))
            pa[0] = base
        else:
            pv, pa = vel[parent], acc[parent]
        for jets, source in ((vel, pv), (acc, pa)):
            z0 = _to_child(R[i], p[i], source[0])
            x1 = _to_child(R[i], p[i], source[1])
            z1 = x1 - _cross(w[0], z0)
            z2 = _to_child(R[i], p[i], source[2]) - _cross(w[0], x1) - _cross(w[1], z0)
            jets[i, 0], jets[i, 1], jets[i, 2] = z0, z1, z2 - _cross(w[0], z1)
        v = vel[i]
        for order in range(3):
            v[order] += w[order]
        a = acc[i]
        a[0] += w[1] + _cross(v[0], w[0])
        a[1] += w[2] + _cross(v[1], w[0]) + _cross(v[0], w[1])
        a[2] += w[3] + _cross(v[2], w[0]) + 2.0 * _cross(v[1], w[1]) + _cross(v[0], w[2])
        h0, h1, h2 = inertia[i] @ v[0], inertia[i] @ v[1], inertia[i] @ v[2]
        force[i, 0] = inertia[i] @ a[0] + _cross_force(v[0], h0)
        force[i, 1] = inertia[i] @ a[1] + _cross_force(v[1], h0) + _cross_force(v[0], h1)
        force[i, 2] = (
            inertia[i] @ a[2]
            + _cross_force(v[2], h0)
            + 2.0 * _cross_force(v[1], h1)
            + _cross_force(v[0], h2)
        )
    for i in range(n - 1, -1, -1):
        f = force[i]
        for order in range(3):
            out[order, i] = S[i] @ f[order]
        parent = parents[i]
        if parent >= 0:  # to the parent's frame: its rates see the joint turn
            w0, w1 = S[i] * rates[0, i], S[i] * rates[1, i]
            cf0 = _cross_force(w0, f[0])
            force[parent, 0] += _to_parent(R[i], p[i], f[0])
            force[parent, 1] += _to_parent(R[i], p[i], f[1] + cf0)
            force[parent, 2] += _to_parent(
                R[i],
                p[i],
                f[2]
                + 2.0 * _cross_force(w0, f[1])
                + _cross_force(w1, f[0])
                + _cross_force(w0, cf0),
            )


def flow_rates(
    model: pin.Model,
    data: pin.Data,
    q: np.ndarray,
    v: np.ndarray,
    tau: np.ndarray,
    dtau: np.ndarray,
    damping: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""The link acceleration and jerk that the spring torque and its rate drive:

    .. math::

        \ddot q = \mathrm{ABA}(q, \dot q, \tau - D\dot q), \qquad
        q^{(3)} = \frac{\partial \ddot q}{\partial q}\dot q
            + \frac{\partial \ddot q}{\partial \dot q}\ddot q + M^{-1}(\dot\tau - D\ddot q)

    (``pinocchio.computeABADerivatives``).

    Args:
        model: Pinocchio model of the links.
        data: Its data.
        q: Configuration (size ``nq``).
        v: Link velocity, rad/s.
        tau: Spring torque :math:`K(\phi - q)`, N·m.
        dtau: Its rate :math:`K(\dot\phi - \dot q)`, N·m/s.
        damping: Link-side viscous friction :math:`D`, N·m·s/rad.

    Returns:
        :math:`(\ddot q, q^{(3)}, M^{-1})`, rad/s², rad/s³, and the inverse mass matrix.
    """
    ddq_dq, ddq_dv, inverse = pin.computeABADerivatives(model, data, q, v, tau - damping * v)
    ddq = data.ddq.copy()
    inverse = np.triu(inverse) + np.triu(inverse, 1).T
    return ddq, ddq_dq @ v + ddq_dv @ ddq + inverse @ (dtau - damping * ddq), inverse
