"""The flexible-joint baselines: their laws by hand, feedback linearisation against the closed
form of its error equation, the postures they hold, tracking with and without the EKF."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from builders import with_elasticity

import vdcpin
from vdcpin.baselines import (
    FeedbackLinearisation,
    FLGains,
    SingularPerturbation,
    TorqueFeedbackPD,
    load_baseline_gains,
)
from vdcpin.comparison import ComparisonSettings, compare
from vdcpin.state import JointState
from vdcpin.trajectories import Sinusoid


def random_case(robot: vdcpin.Robot, seed: int = 5):
    """A state near a reference on a sinusoid, every error and rate non-zero."""
    rng = np.random.default_rng(seed)
    nv = robot.nv
    trajectory = Sinusoid(0.3 * np.ones(nv), 0.4 * np.ones(nv), 0.7 * np.ones(nv), np.arange(nv))
    reference = trajectory(0.37)
    q = reference.q + 0.01 * rng.standard_normal(nv)
    v = reference.dq + 0.1 * rng.standard_normal(nv)
    K = robot.stiffness
    g = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q)
    phi = q + g / K + 1e-3 * rng.standard_normal(nv)
    dphi = v + 0.1 * rng.standard_normal(nv)
    return reference, JointState(q, v, phi, dphi, K * (phi - q), K * (dphi - v))


def damped_paper_arm() -> vdcpin.Robot:
    """The paper's arm in the vertical plane with link damping: every term of each law acts."""
    robot = vdcpin.load_robot("paper_2dof", gravity=[0.0, -9.81, 0.0])
    return with_elasticity(robot, link_damping=[3.0, 1.5])


def reference_torque(robot: vdcpin.Robot, reference, h: float = 1e-4):
    """tau_d = RNEA + D dq_d and its rates: the first from Pinocchio's RNEA derivatives, the
    second a central difference of those."""
    model, data, D = robot.model, robot.model.createData(), robot.link_damping

    def rate(s: float) -> np.ndarray:
        r = reference
        q = r.q + s * r.dq + s**2 / 2 * r.ddq + s**3 / 6 * r.dddq + s**4 / 24 * r.ddddq
        dq = r.dq + s * r.ddq + s**2 / 2 * r.dddq + s**3 / 6 * r.ddddq
        ddq, dddq = r.ddq + s * r.dddq + s**2 / 2 * r.ddddq, r.dddq + s * r.ddddq
        dtau_dq, dtau_dv, M = pin.computeRNEADerivatives(model, data, q, dq, ddq)
        return dtau_dq @ dq + dtau_dv @ ddq + M @ dddq + D * ddq

    r = reference
    tau = pin.rnea(model, data, r.q, r.dq, r.ddq) + D * r.dq
    return tau, rate(0.0), (rate(h) - rate(-h)) / (2 * h)


def test_feedback_linearisation_by_hand():
    """u = J (ddq + K^-1 (M w + h)) + f dphi + tau, every quantity from Pinocchio: ddq by ABA,
    the jerk a central difference of ABA along the motion, h the second difference of RNEA
    along the cubic motion (snap zero)."""
    robot = damped_paper_arm()
    model, data = robot.model, robot.model.createData()
    reference, state = random_case(robot)
    K, J, f, D = robot.stiffness, robot.motor_inertia, robot.motor_friction, robot.link_damping
    q, v, tau, dtau = state.q, state.v, state.tau, state.dtau
    ddq = pin.aba(model, data, q, v, tau - D * v)

    def acceleration(s: float) -> np.ndarray:
        w = v + s * ddq
        return pin.aba(model, data, q + s * v, w, tau + s * dtau - D * w)

    eps = 1e-6
    dddq = (acceleration(eps) - acceleration(-eps)) / (2 * eps)

    def link_torque(s: float) -> np.ndarray:
        position = q + s * v + s**2 / 2 * ddq + s**3 / 6 * dddq
        velocity, accel = v + s * ddq + s**2 / 2 * dddq, ddq + s * dddq
        return pin.rnea(model, data, position, velocity, accel) + D * velocity

    step = 1e-4
    h = (link_torque(step) - 2 * link_torque(0.0) + link_torque(-step)) / step**2
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    p = np.array([15.0, 25.0])  # distinct poles: each gain's own joint
    k3, k2, k1, k0 = 4 * p, 6 * p**2, 4 * p**3, p**4
    r = reference
    w = r.ddddq + k3 * (r.dddq - dddq) + k2 * (r.ddq - ddq) + k1 * (r.dq - v) + k0 * (r.q - q)
    expected = J * (ddq + (M @ w + h) / K) + f * state.dphi + tau
    u = FeedbackLinearisation(robot, FLGains(p), dt=1e-3).update(0.37, reference, state)
    np.testing.assert_allclose(u, expected, rtol=0, atol=1e-6 * np.abs(expected).max())


