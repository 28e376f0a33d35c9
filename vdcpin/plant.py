"""The flexible-joint robot as ground truth: Pinocchio's ABA for the links, Spong's motors on top.

State ``(q, v, phi, dphi)``: link configuration (size ``nq``) and velocity, motor position and
velocity after the gear (size ``nv``). With the spring deflection :math:`\\delta = \\phi - q`
(wrapped to the shortest angle for continuous joints):

.. math::

    \\tau &= K \\delta                                                     && \\text{(17)} \\\\
    \\dot v &= \\mathrm{ABA}(q, v, \\tau - D v)                             && \\text{(24)} \\\\
    J \\ddot\\phi + f \\dot\\phi + \\tau &= u + u_d                        && \\text{(16), (25)}

with ``D`` the link damping. Integration is the classical fourth-order Runge-Kutta scheme in the
tangent space, each stage mapped back on the configuration manifold as ``pinocchio.integrate``
does (exact to fourth order for the one-degree-of-freedom joints vdcpin accepts, whose groups
commute). Pinocchio's ABA gives the link accelerations; the rest of each stage runs in the
compiled kernels of :mod:`vdcpin.plant_kernels`, over arrays allocated once. At
``dt = 1e-4 s`` it keeps the energy of the paper's arm (``k = 10⁴ N·m/rad``) to about 10⁻¹¹
relative over 2 s, and to below 10⁻⁶ at ``dt = 5e-4 s`` (the worst of 60 random states
8.6×10⁻⁷). A stiffer robot needs the smaller step: ur5 keeps 10⁻⁸ at 10⁻⁴ s but drifts up to
3.5×10⁻⁵ at 5×10⁻⁴ s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from . import plant_kernels as kernels
from .config_file import positive_time
from .exceptions import ConfigError, PlantStalled, SimulationDiverged
from .robot import Robot
from .state import joint_vector

#: Local error tolerance of :meth:`FlexibleJointPlant.advance` by default (see docs/plant.md for
#: what it keeps against a fine fixed-step run).
DEFAULT_TOLERANCE = 1e-6
#: The first trial step of :meth:`FlexibleJointPlant.advance`, s; it adapts from there.
INITIAL_STEP = 1e-4
#: Most trial steps one call of :meth:`FlexibleJointPlant.advance` may take (a control
#: period): the shipped robots take 1 to 3 per millisecond, so a plant that needs this many
#: has a mode some 10⁴ times faster than the period and stops (:class:`PlantStalled`) in
#: well under a second rather than run without end.
MAX_STEPS = 10_000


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

    Two integrators over the same RK4 stages: :meth:`step`, at a fixed step, and
    :meth:`advance`, with an embedded third-order error estimate, which chooses its own steps
    to keep the estimated local error of every state component below ``tolerance`` (relative
    to 1 + its size).

    Args:
        robot: The robot to simulate.
        max_speed: Largest sane link or motor speed, rad/s (m/s); beyond it the run diverged.
        max_deflection: Largest sane spring deflection, rad (m).
        tolerance: Local error tolerance of :meth:`advance`, :math:`\\epsilon`: a step is
            accepted when its error estimate is at most :math:`\\epsilon (1 + |y|)` on every
            component (rad, rad/s; m, m/s).
    """

    def __init__(
        self,
        robot: Robot,
        *,
        max_speed: float = 1e3,
        max_deflection: float = 1.0,
        tolerance: float = DEFAULT_TOLERANCE,
    ):
        self.robot = robot
        self.model = robot.model
        self._data = robot.model.createData()
        nv, nq = robot.nv, robot.nq
        # the state and the integrator's buffers, allocated once in the kernels' two work
        # arrays (see plant_kernels); the attributes below are views of them
        self._w = np.zeros((kernels.W_ROWS, nv))
        self._qs = np.zeros((kernels.Q_ROWS, nq))
        self._params = self._w[kernels.W_PARAMS : kernels.W_PARAMS + 5]
        self._params[:] = [
            robot.stiffness,
            robot.link_damping,
            robot.motor_friction,
            1.0 / robot.motor_inertia,
            robot.torque_limit,
        ]
        self._K = self._params[kernels.K_]
        self._neutral = pin.neutral(self.model)
        joints = [self.model.joints[j] for j in range(1, self.model.njoints)]
        self._layout = np.array(
            [[j.idx_q for j in joints], [j.nq == 2 for j in joints]], dtype=np.int64
        )
        self.max_speed = max_speed
        self.max_deflection = max_deflection
        self.tolerance = tolerance
        self._acc = self._w[kernels.W_ACC]  # eq. (24) at the state: every step's first stage
        self._pair_inputs = (
            self._qs[kernels.Q_PAIR_STAGE],
            self._w[kernels.W_PAIR_STAGE + kernels.V],
        )
        self._h = INITIAL_STEP  # the pair's next step, s, carried from call to call
        self._q = self._qs[kernels.Q]
        self._y = self._w[kernels.W_Y : kernels.W_Y + 3]  # v, phi, dphi
        self._torque = self._w[kernels.W_TORQUE : kernels.W_TORQUE + 3]  # spring, joint, u
        self._joint_torque = self._torque[kernels.JOINT]
        self._nv = nv
        self._no_disturbance = np.zeros(nv)
        # the kernels' arrays by address (plant_kernels.REFS): self and self._data keep them
        # alive and in place; Pinocchio writes each ABA result to data.ddq
        ddq = self._data.ddq
        assert ddq.dtype == np.float64 and ddq.flags.c_contiguous and ddq.shape == (nv,)
        self._refs = np.array(
            [nv, nq] + [a.ctypes.data for a in (self._w, self._qs, self._layout, ddq)],
            dtype=np.int64,
        )
        self.reset()

    # -- state ---------------------------------------------------------------------------
    @property
    def q(self) -> np.ndarray:
        """Link configuration, size ``nq`` (rad, m; ``(cos, sin)`` for continuous joints)."""
        return self._q.copy()

    @property
    def v(self) -> np.ndarray:
        """Link velocity, rad/s (m/s)."""
        return self._y[kernels.V].copy()

    @property
    def phi(self) -> np.ndarray:
        """Motor position after the gear, rad (m)."""
        return self._y[kernels.PHI].copy()

    @property
    def dphi(self) -> np.ndarray:
        """Motor velocity after the gear, rad/s (m/s)."""
        return self._y[kernels.DPHI].copy()

    @property
    def t(self) -> float:
        """Simulated time, s."""
        return self._t

    @property
    def tau(self) -> np.ndarray:
        """Spring torque :math:`\\tau = K \\delta` transmitted to the links, N·m (N)."""
        return self._torque[kernels.SPRING].copy()

    def copy_state(self, q: np.ndarray, rows: np.ndarray) -> None:
        """Copy the state into given arrays, as a log row takes it (two copies, no temporaries).

        Args:
            q: Receives the link configuration, size ``nq``.
            rows: Receives, by rows, the link velocity, motor position, motor velocity and
                spring torque, shape ``(4, nv)`` (rad/s, rad, rad/s, N·m).
        """
        q[...] = self._q
        rows[...] = self._w[kernels.W_Y : kernels.W_TORQUE + kernels.SPRING + 1]

    def copy_motors(self, rows: np.ndarray) -> None:
        """Copy the motor position and velocity into ``rows`` (shape ``(2, nv)``; rad, rad/s)."""
        rows[...] = self._y[kernels.PHI : kernels.DPHI + 1]

    def joint_positions(self, q: np.ndarray) -> np.ndarray:
        """Joint coordinates of a configuration, size ``nv`` (angle of a continuous joint)."""
        return pin.difference(self.model, self._neutral, q)

    def deflection(self, q: np.ndarray, phi: np.ndarray) -> np.ndarray:
        """Spring deflection :math:`\\delta = \\phi - q` (wrapped for continuous joints), rad."""
        out = np.empty(self.model.nv)
        kernels.deflections(
            np.asarray(q, dtype=float), np.asarray(phi, dtype=float), self._layout, out
        )
        return out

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
        self._q[:] = self._vector("q", self._neutral if q is None else q, nq)
        if self.model.nq != nv:
            self._q[:] = pin.normalize(self.model, self._q)
        self._y[kernels.V] = self._vector("v", np.zeros(nv) if v is None else v, nv)
        default_phi = self.joint_positions(self._q)
        self._y[kernels.PHI] = self._vector("phi", default_phi if phi is None else phi, nv)
        self._y[kernels.DPHI] = self._vector("dphi", np.zeros(nv) if dphi is None else dphi, nv)
        self._t = float(t)
        kernels.torques(self._q, self._y, self._layout, self._params, self._torque)
        for field, values, bound in (
            ("v", self._y[kernels.V], self.max_speed),
            ("dphi", self._y[kernels.DPHI], self.max_speed),
            ("phi - q", self._torque[kernels.SPRING] / self._K, self.max_deflection),
        ):
            self._raise_if_beyond(field, values, bound)
        # eq. (24) at this state: the first stage of the next step, and link_acceleration()
        self._acc[:] = pin.aba(
            self.model, self._data, self._q, self._y[kernels.V], self._joint_torque
        )

    def _vector(self, name: str, value: np.ndarray, size: int) -> np.ndarray:
        return joint_vector(name, value, self.model, configuration=size != self._nv)

    def _raise_if_beyond(self, field: str, values: np.ndarray, bound: float) -> None:
        bad = np.flatnonzero(~(np.abs(values) <= bound))  # also catches NaN
        if bad.size:
            i = int(bad[0])
            reason = "not finite" if not np.isfinite(values[i]) else f"beyond ±{bound:g}"
            raise SimulationDiverged(
                self._t, self.robot.joint_names[i], field, float(values[i]), reason=reason
            )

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
        q = np.asarray(q, dtype=float)
        y = np.array([v, phi, dphi], dtype=float)
        torque = np.zeros((3, self.model.nv))
        torque[kernels.U] = u
        kernels.torques(q, y, self._layout, self._params, torque)
        a = pin.aba(self.model, self._data, q, y[kernels.V], torque[kernels.JOINT])  # eq. (24)
        slopes = np.zeros((1, 4, self.model.nv))
        kernels.stage_slopes(0, y, a, self._params, torque, slopes)
        return a, slopes[0, 3]  # eq. (16)

    @property
    def max_speed(self) -> float:
        """Largest sane link or motor speed, rad/s (m/s); the compiled stages check it."""
        return float(self._w[kernels.W_BOUNDS, 0])

    @max_speed.setter
    def max_speed(self, value: float) -> None:
        self._w[kernels.W_BOUNDS] = float(value)

    @property
    def max_deflection(self) -> float:
        """Largest sane spring deflection, rad (m); the compiled stages check it."""
        return float(self._w[kernels.W_BOUNDS + 1, 0])

    @max_deflection.setter
    def max_deflection(self, value: float) -> None:
        self._w[kernels.W_BOUNDS + 1] = float(value)

    @property
    def tolerance(self) -> float:
        """Local error tolerance of :meth:`advance` (see the class)."""
        return float(self._w[kernels.W_TOL, 0])

    @tolerance.setter
    def tolerance(self, value: float) -> None:
        if not (math.isfinite(value) and value > 0.0):
            raise ConfigError(f"must be a positive number, got {value}", key="tolerance")
        self._w[kernels.W_TOL] = float(value)

    @property
    def data(self) -> pin.Data:
        """Pinocchio's ``Data`` of the plant (read-only: the compiled stages read its ``ddq``
        in place, so it is never replaced)."""
        return self._data

    def link_acceleration(self) -> np.ndarray:
        """Link acceleration :math:`\\dot v` at the current state (eq. 24), rad/s² (m/s²).

        The same as :meth:`dynamics` gives, without its motor half: it does not depend on ``u``.
        A copy of what the next step's first stage uses, so it costs no ABA call.
        """
        return self._acc.copy()

    def step(
        self, u: np.ndarray, dt: float, u_d: np.ndarray | None = None, *, steps: int = 1
    ) -> None:
        """Advance the state by ``steps`` RK4 steps of ``dt`` with the motor torque ``u`` held.

        ``steps = n`` is exactly ``n`` calls with ``steps = 1``, checked once: what a zero-order
        hold over a control period needs.

        Args:
            u: Motor torque after the gear, N·m (N), size ``nv``; clipped to the robot's
                ``torque_limit``.
            dt: Step, s.
            u_d: Disturbance torque added to ``u`` (paper eq. 16), N·m (N).
            steps: Number of steps.
        """
        u, disturbance = self._inputs(u, u_d)
        h = positive_time(dt, "dt")
        model, data, refs, joint_torque = self.model, self._data, self._refs, self._joint_torque
        qs, vs = self._pair_inputs
        for _ in range(steps):
            self._stages(u, disturbance, h)
            pin.aba(model, data, qs, vs, joint_torque)  # at the new state: the next first stage
            bad = kernels.pair_accept(refs)
            self._t += h
            if bad >= 0:
                self._raise_at(bad)

    def _stages(self, u: np.ndarray, u_d: np.ndarray, h: float) -> None:
        """RK4's stages 0-3 of a step of ``h`` (ABA at stages 1-3), up to the new state."""
        if kernels.pair_begin(u, u_d, h, self._refs) >= 0:
            self._vector("u", u, self._nv)  # raises naming the joint
        model, data, refs, joint_torque = self.model, self._data, self._refs, self._joint_torque
        qs, vs = self._pair_inputs
        for k in range(1, kernels.PAIR_STAGES - 1):
            pin.aba(model, data, qs, vs, joint_torque)
            kernels.pair_next(k, refs)

    def advance(self, u: np.ndarray, duration: float, u_d: np.ndarray | None = None) -> int:
        """Advance the state by ``duration`` with the motor torque ``u`` held, in steps the
        embedded pair chooses: RK4, whose fifth stage at the new state is the next step's
        first (first same as last, four ABA calls a step as for :meth:`step`), with the
        third-order solution of weights (1/6, 1/3, 1/3, 0, 1/6) as the error estimate.

        A step of :math:`h` is accepted when its error norm :math:`E` (see
        :func:`vdcpin.plant_kernels.pair_error`) is at most 1; the next step is
        :math:`h \\min(5, \\max(0.2, 0.9 E^{-1/4}))` (after a rejection, the same rule shortens
        the step), and the last step ends exactly at ``t + duration``. The step carries over
        from call to call.

        Args:
            u: Motor torque after the gear, N·m (N), size ``nv``; clipped to the robot's
                ``torque_limit``.
            duration: Time to advance, s (a control period, for a zero-order hold).
            u_d: Disturbance torque added to ``u`` (paper eq. 16), N·m (N).

        Returns:
            The number of steps accepted.

        Raises:
            SimulationDiverged: A value beyond its bound or not finite.
            PlantStalled: A step that had to shrink below ``1e-12 * duration``, or more than
                :data:`MAX_STEPS` trial steps for ``duration``.
        """
        u, disturbance = self._inputs(u, u_d)
        remaining = positive_time(duration, "duration")
        end = self._t + remaining
        model, data, refs, joint_torque = self.model, self._data, self._refs, self._joint_torque
        qs, vs = self._pair_inputs
        accepted = tried = 0
        while remaining > 0.0:
            if tried == MAX_STEPS:
                self._raise_stalled(
                    self._h, f"more than {MAX_STEPS} steps in one period of {duration:.3g} s"
                )
            tried += 1
            last = self._h >= remaining * (1.0 - 1e-12)
            h = remaining if last else self._h
            self._stages(u, disturbance, h)
            pin.aba(model, data, qs, vs, joint_torque)  # the fifth stage, at the new state
            norm = kernels.pair_error(refs)
            if norm <= 1.0:
                bad = kernels.pair_accept(refs)
                accepted += 1
                self._t = end if last else self._t + h
                remaining = 0.0 if last else end - self._t
                if bad >= 0:
                    self._raise_at(bad)
                if last and h < self._h:
                    continue  # a step cut short to end the period says nothing new
            elif not norm == norm:
                raise SimulationDiverged(
                    self._t,
                    self.robot.joint_names[int(self._w[kernels.W_TOL, 1])],
                    "step",
                    h,
                    reason="a trial step met a value that is not finite",
                )
            elif h < 1e-12 * duration:
                self._raise_stalled(
                    h, f"shorter than {1e-12 * duration:.3g} s, it still had error norm {norm:.3g}"
                )
            growth = 0.9 * norm ** (-1.0 / (kernels.PAIR_ORDER + 1)) if norm > 0.0 else 5.0
            self._h = h * min(5.0, max(0.2, growth))
        return accepted

    def _inputs(self, u: np.ndarray, u_d: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        u = np.asarray(u, dtype=float)
        if u.shape != (self._nv,):
            u = self._vector("u", u, self._nv)  # raises naming the size
        disturbance = self._no_disturbance if u_d is None else self._vector("u_d", u_d, self._nv)
        return u, disturbance

    def _raise_at(self, bad: int) -> None:
        """Raise for the offending value ``bad`` of a step's check (row * nv + joint)."""
        field, values, bound = (
            ("v", self._y[kernels.V], self.max_speed),
            ("dphi", self._y[kernels.DPHI], self.max_speed),
            ("phi - q", self._torque[kernels.SPRING] / self._K, self.max_deflection),
        )[bad // self._nv]
        self._raise_if_beyond(field, values, bound)

    def _raise_stalled(self, h: float, what: str) -> None:
        """Steps that cannot make progress: name the joint and its fastest motor mode."""
        i = int(self._w[kernels.W_TOL, 1])
        inertia, friction, stiffness = (
            float(self._params[row, i]) for row in (kernels.J_INV, kernels.F_, kernels.K_)
        )
        inertia = 1.0 / inertia
        modes = {
            "motor_inertia / motor_friction": inertia / friction if friction else math.inf,
            "sqrt(motor_inertia / stiffness)": math.sqrt(inertia / stiffness),
        }
        name = min(modes, key=modes.__getitem__)
        raise PlantStalled(
            self._t,
            self.robot.joint_names[i],
            "step",
            h,
            reason=f"{what}: this joint's fastest motor mode is {name} = {modes[name]:.3g} s "
            f"(motor_inertia {inertia:.3g}, motor_friction {friction:.3g}, stiffness "
            f"{stiffness:.3g}): check these values",
        )

    def energy(self) -> PlantEnergy:
        """Energies at the current state; conserved when ``u``, friction and damping are zero."""
        delta = self._torque[kernels.SPRING] / self._K
        v, dphi = self._y[kernels.V], self._y[kernels.DPHI]
        return PlantEnergy(
            link_kinetic=float(pin.computeKineticEnergy(self.model, self._data, self._q, v)),
            link_potential=float(pin.computePotentialEnergy(self.model, self._data, self._q)),
            spring=float(0.5 * delta @ (self._K * delta)),
            motor_kinetic=float(0.5 * dphi @ (dphi / self._params[kernels.J_INV])),
        )
