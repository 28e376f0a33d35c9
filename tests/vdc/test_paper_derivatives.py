"""The paper's derivatives (``derivatives="paper"``): filtered differences, the jerk from the
model; bounded on the paper's case where every-derivative-filtered diverges."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import vdcpin
from vdcpin.reproduction import ReproductionSettings, reproduce
from vdcpin.state import JointState
from vdcpin.trajectories import Reference
from vdcpin.vdc import kernels
from vdcpin.vdc.controller import VDCController
from vdcpin.vdc.derivatives import FilteredDerivatives, ModelDerivatives
from vdcpin.vdc.parameters import nominal_parameters

DT = 1e-3
AMPLITUDE = np.array([0.3, 0.2])  # rad
OMEGA = 2 * np.pi * np.array([0.5, 0.7])  # rad/s
PHASE = np.array([0.0, 0.4])  # rad


def smooth_motion(t: float) -> tuple[np.ndarray, ...]:
    """q = A sin(w t + p) and its first three derivatives, rad, rad/s, rad/s², rad/s³."""
    s, c = np.sin(OMEGA * t + PHASE), np.cos(OMEGA * t + PHASE)
    w = OMEGA
    return AMPLITUDE * s, AMPLITUDE * w * c, -AMPLITUDE * w**2 * s, -AMPLITUDE * w**3 * c


def state_along(robot: vdcpin.Robot, t: float) -> tuple[JointState, np.ndarray, np.ndarray]:
    """The state of the smooth motion at ``t`` with the spring torque that drives it (inverse
    dynamics, link damping included) and its exact rate, and the motion's acceleration and
    jerk."""
    model, data = robot.model, robot.model.createData()
    q, v, a, j = smooth_motion(t)
    damping = robot.link_damping
    tau = pin.rnea(model, data, q, v, a) + damping * v
    dtau_dq, dtau_dv, mass = pin.computeRNEADerivatives(model, data, q, v, a)
    mass = np.triu(mass) + np.triu(mass, 1).T
    dtau = dtau_dq @ v + dtau_dv @ a + mass @ j + damping * a
    phi = q + tau / robot.stiffness
    dphi = v + dtau / robot.stiffness
    return JointState(q, v, phi, dphi, tau, dtau), a, j


def paper_controller(robot: vdcpin.Robot, **options) -> VDCController:
    return VDCController(robot, dt=DT, derivatives="paper", cutoff_hz=50.0, **options)


def test_paper_acceleration_and_torque_rates_are_filtered_and_the_jerk_the_models():
    """Along a smooth motion of the paper's arm: the controller's q̈, τ̇_od, τ̈_od are those of
    :class:`FilteredDerivatives` fed the same signals, q̈ follows the exact one with the
    filter's lag, and its jerk is the model's at the same state, the motion's own jerk."""
    robot = vdcpin.load_robot("paper_2dof")
    controller = paper_controller(robot)
    filtered = FilteredDerivatives(cutoff_hz=50.0, dt=DT)
    model_derivatives = ModelDerivatives(robot.model, robot.link_damping)
    reference = Reference(*smooth_motion(0.0), np.zeros(2))
    acceleration_errors, jerk_errors = [], []
    for k in range(2000):
        t = k * DT
        state, a, j = state_along(robot, t)
        controller.update(t, reference, state)
        signals = controller.signals
        inputs = (state.q, state.v, state.tau, state.dtau)
        model_ddq, model_dddq = model_derivatives.link_motion(*inputs)
        np.testing.assert_allclose(model_ddq, a, rtol=0, atol=1e-12)
        np.testing.assert_allclose(signals.dddq, model_dddq, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(signals.ddq, filtered.link_motion(*inputs)[0])
        rates = filtered.torque_rates(signals.tau_od)
        np.testing.assert_array_equal(np.array([signals.dtau_od, signals.ddtau_od]), rates)
        jerk_errors.append(np.abs(signals.dddq - j).max())
        if t >= 0.2:  # the filter's transient decays as exp(-2 pi 50 t): 1e-27 by then
            acceleration_errors.append(np.abs(signals.ddq - a))
    assert max(jerk_errors) < 5e-14  # rounding: 2.3e-14 measured
    # the lag of the filter and the backward difference, |q̈| (atan(f / f_c) + w dt / 2):
    # 0.034 / 0.063 rad/s² predicted, 0.0299 / 0.0546 measured
    assert np.all(np.max(acceleration_errors, axis=0) < 1.5 * np.array([0.0299, 0.0546]))


def test_paper_jerk_uses_the_estimates_with_derivative_model_estimate():
    """With ``derivative_model="estimate"`` the jerk's model is the current θ̂ (at the first
    tick, the initial estimates), not the URDF's."""
    robot = vdcpin.load_robot("paper_2dof")
    theta = 1.3 * nominal_parameters(robot.model)
    controller = paper_controller(robot, derivative_model="estimate", theta_init=theta)
    state, _, _ = state_along(robot, 0.3)
    controller.update(0.0, Reference(*smooth_motion(0.3), np.zeros(2)), state)
    nominal = ModelDerivatives(robot.model, robot.link_damping)
    estimated = ModelDerivatives(robot.model, robot.link_damping)
    estimated.buffer[:2, kernels.DYN_THETA : kernels.DYN_THETA + 10] = theta
    inputs = (state.q, state.v, state.tau, state.dtau)
    jerk = controller.signals.dddq
    np.testing.assert_allclose(jerk, estimated.link_motion(*inputs)[1], rtol=0, atol=1e-12)
    assert np.abs(jerk - nominal.link_motion(*inputs)[1]).max() > 1e-2


#: vdc-ekf on the paper's case from rest, 3 s, cut-off 50 Hz: RMS error per joint, rad.
MEASURED_RMS = np.array([3.444e-3, 2.177e-3])


def test_paper_derivatives_track_the_paper_case_where_every_one_filtered_diverges():
    """At Table 3's gains, "paper" stays bounded over the paper's 3 s run; "filtered", which
    differs from it only by its jerk (a second filtered difference), diverges."""
    runs = {
        name: reproduce(
            ReproductionSettings(
                start="rest", beside=None, controllers=("vdc-ekf",), derivatives=name
            )
        )
        for name in ("paper", "filtered")
    }
    paper, filtered = (runs[name].report["controllers"]["vdc-ekf"] for name in runs)
    assert not paper["diverged"]
    assert np.all(np.array(paper["rms"]) < 1.5 * MEASURED_RMS)
    assert filtered["diverged"] and filtered["diverged_at"] < 0.1  # 0.056 s measured