def test_singular_perturbation_by_hand():
    robot = damped_paper_arm()
    model = robot.model.copy()
    model.armature = robot.motor_inertia.copy()
    reference, state = random_case(robot)
    controller = SingularPerturbation(robot, dt=1e-3)
    g = controller.gains
    assert np.all(g.K_f > 0)
    _, dtau_d, _ = reference_torque(robot, reference)
    q, v, r = state.q, state.v, reference
    expected = (
        pin.rnea(model, model.createData(), q, v, r.ddq)  # (M + J) ddq_d + n
        + robot.motor_friction * v
        + g.K_p * (r.q - q)
        + g.K_v * (r.dq - v)
        + g.K_f * (dtau_d - state.dtau)
    )
    u = controller.update(0.37, reference, state)
    np.testing.assert_allclose(u, expected, rtol=0, atol=1e-7 * np.abs(expected).max())


def test_torque_feedback_pd_by_hand():
    robot = damped_paper_arm()
    reference, state = random_case(robot)
    controller = TorqueFeedbackPD(robot, dt=1e-3)
    g = controller.gains
    K, J, f = robot.stiffness, robot.motor_inertia, robot.motor_friction
    tau_d, dtau_d, ddtau_d = reference_torque(robot, reference)
    r = reference
    phi_d, dphi_d, ddphi_d = r.q + tau_d / K, r.dq + dtau_d / K, r.ddq + ddtau_d / K
    B = 0.5 * J
    np.testing.assert_array_equal(g.B_ratio, [0.5, 0.5])
    u_theta = tau_d + B * ddphi_d + g.K_p * (phi_d - state.phi) + g.K_v * (dphi_d - state.dphi)
    feedback = state.tau + g.D_tau * (state.dtau - dtau_d) / K
    expected = J / B * u_theta + (1 - J / B) * feedback + f * state.dphi
    u = controller.update(0.37, reference, state)
    np.testing.assert_allclose(u, expected, rtol=0, atol=1e-6 * np.abs(expected).max())


def _closed_form_deviation(robot: vdcpin.Robot, dt: float) -> float:
    """Largest |e - e_closed| of fl from rest at q0 = 0.3 (springs holding gravity) on a
    sinusoid starting 0.1 rad away, controlled every ``dt`` with the extrapolated hold, 0.6 s.

    e_closed = (c0 + c1 t + c2 t^2 + c3 t^3) exp(-p t) solves (d/dt + p)^4 e = 0 from the
    start's e, de, dde, ddde (the start is at rest: q's rates are zero)."""
    n, p = robot.nv, 20.0
    q0 = np.full(n, 0.3)
    trajectory = Sinusoid(q0 + 0.1, 0.05 * np.ones(n), 0.5 * np.ones(n), np.zeros(n))
    result = vdcpin.simulate(
        robot,
        FeedbackLinearisation(robot, FLGains(np.full(n, p)), dt=dt),
        trajectory,
        duration=0.6,
        control_dt=dt,
        initial_q=q0,
        hold="extrapolated",
    )
    start = trajectory(0.0)
    e0, e1, e2, e3 = start.q - q0, start.dq, start.ddq, start.dddq
    c0 = e0
    c1 = e1 + p * c0
    c2 = (e2 + 2 * p * c1 - p**2 * c0) / 2
    c3 = (e3 + 6 * p * c2 - 3 * p**2 * c1 + p**3 * c0) / 6
    t = result["t"][:, None]
    closed = (c0 + c1 * t + c2 * t**2 + c3 * t**3) * np.exp(-p * t)
    return float(np.abs(result["e"] - closed).max())


#: The deviation at 5e-5 s, rad, measured 3.6e-7 (paper arm) and 1.7e-7 (ur5), from a 0.1 rad
#: start: the hold's, second order in the period (4.0 times as much at 1e-4 s on both).
CLOSED_FORM_BOUNDS = {"paper_2dof": 5e-7, "ur5": 2.5e-7}


@pytest.mark.parametrize("name", list(CLOSED_FORM_BOUNDS))
def test_feedback_linearisation_follows_the_closed_form_of_its_error_equation(name):
    robot = vdcpin.load_robot(name)
    coarse, fine = (_closed_form_deviation(robot, dt) for dt in (1e-4, 5e-5))
    assert fine < CLOSED_FORM_BOUNDS[name]
    assert 3.5 < coarse / fine < 4.5  # what is left is the hold's: nothing of the law


