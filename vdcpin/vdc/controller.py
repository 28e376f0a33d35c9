r"""The VDC controller of a flexible-joint robot: rigid links, flexible joints, one tick.

Per control tick, from the reference :math:`q_d(t)` (to its fourth derivative) and the state
the sensors or an observer give:

1. Required joint velocity :math:`\dot q_r = \dot q_d + \lambda (q_d - q)` (19) and its
   derivatives, with :math:`\ddot q` and :math:`q^{(3)}` from :mod:`vdcpin.vdc.derivatives`.
2. Rigid links (:class:`vdcpin.vdc.RigidLinkChain`): required twists base to tip, adaptive
   wrenches (9), force recursion tip to base (15): :math:`\tau_{od} = S^T F_r`; its two time
   derivatives.
3. Flexible joints (:class:`vdcpin.vdc.joints.FlexibleJoints`): law (18)-(23) gives the motor
   torque :math:`u`.
4. The estimates :math:`\hat\theta` (10) and the bounded integral :math:`t_s` (21) advance over
   the control period with the P function.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..exceptions import ConfigError
from ..robot import Robot
from ..robot_sources import bundled_robots_dir
from ..state import JointState
from ..trajectories import Reference
from .derivatives import FilteredDerivatives, ModelDerivatives
from .gains import VDCGains, default_gains, load_gains
from .joints import FlexibleJoints, JointSignals
from .links import RigidLinkChain, VirtualPowerFlows
from .parameters import parameter_bounds
from .projection import projected_rate


@dataclass(frozen=True)
class VDCSignals:
    """Internal signals of one tick, for logging (rad, s, N·m units).

    Attributes:
        t: Time, s.
        e: Link position error :math:`q_d - q`.
        v_r: Required joint velocity :math:`\\dot q_r` (19).
        a_r: Its derivative :math:`\\ddot q_r`.
        ddq: Link acceleration used by the law.
        dddq: Link jerk used by the law.
        tau_od: Torque the links demand, :math:`S^T F_r`.
        dtau_od: Its time derivative.
        ddtau_od: Its second time derivative.
        joints: Signals of the flexible-joint law (``tau_r``, ``phi_d``, ``u``, ...).
    """

    t: float
    e: np.ndarray
    v_r: np.ndarray
    a_r: np.ndarray
    ddq: np.ndarray
    dddq: np.ndarray
    tau_od: np.ndarray
    dtau_od: np.ndarray
    ddtau_od: np.ndarray
    joints: JointSignals


def find_gains(robot: Robot) -> VDCGains:
    """``robots/<name>.gains.yaml`` if vdcpin ships one, :func:`default_gains` otherwise."""
    path = bundled_robots_dir() / f"{robot.name}.gains.yaml"
    return load_gains(path, robot) if path.is_file() else default_gains(robot)


class VDCController:
    """Virtual decomposition control of a flexible-joint robot (paper sections 3.2-3.3).

    Args:
        robot: The robot as the controller knows it (URDF inertias are the nominal parameters).
        gains: Gains, or a gains YAML file; by default :func:`find_gains`.
        dt: Control period, s: the estimates and the integral term advance by ``dt`` per tick.
        derivatives: ``"model"`` (default: along the model's flow) or ``"filtered"`` (the
            paper's low-pass-filtered differences); see :mod:`vdcpin.vdc.derivatives`.
        cutoff_hz: Cut-off of the filters for ``derivatives="filtered"``, Hz.
        theta_init: Initial parameter estimates, shape ``(n, 10)``; nominal by default.
    """

    def __init__(
        self,
        robot: Robot,
        gains: VDCGains | str | Path | None = None,
        *,
        dt: float,
        derivatives: str = "model",
        cutoff_hz: float = 50.0,
        theta_init: np.ndarray | None = None,
    ) -> None:
        if gains is None:
            gains = find_gains(robot)
        elif not isinstance(gains, VDCGains):
            gains = load_gains(gains, robot)
        self.robot = robot
        self.gains = gains
        self.dt = float(dt)
        model = robot.model
        self._neutral = pin.neutral(model)
        self._wraps = model.nq != model.nv
        links = RigidLinkChain(model, gain=gains.k_B)
        lower, upper = parameter_bounds(
            links.theta_nominal,
            lower_ratio=gains.bounds.lower_ratio,
            upper_ratio=gains.bounds.upper_ratio,
            zero_band=gains.bounds.zero_band,
        )
        self.links = RigidLinkChain(
            model,
            gain=gains.k_B,
            adaptation_rate=gains.rho,
            theta_init=theta_init,
            theta_lower=lower,
            theta_upper=upper,
        )
        self._shifted = links  # evaluates the recursion at t ± h for the derivatives
        self.joints = FlexibleJoints(
            robot.stiffness, robot.motor_inertia, robot.motor_friction, gains.joints
        )
        if derivatives == "model":
            self.derivatives = ModelDerivatives(model, robot.link_damping)
        elif derivatives == "filtered":
            self.derivatives = FilteredDerivatives(cutoff_hz, self.dt)
        else:
            raise ConfigError(
                f"derivatives must be 'model' or 'filtered', got {derivatives!r}",
                key="derivatives",
            )
        self.signals: VDCSignals | None = None

    @property
    def theta_hat(self) -> np.ndarray:
        """Current parameter estimates, shape ``(n, 10)`` (Pinocchio's dynamic parameters)."""
        return self.links.theta_hat.copy()

    def reset(self) -> None:
        """Restore the initial estimates, zero the integral term, forget derivative history."""
        self.links.reset()
        self.joints.reset()
        self.derivatives.reset()
        self.signals = None

    def _position_error(self, q: np.ndarray, q_d: np.ndarray) -> np.ndarray:
        if self._wraps:
            target = pin.integrate(self.robot.model, self._neutral, q_d)
            return pin.difference(self.robot.model, q, target)
        return q_d - q

    def update(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        """Motor torques for the coming control period.

        Args:
            t: Time, s.
            reference: Desired motion at ``t`` (joint coordinates and four derivatives).
            state: Measured or estimated state at ``t``.

        Returns:
            The motor torques :math:`u`, N·m (N), size ``nv``.
        """
        lam = self.gains.joints.lam
        q, v = state.q, state.v
        e = self._position_error(q, reference.q)
        v_r = reference.dq + lam * e  # (19)
        ddq, dddq = self.derivatives.link_motion(q, v, state.tau, state.dtau)
        a_r = reference.ddq + lam * (reference.dq - v)
        j_r = reference.dddq + lam * (reference.ddq - ddq)
        snap_r = reference.ddddq + lam * (reference.dddq - dddq)
        tau_od = self.links.update(q, v, v_r, a_r).copy()  # (9), (15)
        links = self.links
        theta_rate = projected_rate(
            links.theta_hat, links.s, links.adaptation_rate, links.theta_lower, links.theta_upper
        )
        model, shifted = self.robot.model, self._shifted

        def tau_od_at(h: float) -> np.ndarray:
            shifted.theta_hat[...] = links.theta_hat + h * theta_rate
            q_h = pin.integrate(model, q, h * v + h * h / 2 * ddq + h**3 / 6 * dddq)
            return shifted.update(
                q_h,
                v + h * ddq + h * h / 2 * dddq,
                v_r + h * a_r + h * h / 2 * j_r,
                a_r + h * j_r + h * h / 2 * snap_r,
            ).copy()

        dtau_od, ddtau_od = self.derivatives.torque_rates(tau_od_at, tau_od)
        s = v_r - v
        joint_signals = self.joints.control(
            s=s,
            ds=a_r - ddq,
            dds=j_r - dddq,
            tau_od=tau_od,
            dtau_od=dtau_od,
            ddtau_od=ddtau_od,
            dq=v,
            ddq=ddq,
            phi=state.phi,
            dphi=state.dphi,
            tau=state.tau,
            dtau=state.dtau,
        )
        self.signals = VDCSignals(
            t, e, v_r, a_r, ddq, dddq, tau_od, dtau_od, ddtau_od, joint_signals
        )
        self.links.adapt(self.dt)  # (10)
        self.joints.advance(s, self.dt)  # (21)
        return joint_signals.u

    def virtual_power_flows(self, F: np.ndarray) -> VirtualPowerFlows:
        """Virtual power flows (eq. 1) of the last tick, given the actual joint wrenches ``F``.

        Args:
            F: Actual wrench on each link through its joint, link frame, shape ``(n, 6)`` (or
                Pinocchio's ``data.f`` after ``rnea`` at the actual motion).
        """
        return self.links.virtual_power_flows(F)
