"""EKF observers: convergence from a wrong estimate, consistency (NEES), closed loop with VDC."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from builders import with_elasticity

import vdcpin
from vdcpin.comparison import desired_motion
from vdcpin.observers import DirectEKF, IndirectEKF, nees, nees_band
from vdcpin.observers.discretization import NystromModel
from vdcpin.plant import FlexibleJointPlant
from vdcpin.sensors import Measurement, Sensors
from vdcpin.simulation import simulate
from vdcpin.state import JointState
from vdcpin.trajectories import paper_trajectory
from vdcpin.vdc.controller import VDCController

OBSERVERS = [IndirectEKF, DirectEKF]


def at_rest(robot, offset=0.2):
    plant = FlexibleJointPlant(robot)
    q0 = pin.neutral(robot.model) + offset
    g = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q0)
    plant.reset(q=q0, phi=q0 + g / robot.stiffness)
    return plant, g


def prior(cls, robot, sigma_q, sigma_v, sigma_phi, sigma_dphi):
    """P0 of each observer's own coordinates for the given link and motor uncertainties."""
    nv, K = robot.nv, robot.stiffness
    motor = [np.full(nv, sigma_phi**2), np.full(nv, sigma_dphi**2)]
    if cls is IndirectEKF:  # tau = K (phi - q): the link uncertainty seen through the spring
        return np.concatenate([(K * sigma_q) ** 2, (K * sigma_v) ** 2, *motor])
    return np.concatenate([np.full(nv, sigma_q**2), np.full(nv, sigma_v**2), *motor])


def state(q, v, phi, dphi) -> JointState:
    """An initial estimate (the filter derives its spring torque itself)."""
    return JointState(q, v, phi, dphi, np.full(len(v), np.nan), np.full(len(v), np.nan))


@pytest.mark.parametrize("cls", OBSERVERS)
@pytest.mark.parametrize("name", ["paper_2dof", "ur5"])
def test_wrong_initial_estimate_converges_a_hundredfold_within_0_2_s(cls, name):
    robot = vdcpin.load_robot(name)
    plant, g = at_rest(robot)
    dq, dv = 0.05, 0.3
    observer = cls(
        robot, dt=1e-3, Q=1e-6, R=1e-8, noise="discrete", P0=prior(cls, robot, dq, dv, 1e-2, 1e-2)
    )
    observer.reset(state(plant.q + dq, np.full(robot.nv, dv), plant.phi + 0.01, plant.dphi))
    errors, u = [], None
    for k in range(201):
        estimate = observer.update(u, Sensors().measure(plant).y)
        errors.append(np.abs(pin.difference(robot.model, plant.q, estimate.q)).max())
        u = g + 2.0 * np.sin(2 * np.pi * 2 * k * 1e-3)  # known torque, open loop
        for _ in range(10):
            plant.step(u, 1e-4)
    assert errors[0] > 0.03
    assert errors[200] < errors[0] / 100, (errors[0], errors[200])


@pytest.mark.parametrize("cls", OBSERVERS)
@pytest.mark.parametrize("name", ["paper_2dof", "ur5"])
def test_nees_stays_in_its_95_percent_band_with_noise(cls, name):
    """Monte Carlo: the filter's covariance describes its actual errors."""
    robot = vdcpin.load_robot(name)
    nv = robot.nv
    s_phi, s_dphi, s_u = 1e-4, 1e-3, 0.1
    runs, ticks = 10, 300
    average = np.zeros(ticks)
    for run in range(runs):
        rng = np.random.default_rng(100 + run)
        plant, g = at_rest(robot)
        sensors = Sensors(phi_noise=s_phi, dphi_noise=s_dphi, seed=run)
        observer = cls(
            robot,
            dt=1e-3,
            Q=0.0,
            R=np.concatenate([np.full(nv, s_phi**2), np.full(nv, s_dphi**2)]),
            noise="discrete",
            torque_noise_std=s_u,
            P0=prior(cls, robot, 1e-4, 1e-3, s_phi, s_dphi),
        )
        model = observer.model

        def truth(plant=plant, model=model):
            theta = plant.joint_positions(plant.q)
            return model.state(theta, plant.v, plant.phi, plant.dphi)

        start = truth() + np.sqrt(np.diag(observer.P0)) * rng.standard_normal(4 * nv)
        theta, v, _, _ = model.link_state(start)
        observer.reset(
            state(model.configuration(theta), v, start[2 * nv : 3 * nv], start[3 * nv :])
        )
        u = None
        for k in range(ticks):
            estimate = observer.update(u, sensors.measure(plant).y)
            average[k] += nees(truth() - estimate.x, estimate.P) / runs
            u = g + 2.0 * np.sin(2 * np.pi * 2 * k * 1e-3)
            u_d = s_u * rng.standard_normal(nv)  # the torque noise the filter is told of
            for _ in range(10):
                plant.step(u, 1e-4, u_d)
    low, high = nees_band(4 * nv, runs)
    inside = np.mean((average >= low) & (average <= high))
    assert inside >= 0.9, (inside, average.mean(), low, high)
    assert low <= average.mean() <= high


