"""simulate(): the blocks wired with a zero-order hold, and what it logs."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from builders import with_elasticity

import vdcpin
from vdcpin.baselines import RigidComputedTorque
from vdcpin.observers import IndirectEKF
from vdcpin.plant import FlexibleJointPlant
from vdcpin.simulation import simulate
from vdcpin.trajectories import paper_trajectory
from vdcpin.vdc.controller import VDCController


class ConstantTorque:
    """A controller block that records what it was given."""

    def __init__(self, u, dt):
        self.u, self.dt, self.seen = np.asarray(u, float), dt, []

    def reset(self):
        self.seen = []

    def update(self, t, reference, state):
        self.seen.append((t, state))
        return self.u


FIELDS = ("q", "v", "phi", "dphi", "tau")  # of a JointState, and logged


class TickTorque:
    """A controller block whose torque changes every tick, u_k = [3 sin k, -2 cos 0.7k]; it
    records the time and a copy of the state it was given."""

    def __init__(self, dt):
        self.dt, self.seen = dt, []

    def reset(self):
        self.seen = []

    def update(self, t, reference, state):
        k = len(self.seen)
        self.seen.append((t, replace(state, **{f: getattr(state, f).copy() for f in FIELDS})))
        return np.array([3.0 * np.sin(k), -2.0 * np.cos(0.7 * k)])


def hold_by_hand(plant: FlexibleJointPlant, u: np.ndarray, plant_dt: float | None) -> None:
    """u held over one control period of 2 ms: four fixed steps, or the plant's own."""
    if plant_dt is None:
        plant.advance(u, 2e-3)
    else:
        plant.step(u, plant_dt, steps=4)


@pytest.mark.parametrize("plant_dt", [5e-4, None])
def test_each_ticks_torque_is_held_over_its_period_and_the_next_tick_sees_the_result(plant_dt):
    """The logs and what the controller saw equal a plant stepped by hand with u_k held over
    tick k (4 fixed plant steps, or the error-controlled steps of the default): tick k sees
    (and logs) the state after u_(k-1)."""
    robot = vdcpin.load_robot("paper_2dof", gravity=[0.0, -9.81, 0.0])
    start = {"q": [0.3, -0.5], "v": [0.4, -0.2], "phi": [0.301, -0.502], "dphi": [0.5, 0.1]}
    plant, by_hand = FlexibleJointPlant(robot), FlexibleJointPlant(robot)
    for p in (plant, by_hand):
        p.reset(**{name: np.array(value) for name, value in start.items()})
    controller = TickTorque(dt=2e-3)
    result = simulate(
        robot, controller, paper_trajectory(), duration=0.1, plant_dt=plant_dt, plant=plant
    )
    ticks = 50
    np.testing.assert_allclose(result["t"], np.arange(ticks) * 2e-3, rtol=0, atol=1e-15)
    u = np.array([[3.0 * np.sin(k), -2.0 * np.cos(0.7 * k)] for k in range(ticks)])
    np.testing.assert_array_equal(result["u"], u)
    for k in range(ticks):
        t, seen = controller.seen[k]
        assert t == result["t"][k]
        for name in FIELDS:
            np.testing.assert_array_equal(result[name][k], getattr(by_hand, name), err_msg=name)
            np.testing.assert_array_equal(getattr(seen, name), getattr(by_hand, name))
        hold_by_hand(by_hand, u[k], plant_dt)
    np.testing.assert_array_equal(plant.q, by_hand.q)  # the last torque was held too
    assert by_hand.t == pytest.approx(0.1, abs=1e-15)
    if plant_dt is None:  # the plant chose steps shorter than the period on this start
        assert result.info["plant_steps"] > ticks


