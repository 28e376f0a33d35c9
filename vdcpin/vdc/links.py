r"""Rigid-link subsystems of Virtual Decomposition Control (paper section 3.2).

The robot is cut at every joint. Link ``k`` (Pinocchio joint ``k + 1``) is a rigid body in its
own frame (eq. 7):

.. math::

    M_k \dot V_k + C_B(V_k) V_k + G_k = F^*_k,

with the conventions of :mod:`vdcpin.vdc.spatial` (twists linear first, body frame; ten dynamic
parameters; Pinocchio's skew-symmetric :math:`C_B`). Per control tick, from the measured
:math:`(q, \dot q)` and the required joint velocity and acceleration
:math:`(\dot q_r, \ddot q_r)`:

1. Twists, base to tip (eq. 11-13), with :math:`X_k = {}^kX_{p(k)}(q)` evaluated at the
   ACTUAL configuration (the frames move with the robot):

   .. math::

       V_k &= X_k V_{p} + S_k \dot q_k \\
       V_{r,k} &= X_k V_{r,p} + S_k \dot q_{r,k} \\
       \dot V_{r,k} &= X_k \dot V_{r,p} + S_k \ddot q_{r,k} + V_{r,k} \times S_k \dot q_k

   The last term is :math:`\dot X_k V_{r,p}` with :math:`\dot X_k = -(S_k \dot q_k)\times X_k`:
   the frame rate is driven by the actual joint rate :math:`\dot q_k`, not by
   :math:`\dot q_{r,k}`. :math:`\dot V_{r,k}` is the derivative of the body-frame components.
2. Required net wrench of each link (eq. 8-9):
   :math:`F^*_{r,k} = Y_k \hat\theta_k + K_{B,k} (V_{r,k} - V_k)`, with
   :math:`Y_k \theta_k = M_k \dot V_{r,k} + C_B(V_k) V_{r,k} + G_k`.
3. Required wrenches at the cuts, tip to base (eq. 15):
   :math:`F_{r,k} = F^*_{r,k} + \sum_{c \in \text{children}(k)} X_c^T F_{r,c}`, and the joint
   torque the links require :math:`\tau_{od,k} = S_k^T F_{r,k}` (N·m, or N for a prismatic
   joint).
4. Adaptation (eq. 10) on demand: :math:`\hat\theta` follows the P function driven by
   :math:`s_k = Y_k^T (V_{r,k} - V_k)` (:mod:`vdcpin.vdc.projection`).

Given the rates of the inputs (:math:`\ddot q`, :math:`q_r^{(3)}`, then :math:`q^{(3)}`,
:math:`q_r^{(4)}`), :meth:`RigidLinkChain.update` also gives the first two time derivatives of
:math:`\tau_{od}`, exactly, by carrying the derivatives of every quantity through the same
recursion (forward-mode differentiation, :mod:`vdcpin.vdc.kernels`), with the estimates moving
at their rate :math:`\rho\kappa s` (eq. 10). The recursion runs in one compiled kernel over
arrays allocated at construction (one row per link); the attributes are views of them.

With exact parameters, :math:`K_B = 0` and :math:`\dot q_r = \dot q`, :math:`\ddot q_r = \ddot q`
this is the recursive Newton-Euler algorithm (:func:`inverse_dynamics` equals
``pinocchio.rnea``); with :math:`\dot q_r \ne \dot q` it is
:math:`M(q)\ddot q_r + C(q, \dot q) \dot q_r + g(q)` with Pinocchio's Coriolis matrix.

Virtual power flows (eq. 1). At joint ``k`` there are two cutting points: :math:`T_k`, fixed to
the parent link, and :math:`B_k`, fixed to link ``k``. The wrench through the joint is
:math:`F_k` at both (expressed in the link frame, the joint frame at :math:`q`):

.. math::

    p_{B_k} = (V_{r,k} - V_k)^T (F_{r,k} - F_k), \qquad
    p_{T_k} = (X_k (V_{r,p} - V_p))^T (F_{r,k} - F_k).

Link ``k`` sees :math:`p_{B_k} - \sum_c p_{T_c}` (eq. 40), its joint
:math:`p_{T_k} - p_{B_k} = -(\dot q_{r,k} - \dot q_k)(\tau_{od,k} - \tau_k)` (eq. 44); adjacent
subsystems see each flow with opposite signs, so the sum over the robot telescopes to the flow at
the base, which is zero (eq. 45-46).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..exceptions import ConfigError
from . import kernels
from .kinematics import ChainKinematics
from .parameters import nominal_parameters, parameter_bounds
from .projection import check_bounds
from .spatial import NUM_PARAMETERS, link_regressor, spatial_inertia


def _per_link(value: ArrayLike, n: int, width: int, name: str) -> np.ndarray:
    """Broadcast a scalar, a per-link ``(n,)`` or a full ``(n, width)`` setting to ``(n, width)``.

    Args:
        value: The setting.
        n: Number of links.
        width: Entries per link.
        name: Setting name, for the error message.

    Returns:
        A new array of shape ``(n, width)``.
    """
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        out = np.full((n, width), float(array))
    elif array.shape == (n,):
        out = np.repeat(array[:, None], width, axis=1)
    elif array.shape == (n, width):
        out = array.copy()
    else:
        raise ConfigError(
            f"{name} must be a scalar, one value per link ({n},) or ({n}, {width}); "
            f"got shape {array.shape}",
            key=name,
        )
    if not np.all(np.isfinite(out)) or np.any(out < 0.0):
        raise ConfigError(f"{name} must be finite and >= 0", key=name)
    return out


@dataclass(frozen=True)
class VirtualPowerFlows:
    r"""Virtual power flows at the cutting points of the joints (eq. 1), in W.

    Attributes:
        parent_side: :math:`p_{T_k}`, at the cut on the parent's side of joint ``k``;
            shape ``(n,)``. Zero for joints on the fixed base.
        link_side: :math:`p_{B_k}`, at the cut on link ``k``'s side of joint ``k``;
            shape ``(n,)``.
        parents: Parent link of each link, ``-1`` for the base; shape ``(n,)``.
    """

    parent_side: np.ndarray
    link_side: np.ndarray
    parents: np.ndarray

    @property
    def link_net(self) -> np.ndarray:
        r"""Net flow into each link subsystem, :math:`p_{B_k} - \sum_c p_{T_c}` (eq. 40)."""
        net = self.link_side.copy()
        for c, p in enumerate(self.parents):
            if p >= 0:
                net[p] -= self.parent_side[c]
        return net

    @property
    def joint_net(self) -> np.ndarray:
        r"""Net flow into each joint subsystem, :math:`p_{T_k} - p_{B_k}` (eq. 44)."""
        return self.parent_side - self.link_side

    @property
    def total(self) -> float:
        """Sum of all net flows: the flows at the fixed base (zero) once adjacent terms cancel."""
        return float(self.link_net.sum() + self.joint_net.sum())


class _BufferView:
    """An attribute holding a view of the kernels' arrays; assigning to it copies in place.

    The first assignment (in ``__init__``) binds the view; later ones write through it, so the
    kernels always see the value.
    """

    def __set_name__(self, owner: type, name: str) -> None:
        self.key = f"_view_{name}"

    def __get__(self, obj: object, objtype: type | None = None):
        return self if obj is None else obj.__dict__[self.key]

    def __set__(self, obj: object, value: ArrayLike) -> None:
        if self.key in obj.__dict__:
            obj.__dict__[self.key][...] = value
        else:
            obj.__dict__[self.key] = value


class RigidLinkChain:
    r"""The rigid-link subsystems of a robot and their adaptive VDC law (eq. 7-15).

    Args:
        model: Pinocchio model of the robot as the controller knows it (revolute, continuous or
            prismatic joints); its inertias are the nominal parameters.
        gain: :math:`K_B`, diagonal feedback gain of eq. (9): a scalar, one value per link
            ``(n,)`` or the diagonal per link ``(n, 6)``; N·s/m (linear rows) and N·m·s/rad
            (angular rows). Zero by default.
        adaptation_rate: :math:`\rho` of eq. (10): a scalar, ``(n,)`` or ``(n, 10)``. Zero
            (fixed parameters) by default.
        theta_init: Initial estimates :math:`\hat\theta(0)`, shape ``(n, 10)``; the nominal
            parameters by default.
        theta_lower: Lower bounds :math:`\theta^-`, shape ``(n, 10)``; by default
            :func:`vdcpin.vdc.parameters.parameter_bounds` of the nominal parameters (60 % to
            180 %, widened around zero).
        theta_upper: Upper bounds :math:`\theta^+`, shape ``(n, 10)``; same default.

    Attributes:
        kinematics: The joint kinematics (:attr:`~ChainKinematics.X`, ``S``, ``parents``).
        n: Number of links.
        S: Motion subspaces, shape ``(n, 6)`` (alias of ``kinematics.S``).
        X: Motion transforms parent to link at the last :meth:`update`, shape ``(n, 6, 6)``.
        inertias: Nominal spatial inertias at the link frames, shape ``(n, 6, 6)``.
        theta_nominal: Nominal parameters, shape ``(n, 10)``.
        theta_lower: Lower bounds of the estimates, shape ``(n, 10)``.
        theta_upper: Upper bounds of the estimates, shape ``(n, 10)``.
        theta_init: Estimates restored by :meth:`reset`, shape ``(n, 10)``.
        theta_hat: Current estimates :math:`\hat\theta`, shape ``(n, 10)``.
        theta_rate: Their rate at the last :meth:`update`, per second, shape ``(n, 10)``:
            :math:`\rho\kappa s` (eq. 10), or, where the step of ``dt`` given to
            :meth:`update` stops at a bound, the rate that reaches it
            (:func:`vdcpin.vdc.kernels.step_rate`).
        gain: Diagonals of :math:`K_B`, shape ``(n, 6)``.
        adaptation_rate: :math:`\rho`, shape ``(n, 10)``.
        gravity: Gravity acceleration ``[g; 0]`` in each link frame, m/s², shape ``(n, 6)``.
        V: Actual twists, shape ``(n, 6)``.
        V_r: Required twists, shape ``(n, 6)``.
        dV_r: Time derivatives of the required twists (body-frame components), ``(n, 6)``.
        F_star_r: Required net wrenches :math:`F^*_r` (eq. 9), N and N·m, shape ``(n, 6)``.
        F_r: Required wrenches through the joints :math:`F_r` (eq. 15), shape ``(n, 6)``.
        s: Adaptation signals :math:`Y^T (V_r - V)`, shape ``(n, 10)``.
        tau_od: Joint torques required by the links, shape ``(nv,)``.
        dtau_od: Time derivative of :attr:`tau_od`, N·m/s (N/s), shape ``(nv,)``; NaN unless
            :meth:`update` was given the first rates.
        ddtau_od: Second time derivative, N·m/s² (N/s²); NaN unless :meth:`update` was given
            the second rates.

    The arrays are views of :attr:`buffers` (but :attr:`X`, formed on access): assigning to an
    attribute copies into it. The recursion carries :math:`\dot V_r - g` (gravity folded into
    the required acceleration, as the recursive Newton-Euler algorithm does) and stores
    :attr:`dV_r` and :attr:`gravity` beside it for the attributes.
    """

    theta_lower = _BufferView()
    theta_upper = _BufferView()
    theta_hat = _BufferView()
    theta_rate = _BufferView()
    gain = _BufferView()
    adaptation_rate = _BufferView()
    gravity = _BufferView()
    V = _BufferView()
    V_r = _BufferView()
    dV_r = _BufferView()
    F_star_r = _BufferView()
    F_r = _BufferView()
    s = _BufferView()
    tau_od = _BufferView()
    dtau_od = _BufferView()
    ddtau_od = _BufferView()

    def __init__(
        self,
        model: pin.Model,
        *,
        gain: ArrayLike = 0.0,
        adaptation_rate: ArrayLike = 0.0,
        theta_init: ArrayLike | None = None,
        theta_lower: ArrayLike | None = None,
        theta_upper: ArrayLike | None = None,
    ) -> None:
        self.kinematics = ChainKinematics(model)
        n = self.kinematics.n
        self.n = n
        self.nq = model.nq
        self.nv = model.nv
        self.S = self.kinematics.S
        self.theta_nominal = nominal_parameters(model)
        self.inertias = spatial_inertia(self.theta_nominal)
        self._links = np.zeros((n + 1, kernels.LINK_WIDTH))  # row n: the fixed base
        self._links[n, kernels.LINK_G : kernels.LINK_G + 6] = model.gravity.vector
        self._links[n, kernels.LINK_A : kernels.LINK_A + 6] = -model.gravity.vector
        self.gain = self._view(kernels.LINK_KB, 6)
        self.adaptation_rate = self._view(kernels.LINK_RHO, NUM_PARAMETERS)
        self.theta_lower = self._view(kernels.LINK_LO, NUM_PARAMETERS)
        self.theta_upper = self._view(kernels.LINK_HI, NUM_PARAMETERS)
        self.theta_hat = self._view(kernels.LINK_THETA, NUM_PARAMETERS)
        self.theta_rate = self._view(kernels.LINK_THETA_RATE, NUM_PARAMETERS)
        self.s = self._view(kernels.LINK_S, NUM_PARAMETERS)
        self.V = self._view(kernels.LINK_V, 6)
        self.V_r = self._view(kernels.LINK_VR, 6)
        self.dV_r = self._view(kernels.LINK_DVR, 6)
        self.gravity = self._view(kernels.LINK_G, 6)
        self.F_star_r = self._view(kernels.LINK_FS, 6)
        self.F_r = self._view(kernels.LINK_FR, 6)
        self.tau_od = self._links[:n, kernels.LINK_TAU]
        self.dtau_od = self._links[:n, kernels.LINK_TAU + 1]
        self.ddtau_od = self._links[:n, kernels.LINK_TAU + 2]
        self.gain = _per_link(gain, n, 6, "gain")
        self.adaptation_rate = _per_link(adaptation_rate, n, NUM_PARAMETERS, "adaptation_rate")
        default_lower, default_upper = parameter_bounds(self.theta_nominal)
        self.theta_lower = self._parameter_array(theta_lower, default_lower, "theta_lower")
        self.theta_upper = self._parameter_array(theta_upper, default_upper, "theta_upper")
        self.theta_init = self._parameter_array(theta_init, self.theta_nominal, "theta_init")
        check_bounds(self.theta_lower, self.theta_upper, self.theta_init, name="theta_init")
        self.theta_hat = self.theta_init
        self.reset()

    def _view(self, column: int, width: int) -> np.ndarray:
        return self._links[: self.n, column : column + width]

    def _parameter_array(self, value: ArrayLike | None, default: np.ndarray, name: str):
        if value is None:
            return default.copy()
        array = np.array(value, dtype=float)
        if array.shape != (self.n, NUM_PARAMETERS):
            raise ConfigError(
                f"{name} must have shape ({self.n}, {NUM_PARAMETERS}), got {array.shape}", key=name
            )
        return array

    @property
    def X(self) -> np.ndarray:
        """Motion transforms parent to link at the last :meth:`update`, ``(n, 6, 6)``."""
        return self.kinematics.X

    @property
    def buffers(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(table, kin, links)``, the arrays the kernels work on (:mod:`vdcpin.vdc.kernels`)."""
        return self.kinematics.table, self.kinematics.buffer, self._links

    @property
    def Y(self) -> np.ndarray:
        r"""Regressors :math:`Y_B` (eq. 8) at the last :meth:`update`, shape ``(n, 6, 10)``.

        Evaluated on access from :attr:`V`, :attr:`V_r`, :attr:`dV_r` and :attr:`gravity`
        (:func:`vdcpin.vdc.spatial.link_regressor`): the recursion itself needs only the
        products :math:`Y\hat\theta` and :math:`Y^T (V_r - V)`, which it forms directly.
        """
        return link_regressor(self.V, self.V_r, self.dV_r, self.gravity)

    @property
    def velocity_error(self) -> np.ndarray:
        r"""Twist errors :math:`V_r - V` at the last :meth:`update`, shape ``(n, 6)``."""
        return self.V_r - self.V

    def _joint_vector(self, name: str, value: ArrayLike) -> np.ndarray:
        array = np.asarray(value, dtype=float)
        if array.shape != (self.nv,):
            raise ConfigError(f"{name} must have shape ({self.nv},), got {array.shape}")
        return array

    def update(
        self,
        q: np.ndarray,
        v: np.ndarray,
        v_r: np.ndarray,
        a_r: np.ndarray,
        *,
        a: np.ndarray | None = None,
        j_r: np.ndarray | None = None,
        j: np.ndarray | None = None,
        snap_r: np.ndarray | None = None,
        dt: float = 0.0,
    ) -> np.ndarray:
        r"""Run the VDC recursion of the rigid links for one control tick.

        Fills :attr:`X`, :attr:`gravity`, :attr:`V`, :attr:`V_r`, :attr:`dV_r`,
        :attr:`F_star_r`, :attr:`F_r`, :attr:`s`, :attr:`theta_rate` and :attr:`tau_od` with
        the current estimates :attr:`theta_hat`; does not adapt them (see :meth:`adapt`).
        Given the rates of the inputs, also :attr:`dtau_od` (with ``a`` and ``j_r``) and
        :attr:`ddtau_od` (with ``j`` and ``snap_r`` too): the exact time derivatives along the
        motion, the estimates moving at :attr:`theta_rate`.

        Args:
            q: Actual configuration, shape ``(nq,)``.
            v: Actual joint velocity :math:`\dot q`, rad/s (m/s), shape ``(nv,)``.
            v_r: Required joint velocity :math:`\dot q_r` (eq. 19), shape ``(nv,)``.
            a_r: Its time derivative :math:`\ddot q_r`, rad/s² (m/s²), shape ``(nv,)``.
            a: Actual joint acceleration :math:`\ddot q`, rad/s², shape ``(nv,)``.
            j_r: :math:`q_r^{(3)}`, the rate of ``a_r``, rad/s³, shape ``(nv,)``.
            j: Actual joint jerk :math:`q^{(3)}`, rad/s³, shape ``(nv,)``.
            snap_r: :math:`q_r^{(4)}`, the rate of ``j_r``, rad/s⁴, shape ``(nv,)``.
            dt: The step :meth:`adapt` will take, s: :attr:`theta_rate` is the rate of that
                step, so that the rates fed forward are those of the estimates used next
                (0: the rate at the instant).

        Returns:
            :attr:`tau_od`, the joint torques the links require, N·m (N); the attribute
            itself, overwritten by the next call.
        """
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            raise ConfigError(f"q must have shape ({self.nq},), got {q.shape}")
        v = self._joint_vector("v", v)
        v_r = self._joint_vector("v_r", v_r)
        a_r = self._joint_vector("a_r", a_r)
        given = tuple(x is not None for x in (a, j_r, j, snap_r))
        order = {(False,) * 4: 0, (True, True, False, False): 1, (True,) * 4: 2}.get(given)
        if order is None:
            raise ConfigError("rates: give a and j_r (first), or a, j_r, j and snap_r (second)")
        a = v if a is None else self._joint_vector("a", a)
        j_r = v if j_r is None else self._joint_vector("j_r", j_r)
        j = v if j is None else self._joint_vector("j", j)
        snap_r = v if snap_r is None else self._joint_vector("snap_r", snap_r)
        if not dt >= 0.0:
            raise ConfigError(f"time step must be >= 0 s, got {dt}", key="dt")
        table, kin, links = self.buffers
        kernels.recursion(
            table, kin, links, q, v, v_r, a_r, a, j_r, j, snap_r, order, float(dt), False
        )
        if order < 2:
            self.ddtau_od[...] = np.nan
        if order < 1:
            self.dtau_od[...] = np.nan
        return self.tau_od

    def adapt(self, dt: float) -> np.ndarray:
        r"""Advance the estimates over ``dt`` with the P function (eq. 10).

        Uses the signals :attr:`s` of the last :meth:`update`, held over the step:
        :math:`\hat\theta \leftarrow \mathrm{clip}(\hat\theta + \rho\kappa s\,\Delta t,
        \theta^-, \theta^+)`.

        Args:
            dt: Step length, s (>= 0).

        Returns:
            :attr:`theta_hat`, updated in place.
        """
        if not dt >= 0.0:
            raise ConfigError(f"time step must be >= 0 s, got {dt}")
        kernels.adapt(self._links, float(dt))
        return self.theta_hat

    def reset(self, theta_hat: ArrayLike | None = None) -> None:
        """Restore the initial estimates (or set ``theta_hat``) and clear the per-tick arrays.

        Args:
            theta_hat: New estimates, shape ``(n, 10)``, inside the bounds; :attr:`theta_init`
                if ``None``.
        """
        if theta_hat is None:
            self.theta_hat = self.theta_init
        else:
            new = self._parameter_array(theta_hat, self.theta_init, "theta_hat")
            check_bounds(self.theta_lower, self.theta_upper, new, name="theta_hat")
            self.theta_hat = new
        self._links[: self.n, kernels.LINK_THETA_RATE :] = 0.0  # every per-tick column
        self.dtau_od[...] = np.nan
        self.ddtau_od[...] = np.nan

    def virtual_power_flows(self, F: ArrayLike | Sequence[pin.Force]) -> VirtualPowerFlows:
        r"""Virtual power flows at every cut, given the actual wrenches through the joints.

        Uses the twists and required wrenches of the last :meth:`update`.

        Args:
            F: Actual wrench :math:`F_k` exerted on link ``k`` through joint ``k``, in the link
                frame, N and N·m: an array of shape ``(n, 6)``, or Pinocchio's ``data.f`` after
                ``pinocchio.rnea(model, data, q, v, a)`` (its universe entry is dropped).

        Returns:
            The flows :math:`p_{T_k}` and :math:`p_{B_k}` (eq. 1).
        """
        if not isinstance(F, np.ndarray) and len(F) and isinstance(F[0], pin.Force):
            forces = [f.vector for f in F]
            F = np.array(forces[1:] if len(forces) == self.n + 1 else forces)
        F = np.ascontiguousarray(F, dtype=float)
        if F.shape != (self.n, 6):
            raise ConfigError(f"F must have shape ({self.n}, 6), got {F.shape}")
        parent_side = np.zeros(self.n)
        link_side = np.zeros(self.n)
        kernels.power_flows(*self.buffers, F, parent_side, link_side)
        return VirtualPowerFlows(
            parent_side=parent_side,
            link_side=link_side,
            parents=self.kinematics.parents.copy(),
        )


def inverse_dynamics(model: pin.Model, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    r"""Joint torques by the VDC recursion with exact parameters, :math:`K_B = 0`,
    :math:`\dot q_r = \dot q` and :math:`\ddot q_r = \ddot q`.

    This is the recursive Newton-Euler algorithm written as VDC does; it equals
    ``pinocchio.rnea(model, data, q, v, a)``.

    Args:
        model: Pinocchio model (revolute, continuous or prismatic joints).
        q: Configuration, shape ``(nq,)``.
        v: Joint velocity, shape ``(nv,)``.
        a: Joint acceleration, shape ``(nv,)``.

    Returns:
        Joint torques, N·m (N), shape ``(nv,)``.
    """
    return RigidLinkChain(model).update(q, v, v, a).copy()