@pytest.mark.parametrize(
    ("cls", "name", "bound"),
    [
        (IndirectEKF, "paper_2dof", 5e-7),
        (DirectEKF, "paper_2dof", 6e-8),
        (IndirectEKF, "ur5", 4e-6),
        (DirectEKF, "ur5", 6e-7),
    ],
)
def test_started_at_the_truth_the_estimate_follows_a_damped_plant_noise_free(cls, name, bound):
    """The observer's model is the plant's, link damping included: only the discretisation
    separates them (a model with the damping's sign flipped is 1e-4 to 3e-3 rad off)."""
    damping = {"paper_2dof": 3.0, "ur5": [1.0, 1.0, 1.0, 0.2, 0.2, 0.02]}[name]
    gravity = [0.0, -9.81, 0.0] if name == "paper_2dof" else None
    robot = with_elasticity(vdcpin.load_robot(name, gravity=gravity), link_damping=damping)
    plant, g = at_rest(robot)
    observer = cls(robot, dt=1e-3, Q=1e-6, R=1e-8, noise="discrete")
    observer.reset(state(plant.q, plant.v, plant.phi, plant.dphi))
    errors, u = [], None
    for k in range(500):
        estimate = observer.update(u, Sensors().measure(plant).y)
        errors.append(np.abs(pin.difference(robot.model, plant.q, estimate.q)).max())
        u = g + 20.0 * np.sin(2 * np.pi * 3 * k * 1e-3) * np.linspace(1.0, 0.3, robot.nv)
        plant.step(u, 1e-4, steps=10)
    assert max(errors) < bound, max(errors)


@pytest.mark.parametrize("cls", OBSERVERS)
def test_covariance_stays_symmetric_positive_definite(cls):
    robot = vdcpin.load_robot("panda")
    plant, g = at_rest(robot, offset=0.1)
    observer = cls(robot, dt=1e-3)  # the paper's Q = 4 I, R = 0.1 I, P0 = I
    u = None
    for _ in range(300):
        estimate = observer.update(u, Sensors().measure(plant).y)
        u = g
        for _ in range(10):
            plant.step(u, 1e-4)
    P = estimate.P
    np.testing.assert_array_equal(P, P.T)
    assert np.linalg.eigvalsh(P).min() > 0.0


def test_paper_noise_is_discretised_consistently():
    robot = vdcpin.load_robot("paper_2dof")
    observer = IndirectEKF(robot, dt=2e-3)
    np.testing.assert_allclose(observer.Q_d, 4.0 * 2e-3 * np.eye(8))
    np.testing.assert_allclose(observer.R_d, 0.1 / 2e-3 * np.eye(4))
    np.testing.assert_allclose(observer.P, np.eye(8))


def test_bad_measurements_and_settings_are_config_errors():
    robot = vdcpin.load_robot("paper_2dof")
    observer = IndirectEKF(robot, dt=1e-3)
    with pytest.raises(vdcpin.ConfigError, match="key 'y'"):
        observer.update(None, np.array([0.0, np.nan, 0.0, 0.0]))
    with pytest.raises(vdcpin.ConfigError, match="key 'R'"):
        IndirectEKF(robot, dt=1e-3, R=-1.0)
    with pytest.raises(vdcpin.ConfigError, match="key 'noise'"):
        DirectEKF(robot, dt=1e-3, noise="pink")


