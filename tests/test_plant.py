"""Tests of vdcpin.plant against energy conservation, Pinocchio's rigid ABA and equilibria."""

from __future__ import annotations

import signal

import numpy as np
import pinocchio as pin
import pytest
from builders import with_elasticity

import vdcpin
from vdcpin.plant import FlexibleJointPlant


def random_state(robot: vdcpin.Robot, rng: np.random.Generator, deflection: float):
    model = robot.model
    lower = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    upper = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    q = pin.randomConfiguration(model, np.maximum(lower, -np.pi), np.minimum(upper, np.pi))
    v = 0.5 * rng.standard_normal(model.nv)
    plant = FlexibleJointPlant(robot)
    phi = plant.joint_positions(q) + deflection * rng.standard_normal(model.nv)
    dphi = 0.5 * rng.standard_normal(model.nv)
    return q, v, phi, dphi


@pytest.mark.parametrize(
    ("name", "dt"),
    [
        ("paper_2dof", 1e-4),
        ("paper_2dof", 5e-4),  # the reproduction's plant step (not a default for other robots)
        ("ur5", 1e-4),
        ("double_pendulum_continuous", 1e-4),
        # the default error control over periods of 1 ms: worst drift measured 5.2e-7
        ("paper_2dof", None),
        ("ur5", None),
        ("double_pendulum_continuous", None),
    ],
)
def test_energy_is_conserved_without_friction_or_input(name, dt):
    robot = with_elasticity(vdcpin.load_robot(name), motor_friction=0.0, link_damping=0.0)
    if name == "paper_2dof":  # vertical plane, so that gravity does work
        robot.model.gravity = pin.Motion(np.array([0.0, -9.81, 0.0]), np.zeros(3))
    plant = FlexibleJointPlant(robot)
    rng = np.random.default_rng(1)
    plant.reset(*random_state(robot, rng, deflection=2e-3))
    period = 1e-3 if dt is None else dt
    steps, every = round(2.0 / period), round(2e-3 / period)  # 2 s, sampled every 2 ms
    u = np.zeros(robot.nv)
    totals, moving = [], []
    for k in range(steps + 1):
        if k % every == 0:
            e = plant.energy()
            totals.append(e.total)
            moving.append(e.link_kinetic + e.spring + e.motor_kinetic)
        if k < steps and dt is None:
            plant.advance(u, period)
        elif k < steps:
            plant.step(u, dt)
    totals = np.array(totals)
    # Relative to the largest energy in motion over the run: independent of the arbitrary zero
    # of the potential energy, and the strictest meaningful scale.
    drift = np.max(np.abs(totals - totals[0])) / np.max(moving)
    assert drift < 1e-6, drift
    assert np.max(moving) > 1e-2  # the test exercised real motion


def simpson(values: np.ndarray, dt: float) -> float:
    """Simpson's rule over equally spaced samples (an odd number of them)."""
    assert values.size % 2 == 1
    return dt / 3 * (values[0] + 4 * values[1:-1:2].sum() + 2 * values[2:-1:2].sum() + values[-1])


@pytest.mark.parametrize(
    ("name", "damping", "bound"),
    [("paper_2dof", [2.0, 1.0], 1e-11), ("ur5", [0.5, 0.5, 0.5, 0.1, 0.1, 0.01], 1e-10)],
)
def test_energy_changes_by_the_work_of_input_friction_and_damping(name, damping, bound):
    """dE/dt = u·dphi - f dphi² - D v²: the energy balance of eq. (16), (17), (24)."""
    base = vdcpin.load_robot(name, gravity=[0.0, -9.81, 0.0] if name == "paper_2dof" else None)
    robot = with_elasticity(base, link_damping=damping)
    D, f = robot.link_damping, robot.motor_friction
    plant = FlexibleJointPlant(robot)
    plant.reset(*random_state(robot, np.random.default_rng(1), deflection=2e-3))
    u = np.linspace(5.0, -2.0, robot.nv)  # within every torque limit
    dt, steps = 1e-4, 10_000  # 1 s
    energy, power, damping_power = np.empty((3, steps + 1))
    for k in range(steps + 1):
        v, dphi = plant.v, plant.dphi
        energy[k] = plant.energy().total
        damping_power[k] = v @ (D * v)
        power[k] = u @ dphi - dphi @ (f * dphi) - damping_power[k]
        if k < steps:
            plant.step(u, dt)
    damping_work = simpson(damping_power, dt)
    residual = abs(energy[-1] - energy[0] - simpson(power, dt))
    assert damping_work > 0.2 * abs(energy[-1] - energy[0])  # damping does a fair part of it
    assert residual < bound * damping_work, residual / damping_work


