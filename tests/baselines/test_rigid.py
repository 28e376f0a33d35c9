"""Baselines: the literal eq. (60), its instability, and the stable alternatives."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

import vdcpin
from vdcpin.analysis import closed_loop_eigenvalues, closed_loop_jacobian
from vdcpin.baselines import (
    BaselineGains,
    ComputedTorquePD,
    PDGravity,
    RigidComputedTorque,
    StabilisedComputedTorquePD,
    desired_torque,
    load_baseline_gains,
)
from vdcpin.plant import FlexibleJointPlant
from vdcpin.simulation import simulate
from vdcpin.state import JointState
from vdcpin.trajectories import Sinusoid, paper_trajectory


def test_paper_gains_are_read_from_the_baselines_file():
    gains = load_baseline_gains(vdcpin.load_robot("paper_2dof"), "ct-pd")
    np.testing.assert_array_equal(gains.K_p, [1900, 500])
    np.testing.assert_array_equal(gains.K_v, [500, 150])
    np.testing.assert_array_equal(gains.K_d, [110, 110])


def test_literal_ct_pd_satisfies_eq_60_with_the_true_accelerations():
    robot = vdcpin.load_robot("paper_2dof", gravity=[0.0, -9.81, 0.0])
    controller = ComputedTorquePD(robot, dt=1e-3)
    plant = FlexibleJointPlant(robot)
    plant.reset(q=np.array([0.3, -0.4]), v=np.array([0.5, 1.0]), phi=np.array([0.31, -0.41]))
    K = robot.stiffness
    state = JointState(
        plant.q, plant.v, plant.phi, plant.dphi, plant.tau, K * (plant.dphi - plant.v)
    )
    reference = paper_trajectory()(0.2)
    u = controller.update(0.2, reference, state)
    ddq, ddphi = plant.dynamics(plant.q, plant.v, plant.phi, plant.dphi, u)  # the truth
    model = robot.model
    g = controller.gains
    rhs = (
        pin.rnea(model, model.createData(), plant.q, plant.v, ddq)
        + g.K_p * (reference.q - plant.q)
        + g.K_v * (reference.dq - plant.v)
        + g.K_d * (ddq - ddphi)
    )
    np.testing.assert_allclose(u, rhs, rtol=1e-12)


def test_literal_ct_pd_is_unstable_and_diverges_on_the_paper_case():
    robot = vdcpin.load_robot("paper_2dof")
    controller = ComputedTorquePD(robot, dt=1e-3)
    assert closed_loop_eigenvalues(robot, controller, np.zeros(2))[0].real > 1.0
    with pytest.raises(vdcpin.SimulationDiverged) as info:
        simulate(robot, controller, paper_trajectory(), duration=2.0)
    assert 0.1 < info.value.time < 2.0
    assert info.value.signals.diverged
    assert info.value.signals["t"][-1] <= info.value.time


@pytest.mark.parametrize(
    ("kind", "bound"),
    [(StabilisedComputedTorquePD, 5e-4), (RigidComputedTorque, 1e-2), (PDGravity, 4e-2)],
)
def test_stable_baselines_have_stable_linearisations_and_track(kind, bound):
    """Bounds: about 3 times each one's error over the last 0.5 s of the paper's case (1.8e-4,
    3.6e-3, 1.6e-2 rad; without its feedforward J phi_d'' + f phi_d', ct-pd-stable's is
    3.6e-3)."""
    robot = vdcpin.load_robot("paper_2dof")
    controller = kind(robot, dt=1e-3)
    assert closed_loop_eigenvalues(robot, controller, np.array([0.2, 0.5]))[0].real < 0.0
    result = simulate(robot, controller, paper_trajectory(), duration=2.0)
    assert not result.diverged
    error = np.abs(result["e"][-500:]).max()
    assert error < bound, error


@pytest.mark.parametrize(("name", "bound"), [("paper_2dof", 8e-9), ("ur5", 3e-8)])
def test_stabilised_ct_pd_is_its_law_computed_term_by_term(name, bound):
    """u = tau_d + J phi_d'' + f phi_d' + K_p (phi_d - phi) + K_v (phi_d' - phi')
    + K_d ((q' - phi') - (q_d' - phi_d')), with tau_d' exact from Pinocchio's RNEA derivatives
    along the trajectory and tau_d'' its central difference. The bound, relative to the largest
    torque, is about 3 times the controller's own finite-difference error (2.7e-9, 1.0e-8); the
    feedforward J phi_d'' + f phi_d' alone is 15 and 5.7 N·m."""
    gravity = [0.0, -9.81, 0.0] if name == "paper_2dof" else None
    robot = vdcpin.load_robot(name, gravity=gravity)
    model, data = robot.model, robot.model.createData()
    nv = robot.nv
    trajectory = Sinusoid(0.3 * np.ones(nv), 0.4 * np.ones(nv), 0.7 * np.ones(nv), np.arange(nv))
    t, h = 0.37, 1e-4

    def torque_rate(time):
        r = trajectory(time)
        dq, dv, M = pin.computeRNEADerivatives(model, data, r.q, r.dq, r.ddq)
        return dq @ r.dq + dv @ r.ddq + M @ r.dddq

    r = trajectory(t)
    tau_d = pin.rnea(model, data, r.q, r.dq, r.ddq)
    dtau_d = torque_rate(t)
    ddtau_d = (torque_rate(t + h) - torque_rate(t - h)) / (2 * h)
    K, J, f = robot.stiffness, robot.motor_inertia, robot.motor_friction
    phi_d, dphi_d, ddphi_d = r.q + tau_d / K, r.dq + dtau_d / K, r.ddq + ddtau_d / K
    rng = np.random.default_rng(4)
    q, v = r.q + 0.01 * rng.standard_normal(nv), r.dq + 0.1 * rng.standard_normal(nv)
    phi, dphi = q + tau_d / K + 1e-3 * rng.standard_normal(nv), v + 0.1 * rng.standard_normal(nv)
    state = JointState(q, v, phi, dphi, K * (phi - q), K * (dphi - v))
    controller = StabilisedComputedTorquePD(robot, dt=1e-3)
    g = controller.gains
    expected = (
        tau_d
        + J * ddphi_d
        + f * dphi_d
        + g.K_p * (phi_d - phi)
        + g.K_v * (dphi_d - dphi)
        + g.K_d * ((v - dphi) - (r.dq - dphi_d))
    )
    u = controller.update(t, r, state)
    error = np.abs(u - expected).max() / np.abs(expected).max()
    assert error < bound, error


