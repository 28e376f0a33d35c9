"""Closed-loop tests of the VDC controller with full state feedback on the flexible plant."""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pinocchio as pin
import pytest

import vdcpin
from vdcpin.benchmarks import chain_robot
from vdcpin.metrics import compute_metrics
from vdcpin.plant import FlexibleJointPlant
from vdcpin.state import JointState
from vdcpin.trajectories import Reference, Sinusoid, default_excitation, paper_trajectory
from vdcpin.vdc import RigidLinkChain
from vdcpin.vdc.controller import VDCController
from vdcpin.vdc.derivatives import ModelDerivatives
from vdcpin.vdc.joints import FlexibleJoints


def random_inputs(model: pin.Model, rng: np.random.Generator) -> tuple[JointState, Reference]:
    """A state (configuration within ±1 rad, normal rates and torques) and a reference."""
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    state = JointState(q, *(rng.standard_normal(model.nv) for _ in range(5)))
    return state, Reference(*(rng.standard_normal(model.nv) for _ in range(5)))


def full_state(plant: FlexibleJointPlant) -> JointState:
    K = plant.robot.stiffness
    return JointState(
        plant.q, plant.v, plant.phi, plant.dphi, plant.tau, K * (plant.dphi - plant.v)
    )


def run(plant, controller, trajectory, duration, plant_steps=10):
    """Zero-order hold of u over each control period; returns the per-tick logs."""
    dt = controller.dt
    log = {"t": [], "e": [], "u": [], "tau_od": [], "dtau_od": [], "ddtau_od": []}
    for k in range(int(round(duration / dt))):
        t = k * dt
        u = controller.update(t, trajectory(t), full_state(plant))
        s = controller.signals
        for key, value in (("t", t), ("e", s.e), ("u", u), ("tau_od", s.tau_od)):
            log[key].append(value)
        log["dtau_od"].append(s.dtau_od)
        log["ddtau_od"].append(s.ddtau_od)
        for _ in range(plant_steps):
            plant.step(u, dt / plant_steps)
    return {key: np.array(value) for key, value in log.items()}


#: RMS error after 1 s, rad, bound of each run of the paper's arm: measured 1.5-1.6e-4 per
#: joint with the nominal derivatives, 2.2-2.4e-4 / 5.7e-4 with the estimate's (whose
#: rotational inertias sit at a bound from the first ticks on); the last 0.5 s at most 1.8e-4
#: and 8.7e-4.
PAPER_ARM_BOUNDS = {"nominal": (3e-4, 4e-4), "estimate": (1.2e-3, 1.8e-3)}


@pytest.mark.parametrize("derivative_model", ["nominal", "estimate"])
@pytest.mark.parametrize("scale", [1.0, 0.6, 1.8])
def test_paper_arm_tracks_with_exact_and_wrong_initial_parameters(scale, derivative_model):
    robot = vdcpin.load_robot("paper_2dof")
    nominal = VDCController(robot, dt=1e-3).links.theta_nominal
    controller = VDCController(
        robot, dt=1e-3, theta_init=scale * nominal, derivative_model=derivative_model
    )
    plant = FlexibleJointPlant(robot)
    log = run(plant, controller, paper_trajectory(), duration=2.0)
    e = log["e"]
    rms_after = np.sqrt(np.mean(e[1000:] ** 2, axis=0))
    rms_bound, last_bound = PAPER_ARM_BOUNDS[derivative_model]
    assert np.abs(e[0]).max() > 0.01  # it starts off the trajectory (eq. 59)
    assert np.all(rms_after < rms_bound), rms_after
    assert np.abs(e[-500:]).max() < last_bound
    theta = controller.theta_hat
    assert np.all(theta >= controller.links.theta_lower - 1e-12)
    assert np.all(theta <= controller.links.theta_upper + 1e-12)
    if scale != 1.0:
        assert np.abs(theta - scale * nominal).max() > 1e-3  # the estimates adapted