def test_continuous_joints_stay_on_the_manifold_and_springs_wrap():
    robot = vdcpin.load_robot("double_pendulum_continuous")
    plant = FlexibleJointPlant(robot)
    q = pin.neutral(robot.model)
    plant.reset(q=q, phi=np.array([2 * np.pi, -2 * np.pi]))  # a full motor turn: no deflection
    np.testing.assert_allclose(plant.tau, 0.0, atol=1e-9)
    plant.reset(q=q, v=np.array([30.0, -20.0]))  # the links spin several turns
    for _ in range(3000):
        plant.step(np.zeros(2), 1e-4)
    cos_sin = plant.q.reshape(2, 2)
    np.testing.assert_allclose(np.sum(cos_sin**2, axis=1), 1.0, atol=1e-12)
    assert np.all(np.abs(plant.phi - plant.joint_positions(plant.q) + 0.0) < 10.0)
    assert np.all(np.abs(plant.deflection(plant.q, plant.phi)) < 0.1)


def rigid_rk4(model, q, v, u, friction, dt, steps):
    """Reference: the rigid robot with the motor inertia as armature, integrated with RK4."""
    data = model.createData()

    def acc(q, v):
        return pin.aba(model, data, q, v, u - friction * v)

    for _ in range(steps):
        a1 = acc(q, v)
        a2 = acc(pin.integrate(model, q, 0.5 * dt * v), v + 0.5 * dt * a1)
        v2 = v + 0.5 * dt * a1
        a3 = acc(pin.integrate(model, q, 0.5 * dt * v2), v + 0.5 * dt * a2)
        v3 = v + 0.5 * dt * a2
        a4 = acc(pin.integrate(model, q, dt * v3), v + dt * a3)
        v4 = v + dt * a3
        q = pin.integrate(model, q, dt / 6 * (v + 2 * v2 + 2 * v3 + v4))
        v = v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
    return q, v


def test_stiff_springs_approach_rigid_aba_with_armature():
    base = vdcpin.load_robot("paper_2dof", gravity=[0.0, -9.81, 0.0])
    q0 = np.array([0.3, -0.5])
    u = np.array([40.0, 10.0])
    dt, steps = 1e-4, 3000
    rigid = base.model.copy()
    rigid.armature = base.motor_inertia.copy()
    q_ref, _ = rigid_rk4(rigid, q0, np.zeros(2), u, base.motor_friction, dt, steps)
    errors = []
    for k in (1e5, 1e6):
        robot = with_elasticity(base, stiffness=k)
        plant = FlexibleJointPlant(robot)
        plant.reset(q=q0)
        for _ in range(steps):
            plant.step(u, dt)
        errors.append(np.max(np.abs(plant.q - q_ref)))
    assert np.max(np.abs(q_ref - q0)) > 0.1  # the arm moved well beyond the errors
    assert errors[1] < 1e-3
    assert errors[1] < errors[0] / 3  # converges with the stiffness


@pytest.mark.parametrize("name", ["paper_2dof", "ur5", "z1"])
def test_gravity_held_by_motor_torque_keeps_the_robot_still(name):
    robot = vdcpin.load_robot(name, gravity=[0.0, -9.81, 0.0] if name == "paper_2dof" else None)
    model = robot.model
    q0 = pin.neutral(model) + 0.3
    g = pin.computeGeneralizedGravity(model, model.createData(), q0)
    assert np.linalg.norm(g) > 1.0
    plant = FlexibleJointPlant(robot)
    plant.reset(q=q0, phi=q0 + g / robot.stiffness)
    for _ in range(5000):
        plant.step(g, 1e-4)
    np.testing.assert_allclose(plant.q, q0, atol=1e-9)
    np.testing.assert_allclose(plant.v, 0.0, atol=1e-9)
    np.testing.assert_allclose(plant.tau, g, rtol=1e-6, atol=1e-9)


def test_torque_limit_clips_the_motor_torque():
    limited = with_elasticity(vdcpin.load_robot("paper_2dof"), torque_limit=[3.0, 1.0])
    free = vdcpin.load_robot("paper_2dof")
    a, b = FlexibleJointPlant(limited), FlexibleJointPlant(free)
    for _ in range(100):
        a.step(np.array([50.0, -50.0]), 1e-4)
        b.step(np.array([3.0, -1.0]), 1e-4)
    np.testing.assert_array_equal(a.phi, b.phi)


