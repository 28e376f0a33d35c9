"""The start settings: the plant's state and the observer's initial estimate at t = 0."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from builders import with_elasticity

import vdcpin
from vdcpin.comparison import ComparisonSettings, compare
from vdcpin.metrics import STARTS_ON_REFERENCE
from vdcpin.observers import IndirectEKF
from vdcpin.simulation import simulate
from vdcpin.starts import STARTS, Start, initial_state, trajectory_state
from vdcpin.trajectories import paper_trajectory


class Spy(IndirectEKF):
    """The indirect EKF, keeping what each reset was given."""

    def __init__(self, *args, **options) -> None:
        super().__init__(*args, **options)
        self.given = []

    def reset(self, initial=None) -> None:
        self.given.append(initial)
        super().reset(initial)


def loaded_arm() -> vdcpin.Robot:
    """The paper's arm in the vertical plane (gravity loads the springs), link damping on."""
    robot = vdcpin.load_robot("paper_2dof", gravity=[0.0, -9.81, 0.0])
    return with_elasticity(robot, link_damping=[3.0, 1.0])


def first_tick(start: str, q0=None):
    """The first logged row of a one-tick-long run of VDC on the spy, and the spy."""
    robot = loaded_arm()
    observer = Spy(robot, dt=1e-3)
    controller = vdcpin.VDCController(robot, dt=1e-3)
    result = simulate(
        robot,
        controller,
        paper_trajectory(),
        duration=2e-3,
        observer=observer,
        start=start,
        initial_q=q0,
    )
    row = {name: result[name][0] for name in ("q", "v", "phi", "dphi", "tau")}
    return robot, row, observer.given[-1]


def test_rest_starts_the_plant_at_rest_on_springs_holding_gravity_the_ekf_from_a_reading():
    q0 = np.array([0.3, -0.5])
    robot, row, given = first_tick("rest", q0)
    g = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q0)
    assert np.abs(g).min() > 1.0  # the check is not vacuous: the springs hold a load
    np.testing.assert_array_equal(row["q"], q0)
    np.testing.assert_array_equal(row["v"], 0.0)
    np.testing.assert_allclose(row["phi"], q0 + g / robot.stiffness, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(row["dphi"], 0.0)
    np.testing.assert_allclose(row["tau"], g, rtol=1e-12)
    assert given is None  # from the first measurement


def test_paper_starts_the_plant_at_q0_moving_at_the_desired_speed_the_ekf_on_the_reference():
    q0 = np.array([0.3, -0.5])
    robot, row, given = first_tick("paper", q0)
    reference = paper_trajectory()(0.0)
    g = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q0)
    np.testing.assert_array_equal(row["q"], q0)
    np.testing.assert_array_equal(row["v"], reference.dq)
    np.testing.assert_array_equal(row["dphi"], reference.dq)
    np.testing.assert_allclose(row["phi"], q0 + g / robot.stiffness, rtol=0, atol=1e-15)
    assert np.abs(reference.dq).min() > 0.9  # the reference does start moving
    # the estimate: the state on the reference, checked against the plant's own dynamics
    np.testing.assert_array_equal(given.q, reference.q)
    np.testing.assert_array_equal(given.v, reference.dq)
    check_on_the_reference(robot, given, reference)


def check_on_the_reference(robot, state, reference):
    """``state`` holds the reference's motion: ABA of its spring torque gives q̈_d (the plant's
    eq. 24), its rate is the torque's along the reference (a central difference), and the
    motors sit where the springs give them."""
    model, data = robot.model, robot.model.createData()
    D = robot.link_damping
    acceleration = pin.aba(model, data, state.q, state.v, state.tau - D * state.v)
    np.testing.assert_allclose(acceleration, reference.ddq, rtol=0, atol=1e-12)  # 0 measured
    h, trajectory = 1e-5, paper_trajectory()

    def torque(t):
        r = trajectory(t)
        return pin.rnea(model, data, r.q, r.dq, r.ddq) + D * r.dq

    rate = (torque(h) - torque(-h)) / (2 * h)
    # the difference's own error: 1.5e-7 N·m/s measured on a rate of 217 N·m/s
    np.testing.assert_allclose(state.dtau, rate, rtol=0, atol=2.3e-7)
    np.testing.assert_allclose(state.phi, state.q + state.tau / robot.stiffness, rtol=1e-15)
    np.testing.assert_allclose(state.dphi, state.v + state.dtau / robot.stiffness, rtol=1e-15)


def test_on_trajectory_starts_plant_and_ekf_on_the_reference():
    robot, row, given = first_tick("on-trajectory")
    reference = paper_trajectory()(0.0)
    on = trajectory_state(robot, reference)
    for name in ("q", "v", "phi", "dphi", "tau"):
        np.testing.assert_allclose(row[name], getattr(on, name), rtol=1e-14, atol=1e-14)
        np.testing.assert_array_equal(getattr(given, name), getattr(on, name))
    check_on_the_reference(robot, on, reference)


def test_the_ekf_starts_exactly_at_the_estimate_it_is_given():
    """reset(initial): the filter's state is [K(phi - q), K(dphi - v), phi, dphi] of it, its
    covariance P0; reset() again waits for a measurement."""
    robot = loaded_arm()
    state = trajectory_state(robot, paper_trajectory()(0.3))
    observer = IndirectEKF(robot, dt=1e-3, P0=2.0)
    observer.reset(state)
    K = robot.stiffness
    expected = np.concatenate(
        [K * (state.phi - state.q), K * (state.dphi - state.v), state.phi, state.dphi]
    )
    np.testing.assert_array_equal(observer.x, expected)
    np.testing.assert_array_equal(observer.P, 2.0 * np.eye(8))
    observer.reset()
    assert observer.x is None


def test_compare_starts_on_the_trajectory_when_asked():
    """Nothing to settle (the settling time is null, with its reason) and a tracking error
    below 3.2e-4 of a start from rest's (0.3 s, VDC on full state, ideal encoders; 2.2e-4
    measured)."""
    robot = vdcpin.load_robot("paper_2dof")
    ideal = {"dphi_noise": 0.0, "phi_resolution": 0.0}
    entries = {
        start: compare(
            robot, ComparisonSettings(controllers=("vdc",), duration=0.3, start=start, **ideal)
        ).report["controllers"]["vdc"]
        for start in ("rest", "on-trajectory")
    }
    on, rest = entries["on-trajectory"], entries["rest"]
    assert on["settling_time"] is None and on["settling_time_reason"] == STARTS_ON_REFERENCE
    assert rest["settling_time"] is not None
    assert max(on["rms"]) < 3.2e-4 * min(rest["rms"])


def test_a_start_object_is_used_as_it_is():
    robot = loaded_arm()
    state = trajectory_state(robot, paper_trajectory()(0.0))
    start = Start(plant=state, estimate=None)
    assert initial_state(robot, start, paper_trajectory()(0.0)) is start


@pytest.mark.parametrize(
    ("start", "q0", "message"),
    [
        ("standing", None, r"'start': must be one of rest, paper, on-trajectory, got 'standing'"),
        ("on-trajectory", np.zeros(2), r"'initial_q': the on-trajectory start begins at q_d"),
        ("paper", np.array([0.0, np.nan]), r"'initial_q': must be 2 finite numbers"),
    ],
)
def test_a_bad_start_is_a_config_error_naming_the_field(start, q0, message):
    assert STARTS == ("rest", "paper", "on-trajectory")
    with pytest.raises(vdcpin.ConfigError, match=message):
        first_tick(start, q0)