def test_estimate_based_derivatives_are_aba_of_the_estimated_model():
    """With derivative_model="estimate" the tick's link acceleration is pinocchio.aba of the
    model whose inertias are the current estimates (a different estimate per link)."""
    robot = vdcpin.load_robot("panda")
    model = robot.model
    rng = np.random.default_rng(12)
    state, reference = random_inputs(model, rng)
    controller = VDCController(robot, dt=1e-3, derivative_model="estimate")
    nominal = controller.links.theta_nominal
    theta = nominal * rng.uniform(0.7, 1.5, (len(nominal), 1))  # a scaled body per link
    controller.links.theta_hat = theta
    controller.update(0.0, reference, state)
    estimated = model.copy()
    for k in range(len(theta)):
        estimated.inertias[k + 1] = pin.Inertia.FromDynamicParameters(theta[k])
    torque = state.tau - robot.link_damping * state.v
    expected = pin.aba(estimated, estimated.createData(), state.q, state.v, torque)
    got = controller.signals.ddq
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    nominal_ddq = pin.aba(model, model.createData(), state.q, state.v, torque)
    assert np.abs(got - nominal_ddq).max() > 0.1 * np.abs(nominal_ddq).max()
    with pytest.raises(vdcpin.ConfigError, match="derivative_model"):
        VDCController(robot, dt=1e-3, derivative_model="true")


def test_model_based_torque_rates_match_the_closed_loop_motion():
    robot = vdcpin.load_robot("paper_2dof")
    controller = VDCController(robot, dt=1e-4)
    plant = FlexibleJointPlant(robot)
    log = run(plant, controller, paper_trajectory(), duration=0.4, plant_steps=1)
    tau, dt = log["tau_od"], 1e-4
    window = slice(2000, 3999)  # after the initial transient
    numeric = (tau[2001:4000] - tau[1999:3998]) / (2 * dt)
    model = log["dtau_od"][window]
    assert np.abs(numeric - model).max() < 1e-4 * np.abs(model).max()
    numeric2 = (tau[2001:4000] - 2 * tau[2000:3999] + tau[1999:3998]) / dt**2
    model2 = log["ddtau_od"][window]
    assert np.abs(numeric2 - model2).max() < 2e-2 * np.abs(model2).max()


def at_rest_on_a_sinusoid(name: str):
    """The robot, its plant at rest under gravity 0.3 rad from neutral, and a sinusoid of
    0.2 rad at 0.5 Hz about that posture."""
    robot = vdcpin.load_robot(name)
    plant = FlexibleJointPlant(robot)
    neutral = pin.neutral(robot.model)
    q0 = plant.joint_positions(neutral) + 0.3
    start = pin.integrate(robot.model, neutral, np.full(robot.nv, 0.3))
    g = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), start)
    plant.reset(q=start, phi=q0 + g / robot.stiffness)
    ones = np.ones(robot.nv)
    return robot, plant, Sinusoid(q0, 0.2 * ones, 0.5 * ones, np.zeros(robot.nv))


@pytest.mark.parametrize("name", ["ur5", "double_pendulum_continuous"])
def test_default_gains_track_on_other_robots(name):
    robot, plant, trajectory = at_rest_on_a_sinusoid(name)
    log = run(plant, VDCController(robot, dt=1e-3), trajectory, duration=1.5)
    assert np.sqrt(np.mean(log["e"][1000:] ** 2, axis=0)).max() < 1e-3


@pytest.mark.parametrize("derivative_model", ["nominal", "estimate"])
def test_ur5_tracks_from_60_percent_parameters(derivative_model):
    """ur5 from rest near 0.3 rad, estimates at 60 %: worst RMS after 1 s measured 5.7e-4
    rad with the nominal derivatives, 8.0e-4 with the estimate's."""
    robot, plant, trajectory = at_rest_on_a_sinusoid("ur5")
    nominal = VDCController(robot, dt=1e-3).links.theta_nominal
    controller = VDCController(
        robot, dt=1e-3, theta_init=0.6 * nominal, derivative_model=derivative_model
    )
    log = run(plant, controller, trajectory, duration=1.5)
    assert np.sqrt(np.mean(log["e"][1000:] ** 2, axis=0)).max() < 1.6e-3


def test_reset_restores_estimates_and_integral():
    robot = vdcpin.load_robot("paper_2dof")
    controller = VDCController(robot, dt=1e-3)
    initial = controller.theta_hat
    run(FlexibleJointPlant(robot), controller, paper_trajectory(), duration=0.05)
    assert np.abs(controller.theta_hat - initial).max() > 0
    assert np.abs(controller.joints.t_s.value).max() > 0
    controller.reset()
    np.testing.assert_array_equal(controller.theta_hat, initial)
    np.testing.assert_array_equal(controller.joints.t_s.value, 0.0)
    assert controller.signals is None