def test_disturbance_adds_to_the_motor_torque():
    robot = vdcpin.load_robot("paper_2dof")
    a, b = FlexibleJointPlant(robot), FlexibleJointPlant(robot)
    for _ in range(100):
        a.step(np.array([1.0, 2.0]), 1e-4, u_d=np.array([0.5, -1.0]))
        b.step(np.array([1.5, 1.0]), 1e-4)
    np.testing.assert_allclose(a.phi, b.phi, rtol=0, atol=1e-15)


def test_divergence_raises_with_time_joint_and_value():
    robot = with_elasticity(vdcpin.load_robot("paper_2dof"), stiffness=1e8)
    plant = FlexibleJointPlant(robot)
    plant.reset(phi=np.array([0.0, 1e-3]))
    with pytest.raises(vdcpin.SimulationDiverged) as info:
        for _ in range(1000):
            plant.step(np.zeros(2), 1e-3)  # far beyond RK4's stability limit
    error = info.value
    assert 0.0 < error.time <= 1.0
    assert error.joint in robot.joint_names
    assert error.field in ("v", "dphi", "phi - q")
    assert f"joint '{error.joint}'" in str(error) and "t = " in str(error)


def test_bad_inputs_name_the_field_and_joint():
    plant = FlexibleJointPlant(vdcpin.load_robot("paper_2dof"))
    with pytest.raises(vdcpin.ConfigError, match="joint 'joint2'.*key 'u'.*not finite"):
        plant.step(np.array([0.0, np.nan]), 1e-4)
    with pytest.raises(vdcpin.ConfigError, match="key 'v'.*2 entries, got 3"):
        plant.reset(v=np.zeros(3))
    with pytest.raises(vdcpin.ConfigError, match="joint 'joint1'.*key 'phi'"):
        plant.reset(phi=np.array([np.inf, 0.0]))
    with pytest.raises(vdcpin.ConfigError, match="key 'u_d'.*2 entries, got 1"):
        plant.step(np.zeros(2), 1e-4, np.zeros(1))
    with pytest.raises(vdcpin.ConfigError, match="joint 'joint2'.*key 'u_d'.*not finite"):
        plant.step(np.zeros(2), 1e-4, np.array([0.0, np.nan]))
    for dt in (0.0, -1e-4, np.nan, np.inf):
        with pytest.raises(vdcpin.ConfigError, match="key 'dt'.*positive number of seconds"):
            plant.step(np.zeros(2), dt)
    assert plant.t == 0.0
    pendulum = FlexibleJointPlant(vdcpin.load_robot("double_pendulum_continuous"))
    q = pin.neutral(pendulum.model)
    q[3] = np.nan  # the sine of joint 2: the configuration entry is mapped to its joint
    with pytest.raises(vdcpin.ConfigError, match="joint 'joint2'.*key 'q'.*not finite"):
        pendulum.reset(q=q)


def test_state_reads_are_copies():
    plant = FlexibleJointPlant(vdcpin.load_robot("paper_2dof"))
    q = plant.q
    q[:] = 5.0
    assert np.all(plant.q == 0.0)


def test_link_acceleration_is_the_dynamics_link_half():
    robot = vdcpin.load_robot("double_pendulum_continuous")
    q, v, phi, dphi = random_state(robot, np.random.default_rng(2), deflection=0.05)
    plant = FlexibleJointPlant(robot)
    plant.reset(q=q, v=v, phi=phi, dphi=dphi)
    # at the plant's own state: reset normalises the continuous joints' (cos, sin) pairs
    a, _ = plant.dynamics(plant.q, plant.v, plant.phi, plant.dphi, np.ones(robot.nv))
    np.testing.assert_array_equal(plant.link_acceleration(), a)


def test_several_steps_in_one_call_are_the_steps_one_by_one():
    robot = vdcpin.load_robot("double_pendulum_continuous")
    q, v, phi, dphi = random_state(robot, np.random.default_rng(3), deflection=0.05)
    one, many = FlexibleJointPlant(robot), FlexibleJointPlant(robot)
    for plant in (one, many):
        plant.reset(q=q, v=v, phi=phi, dphi=dphi)
    u, u_d = np.array([0.4, -0.3]), np.array([0.1, 0.0])
    for _ in range(5):
        one.step(u, 1e-4, u_d)
    many.step(u, 1e-4, u_d, steps=5)
    for name in ("q", "v", "phi", "dphi", "tau", "t"):
        np.testing.assert_array_equal(getattr(many, name), getattr(one, name))
    np.testing.assert_array_equal(many.link_acceleration(), one.link_acceleration())