class NaNLinkSensors(Sensors):
    """Motor encoders only; every link-side channel reads NaN."""

    def measure(self, plant):
        m = super().measure(plant)
        nan = np.full_like(m.v, np.nan)
        return Measurement(m.phi, m.dphi, np.full_like(m.q, np.nan), nan, nan, nan)


@pytest.mark.parametrize("cls", OBSERVERS)
def test_vdc_with_ekf_tracks_the_paper_trajectory_from_motor_sensors_only(cls):
    robot = vdcpin.load_robot("paper_2dof")
    result = simulate(
        robot,
        VDCController(robot, dt=1e-3),
        paper_trajectory(),
        duration=2.0,
        observer=cls(robot, dt=1e-3),
        noise=NaNLinkSensors(),
    )
    e = result["e"]
    assert np.all(np.isfinite(result["u"]))
    assert np.sqrt(np.mean(e[1000:] ** 2, axis=0)).max() < 3e-4
    assert np.abs(result["e_hat"][100:]).max() < 1e-5  # the estimate follows the truth


def test_without_observer_nan_link_sensors_reach_the_controller():
    """The converse: the full-state loop does read the link channels, so NaN shows up."""
    robot = vdcpin.load_robot("paper_2dof")
    with pytest.raises(vdcpin.ConfigError):
        simulate(
            robot,
            VDCController(robot, dt=1e-3),
            paper_trajectory(),
            duration=0.01,
            noise=NaNLinkSensors(link_sensors=True),
        )


@pytest.mark.parametrize("cls", OBSERVERS)
@pytest.mark.parametrize("substeps", [1, 2])
def test_an_update_is_the_dense_kalman_filter_on_the_discrete_map(cls, substeps):
    """The factored covariance algebra equals the textbook dense formulas on (F, G)."""
    robot = vdcpin.load_robot("ur5")
    nv, n = robot.nv, 4 * robot.nv
    rng = np.random.default_rng(11)
    A = rng.standard_normal((2 * nv, 2 * nv))
    R = 1e-6 * (A @ A.T + np.eye(2 * nv))  # a full measurement covariance
    observer = cls(
        robot, dt=1e-3, Q=1e-4, R=R, noise="discrete", torque_noise_std=0.3, substeps=substeps
    )
    plant, g = at_rest(robot)
    y0 = Sensors().measure(plant).y
    observer.update(None, y0)
    for _ in range(3):  # a covariance with correlations
        observer.update(g, y0 + 1e-3 * rng.standard_normal(2 * nv))
    x, P = observer.x.copy(), observer.P.copy()
    u, y = g + 0.5, y0 + 1e-3 * rng.standard_normal(2 * nv)
    estimate = observer.update(u, y)

    x_prior, F, G = NystromModel(observer.model, 1e-3, substeps).map(x, u)
    P_prior = F @ P @ F.T + observer.Q_d + G @ observer.torque_covariance @ G.T
    H = np.hstack([np.zeros((2 * nv, 2 * nv)), np.eye(2 * nv)])
    L = P_prior @ H.T @ np.linalg.inv(H @ P_prior @ H.T + R)
    I_LH = np.eye(n) - L @ H
    np.testing.assert_allclose(estimate.x, x_prior + L @ (y - H @ x_prior), rtol=1e-9, atol=1e-12)
    joseph = I_LH @ P_prior @ I_LH.T + L @ R @ L.T
    assert np.abs(estimate.P - joseph).max() <= 1e-9 * np.abs(joseph).max()


@pytest.mark.parametrize("cls", OBSERVERS)
def test_update_returns_views_overwritten_by_the_next_and_estimate_copies(cls):
    robot = vdcpin.load_robot("paper_2dof")
    plant, g = at_rest(robot)
    observer = cls(robot, dt=1e-3)
    y = Sensors().measure(plant).y
    first = observer.update(None, y)
    kept = observer.estimate()
    x_before = first.x.copy()
    second = observer.update(g + 1.0, y + 1e-3)
    assert second is first  # the same views, updated in place
    assert not np.array_equal(second.x, x_before)
    np.testing.assert_array_equal(kept.x, x_before)  # the copy kept its values
    np.testing.assert_array_equal(second.x, observer.x)
    np.testing.assert_array_equal(second.P, observer.P)
    np.testing.assert_array_equal(second.tau, observer.estimate().tau)