def test_an_extrapolated_hold_gives_the_motors_the_command_at_mid_period():
    """u_0 as commanded, then 3/2 u_k - 1/2 u_(k-1), clipped after; the plant gets what is
    logged (a plant held by hand with those torques ends where the run does)."""
    robot = vdcpin.load_robot("paper_2dof")
    plant, by_hand = FlexibleJointPlant(robot), FlexibleJointPlant(robot)
    result = simulate(
        robot,
        TickTorque(dt=2e-3),
        paper_trajectory(),
        duration=0.1,
        hold="extrapolated",
        plant=plant,
        torque_limit=[2.5, 10.0],
    )
    commands = np.array([[3.0 * np.sin(k), -2.0 * np.cos(0.7 * k)] for k in range(50)])
    held = np.vstack([commands[:1], 1.5 * commands[1:] - 0.5 * commands[:-1]])
    np.testing.assert_allclose(result["u"], np.clip(held, [-2.5, -10.0], [2.5, 10.0]), rtol=1e-15)
    assert np.any(np.abs(held[:, 0]) > 2.5)  # the limit was met
    for u in result["u"]:
        hold_by_hand(by_hand, u, None)
    np.testing.assert_array_equal(plant.q, by_hand.q)
    assert result.info["hold"] == "extrapolated"
    with pytest.raises(vdcpin.ConfigError, match="key 'hold'"):
        simulate(robot, TickTorque(dt=2e-3), paper_trajectory(), duration=0.1, hold="foh")


def test_torque_limit_clips_what_is_applied_and_logged():
    robot = vdcpin.load_robot("paper_2dof")
    result = simulate(
        robot,
        ConstantTorque([50.0, -50.0], 1e-3),
        paper_trajectory(),
        duration=0.01,
        torque_limit=[5.0, 2.0],
    )
    np.testing.assert_array_equal(result["u"], np.tile([5.0, -2.0], (10, 1)))


class ToldTorque(ConstantTorque):
    """A controller block that records the torque limit the run tells it."""

    def set_torque_limit(self, limit):
        self.told = np.array(limit)


def test_one_torque_limit_at_most_the_robots_is_told_clipped_to_and_logged():
    """A robot whose drives give 3 and 1 N·m: a run may ask for less (the controller is told
    it, u is clipped to it and logs what a plant held by hand with it delivers), never for
    more (it used to clip at 5 N·m, tell the controller 5, and log 5 where the plant gave 3)."""
    robot = with_elasticity(vdcpin.load_robot("paper_2dof"), torque_limit=[3.0, 1.0])
    controller = ToldTorque([50.0, -50.0], 1e-3)
    plant, by_hand = FlexibleJointPlant(robot), FlexibleJointPlant(robot)
    run = lambda limit: simulate(  # noqa: E731
        robot, controller, paper_trajectory(), duration=0.01, torque_limit=limit, plant=plant
    )
    result = run([2.0, 1.0])
    np.testing.assert_array_equal(controller.told, [2.0, 1.0])
    np.testing.assert_array_equal(result["u"], np.tile([2.0, -1.0], (10, 1)))
    np.testing.assert_array_equal(result.info["torque_limit"], [2.0, 1.0])
    for u in result["u"]:
        by_hand.advance(u, 1e-3)
    np.testing.assert_array_equal(plant.q, by_hand.q)
    with pytest.raises(
        vdcpin.ConfigError, match=r"joint 'joint1'.*'torque_limit': 5 N·m is above the 3 N·m"
    ):
        run([5.0, 1.0])


class SlowTorque(ConstantTorque):
    """A controller block that takes 1 ms of wall time a tick."""

    def update(self, t, reference, state):
        time.sleep(1e-3)
        return super().update(t, reference, state)


def test_a_run_past_its_wall_time_limit_stops_with_where_it_was():
    robot = vdcpin.load_robot("paper_2dof")
    started = time.perf_counter()
    with pytest.raises(vdcpin.RunTimeLimitExceeded, match="wall-time limit of 0.05 s") as caught:
        simulate(
            robot,
            SlowTorque([0.0, 0.0], 1e-3),
            paper_trajectory(),
            duration=1.0,
            wall_time_limit=0.05,
        )
    assert time.perf_counter() - started >= 0.05
    # checked every tick, each >= 1 ms of wall time: stopped by the first tick past 50 ms
    assert 0.0 < caught.value.time <= 0.052 and caught.value.duration == 1.0


def test_disturbance_reaches_the_plant():
    robot = vdcpin.load_robot("paper_2dof")
    calm = simulate(robot, ConstantTorque([0, 0], 1e-3), paper_trajectory(), duration=0.05)
    pushed = simulate(
        robot,
        ConstantTorque([0, 0], 1e-3),
        paper_trajectory(),
        duration=0.05,
        disturbance=lambda t: np.array([10.0, 0.0]),
    )
    assert np.abs(calm["phi"][-1]).max() < 1e-12
    assert pushed["phi"][-1][0] > 1e-3


