r"""Flexible-joint subsystems of VDC (paper section 3.3, eq. 16-23).

Each joint :math:`i` is a motor (reflected inertia :math:`I_i`, friction :math:`f_i`) driving its
link through a spring :math:`k_i`. Given the torque the links demand, :math:`\tau_{od}` (the
force recursion's :math:`S^T F_r`), the law is, per joint,

.. math::

    \tau_r &= \tau_{od} + k_p (\dot q_r - \dot q) + t_s                       && (20) \\
    t_s &= P(\dot q_r - \dot q,\ k_I,\ t_s^-,\ t_s^+)                        && (21) \\
    \phi_d &= q + \tau_r / k                                                && (22) \\
    \dot\phi_r &= \dot\phi_d + \lambda_q (\dot q_r - \dot q)
        + \lambda_\phi (\phi_d - \phi) + \lambda_\tau (\tau_r - \tau)       && (23) \\
    u &= I \ddot\phi_r + f \dot\phi_r + k_\phi (\dot\phi_r - \dot\phi)
        + \tau_r + k_\tau (\tau_r - \tau)                                   && (18)

with :math:`\dot\phi_d = \dot q + \dot\tau_r / k` and :math:`\ddot\phi_r` the time derivative of
(23). The law therefore needs :math:`\dot\tau_r` and :math:`\ddot\tau_r`, hence the first two time
derivatives of :math:`\tau_{od}` and of the velocity error :math:`s = \dot q_r - \dot q`; the
caller supplies them (:mod:`vdcpin.vdc.derivatives` says how they are obtained).

By (17) and (22), :math:`\phi_d - \phi = (\tau_r - \tau)/k` (42): the law is written with the
torque error, which also holds for continuous joints whose angles wrap.

The law runs in :func:`vdcpin.vdc.kernels.flexible_law`, over the gains and joint constants
copied into one array at construction (:attr:`FlexibleJoints.law`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from . import kernels
from .projection import ProjectedIntegrator


@dataclass(frozen=True)
class JointGains:
    """Gains of the flexible-joint law, arrays of length ``nv`` (paper Table 3).

    Units for a revolute joint (N, m for prismatic):

    Attributes:
        lam: :math:`\\lambda`, position error to required velocity (19), 1/s.
        k_p: Velocity error to torque (20), N·m·s/rad.
        k_I: Rate of the bounded integral term (21), N·m/rad.
        t_s_lower: Lower bound :math:`t_s^-` of the integral term, N·m.
        t_s_upper: Upper bound :math:`t_s^+` of the integral term, N·m.
        lam_q: Velocity error in the required motor velocity (23), 1.
        lam_phi: Motor position error in the required motor velocity (23), 1/s.
        lam_tau: Torque error in the required motor velocity (23), rad/(N·m·s).
        k_phi: Motor velocity feedback (18), N·m·s/rad.
        k_tau: Torque feedback (18), 1.
    """

    lam: np.ndarray
    k_p: np.ndarray
    k_I: np.ndarray
    t_s_lower: np.ndarray
    t_s_upper: np.ndarray
    lam_q: np.ndarray
    lam_phi: np.ndarray
    lam_tau: np.ndarray
    k_phi: np.ndarray
    k_tau: np.ndarray


@dataclass(frozen=True)
class JointSignals:
    """What the flexible-joint law computed at one tick (for logging), N·m, rad, s units."""

    tau_r: np.ndarray
    dtau_r: np.ndarray
    ddtau_r: np.ndarray
    t_s: np.ndarray
    phi_d: np.ndarray
    dphi_r: np.ndarray
    ddphi_r: np.ndarray
    u: np.ndarray


class FlexibleJoints:
    """The flexible-joint subsystems of a chain: law (18)-(23) and its bounded integral.

    Args:
        stiffness: Spring stiffness :math:`k`, N·m/rad.
        motor_inertia: Reflected motor inertia :math:`I`, kg·m².
        motor_friction: Viscous motor friction :math:`f`, N·m·s/rad.
        gains: The law's gains.
        torque_limit: The motors' torque limits, N·m (N); none by default. The controller's
            tick remembers whether each torque it computed was beyond its limit, for the
            anti-windup of the next tick (:func:`vdcpin.vdc.kernels.tick`).

    Attributes:
        k: Spring stiffness, N·m/rad.
        inertia: Reflected motor inertia, kg·m².
        friction: Viscous motor friction, N·m·s/rad.
        gains: The law's gains.
        t_s: The bounded integral term (21).
        law: Per joint, the gains in the order of :class:`JointGains` then ``k``, ``inertia``,
            ``friction``, the torque limit and the last tick's saturation, shape ``(nv, 15)``:
            what the kernel reads (columns ``LAW_*`` of :mod:`vdcpin.vdc.kernels`), filled at
            construction.
    """

    def __init__(
        self,
        stiffness: np.ndarray,
        motor_inertia: np.ndarray,
        motor_friction: np.ndarray,
        gains: JointGains,
        torque_limit: np.ndarray | float = np.inf,
    ) -> None:
        self.k = np.asarray(stiffness, dtype=float)
        self.inertia = np.asarray(motor_inertia, dtype=float)
        self.friction = np.asarray(motor_friction, dtype=float)
        self.gains = gains
        self._t_s = ProjectedIntegrator(gains.t_s_lower, gains.t_s_upper, gains.k_I)
        columns = [getattr(gains, field.name) for field in fields(gains)]
        columns += [self.k, self.inertia, self.friction, torque_limit, 0.0]
        self._law = np.ascontiguousarray(np.column_stack(np.broadcast_arrays(*columns)), float)

    @property
    def t_s(self) -> ProjectedIntegrator:
        """The bounded integral term (21) (read-only attribute: the controller's tick holds
        the address of its value)."""
        return self._t_s

    @property
    def law(self) -> np.ndarray:
        """The kernel's per-joint gains and constants, ``(nv, LAW_WIDTH)`` (read-only
        attribute, as :attr:`t_s`)."""
        return self._law

    def reset(self) -> None:
        """Zero the bounded integral term and forget the last tick's saturation."""
        self.t_s.reset()
        self._law[:, kernels.LAW_HELD] = 0.0

    @property
    def torque_limit(self) -> np.ndarray:
        """The motors' torque limits, N·m (N) (a copy; set it with :meth:`set_torque_limit`)."""
        return self._law[:, kernels.LAW_LIMIT].copy()

    def set_torque_limit(self, limit: np.ndarray | float) -> None:
        """Set the motors' torque limits, N·m (N): a positive number or one per joint."""
        self._law[:, kernels.LAW_LIMIT] = limit

    def control(
        self,
        *,
        s: np.ndarray,
        ds: np.ndarray,
        dds: np.ndarray,
        tau_od: np.ndarray,
        dtau_od: np.ndarray,
        ddtau_od: np.ndarray,
        dq: np.ndarray,
        ddq: np.ndarray,
        phi: np.ndarray,
        dphi: np.ndarray,
        tau: np.ndarray,
        dtau: np.ndarray,
        dt: float = 0.0,
    ) -> JointSignals:
        r"""Motor torques of law (18) at one tick.

        Args:
            s: Velocity error :math:`\dot q_r - \dot q`, rad/s.
            ds: Its time derivative :math:`\ddot q_r - \ddot q`, rad/s².
            dds: Its second time derivative, rad/s³.
            tau_od: Torque the links demand, :math:`S^T F_r` (eq. 20), N·m.
            dtau_od: Its time derivative, N·m/s.
            ddtau_od: Its second time derivative, N·m/s².
            dq: Link velocity :math:`\dot q`, rad/s.
            ddq: Link acceleration :math:`\ddot q`, rad/s².
            phi: Motor position :math:`\phi`, rad.
            dphi: Motor velocity :math:`\dot\phi`, rad/s.
            tau: Spring torque :math:`\tau = k(\phi - q)`, N·m.
            dtau: Its rate :math:`\dot\tau`, N·m/s.
            dt: The step :meth:`advance` will take, s: :math:`\dot t_s` is the rate of that
                step, stopped where it reaches a bound (0: the rate at the instant).

        Returns:
            The law's signals; ``u`` is the motor torque, N·m.
        """
        out = np.empty((kernels.OUT_ROWS, self.law.shape[0]))
        inputs = (s, ds, dds, tau_od, dtau_od, ddtau_od, dq, ddq, phi, dphi, tau, dtau)
        kernels.flexible_law(
            self.law, self.t_s.value, out, *(np.asarray(x, dtype=float) for x in inputs), float(dt)
        )
        return JointSignals(*out)

    def advance(self, s: np.ndarray, dt: float) -> None:
        """Integrate the bounded integral term (21) over one control period ``dt`` (s)."""
        self.t_s.step(s, dt)