@pytest.mark.parametrize("cls", OBSERVERS)
def test_the_short_compiled_calls_equal_the_general_ones(cls):
    """Pinocchio's outputs by address (the common case) against passing them as arrays."""
    robot = vdcpin.load_robot("ur5")
    plant, g = at_rest(robot)
    y = Sensors().measure(plant).y
    fast, general = (cls(robot, dt=1e-3, torque_noise_std=0.1) for _ in range(2))
    general._refs = None
    for observer in (fast, general):
        observer.update(None, y)
        for k in range(5):
            estimate = observer.update(g + 0.1 * k, y + 1e-4 * k)
    np.testing.assert_array_equal(fast.x, general.x)
    np.testing.assert_array_equal(fast.P, general.P)
    np.testing.assert_array_equal(fast.estimate().a, estimate.a)


@pytest.mark.parametrize("substeps", [1, 3])
@pytest.mark.parametrize("cls", OBSERVERS)
def test_a_torque_that_is_not_finite_or_of_the_wrong_size_leaves_the_estimate(cls, substeps):
    robot = vdcpin.load_robot("paper_2dof")
    plant, g = at_rest(robot)
    y = Sensors().measure(plant).y
    observer, twin = (cls(robot, dt=1e-3, substeps=substeps) for _ in range(2))
    for o in (observer, twin):
        o.update(None, y)
        o.update(g + 0.5, y + 1e-4)
    for u, message in (
        (np.array([0.0, np.nan]), r"joint 'joint2'.*'u': u must be finite"),
        (np.array([np.inf, 0.0]), r"joint 'joint1'.*'u': u must be finite"),
        (np.zeros(3), r"'u': u must be 2 finite motor torques, got shape \(3,\)"),
    ):
        with pytest.raises(vdcpin.ConfigError, match=message):
            observer.update(u, y)
        np.testing.assert_array_equal(observer.x, twin.x)
        np.testing.assert_array_equal(observer.P, twin.P)
    np.testing.assert_array_equal(observer.update(g, y).x, twin.update(g, y).x)


@pytest.mark.parametrize("cls", OBSERVERS)
@pytest.mark.parametrize("name", ["panda", "kinova", "double_pendulum_continuous", "paper_2dof"])
def test_the_first_measurement_puts_the_links_at_rest_on_the_springs(cls, name):
    """A robot at rest under gravity (phi = q + K^-1 g(q)) is estimated exactly from its first
    measurement; relaxed springs (q = phi) were off by K^-1 g and took seconds to recover."""
    robot = vdcpin.load_robot(name)
    model = robot.model
    plant = FlexibleJointPlant(robot)
    q0 = pin.integrate(model, pin.neutral(model), np.full(robot.nv, 0.3))
    g = pin.computeGeneralizedGravity(model, model.createData(), q0)
    plant.reset(q=q0, phi=plant.joint_positions(q0) + g / robot.stiffness)
    estimate = cls(robot, dt=1e-3).update(None, Sensors().measure(plant).y)
    error = pin.difference(model, plant.q, estimate.q)
    assert np.abs(error).max() < 1e-9
    scale = 1e-9 * np.abs(g).max() + 1e-12
    np.testing.assert_allclose(estimate.tau, plant.tau, rtol=0, atol=scale)
    if name != "paper_2dof":  # the check is not vacuous: gravity loads the springs
        assert np.abs(g / robot.stiffness).max() > 1e-4


@pytest.mark.parametrize("cls", OBSERVERS)
def test_a_reset_to_a_bad_state_is_a_config_error_naming_the_field(cls):
    robot = vdcpin.load_robot("paper_2dof")
    observer = cls(robot, dt=1e-3)
    z = np.zeros(2)
    for args, message in (
        ((np.zeros(3), z, z, z), r"'q': q must have 2 entries, got 3"),
        ((z, np.zeros(1), z, z), r"'v': v must have 2 entries, got 1"),
        ((z, z, np.array([0.0, np.nan]), z), r"joint 'joint2'.*'phi': phi is not finite: nan"),
    ):
        with pytest.raises(vdcpin.ConfigError, match=message):
            observer.reset(state(*args))
    assert observer.x is None  # nothing was set