def test_unknown_derivative_method_is_a_config_error():
    with pytest.raises(vdcpin.ConfigError, match="derivatives"):
        VDCController(vdcpin.load_robot("paper_2dof"), dt=1e-3, derivatives="spline")


def test_paper_filtered_differentiation_option_tracks_with_a_wide_filter():
    """The paper's option, with a cut-off high enough to be nearly a backward difference.

    (With cut-offs of 200 Hz and below it diverges at the paper's gains: see docs/vdc.md.)
    """
    robot = vdcpin.load_robot("paper_2dof")
    controller = VDCController(robot, dt=1e-3, derivatives="filtered", cutoff_hz=1000.0)
    log = run(FlexibleJointPlant(robot), controller, paper_trajectory(), duration=1.5)
    assert np.sqrt(np.mean(log["e"][1000:] ** 2, axis=0)).max() < 3e-4


@pytest.mark.parametrize("name", ["panda", "double_pendulum_continuous"])
def test_one_kernel_tick_equals_its_parts(name):
    """The compiled tick (dynamics passes fused with the link recursion) against the public
    pieces: link motion, the recursion with its rates, the joint law, the P-function steps."""
    robot = vdcpin.load_robot(name)
    model = robot.model
    rng = np.random.default_rng(9)
    controller = VDCController(robot, dt=1e-3)
    nominal = controller.links.theta_nominal
    controller.links.reset(nominal * rng.uniform(0.8, 1.3, nominal.shape))
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    v, phi, dphi, dtau = (rng.standard_normal(model.nv) for _ in range(4))
    tau = 10.0 * rng.standard_normal(model.nv)
    reference = Reference(*(rng.standard_normal(model.nv) for _ in range(5)))
    links = RigidLinkChain(
        model,
        gain=controller.links.gain,
        adaptation_rate=controller.links.adaptation_rate,
        theta_init=controller.links.theta_hat,
        theta_lower=controller.links.theta_lower,
        theta_upper=controller.links.theta_upper,
    )
    joints = FlexibleJoints(
        robot.stiffness, robot.motor_inertia, robot.motor_friction, controller.gains.joints
    )
    ts = rng.uniform(-1.0, 1.0, model.nv)
    controller.joints.t_s.reset(ts)
    joints.t_s.reset(ts)
    u = controller.update(0.0, reference, JointState(q, v, phi, dphi, tau, dtau)).copy()

    ddq, dddq = ModelDerivatives(model, robot.link_damping).link_motion(q, v, tau, dtau)
    target = pin.integrate(model, pin.neutral(model), reference.q)
    e = pin.difference(model, q, target)
    lam = controller.gains.joints.lam
    v_r = reference.dq + lam * e
    a_r = reference.ddq + lam * (reference.dq - v)
    j_r = reference.dddq + lam * (reference.ddq - ddq)
    snap_r = reference.ddddq + lam * (reference.dddq - dddq)
    links.update(q, v, v_r, a_r, a=ddq, j_r=j_r, j=dddq, snap_r=snap_r, dt=1e-3)
    s, ds, dds = v_r - v, a_r - ddq, j_r - dddq
    signals = joints.control(
        s=s,
        ds=ds,
        dds=dds,
        tau_od=links.tau_od,
        dtau_od=links.dtau_od,
        ddtau_od=links.ddtau_od,
        dq=v,
        ddq=ddq,
        phi=phi,
        dphi=dphi,
        tau=tau,
        dtau=dtau,
        dt=1e-3,
    )
    scale = np.abs(signals.u).max()
    np.testing.assert_allclose(u, signals.u, rtol=0, atol=1e-11 * scale)
    got = controller.signals
    np.testing.assert_allclose(got.e, e, rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.ddq, ddq, rtol=0, atol=1e-12 * np.abs(ddq).max())
    np.testing.assert_allclose(got.dddq, dddq, rtol=0, atol=1e-12 * np.abs(dddq).max())
    for value, expected in (
        (got.tau_od, links.tau_od),
        (got.dtau_od, links.dtau_od),
        (got.ddtau_od, links.ddtau_od),
    ):
        np.testing.assert_allclose(value, expected, rtol=0, atol=1e-11 * np.abs(expected).max())
    links.adapt(1e-3)
    np.testing.assert_allclose(controller.theta_hat, links.theta_hat, rtol=0, atol=1e-12)
    joints.advance(s, 1e-3)
    np.testing.assert_allclose(controller.joints.t_s.value, joints.t_s.value, rtol=0, atol=1e-12)


