"""Fault blocks against hand-checked sequences, and in closed loop."""

from __future__ import annotations

import numpy as np
import pytest
from builders import paper_vdc_ekf_run

import vdcpin
from vdcpin.faults import Delay, Dropout, MotorFault, StuckEncoder
from vdcpin.plant import FlexibleJointPlant
from vdcpin.sensors import Sensors
from vdcpin.simulation import simulate
from vdcpin.trajectories import paper_trajectory
from vdcpin.vdc.controller import VDCController


def readings(fault, ticks: int = 12, dt: float = 1e-3) -> list[np.ndarray]:
    """What ``fault`` makes of the readings y_k = [[k, 10 k], [-k, -10 k]] at t = k dt."""
    fault.reset()
    out = []
    for k in range(ticks):
        motors = np.array([[k, 10.0 * k], [-k, -10.0 * k]])
        fault.spoil(k * dt, motors)
        out.append(motors)
    return out


def test_a_dropout_holds_the_last_reading_for_its_ticks_and_repeats_with_its_period():
    seen = [int(m[0, 0]) for m in readings(Dropout(start=0.002, ticks=3, period=0.006))]
    assert seen == [0, 1, 1, 1, 1, 5, 6, 7, 7, 7, 7, 11]
    once = [int(m[0, 0]) for m in readings(Dropout(start=0.002, ticks=3))]
    assert once == [0, 1, 1, 1, 1, 5, 6, 7, 8, 9, 10, 11]


def test_a_delay_gives_each_reading_ticks_later_and_the_first_until_then():
    seen = [m.copy() for m in readings(Delay(ticks=2))]
    for k, motors in enumerate(seen):
        j = max(k - 2, 0)
        np.testing.assert_array_equal(motors, [[j, 10.0 * j], [-j, -10.0 * j]])


def test_a_stuck_encoder_reads_its_angle_and_no_motion_from_its_start():
    seen = readings(StuckEncoder(joint=1, start=0.004))
    for k, motors in enumerate(seen):
        np.testing.assert_array_equal(motors[:, 0], [k, -k])  # joint 0 untouched
        expected = [10.0 * k, -10.0 * k] if k < 4 else [40.0, 0.0]
        np.testing.assert_array_equal(motors[:, 1], expected)


def test_sensor_faults_compose_in_order_and_restart_with_the_sensors():
    robot = vdcpin.load_robot("paper_2dof")
    plant = FlexibleJointPlant(robot)
    plant.reset(v=np.array([1.0, -0.5]), dphi=np.array([1.0, -0.5]))
    sensors = Sensors(faults=(Delay(ticks=1), StuckEncoder(joint=0, start=0.0)))
    y, first, runs = np.empty(4), None, []
    for _ in range(2):
        sensors.reset()
        p = FlexibleJointPlant(robot)
        p.reset(v=np.array([1.0, -0.5]), dphi=np.array([1.0, -0.5]))
        run = []
        for _ in range(3):
            run.append(sensors.read_motors(p, y).copy())
            p.step(np.zeros(2), 1e-3)
        runs.append(run)
        first = first if first is not None else p.phi
    np.testing.assert_array_equal(runs[0], runs[1])
    assert runs[0][0][0] == runs[0][2][0] and runs[0][2][2] == 0.0  # joint 0 stuck, still
    np.testing.assert_array_equal(runs[0][1][[1, 3]], runs[0][0][[1, 3]])  # joint 1 delayed
    measurement = sensors.measure(plant)
    assert measurement.phi[0] == runs[1][0][0]  # measure() spoils the same way


def test_a_weak_motor_delivers_its_fraction_of_the_command_from_its_start():
    """The plant gets 0.4 u on joint 1 from 0.05 s on: a plant stepped by hand with that
    torque is the same, while u logs what the controller commanded."""
    robot = vdcpin.load_robot("paper_2dof")
    controller = VDCController(robot, dt=1e-3)
    fault = MotorFault(joint=1, start=0.05, fraction=0.4)
    result = simulate(
        robot, controller, paper_trajectory(), duration=0.1, plant_dt=5e-4, motor_faults=(fault,)
    )
    applied = result["u"].copy()
    applied[50:, 1] *= 0.4
    np.testing.assert_array_equal(result["u_applied"], applied)
    by_hand = FlexibleJointPlant(robot)
    for k in range(100):
        np.testing.assert_array_equal(result["q"][k], by_hand.q)
        by_hand.step(applied[k], 5e-4, steps=2)


def test_under_a_long_delay_the_run_tracks_or_stops_naming_time_and_joint_never_nan():
    robot = vdcpin.load_robot("paper_2dof")
    for ticks in (2, 40):
        try:
            result = paper_vdc_ekf_run(1.0, noise=Sensors(faults=(Delay(ticks=ticks),)))
        except vdcpin.SimulationDiverged as error:
            assert ticks == 40 and 0.0 < error.time < 1.0 and error.joint in robot.joint_names
            result = error.signals
        for name, value in result.signals.items():
            assert np.all(np.isfinite(value)), name


@pytest.mark.parametrize(
    ("build", "key"),
    [
        (lambda: Dropout(start=-1.0, ticks=2), "start"),
        (lambda: Dropout(start=0.0, ticks=0), "ticks"),
        (lambda: Dropout(start=0.0, ticks=2, period=0.0), "period"),
        (lambda: Delay(ticks=0), "ticks"),
        (lambda: StuckEncoder(joint=-1, start=0.0), "joint"),
        (lambda: MotorFault(joint=0, start=0.0, fraction=1.5), "fraction"),
    ],
)
def test_bad_fault_settings_name_the_field(build, key):
    with pytest.raises(vdcpin.ConfigError, match=f"key '{key}'"):
        build()


def test_a_fault_on_a_joint_the_robot_lacks_is_named_before_the_run():
    robot = vdcpin.load_robot("paper_2dof")
    controller = VDCController(robot, dt=1e-3)
    with pytest.raises(vdcpin.ConfigError, match="MotorFault: joint index 2 is not in 0..1"):
        simulate(
            robot,
            controller,
            paper_trajectory(),
            duration=0.01,
            motor_faults=(MotorFault(joint=2, start=0.0, fraction=0.5),),
        )


class Listening:
    """The indirect EKF, recording the torque the run hands it at each tick."""

    def __init__(self, robot) -> None:
        from vdcpin.observers import IndirectEKF

        self.inner, self.given = IndirectEKF(robot, dt=1e-3), []

    def reset(self, initial=None) -> None:
        self.inner.reset(initial)
        self.given = []

    def update(self, u, y):
        self.given.append(None if u is None else np.array(u))
        return self.inner.update(u, y)


def test_an_observer_is_given_the_commanded_torque_not_what_a_faulty_motor_delivers():
    """VDC on the EKF with joint 2's motor at 30 % from 0.03 s: at every tick the EKF gets the
    torque commanded the tick before (what the controller knows), not what the motor gave."""
    robot = vdcpin.load_robot("paper_2dof")
    observer = Listening(robot)
    fault = MotorFault(joint=1, start=0.03, fraction=0.3)
    result = simulate(
        robot, VDCController(robot, dt=1e-3), paper_trajectory(), duration=0.06,
        observer=observer, motor_faults=(fault,),
    )  # fmt: skip
    assert observer.given[0] is None
    np.testing.assert_array_equal(np.array(observer.given[1:]), result["u"][:-1])
    assert not np.allclose(result["u_applied"][30:, 1], result["u"][30:, 1])