@pytest.mark.parametrize("cls", OBSERVERS)
def test_a_measured_motor_side_gives_the_encoders_and_leaves_the_filter_alone(cls):
    """motor_side="measured": phi and dphi of the estimate are the (noisy) readings; the link
    side and the filter's own state are those of the default, filtered estimate."""
    robot = vdcpin.load_robot("paper_2dof")
    plant, g = at_rest(robot)
    observers = [cls(robot, dt=1e-3, motor_side=side) for side in ("filtered", "measured")]
    sensors = Sensors(phi_noise=1e-4, dphi_noise=1e-3, seed=3)
    u = None
    for k in range(50):
        y = sensors.measure(plant).y
        filtered, measured = (observer.update(u, y) for observer in observers)
        u = g + 2.0 * np.sin(2 * np.pi * 2 * k * 1e-3)
        for _ in range(10):
            plant.step(u, 1e-4)
    nv = robot.nv
    np.testing.assert_array_equal(measured.phi, y[:nv])
    np.testing.assert_array_equal(measured.dphi, y[nv:])
    assert np.abs(filtered.phi - y[:nv]).max() > 1e-6  # the filter does smooth the readings
    for name in ("q", "v", "tau", "dtau", "x"):
        np.testing.assert_array_equal(getattr(measured, name), getattr(filtered, name))
    np.testing.assert_array_equal(observers[1].estimate().phi, y[:nv])
    with pytest.raises(vdcpin.ConfigError, match="motor_side"):
        cls(robot, dt=1e-3, motor_side="raw")


def stiff_so101() -> vdcpin.Robot:
    """so101 with harmonic-drive springs on light links: a 3.9 kHz mode under 1 kHz control."""
    stiff = {"stiffness": 8000.0, "motor_inertia": 0.4, "motor_friction": 0.1}
    return vdcpin.load_robot("so101", elastic={"defaults": stiff, "joints": {}})


@pytest.mark.parametrize("cls", OBSERVERS)
def test_at_their_defaults_the_filters_fit_a_stiff_robot(cls):
    """The substeps follow the fastest spring mode (25 here, 1 on every shipped robot): over
    0.5 s the estimate stays within 1.0e-6 rad of the truth (both filters, measured; with one
    substep, the default before, the run diverges at 0.029 s)."""
    robot = stiff_so101()
    observer = cls(robot, dt=1e-3)
    assert observer.substeps == 25
    assert cls(vdcpin.load_robot("panda"), dt=1e-3).substeps == 1
    _, trajectory, start = desired_motion(robot, "auto", 0.5)
    result = simulate(
        robot, VDCController(robot, dt=1e-3), trajectory, duration=0.5, observer=observer,
        initial_q=start,
    )  # fmt: skip
    assert np.abs(result["e_hat"]).max() < 2.5e-6


def test_a_filter_that_diverges_says_which_mode_and_what_to_change():
    robot = stiff_so101()
    _, trajectory, start = desired_motion(robot, "auto", 0.5)
    observer = IndirectEKF(robot, dt=1e-3, substeps=4)
    with pytest.raises(vdcpin.SimulationDiverged, match="key 'substeps'") as info:
        simulate(
            robot, VDCController(robot, dt=1e-3), trajectory, duration=0.5, observer=observer,
            initial_q=start,
        )  # fmt: skip
    message = str(info.value)
    assert "fastest spring mode (3873 Hz)" in message and "omega h = 6.08" in message
    assert "raise substeps" in message and info.value.field == "substeps"
    # Stopped within its first ticks, what it logged kept: 5 ticks in earlier sessions, 6 with
    # pin 4.1.0 and numpy 2.4.6 (a diverging filter's last digits decide), 4 with the matched
    # default gains (VDC at 40 rad/s here, 20 before).
    assert info.value.signals.diverged and 4 <= len(info.value.signals["t"]) <= 6