def test_the_rate_fed_forward_is_the_rate_of_the_projected_step_at_a_bound():
    """Estimates half a step short of a bound: the P step stops there, and the rate the tick
    feeds into the rates of tau_od is the finite difference of the estimate, (bound -
    theta) / dt, half of rho s, not the unclipped rho s (eq. 10)."""
    robot = vdcpin.load_robot("panda")
    rng = np.random.default_rng(6)  # 16 estimates moving, none past a bound in one step
    state, reference = random_inputs(robot.model, rng)
    dt = 1e-3
    probe = VDCController(robot, dt=dt)
    probe.update(0.0, reference, state)
    free = probe.links.adaptation_rate * probe.links.s  # rho s, s does not depend on theta
    lower, upper = probe.links.theta_lower, probe.links.theta_upper
    start = np.where(free > 0, upper, lower) - 0.5 * free * dt
    width = upper - lower
    moving = (np.abs(free) * dt > 1e-9 * width) & (np.abs(free) * dt < width)
    start = np.where(moving, start, probe.links.theta_nominal)
    controller = VDCController(robot, dt=dt, theta_init=start)
    controller.update(0.0, reference, state)
    rate = controller.links.theta_rate
    assert moving.sum() >= 10
    np.testing.assert_array_equal(
        controller.theta_hat[moving], np.where(free > 0, upper, lower)[moving]
    )
    step = (controller.theta_hat - start) / dt
    np.testing.assert_allclose(rate, step, rtol=1e-6, atol=1e-9 * np.abs(free).max())
    np.testing.assert_allclose(rate[moving], 0.5 * free[moving], rtol=1e-6)


def test_tick_by_address_follows_reset_and_new_estimates():
    """The tick holds its arrays by address: reset(), assigning theta_hat and resetting t_s
    write into them, so the next tick equals that of a fresh controller in the same state."""
    robot = vdcpin.load_robot("paper_2dof")
    model = robot.model
    rng = np.random.default_rng(3)
    state, reference = random_inputs(model, rng)
    controller = VDCController(robot, dt=1e-3)
    first = controller.update(0.0, reference, state).copy()
    for k in range(20):
        controller.update(k * 1e-3, reference, state)
    assert np.abs(controller.theta_hat - controller.links.theta_init).max() > 0
    controller.reset()
    np.testing.assert_array_equal(controller.update(0.0, reference, state), first)

    nominal = controller.links.theta_nominal
    theta = nominal * rng.uniform(0.8, 1.3, nominal.shape)
    ts = rng.uniform(-1.0, 1.0, model.nv)
    controller.links.theta_hat = theta
    controller.joints.t_s.reset(ts)
    fresh = VDCController(robot, dt=1e-3, theta_init=theta)
    fresh.joints.t_s.reset(ts)
    expected = fresh.update(0.0, reference, state)
    np.testing.assert_array_equal(controller.update(0.0, reference, state), expected)
    np.testing.assert_array_equal(controller.theta_hat, fresh.theta_hat)
    np.testing.assert_array_equal(controller.joints.t_s.value, fresh.joints.t_s.value)

    for owner, name in (
        (controller, "links"),
        (controller, "joints"),
        (controller, "derivatives"),
        (controller.joints, "law"),
        (controller.joints, "t_s"),
        (controller.joints.t_s, "value"),
        (controller.derivatives, "buffer"),
        (controller.links.kinematics, "buffer"),
        (controller.links.kinematics, "table"),
    ):
        with pytest.raises(AttributeError):
            setattr(owner, name, None)