@pytest.mark.parametrize(
    ("times", "message"),
    [
        ({"plant_dt": 3e-4}, "'plant_dt': plant_dt .* must divide control_dt"),
        ({"plant_dt": 0.0}, "'plant_dt': must be a positive number of seconds, got 0.0"),
        ({"control_dt": -1e-3}, "'control_dt': must be a positive number of seconds"),
        ({"duration": -1.0}, "'duration': must be a positive number of seconds, got -1.0"),
        ({"duration": float("nan")}, "'duration': must be a positive number of seconds"),
        ({"duration": 4e-4}, "'duration': 0.0004 s holds 0 control periods"),
    ],
)
def test_bad_times_are_config_errors_naming_the_field(times, message):
    robot = vdcpin.load_robot("paper_2dof")
    run = {"duration": 0.01, "plant_dt": 1e-4, **times}
    with pytest.raises(vdcpin.ConfigError, match=message):
        simulate(robot, ConstantTorque([0, 0], 1e-3), paper_trajectory(), **run)


@pytest.mark.parametrize("initial_q", [np.zeros(3), np.array([np.nan, 0.0])])
def test_an_initial_configuration_of_the_wrong_size_or_not_finite_is_a_config_error(initial_q):
    robot = vdcpin.load_robot("paper_2dof")
    with pytest.raises(vdcpin.ConfigError, match="'initial_q': must be 2 finite numbers"):
        simulate(
            robot, ConstantTorque([0, 0], 1e-3), paper_trajectory(), duration=0.01,
            initial_q=initial_q,
        )  # fmt: skip


@pytest.mark.parametrize(
    ("limit", "message"),
    [
        (-1.0, r"joint 'joint1'.*'torque_limit': must be positive, got -1.0"),
        ([5.0, np.nan], r"joint 'joint2'.*'torque_limit': must be positive, got nan"),
        ([1.0, 2.0, 3.0], r"'torque_limit': must be a number or 2 numbers"),
    ],
)
def test_a_torque_limit_that_is_not_positive_is_a_config_error(limit, message):
    robot = vdcpin.load_robot("paper_2dof")
    with pytest.raises(vdcpin.ConfigError, match=message):
        simulate(
            robot,
            ConstantTorque([1, 1], 1e-3),
            paper_trajectory(),
            duration=0.01,
            torque_limit=limit,
        )


@pytest.mark.parametrize("block", ["vdc", "ct", "ekf"])
@pytest.mark.parametrize("dt", [0.0, -1e-3, np.nan])
def test_a_block_with_a_period_that_is_not_positive_is_a_config_error(block, dt):
    robot = vdcpin.load_robot("paper_2dof")
    make = {"vdc": VDCController, "ct": RigidComputedTorque, "ekf": IndirectEKF}[block]
    with pytest.raises(vdcpin.ConfigError, match="'dt': must be a positive number of seconds"):
        make(robot, dt=dt)


def test_a_trajectory_of_the_wrong_size_or_with_nan_is_a_config_error():
    """Caught before the first tick, naming the field (and the joint and time for a NaN)."""
    robot = vdcpin.load_robot("paper_2dof")

    def half_scalar(t):  # a user's trajectory whose velocity came out as a scalar
        return replace(paper_trajectory()(t), dq=1.0)

    with pytest.raises(vdcpin.ConfigError, match=r"dq of shape \(\) per instant.*\(2,\)"):
        simulate(robot, ConstantTorque([0, 0], 1e-3), half_scalar, duration=0.01)

    def broken(t):  # a user's trajectory with a NaN in joint 2's position
        reference = paper_trajectory()(t)
        q = np.array([reference.q[0], np.nan])
        return replace(reference, q=q)

    with pytest.raises(vdcpin.ConfigError, match=r"joint 'joint2'.*q = nan at t = 0 s") as info:
        simulate(robot, ConstantTorque([0, 0], 1e-3), broken, duration=0.01)
    assert info.value.joint == "joint2" and info.value.key == "q"


