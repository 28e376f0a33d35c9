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

With the model's derivatives (the default) the whole tick is one compiled kernel
(:func:`vdcpin.vdc.kernels.tick`, called with its arrays by address,
:func:`~vdcpin.vdc.kernels.fast_tick`): the link acceleration and jerk by the articulated-body
algorithm (:func:`~vdcpin.vdc.kernels.link_motion`), then steps 1-4 over arrays allocated at
construction, with the exact rates of :math:`\tau_{od}` from the forward-mode derivatives of the
link recursion, the rigid-link recursion sharing the joint placements, twists and their rates of
the dynamics' passes. With ``derivatives="paper"`` (:math:`\ddot q`, :math:`\dot\tau_{od}`,
:math:`\ddot\tau_{od}` filtered differences, :math:`q^{(3)}` from the model, the paper's
reading) or ``"filtered"`` (every derivative a filtered difference, the jerk too: it diverges
at the paper's gains, kept for the record) the tick is cut after :math:`\tau_{od}` for the
filters (:func:`~vdcpin.vdc.kernels.tick_links`, :func:`~vdcpin.vdc.kernels.tick_joints`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config_file import positive_time
from ..exceptions import ConfigError
from ..robot import Robot
from ..robot_sources import bundled_robots_dir
from ..state import JointState, as_vectors, input_error
from ..trajectories import Reference
from . import kernels
from .derivatives import FilteredDerivatives, ModelDerivatives, PaperDerivatives
from .gains import VDCGains, default_gains, load_gains
from .joints import FlexibleJoints, JointSignals
from .links import RigidLinkChain, VirtualPowerFlows
from .parameters import nominal_parameters, parameter_bounds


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


def find_gains_file(robot: Robot) -> Path | None:
    """The gains file beside the URDF (``<stem>.gains.yaml``), else ``robots/<name>.gains.yaml``
    if vdcpin ships one, else ``None`` (the sidecar's search, for gains)."""
    candidates = [bundled_robots_dir() / f"{robot.name}.gains.yaml"]
    if robot.urdf_path is not None:
        urdf = Path(robot.urdf_path)
        candidates.insert(0, urdf.with_name(f"{urdf.stem}.gains.yaml"))
    return next((path for path in candidates if path.is_file()), None)


def find_gains(robot: Robot) -> VDCGains:
    """The gains of :func:`find_gains_file`, else :func:`default_gains`."""
    path = find_gains_file(robot)
    return load_gains(path, robot) if path is not None else default_gains(robot)


class VDCController:
    """Virtual decomposition control of a flexible-joint robot (paper sections 3.2-3.3).

    Args:
        robot: The robot as the controller knows it (URDF inertias are the nominal parameters).
        gains: Gains, or a gains YAML file; by default :func:`find_gains`.
        dt: Control period, s: the estimates and the integral term advance by ``dt`` per tick.
        derivatives: ``"model"`` (default: along the model's flow), ``"paper"`` (the
            paper's low-pass-filtered differences for :math:`\\ddot q, \\dot\\tau_{od},
            \\ddot\\tau_{od}`, the jerk from the model) or ``"filtered"`` (every derivative
            a filtered difference); see :mod:`vdcpin.vdc.derivatives`.
        cutoff_hz: Cut-off of the filters for ``derivatives="paper"`` or ``"filtered"``, Hz.
        derivative_model: The link parameters the model-based derivatives (all of
            ``"model"``, the jerk of ``"paper"``) use: ``"nominal"`` (default: the URDF's, a
            fixed model beside the adaptive one) or ``"estimate"`` (the current estimates
            :math:`\\hat\\theta`, the adaptive controller's own belief, at every tick).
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
        derivative_model: str = "nominal",
        theta_init: np.ndarray | None = None,
    ) -> None:
        kernels.declare_tick_types()
        if gains is None:
            gains = find_gains(robot)
        elif not isinstance(gains, VDCGains):
            gains = load_gains(gains, robot)
        self.robot = robot
        self.gains = gains
        self.dt = positive_time(dt, "dt")
        model = robot.model
        lower, upper = parameter_bounds(
            nominal_parameters(model),
            lower_ratio=gains.bounds.lower_ratio,
            upper_ratio=gains.bounds.upper_ratio,
            zero_band=gains.bounds.zero_band,
        )
        self._chain = RigidLinkChain(
            model,
            gain=gains.k_B,
            adaptation_rate=gains.rho,
            theta_init=theta_init,
            theta_lower=lower,
            theta_upper=upper,
        )
        self._joints = FlexibleJoints(
            robot.stiffness,
            robot.motor_inertia,
            robot.motor_friction,
            gains.joints,
            robot.torque_limit,
        )
        if derivatives == "model":
            self._derivatives = ModelDerivatives(model, robot.link_damping)
        elif derivatives == "paper":
            self._derivatives = PaperDerivatives(model, robot.link_damping, cutoff_hz, self.dt)
        elif derivatives == "filtered":
            self._derivatives = FilteredDerivatives(cutoff_hz, self.dt)
        else:
            raise ConfigError(
                f"derivatives must be 'model', 'paper' or 'filtered', got {derivatives!r}",
                key="derivatives",
            )
        if derivative_model not in ("nominal", "estimate"):
            raise ConfigError(
                f"derivative_model must be 'nominal' or 'estimate', got {derivative_model!r}",
                key="derivative_model",
            )
        self.derivative_model = derivative_model
        self._exact_rates = derivatives == "model"
        self._rates = np.zeros((kernels.RATE_ROWS, model.nv))
        self._joint_out = np.zeros((kernels.OUT_ROWS, model.nv))
        # The kernels' arguments that do not change between ticks, in their order: arrays the
        # components update in place (the estimates, the integral term), bound once. The
        # components never replace them (their attributes write into them, the arrays
        # themselves are read-only properties), so the model tick takes them by address.
        table, kin, links = self.links.buffers
        law, ts = self.joints.law, self.joints.t_s.value
        if self._exact_rates:
            self._refs = kernels.tick_refs(
                model.nq,
                derivative_model == "estimate",
                table,
                kin,
                links,
                self.derivatives.buffer,
                law,
                ts,
                self._joint_out,
                self._rates,
            )
        self._tick_args = (table, kin, links, law, ts, self._joint_out, self._rates)
        self._u = self._joint_out[kernels.OUT_U]
        self._theta = self.links.theta_hat  # a view of the buffer the tick updates in place
        self._jerk_parameters = None
        if derivatives == "paper" and derivative_model == "estimate":
            dyn = self.derivatives.model_derivatives.buffer
            self._jerk_parameters = dyn[
                : len(self._theta), kernels.DYN_THETA : kernels.DYN_THETA + 10
            ]
        self._last: float | None = None

    @property
    def links(self) -> RigidLinkChain:
        """The rigid-link subsystems and their adaptive law (read-only: the tick holds its
        arrays)."""
        return self._chain

    @property
    def joints(self) -> FlexibleJoints:
        """The flexible-joint law (read-only: the tick holds its arrays)."""
        return self._joints

    @property
    def derivatives(self) -> ModelDerivatives | PaperDerivatives | FilteredDerivatives:
        """The source of the link acceleration and jerk (read-only: the tick holds its
        arrays)."""
        return self._derivatives

    @property
    def theta_hat(self) -> np.ndarray:
        """Current parameter estimates, shape ``(n, 10)`` (Pinocchio's dynamic parameters)."""
        return self.links.theta_hat.copy()

    def set_torque_limit(self, limit: np.ndarray | float) -> None:
        """Tell the controller the motors' torque limits, N·m (N) (the robot's by default):
        while a motor's torque is beyond its limit, the bounded integral term of that joint
        stops integrating towards it and every estimate stops adapting (see :meth:`update`).
        :func:`vdcpin.simulation.simulate` calls it with the limits it applies."""
        self.joints.set_torque_limit(limit)

    def copy_theta_hat(self, out: np.ndarray) -> None:
        """Copy the current estimates into ``out``, shape ``(n, 10)``: :attr:`theta_hat`
        without a new array, as a log row takes it."""
        out[...] = self._theta

    @property
    def signals(self) -> VDCSignals | None:
        """Internal signals of the last tick (copies), ``None`` before the first one."""
        if self._last is None:
            return None
        rates, links = self._rates, self.links
        return VDCSignals(
            self._last,
            rates[kernels.RATE_E].copy(),
            rates[kernels.RATE_VR].copy(),
            rates[kernels.RATE_AR].copy(),
            rates[kernels.RATE_A].copy(),
            rates[kernels.RATE_J].copy(),
            links.tau_od.copy(),
            links.dtau_od.copy(),
            links.ddtau_od.copy(),
            JointSignals(*self._joint_out.copy()),
        )

    def reset(self) -> None:
        """Restore the initial estimates, zero the integral term, forget derivative history."""
        self.links.reset()
        self.joints.reset()
        self.derivatives.reset()
        self._last = None

    def _tick(self, state: JointState, reference: Reference) -> int:
        r = reference
        return kernels.fast_tick(
            self._refs, state.q, state.v, state.phi, state.dphi, state.tau, state.dtau,
            r.q, r.dq, r.ddq, r.dddq, r.ddddq, self.dt,
        )  # fmt: skip

    def update(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        """Motor torques for the coming control period.

        Anti-windup by conditional integration (Åström & Hägglund, *Advanced PID Control*,
        ISA 2006, sec. 3.5): when the torque of joint :math:`i` at the last tick was beyond its
        limit :math:`\\bar u_i` (:meth:`set_torque_limit`), the bounded integral (21) of that
        joint does not integrate this tick if :math:`s_i` pushes it further that way,

        .. math::

            \\dot t_{s,i} = 0 \\quad \\text{if}\\quad \\sigma_i s_i > 0, \\qquad
            \\sigma_i = \\operatorname{sign}(u_i) \\text{ if } |u_i| > \\bar u_i
            \\text{ else } 0,

        and while any joint was saturated every estimate holds (:math:`\\dot{\\hat\\theta} =
        0` in eq. 10 and in the rates fed into :math:`\\dot\\tau_{od}`, :math:`\\ddot
        \\tau_{od}`): what the links did then says little about their parameters, since the
        motors did not deliver the torque the law asked for. The returned torque itself is not
        clipped (the plant's drive does that).

        Args:
            t: Time, s.
            reference: Desired motion at ``t`` (joint coordinates and four derivatives).
            state: Measured or estimated state at ``t``.

        Returns:
            The motor torques :math:`u`, N·m (N), size ``nv``: a view of an internal array,
            overwritten by the next call.

        Raises:
            ConfigError: An input is not a vector of the model's size or holds a value that is
                not finite (``key`` names it, ``joint`` the joint); the controller is left as
                it was.
        """
        if self._exact_rates:  # one kernel call, the inputs checked first
            try:
                status = self._tick(state, reference)
            except TypeError:  # not C-ordered float vectors
                state, reference = as_vectors(state, reference)
                status = self._tick(state, reference)
            if status:
                raise input_error(status, self.robot.model, state, reference)
            self._last = t
            return self._u
        state, reference = kernels.require_inputs(self.robot.model, state, reference)
        table, kin, links, law, ts, out, rates = self._tick_args
        q, v = state.q, state.v
        if self._jerk_parameters is not None:  # "paper"'s jerk from the current estimates
            self._jerk_parameters[...] = self._theta
        rates[kernels.RATE_A], rates[kernels.RATE_J] = self.derivatives.link_motion(
            q, v, state.tau, state.dtau
        )
        kernels.tick_links(
            table,
            kin,
            links,
            law,
            rates,
            q,
            reference.q,
            reference.dq,
            reference.ddq,
            reference.dddq,
            reference.ddddq,
            v,
            0,
            self.dt,
        )
        dtau_od, ddtau_od = self.derivatives.torque_rates(self.links.tau_od)
        self.links.dtau_od = dtau_od
        self.links.ddtau_od = ddtau_od
        kernels.tick_joints(
            links, law, ts, out, rates, v, state.phi, state.dphi, state.tau, state.dtau, self.dt
        )
        self._last = t
        return self._u

    def virtual_power_flows(self, F: np.ndarray) -> VirtualPowerFlows:
        """Virtual power flows (eq. 1) of the last tick, given the actual joint wrenches ``F``.

        Args:
            F: Actual wrench on each link through its joint, link frame, shape ``(n, 6)`` (or
                Pinocchio's ``data.f`` after ``rnea`` at the actual motion).
        """
        return self.links.virtual_power_flows(F)