@pytest.mark.parametrize("derivatives", ["model", "paper", "filtered"])
def test_bad_inputs_are_named_and_leave_the_controller_as_it_was(derivatives):
    """NaN, inf, a wrong size or a non-array never reach the estimates: a ConfigError names
    the input and the joint (a configuration entry of a continuous joint included)."""
    robot = vdcpin.load_robot("double_pendulum_continuous")
    model = robot.model
    rng = np.random.default_rng(4)
    state, reference = random_inputs(model, rng)
    controller = VDCController(robot, dt=1e-3, derivatives=derivatives)
    twin = VDCController(robot, dt=1e-3, derivatives=derivatives)
    for c in (controller, twin):
        c.update(0.0, reference, state)
    q = state.q
    bad_q = q.copy()
    bad_q[3] = np.nan  # the sine of joint 2
    bad_snap = reference.ddddq.copy()
    bad_snap[0] = np.inf
    cases = [
        (replace(state, q=bad_q), reference, r"joint 'joint2'.*'state.q': nan \(entry 3\)"),
        (state, replace(reference, ddddq=bad_snap), r"joint 'joint1'.*'reference.ddddq': inf"),
        (replace(state, dtau=np.zeros(3)), reference, r"'state.dtau': has shape \(3,\)"),
        (replace(state, q=q[:2]), reference, r"'state.q': has shape \(2,\), expected \(4,\)"),
        (replace(state, v="fast"), reference, r"'state.v': must be a vector of numbers"),
        (replace(state, tau=np.zeros((2, 1))), reference, "'state.tau': must be a vector"),
    ]
    for bad_state, bad_reference, message in cases:
        with pytest.raises(vdcpin.ConfigError, match=message):
            controller.update(1e-3, bad_reference, bad_state)
    np.testing.assert_array_equal(controller.theta_hat, twin.theta_hat)
    np.testing.assert_array_equal(controller.joints.t_s.value, twin.joints.t_s.value)
    # lists, integers and strided views are converted: the same torques as from arrays
    as_lists = replace(state, v=list(state.v), phi=np.zeros(2 * model.nv)[::2])
    np.testing.assert_array_equal(
        controller.update(1e-3, replace(reference, q=reference.q.tolist()), as_lists),
        twin.update(1e-3, reference, replace(state, phi=np.zeros(model.nv))),
    )


def test_the_kernels_check_every_input_the_state_module_names():
    from vdcpin.state import CONTROLLER_INPUTS
    from vdcpin.vdc import kernels

    assert len(CONTROLLER_INPUTS) == kernels.N_INPUTS
    assert [name.split(".")[1] for name in CONTROLLER_INPUTS] == [
        *(f.name for f in fields(JointState)),
        *(f.name for f in fields(Reference)),
    ]


def saturated_paper_run(limit: np.ndarray | None) -> dict[str, np.ndarray]:
    """The paper's case (VDC on the indirect EKF, 5 s), torque limits applied by simulate."""
    from builders import paper_vdc_ekf_run

    result = paper_vdc_ekf_run(5.0, torque_limit=limit)
    return {name: result[name] for name in ("t", "e", "u")}


def test_with_motors_that_saturate_vdc_leaves_the_limits_early_and_tracks_as_unlimited():
    """Limits at 1.5 times the steady-state peaks (70 / 21.7 N·m): with its anti-windup VDC
    is off them from 0.353 / 0.384 s on (target 0.5 s; without it 1.36 / 1.42 s) and tracks
    after 1 s at 0.042 / 0.075e-3 rad RMS against 0.079 / 0.077e-3 unlimited (target: within
    2x; without it 2.9 / 29.5e-3)."""
    limit = np.array([70.0, 21.7])
    free, limited = saturated_paper_run(None), saturated_paper_run(limit)
    on_limit = np.abs(limited["u"]) >= limit * (1.0 - 1e-12)
    assert on_limit[:100].any(axis=0).all()  # the start does saturate both motors
    last = [limited["t"][np.flatnonzero(on_limit[:, j])[-1]] for j in range(2)]
    assert max(last) < 0.45, last
    after = free["t"] >= 1.0
    rms_free, rms_limited = (np.sqrt(np.mean(r["e"][after] ** 2, axis=0)) for r in (free, limited))
    assert np.all(rms_limited < 1.2 * rms_free), (rms_limited, rms_free)


@pytest.mark.parametrize(("links", "bound"), [(16, 1e-4), (32, 3e-4)])
def test_long_chains_under_gravity_start_at_rest_and_track(links, bound):
    """The benchmark chain with its default springs, outstretched under gravity, from rest
    (springs holding the weight) on a 0.05 rad excitation of every joint for 1 s: the
    after-transient RMS of |e| (the last 0.5 s) measured 0.9e-4 at 16 links and 2.0e-4 at
    32. With springs sized to the free inertia alone, the 32-link chain's base spring
    stretched beyond a radian."""
    robot = chain_robot(links)
    trajectory = default_excitation(robot, duration=1.0, ramp=0.5, max_half_range=0.05)
    result = vdcpin.simulate(
        robot,
        VDCController(robot, dt=1e-3),
        trajectory,
        duration=1.0,
        initial_q=pin.integrate(robot.model, pin.neutral(robot.model), trajectory.start),
    )
    metrics = compute_metrics(result, after=0.5)
    assert np.linalg.norm(metrics.rms_after) < bound