def test_a_diverging_run_raises_with_the_signals_so_far():
    robot = vdcpin.load_robot("paper_2dof")
    with pytest.raises(vdcpin.SimulationDiverged) as info:
        simulate(robot, ConstantTorque([5e5, 0.0], 1e-3), paper_trajectory(), duration=1.0)
    partial = info.value.signals
    assert partial.diverged and partial.info["diverged_at"] == info.value.time
    assert 0 < len(partial["t"]) < 1000
    assert np.all(np.isfinite(partial["q"]))


def test_logged_errors_are_pinocchio_differences_also_on_continuous_joints():
    robot = vdcpin.load_robot("double_pendulum_continuous")
    model = robot.model
    result = simulate(robot, ConstantTorque([0.5, -0.2], 1e-3), paper_trajectory(), duration=0.2)
    assert result["q"].shape == (200, model.nq) and result["e"].shape == (200, model.nv)
    neutral = pin.neutral(model)
    for q, q_d, e in zip(result["q"], result["q_d"], result["e"], strict=True):
        expected = pin.difference(model, q, pin.integrate(model, neutral, q_d))
        np.testing.assert_array_equal(e, expected)


def test_a_diverged_run_keeps_every_signal_up_to_the_same_tick():
    robot = vdcpin.load_robot("paper_2dof")
    controller = vdcpin.VDCController(robot, dt=1e-3)
    with pytest.raises(vdcpin.SimulationDiverged) as info:
        simulate(
            robot,
            controller,
            paper_trajectory(),
            duration=1.0,
            observer=IndirectEKF(robot, dt=1e-3),
            disturbance=lambda t: np.array([5e5, 0.0]),
            power_flows=True,
        )
    partial = info.value.signals
    ticks = len(partial["t"])
    assert 0 < ticks < 1000
    assert {"e_hat", "theta_hat", "p_link", "p_joint"} <= set(partial.signals)
    for name, value in partial.signals.items():
        assert len(value) == ticks, name
        assert np.all(np.isfinite(value)), name


class RecordingVDC(vdcpin.VDCController):
    """VDC that keeps the net flows of each tick's VirtualPowerFlows as it hands them out."""

    def reset(self):
        super().reset()
        self.nets = []

    def virtual_power_flows(self, F):
        flows = super().virtual_power_flows(F)
        self.nets.append((flows.link_net, flows.joint_net))
        return flows


def test_logged_power_flows_are_each_ticks_net_flows():
    robot = vdcpin.load_robot("paper_2dof")
    controller = RecordingVDC(robot, dt=1e-3)
    result = simulate(robot, controller, paper_trajectory(), duration=0.05, power_flows=True)
    link_net, joint_net = (np.array(column) for column in zip(*controller.nets, strict=True))
    np.testing.assert_array_equal(result["p_link"], link_net)
    np.testing.assert_array_equal(result["p_joint"], joint_net)
    assert np.abs(link_net).max() > 0.0

    assert "p_link" not in simulate(robot, controller, paper_trajectory(), duration=0.01).signals


def test_a_start_the_springs_cannot_hold_diverges_at_zero_with_its_empty_result():
    from builders import with_elasticity

    robot = vdcpin.load_robot("paper_2dof", gravity=[0.0, -9.81, 0.0])
    soft = with_elasticity(robot, stiffness=10.0)  # a sag of about 5 rad
    with pytest.raises(vdcpin.SimulationDiverged) as info:
        simulate(soft, VDCController(soft, dt=1e-3), paper_trajectory(), duration=0.1)
    assert info.value.time == 0.0 and info.value.field == "phi - q"
    partial = info.value.signals
    assert partial.diverged and partial.info["diverged_at"] == 0.0
    assert {"t", "q", "e", "u", "theta_hat"} <= set(partial.signals)
    assert all(len(value) == 0 for value in partial.signals.values())


def test_progress_is_a_tqdm_bar_when_asked_and_silent_off_a_terminal(capsys):
    robot = vdcpin.load_robot("paper_2dof")
    controller = ConstantTorque([0.0, 0.0], 1e-3)
    simulate(robot, controller, paper_trajectory(), duration=0.2, progress=True)
    assert "/200 [" in capsys.readouterr().err  # tqdm's bar, counting the 200 ticks
    simulate(robot, controller, paper_trajectory(), duration=3.0)  # long, but not a terminal
    assert capsys.readouterr().err == ""