def flexible_rk4(robot, q, v, phi, dphi, u, u_d, dt, steps):
    """Reference: the plant's equations in plain NumPy, RK4 on the manifold with pin.aba."""
    model = robot.model
    data, neutral = model.createData(), pin.neutral(model)
    K, D, f, J = robot.stiffness, robot.link_damping, robot.motor_friction, robot.motor_inertia
    u = np.clip(u, -robot.torque_limit, robot.torque_limit) + u_d
    continuous = np.array([model.joints[j].nq == 2 for j in range(1, model.njoints)])

    def rates(q, y):
        v, phi, dphi = y
        delta = phi - pin.difference(model, neutral, q)
        delta = np.where(continuous, (delta + np.pi) % (2 * np.pi) - np.pi, delta)
        a = pin.aba(model, data, q, v, K * delta - D * v)
        return v, np.array([a, dphi, (u - f * dphi - K * delta) / J])

    y = np.array([v, phi, dphi], dtype=float)
    for _ in range(steps):
        dq1, k1 = rates(q, y)
        dq2, k2 = rates(pin.integrate(model, q, 0.5 * dt * dq1), y + 0.5 * dt * k1)
        dq3, k3 = rates(pin.integrate(model, q, 0.5 * dt * dq2), y + 0.5 * dt * k2)
        dq4, k4 = rates(pin.integrate(model, q, dt * dq3), y + dt * k3)
        q = pin.integrate(model, q, dt / 6 * (dq1 + 2 * dq2 + 2 * dq3 + dq4))
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return q, y


@pytest.mark.parametrize("name", ["paper_2dof", "ur5", "double_pendulum_continuous"])
def test_step_is_rk4_of_the_plant_equations(name):
    robot = with_elasticity(vdcpin.load_robot(name), link_damping=0.7)  # every term at work
    q, v, phi, dphi = random_state(robot, np.random.default_rng(5), deflection=0.01)
    plant = FlexibleJointPlant(robot)
    plant.reset(q=q, v=v, phi=phi, dphi=dphi)
    q0 = plant.q  # normalised
    rng = np.random.default_rng(6)
    u, u_d = 2.0 * rng.standard_normal(robot.nv), 0.5 * rng.standard_normal(robot.nv)
    plant.step(u, 1e-4, u_d, steps=50)
    q_ref, y_ref = flexible_rk4(robot, q0, v, phi, dphi, u, u_d, 1e-4, 50)
    np.testing.assert_allclose(plant.q, q_ref, rtol=0, atol=1e-12)
    for got, expected in zip((plant.v, plant.phi, plant.dphi), y_ref, strict=True):
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
    assert plant.t == pytest.approx(50 * 1e-4)


def test_bad_input_leaves_the_state_unchanged():
    robot = vdcpin.load_robot("paper_2dof")
    plant = FlexibleJointPlant(robot)
    plant.reset(v=np.array([0.1, -0.2]))
    plant.step(np.array([1.0, 2.0]), 1e-4)
    before = [getattr(plant, name) for name in ("q", "v", "phi", "dphi", "tau", "t")]
    with pytest.raises(vdcpin.ConfigError, match="joint 'joint1'.*key 'u'.*not finite"):
        plant.step(np.array([np.inf, 0.0]), 1e-4, steps=3)
    after = [getattr(plant, name) for name in ("q", "v", "phi", "dphi", "tau", "t")]
    for a, b in zip(before, after, strict=True):
        np.testing.assert_array_equal(a, b)


def test_bounds_set_after_construction_are_the_ones_checked():
    plant = FlexibleJointPlant(vdcpin.load_robot("paper_2dof"))
    plant.reset(v=np.array([1.0, 1.0]))
    plant.max_speed = 0.5  # the compiled stages read the bound the plant holds now
    with pytest.raises(vdcpin.SimulationDiverged, match="v") as info:
        plant.step(np.zeros(2), 1e-4)
    assert info.value.field == "v" and plant.max_speed == 0.5
    with pytest.raises(AttributeError):
        plant.data = None  # the stages read its ddq in place: never replaced


