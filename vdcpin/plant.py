"""The flexible-joint robot as ground truth: Pinocchio's ABA for the links, Spong's motors on top.

State ``(q, v, phi, dphi)``: link configuration (size ``nq``) and velocity, motor position and
velocity after the gear (size ``nv``). With the spring deflection :math:`\\delta = \\phi - q`
(wrapped to the shortest angle for continuous joints):

.. math::

    \\tau &= K \\delta                                                     && \\text{(17)} \\\\
    \\dot v &= \\mathrm{ABA}(q, v, \\tau - D v)                             && \\text{(24)} \\\\
    J \\ddot\\phi + f \\dot\\phi + \\tau &= u + u_d                        && \\text{(16), (25)}

with ``D`` the link damping. Integration is the classical fourth-order Runge-Kutta scheme in the
tangent space, each stage mapped back on the configuration manifold with
``pinocchio.integrate`` (exact to fourth order for the one-degree-of-freedom joints vdcpin
accepts, whose groups commute). At ``dt = 1e-4 s`` it keeps the energy of the paper's arm
(``k = 10⁴ N·m/rad``) to better than 10⁻⁸ relative over 2 s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .exceptions import ConfigError, SimulationDiverged
from .robot import Robot


@dataclass(frozen=True)
class PlantEnergy:
    """Energies of the flexible-joint robot, in J.

    Attributes:
        link_kinetic: Kinetic energy of the links.
        link_potential: Gravitational potential energy of the links (Pinocchio's zero).
        spring: Elastic energy of the joint springs, :math:`\\tfrac12 \\delta^T K \\delta`.
        motor_kinetic: Kinetic energy of the motors, :math:`\\tfrac12 \\dot\\phi^T J \\dot\\phi`.
    """

    link_kinetic: float
    link_potential: float
    spring: float
    motor_kinetic: float

    @property
    def total(self) -> float:
        """Sum of all terms, J."""
        return self.link_kinetic + self.link_potential + self.spring + self.motor_kinetic


class FlexibleJointPlant:
    """Simulated flexible-joint robot.

    Args:
        robot: The robot to simulate.
        max_speed: Largest sane link or motor speed, rad/s (m/s); beyond it the run diverged.
        max_deflection: Largest sane spring deflection, rad (m).
    """

    def __init__(self, robot: Robot, *, max_speed: float = 1e3, max_deflection: float = 1.0):
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.max_speed = float(max_speed)
        self.max_deflection = float(max_deflection)
        self._K = robot.stiffness.copy()
        self._J_inv = 1.0 / robot.motor_inertia
        self._f = robot.motor_friction.copy()
        self._D = robot.link_damping.copy()
        self._u_max = robot.torque_limit.copy()
        self._limited = bool(np.isfinite(self._u_max).any())
        self._neutral = pin.neutral(self.model)
        self._wraps = self.model.nq != self.model.nv  # continuous joints: q is (cos, sin)
        self.reset()

    # -- state ---------------------------------------------------------------------------
    @property
    def q(self) -> np.ndarray:
        """Link configuration, size ``nq`` (rad, m; ``(cos, sin)`` for continuous joints)."""
        return self._q.copy()

    @property
    def v(self) -> np.ndarray:
        """Link velocity, rad/s (m/s)."""
        return self._v.copy()

    @property
    def phi(self) -> np.ndarray:
        """Motor position after the gear, rad (m)."""
        return self._phi.copy()

    @property
    def dphi(self) -> np.ndarray:
        """Motor velocity after the gear, rad/s (m/s)."""
        return self._dphi.copy()

    @property
    def t(self) -> float:
        """Simulated time, s."""
        return self._t

    @property
    def tau(self) -> np.ndarray:
        """Spring torque :math:`\\tau = K \\delta` transmitted to the links, N·m (N)."""
        return self._K * self.deflection(self._q, self._phi)

    def joint_positions(self, q: np.ndarray) -> np.ndarray:
        """Joint coordinates of a configuration, size ``nv`` (angle of a continuous joint)."""
        return pin.difference(self.model, self._neutral, q) if self._wraps else np.array(q)

    def deflection(self, q: np.ndarray, phi: np.ndarray) -> np.ndarray:
        """Spring deflection :math:`\\delta = \\phi - q` (wrapped for continuous joints), rad."""
        if self._wraps:
            return pin.difference(self.model, q, pin.integrate(self.model, self._neutral, phi))
        return phi - q

    def reset(
        self,
        q: np.ndarray | None = None,
        v: np.ndarray | None = None,
        phi: np.ndarray | None = None,
        dphi: np.ndarray | None = None,
        t: float = 0.0,
    ) -> None:
        """Set the state; by default at rest at the neutral configuration with relaxed springs.

        Args:
            q: Link configuration, size ``nq``.
            v: Link velocity, size ``nv``; zero by default.
            phi: Motor position, size ``nv``; by default the joint positions of ``q`` (relaxed
                springs).
            dphi: Motor velocity, size ``nv``; zero by default.
            t: Time, s.
        """
        nq, nv = self.model.nq, self.model.nv
        self._q = self._vector("q", self._neutral if q is None else q, nq)
        if self._wraps:
            self._q = pin.normalize(self.model, self._q)
        self._v = self._vector("v", np.zeros(nv) if v is None else v, nv)
        self._phi = self._vector("phi", self.joint_positions(self._q) if phi is None else phi, nv)
        self._dphi = self._vector("dphi", np.zeros(nv) if dphi is None else dphi, nv)
        self._t = float(t)
        self._check(self._q, self._v, self._phi, self._dphi)

    def _vector(self, name: str, value: np.ndarray, size: int) -> np.ndarray:
        array = np.array(value, dtype=float).reshape(-1)
        if array.size != size:
            raise ConfigError(f"{name} must have {size} entries, got {array.size}", key=name)
        bad = np.flatnonzero(~np.isfinite(array))
        if bad.size:
            index = min(int(bad[0]), self.model.nv - 1) if name != "q" else None
            joint = self.robot.joint_names[index] if index is not None else None
            raise ConfigError(f"{name} is not finite: {array[bad[0]]}", joint=joint, key=name)
        return array

    # -- dynamics ------------------------------------------------------------------------
    def dynamics(
        self, q: np.ndarray, v: np.ndarray, phi: np.ndarray, dphi: np.ndarray, u: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Link and motor accelerations at a state under the motor torque ``u`` (incl. ``u_d``).

        .. math::

            \\dot v = \\mathrm{ABA}(q, v, K\\delta - D v), \\qquad
            \\ddot\\phi = J^{-1} (u - f\\dot\\phi - K\\delta)

        Returns:
            ``(a, ddphi)``, rad/s² (m/s²).
        """
        tau = self._K * self.deflection(q, phi)
        a = pin.aba(self.model, self.data, q, v, tau - self._D * v)  # eq. (24)
        ddphi = (u - self._f * dphi - tau) * self._J_inv  # eq. (16)
        return a, ddphi

    def step(self, u: np.ndarray, dt: float, u_d: np.ndarray | None = None) -> None:
        """Advance the state by ``dt`` with the motor torque ``u`` held constant.

        Args:
            u: Motor torque after the gear, N·m (N), size ``nv``; clipped to the robot's
                ``torque_limit``.
            dt: Step, s.
            u_d: Disturbance torque added to ``u`` (paper eq. 16), N·m (N).
        """
        u = np.asarray(u, dtype=float)
        if u.shape != (self.model.nv,) or not np.isfinite(u).all():
            u = self._vector("u", u, self.model.nv)  # raises naming the joint, or reshapes
        if self._limited:
            u = np.clip(u, -self._u_max, self._u_max)
        if u_d is not None:
            u = u + u_d
        model, q, v, phi, dphi = self.model, self._q, self._v, self._phi, self._dphi
        h = float(dt)
        a1, b1 = self.dynamics(q, v, phi, dphi, u)
        v2, p2, w2 = v + 0.5 * h * a1, phi + 0.5 * h * dphi, dphi + 0.5 * h * b1
        q2 = pin.integrate(model, q, 0.5 * h * v)
        a2, b2 = self.dynamics(q2, v2, p2, w2, u)
        v3, p3, w3 = v + 0.5 * h * a2, phi + 0.5 * h * w2, dphi + 0.5 * h * b2
        q3 = pin.integrate(model, q, 0.5 * h * v2)
        a3, b3 = self.dynamics(q3, v3, p3, w3, u)
        v4, p4, w4 = v + h * a3, phi + h * w3, dphi + h * b3
        q4 = pin.integrate(model, q, h * v3)
        a4, b4 = self.dynamics(q4, v4, p4, w4, u)
        sixth = h / 6.0
        self._q = pin.integrate(model, q, sixth * (v + 2.0 * (v2 + v3) + v4))
        self._v = v + sixth * (a1 + 2.0 * (a2 + a3) + a4)
        self._phi = phi + sixth * (dphi + 2.0 * (w2 + w3) + w4)
        self._dphi = dphi + sixth * (b1 + 2.0 * (b2 + b3) + b4)
        self._t += h
        self._check(self._q, self._v, self._phi, self._dphi)

    def _check(self, q: np.ndarray, v: np.ndarray, phi: np.ndarray, dphi: np.ndarray) -> None:
        """Raise :class:`SimulationDiverged` on a non-finite or insane state."""
        delta = self.deflection(q, phi) if np.isfinite(q).all() else np.full_like(v, np.nan)
        for field, values, bound in (
            ("v", v, self.max_speed),
            ("dphi", dphi, self.max_speed),
            ("phi - q", delta, self.max_deflection),
        ):
            if not (np.abs(values) <= bound).all():  # also catches NaN
                i = int(np.flatnonzero(~(np.abs(values) <= bound))[0])
                reason = "not finite" if not np.isfinite(values[i]) else f"beyond ±{bound:g}"
                raise SimulationDiverged(
                    self._t, self.robot.joint_names[i], field, float(values[i]), reason=reason
                )

    def energy(self) -> PlantEnergy:
        """Energies at the current state; conserved when ``u``, friction and damping are zero."""
        delta = self.deflection(self._q, self._phi)
        return PlantEnergy(
            link_kinetic=float(pin.computeKineticEnergy(self.model, self.data, self._q, self._v)),
            link_potential=float(pin.computePotentialEnergy(self.model, self.data, self._q)),
            spring=float(0.5 * delta @ (self._K * delta)),
            motor_kinetic=float(0.5 * self._dphi @ (self._dphi / self._J_inv)),
        )
