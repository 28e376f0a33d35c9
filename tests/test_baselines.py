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


@pytest.mark.parametrize("kind", [StabilisedComputedTorquePD, RigidComputedTorque, PDGravity])
def test_stable_baselines_have_stable_linearisations_and_run(kind):
    robot = vdcpin.load_robot("paper_2dof")
    controller = kind(robot, dt=1e-3)
    assert closed_loop_eigenvalues(robot, controller, np.array([0.2, 0.5]))[0].real < 0.0
    result = simulate(robot, controller, paper_trajectory(), duration=2.0)
    assert not result.diverged
    assert np.abs(result["e"][-500:]).max() < 0.05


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