def test_the_error_controlled_steps_meet_their_tolerance_and_end_on_the_period():
    """ur5 from a random moving state, 0.1 s in periods of 1 ms: every call ends exactly on
    its period; a tighter tolerance takes more steps and lands closer to a fine RK4 run
    (1e-6 s steps): measured 4.6e-8 rad at 1e-6 (2.96 steps a period) and 6.6e-11 at 1e-9
    (13.7 steps)."""
    robot = vdcpin.load_robot("ur5")
    state = random_state(robot, np.random.default_rng(4), deflection=2e-3)
    u = np.linspace(-3.0, 3.0, robot.nv)
    fine = FlexibleJointPlant(robot)
    fine.reset(*state)
    fine.step(u, 1e-6, steps=100_000)
    errors, steps = [], []
    for tolerance in (1e-6, 1e-9):
        plant = FlexibleJointPlant(robot, tolerance=tolerance)
        plant.reset(*state)
        taken = 0
        for k in range(100):
            taken += plant.advance(u, 1e-3)
            assert plant.t == pytest.approx((k + 1) * 1e-3, abs=1e-15)
        errors.append(np.abs(pin.difference(robot.model, plant.q, fine.q)).max())
        steps.append(taken)
    assert errors[0] < 1e-7 and errors[1] < 1.5e-10, (errors, steps)
    assert 100 < steps[0] < steps[1], (errors, steps)


def test_error_controlled_steps_raise_on_bad_input_divergence_and_endless_shrinking():
    robot = vdcpin.load_robot("paper_2dof")
    plant = FlexibleJointPlant(robot)
    plant.reset(v=np.array([0.1, -0.2]))
    before = [getattr(plant, name) for name in ("q", "v", "phi", "dphi", "tau", "t")]
    with pytest.raises(vdcpin.ConfigError, match="joint 'joint2'.*key 'u'.*not finite"):
        plant.advance(np.array([0.0, np.nan]), 1e-3)
    for duration in (0.0, -1e-3, np.nan):
        with pytest.raises(vdcpin.ConfigError, match="key 'duration'"):
            plant.advance(np.zeros(2), duration)
    after = [getattr(plant, name) for name in ("q", "v", "phi", "dphi", "tau", "t")]
    for a, b in zip(before, after, strict=True):
        np.testing.assert_array_equal(a, b)
    with pytest.raises(vdcpin.SimulationDiverged, match="dphi") as info:
        plant.advance(np.array([1e9, 0.0]), 1e-3)  # the motor passes 1000 rad/s within 1 ms
    assert info.value.joint == "joint1"
    strict = FlexibleJointPlant(robot, tolerance=1e-300)  # no step can meet it
    strict.reset(v=np.array([0.1, -0.2]))
    with pytest.raises(
        vdcpin.SimulationDiverged, match="step = .*shorter than 1e-15 s, it still had error norm"
    ):
        strict.advance(np.zeros(2), 1e-3)
    for tolerance in (0.0, -1e-6, np.nan):
        with pytest.raises(vdcpin.ConfigError, match="key 'tolerance'"):
            FlexibleJointPlant(robot, tolerance=tolerance)


@pytest.fixture
def alarm():
    """Fail a test that runs past 60 s (a plant that cannot make progress used to hang)."""

    def expire(signum, frame):
        raise AssertionError("still running after 60 s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(60)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


@pytest.mark.parametrize(
    ("changes", "mode"),
    [
        ({"motor_friction": [1.0, 1e12]}, r"motor_inertia / motor_friction = 5e-13 s"),
        ({"motor_inertia": [2.0, 1e-12]}, r"motor_inertia / motor_friction = 2e-12 s"),
        ({"stiffness": [1e4, 1e15]}, r"sqrt\(motor_inertia / stiffness\) = 2.24e-08 s"),
    ],
    ids=["friction", "inertia", "stiffness"],
)
def test_a_plant_that_cannot_make_progress_stops_naming_the_joint_and_the_value(
    changes, mode, alarm
):
    """Sidecar values accepted (friction 1e12, inertia 1e-12, stiffness 1e15 on joint 2)
    whose modes need steps far below a control period: the plant stops after MAX_STEPS
    trial steps in one period, naming the joint and its fastest mode (friction and inertia
    ran > 20 s without end for 0.01 s; stiffness took 25,000 steps a period)."""
    from vdcpin.baselines import PDGravity
    from vdcpin.exceptions import PlantStalled
    from vdcpin.plant import MAX_STEPS
    from vdcpin.simulation import simulate
    from vdcpin.trajectories import paper_trajectory

    robot = with_elasticity(vdcpin.load_robot("paper_2dof"), **changes)
    with pytest.raises(PlantStalled, match=rf"joint 'joint2', step = .*{mode}") as info:
        simulate(robot, PDGravity(robot, dt=1e-3), paper_trajectory(), duration=0.01)
    assert f"more than {MAX_STEPS} steps in one period of 0.001 s" in str(info.value)