@pytest.mark.parametrize("cls", [SingularPerturbation, TorqueFeedbackPD, FeedbackLinearisation])
@pytest.mark.parametrize("name", ["paper_2dof", "ur5"])
def test_each_holds_a_posture_under_gravity_with_the_deflection_the_springs_imply(cls, name):
    """From rest 0.05 rad away, a constant reference: after 3 s the links are on it and the
    motors at q0 + K^-1 g(q0), the springs' static deflection (3.6e-3 to 5e-3 rad here)."""
    gravity = [0.0, -9.81, 0.0] if name == "paper_2dof" else None  # the arm in its vertical plane
    robot = vdcpin.load_robot(name, gravity=gravity)
    n = robot.nv
    q0 = np.full(n, 0.3)
    result = vdcpin.simulate(
        robot,
        cls(robot, dt=1e-3),
        Sinusoid(q0, np.zeros(n), np.ones(n), np.zeros(n)),
        duration=3.0,
        initial_q=q0 + 0.05,
    )
    g = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q0)
    np.testing.assert_allclose(result["q"][-1], q0, rtol=0, atol=1e-8)
    np.testing.assert_allclose(result["phi"][-1], q0 + g / robot.stiffness, rtol=0, atol=1e-8)


def test_the_gains_have_their_own_blocks_and_defaults(tmp_path):
    robot = vdcpin.load_robot("paper_2dof")
    fl = load_baseline_gains(robot, "fl")  # not the ct-pd block: the defaults
    np.testing.assert_array_equal(fl.poles, FeedbackLinearisation.default_gains(robot).poles)
    path = tmp_path / "arm.baselines.yaml"
    path.write_text("fl: {poles: [12.0, 18.0]}\ntorque-pd: {B_ratio: 0.25}\n")
    np.testing.assert_array_equal(load_baseline_gains(robot, "fl", path).poles, [12.0, 18.0])
    torque_pd = load_baseline_gains(robot, "torque-pd", path)
    np.testing.assert_array_equal(torque_pd.B_ratio, [0.25, 0.25])
    default = TorqueFeedbackPD.default_gains(robot)
    np.testing.assert_array_equal(torque_pd.K_p, default.K_p)
    path.write_text("torque-pd: {B_ratio: [0.5, 0.0]}\n")
    with pytest.raises(vdcpin.ConfigError, match=r"joint 'joint2'.*key 'B_ratio'"):
        TorqueFeedbackPD(robot, load_baseline_gains(robot, "torque-pd", path), dt=1e-3)
    with pytest.raises(vdcpin.ConfigError, match=r"key 'poles'.*must be positive"):
        FeedbackLinearisation(robot, FLGains(np.array([20.0, 0.0])), dt=1e-3)
    path.write_text("sp: {K_p: 1.0, poles: 3.0}\n")
    with pytest.raises(vdcpin.ConfigError, match=r"arm\.baselines\.yaml.*poles"):
        load_baseline_gains(robot, "sp", path)


#: RMS of |e| from 1 s on, rad, of a 3 s `vdcpin compare` run (its defaults: the matched gains
#: and real encoders), measured with the zero-order and the extrapolated hold, full state and on
#: the indirect EKF; each bound 1.5 times its figure.
TRACKING = {
    "paper_2dof": {
        "fl": (1.22e-4, 5.67e-6),
        "fl+ekf": (1.76e-4, 1.22e-4),
        "sp": (5.92e-5, 4.27e-5),
        "sp+ekf": (1.35e-4, 1.28e-4),
        "torque-pd": (9.42e-5, 8.94e-5),
        "torque-pd+ekf": (1.24e-4, 1.21e-4),
    },
    "ur5": {
        "fl": (1.53e-4, 4.39e-5),
        "fl+ekf": (2.81e-4, 2.26e-4),
        "sp": (1.94e-4, 1.38e-4),
        "sp+ekf": (3.24e-4, 2.94e-4),
        "torque-pd": (1.73e-4, 1.52e-4),
        "torque-pd+ekf": (2.47e-4, 2.34e-4),
    },
}


@pytest.mark.parametrize("hold", ["zoh", "extrapolated"])
@pytest.mark.parametrize("name", list(TRACKING))
def test_each_tracks_with_full_state_and_on_the_ekf(name, hold):
    robot = vdcpin.load_robot(name)
    report = compare(
        robot, ComparisonSettings(controllers=tuple(TRACKING[name]), duration=3.0, hold=hold)
    ).report["controllers"]
    column = 0 if hold == "zoh" else 1
    for controller, entry in report.items():
        bound = 1.5 * TRACKING[name][controller][column]
        assert np.linalg.norm(entry["rms_after"]) < bound, controller