def test_closed_loop_jacobian_matches_the_linear_model_of_pd_on_the_motors():
    """Horizontal plane, at rest at 0: the linearised closed loop in closed form."""
    robot = vdcpin.load_robot("paper_2dof")
    gains = BaselineGains(np.array([300.0, 100.0]), np.array([40.0, 10.0]), np.zeros(2))
    A = closed_loop_jacobian(robot, PDGravity(robot, gains, dt=1e-3), np.zeros(2))
    model = robot.model
    M = pin.crba(model, model.createData(), np.zeros(2))
    M = np.triu(M) + np.triu(M, 1).T
    K, J, f = np.diag(robot.stiffness), np.diag(robot.motor_inertia), np.diag(robot.motor_friction)
    Minv, Jinv = np.linalg.inv(M), np.linalg.inv(J)
    Z, eye = np.zeros((2, 2)), np.eye(2)
    expected = np.block(
        [
            [Z, eye, Z, Z],
            [-Minv @ K, Z, Minv @ K, Z],
            [Z, Z, Z, eye],
            [Jinv @ K, Z, -Jinv @ (K + np.diag(gains.K_p)), -Jinv @ (f + np.diag(gains.K_v))],
        ]
    )
    np.testing.assert_allclose(A, expected, rtol=1e-6, atol=1e-6 * np.abs(expected).max())


def test_desired_torque_rates_match_finite_differences_of_the_trajectory():
    robot = vdcpin.load_robot("ur5")
    controller = StabilisedComputedTorquePD(robot, dt=1e-3)
    ones = np.ones(6)
    trajectory = Sinusoid(0.3 * ones, 0.4 * ones, 0.7 * ones, np.arange(6.0))
    t, h = 0.37, 1e-4
    tau, dtau, ddtau = desired_torque(controller, trajectory(t))

    def exact(time):
        r = trajectory(time)
        return pin.rnea(robot.model, robot.model.createData(), r.q, r.dq, r.ddq)

    np.testing.assert_allclose(tau, exact(t), rtol=1e-12)
    np.testing.assert_allclose(dtau, (exact(t + h) - exact(t - h)) / (2 * h), rtol=1e-6)
    second = (exact(t + h) - 2 * exact(t) + exact(t - h)) / h**2
    np.testing.assert_allclose(ddtau, second, rtol=1e-4, atol=1e-4 * np.abs(second).max())


def test_unknown_reading_and_baseline_are_config_errors():
    robot = vdcpin.load_robot("paper_2dof")
    with pytest.raises(vdcpin.ConfigError, match="reading"):
        ComputedTorquePD(robot, dt=1e-3, reading="guess")
    with pytest.raises(vdcpin.ConfigError, match="unknown baseline"):
        load_baseline_gains(robot, "lqr")


@pytest.mark.parametrize(
    "kind", [ComputedTorquePD, StabilisedComputedTorquePD, RigidComputedTorque, PDGravity]
)
def test_a_state_that_is_not_finite_is_named_not_turned_into_torques(kind):
    robot = vdcpin.load_robot("paper_2dof")
    baseline = kind(robot, dt=1e-3)
    state = JointState(*(np.zeros(2) for _ in range(6)))
    reference = paper_trajectory()(0.2)
    assert np.all(np.isfinite(baseline.update(0.2, reference, state)))
    with pytest.raises(vdcpin.ConfigError, match=r"joint 'joint2'.*'state.phi': nan"):
        baseline.update(0.2, reference, replace(state, phi=np.array([0.0, np.nan])))
    with pytest.raises(vdcpin.ConfigError, match=r"'reference.q': has shape \(3,\)"):
        baseline.update(0.2, replace(reference, q=np.zeros(3)), state)
