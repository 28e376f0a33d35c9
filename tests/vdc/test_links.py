"""Tests of the rigid-link subsystems of VDC against Pinocchio's own algorithms."""

from __future__ import annotations

from functools import cache

import numpy as np
import pinocchio as pin
import pytest
from builders import mixed_model

import vdcpin
from vdcpin.exceptions import ConfigError, RobotModelError
from vdcpin.vdc import RigidLinkChain, inverse_dynamics, nominal_parameters, spatial_inertia

ARMS = ("ur5", "panda", "z1", "xarm7", "talos_left_arm", "kinova", "paper_2dof")

PRISMATIC_URDF = """<?xml version="1.0"?>
<robot name="slider">
  <link name="base"/>
  <link name="column">
    <inertial>
      <origin xyz="0.01 0.02 0.2"/>
      <mass value="3.0"/>
      <inertia ixx="0.05" ixy="0.001" ixz="0.002" iyy="0.04" iyz="0.003" izz="0.015"/>
    </inertial>
  </link>
  <link name="carriage">
    <inertial>
      <origin xyz="0.1 0.0 -0.03"/>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.2 0.01 0.0"/>
      <mass value="0.8"/>
      <inertia ixx="0.002" ixy="0" ixz="0.0005" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="hand">
    <inertial>
      <origin xyz="0.03 0.01 0.02"/>
      <mass value="0.4"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0015"/>
    </inertial>
  </link>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="column"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="5"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="column"/><child link="carriage"/>
    <origin xyz="0.05 0 0.3" rpy="0.3 -0.2 0.1"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="carriage"/><child link="forearm"/>
    <origin xyz="0.2 0 0" rpy="0 0.4 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="5"/>
  </joint>
  <joint name="wrist" type="continuous">
    <parent link="forearm"/><child link="hand"/>
    <origin xyz="0.25 0 0.01" rpy="0.1 0 0.2"/><axis xyz="0.6 0 0.8"/>
  </joint>
</robot>
"""


@cache
def arm(name: str) -> pin.Model:
    """Model of an arm, loaded once."""
    return vdcpin.load_robot(name).model


def prismatic_robot(tmp_path) -> pin.Model:
    """The URDF above, through vdcpin.load_robot."""
    path = tmp_path / "slider.urdf"
    path.write_text(PRISMATIC_URDF)
    return vdcpin.load_robot(path).model


def all_models(tmp_path) -> dict[str, pin.Model]:
    models = {name: arm(name) for name in ARMS}
    models["slider_urdf"] = prismatic_robot(tmp_path)
    models["mixed"] = mixed_model()
    models["tree"] = mixed_model(tree=True)
    return models


def random_state(model: pin.Model, rng: np.random.Generator):
    """A configuration on the manifold and three random joint-space vectors."""
    q = pin.integrate(model, pin.neutral(model), rng.uniform(-np.pi, np.pi, model.nv))
    v, v_r, a = rng.normal(scale=2.0, size=(3, model.nv))
    return q, v, v_r, a


def mass_matrix(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    upper = pin.crba(model, data, q)
    return np.triu(upper) + np.triu(upper, 1).T


@pytest.mark.parametrize("name", [*ARMS, "slider_urdf", "mixed", "tree"])
def test_inverse_dynamics_equals_rnea(name, tmp_path):
    model = all_models(tmp_path)[name]
    data = model.createData()
    rng = np.random.default_rng(1)
    for _ in range(10):
        q, v, _, a = random_state(model, rng)
        expected = pin.rnea(model, data, q, v, a)
        np.testing.assert_allclose(inverse_dynamics(model, q, v, a), expected, rtol=0, atol=1e-9)


def test_models_cover_joint_types(tmp_path):
    kinds = {j.shortname() for m in all_models(tmp_path).values() for j in list(m.joints)[1:]}
    assert {"JointModelRX", "JointModelRY", "JointModelRUBZ", "JointModelPrismaticUnaligned"} <= (
        kinds
    )
    assert "JointModelRevoluteUnboundedUnaligned" in kinds
    assert prismatic_robot(tmp_path).joints[2].shortname().startswith("JointModelP")


@pytest.mark.parametrize("name", [*ARMS, "slider_urdf", "mixed", "tree"])
def test_required_torque_is_lagrangian_with_pinocchio_coriolis(name, tmp_path):
    """τ_od = M(q) q̈_r + C(q, q̇) q̇_r + g(q) with q̇_r ≠ q̇ (exact parameters, K_B = 0)."""
    model = all_models(tmp_path)[name]
    data = model.createData()
    chain = RigidLinkChain(model)
    rng = np.random.default_rng(2)
    for _ in range(10):
        q, v, v_r, a_r = random_state(model, rng)
        expected = (
            mass_matrix(model, data, q) @ a_r
            + pin.computeCoriolisMatrix(model, data, q, v) @ v_r
            + pin.computeGeneralizedGravity(model, data, q)
        )
        np.testing.assert_allclose(chain.update(q, v, v_r, a_r), expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", ["kinova", "talos_left_arm", "mixed", "tree"])
def test_per_link_quantities_match_pinocchio(name, tmp_path):
    model = all_models(tmp_path)[name]
    data = model.createData()
    chain = RigidLinkChain(model)
    rng = np.random.default_rng(3)
    q, v, v_r, a = random_state(model, rng)
    chain.update(q, v, v, a)
    pin.rnea(model, data, q, v, a)
    pin.forwardKinematics(model, data, q)  # for data.oMi; rnea fills data.v, a_gf, f
    for k in range(chain.n):
        j = k + 1
        np.testing.assert_allclose(chain.X[k], data.liMi[j].toActionMatrixInverse(), atol=1e-12)
        np.testing.assert_allclose(chain.V[k], data.v[j].vector, atol=1e-12)
        np.testing.assert_allclose(chain.V_r[k], data.v[j].vector, atol=1e-12)
        np.testing.assert_allclose(
            chain.dV_r[k] - chain.gravity[k], data.a_gf[j].vector, atol=1e-9
        )
        np.testing.assert_allclose(chain.F_r[k], data.f[j].vector, atol=1e-9)
        np.testing.assert_allclose(
            chain.gravity[k, :3], data.oMi[j].rotation.T @ model.gravity.linear, atol=1e-12
        )
        np.testing.assert_allclose(chain.inertias[k], model.inertias[j].matrix(), atol=1e-12)
    # Required twists with the actual frames: V_r = J(q) q̇_r in the link frames.
    chain.update(q, v, v_r, a)
    pin.computeJointJacobians(model, data, q)
    for k in range(chain.n):
        J = pin.getJointJacobian(model, data, k + 1, pin.ReferenceFrame.LOCAL)
        np.testing.assert_allclose(chain.V_r[k], J @ v_r, atol=1e-12)


def test_regressor_reproduces_required_wrench(tmp_path):
    """Y θ̂ equals F*_r − K_B (V_r − V) and the wrench summed over the joints."""
    model = all_models(tmp_path)["mixed"]
    rng = np.random.default_rng(4)
    chain = RigidLinkChain(model, gain=rng.uniform(1.0, 5.0, size=(model.nv, 6)))
    q, v, v_r, a_r = random_state(model, rng)
    chain.update(q, v, v_r, a_r)
    error = chain.V_r - chain.V
    for k in range(chain.n):
        M = chain.inertias[k]
        C = pin.Motion(chain.V[k])
        Vr = pin.Motion(chain.V_r[k])
        direct = (
            M @ (chain.dV_r[k] - chain.gravity[k])
            + 0.5 * C.cross(pin.Force(M @ Vr.vector)).vector
            + 0.5 * M @ C.cross(Vr).vector
            + 0.5 * Vr.cross(pin.Force(M @ C.vector)).vector
        )
        np.testing.assert_allclose(chain.Y[k] @ chain.theta_hat[k], direct, atol=1e-10)
        np.testing.assert_allclose(
            chain.F_star_r[k], direct + chain.gain[k] * error[k], atol=1e-10
        )
        np.testing.assert_allclose(chain.s[k], chain.Y[k].T @ error[k], atol=1e-12)


def test_feedback_gain_adds_to_required_torque(tmp_path):
    """τ_od with K_B is τ_od without it plus Σ over descendants of Jᵀ K_B (V_r − V)."""
    model = arm("ur5")
    data = model.createData()
    rng = np.random.default_rng(5)
    gain = rng.uniform(10.0, 30.0, size=(model.nv, 6))
    q, v, v_r, a_r = random_state(model, rng)
    with_gain = RigidLinkChain(model, gain=gain).update(q, v, v_r, a_r).copy()
    without = RigidLinkChain(model).update(q, v, v_r, a_r).copy()
    pin.computeJointJacobians(model, data, q)
    expected = without.copy()
    for k in range(model.nv):
        J = pin.getJointJacobian(model, data, k + 1, pin.ReferenceFrame.LOCAL)
        expected += J.T @ (gain[k] * (J @ (v_r - v)))
    np.testing.assert_allclose(with_gain, expected, atol=1e-9)


@pytest.mark.parametrize("name", ["panda", "kinova", "slider_urdf", "tree"])
def test_virtual_power_flows_cancel_and_telescope(name, tmp_path):
    model = all_models(tmp_path)[name]
    data = model.createData()
    rng = np.random.default_rng(6)
    theta = nominal_parameters(model)
    chain = RigidLinkChain(
        model,
        gain=20.0,
        theta_init=theta * rng.uniform(0.7, 1.5, size=theta.shape),
        theta_lower=theta - np.abs(theta) - 1.0,
        theta_upper=theta + np.abs(theta) + 1.0,
    )
    q, v, v_r, a_r = random_state(model, rng)
    a = rng.normal(size=model.nv)  # actual acceleration, unrelated to the required one
    tau_od = chain.update(q, v, v_r, a_r).copy()
    tau = pin.rnea(model, data, q, v, a)
    flows = chain.virtual_power_flows(data.f)
    error = chain.V_r - chain.V
    # Link k: (V_r − V)ᵀ (F*_r − F*) with Pinocchio's actual net wrench F* = I a_gf + v ×* I v.
    for k in range(chain.n):
        inertia = model.inertias[k + 1]
        net = inertia * data.a_gf[k + 1] + data.v[k + 1].cross(inertia * data.v[k + 1])
        assert flows.link_net[k] == pytest.approx(
            error[k] @ (chain.F_star_r[k] - net.vector), abs=1e-8
        )
    # Joint k: −(q̇_r − q̇)(τ_od − τ), the joint's side of the same cuts (eq. 44).
    idx_v = chain.kinematics.idx_v
    np.testing.assert_allclose(
        flows.joint_net, -(v_r - v)[idx_v] * (tau_od - tau)[idx_v], atol=1e-8
    )
    # Adjacent subsystems cancel: the total is the flow at the fixed base, zero.
    assert abs(flows.total) < 1e-8 * (1.0 + np.abs(flows.link_side).sum())
    assert np.all(flows.parent_side[chain.kinematics.parents < 0] == 0.0)
    assert np.abs(flows.link_net).max() > 1.0  # the check is not vacuous
    # The same flows from an (n, 6) array.
    array = np.array([f.vector for f in data.f[1:]])
    np.testing.assert_array_equal(chain.virtual_power_flows(array).link_side, flows.link_side)


def test_adaptation_follows_rho_s_and_stops_at_bounds():
    model = arm("ur5")
    rng = np.random.default_rng(8)
    theta = nominal_parameters(model)
    rho = rng.uniform(1.0, 3.0, size=theta.shape)
    chain = RigidLinkChain(model, gain=30.0, adaptation_rate=rho)
    q, v, v_r, a_r = random_state(model, rng)
    chain.update(q, v, v_r, a_r)
    s = chain.Y.transpose(0, 2, 1) @ (chain.V_r - chain.V)[..., None]
    s = s[..., 0]
    assert np.count_nonzero(s) > 40
    dt = 1e-6
    np.testing.assert_allclose(chain.adapt(dt), theta + rho * s * dt, rtol=0, atol=1e-15)
    # Held state: every estimate with s ≠ 0 runs to the bound s points to and stays there.
    for _ in range(200):
        chain.adapt(100.0)
        assert np.all(chain.theta_hat >= chain.theta_lower)
        assert np.all(chain.theta_hat <= chain.theta_upper)
    moving = np.abs(s) > 1e-3  # far enough in 2·10⁴ s
    np.testing.assert_array_equal(
        chain.theta_hat[moving],
        np.where(s > 0, chain.theta_upper, chain.theta_lower)[moving],
    )
    np.testing.assert_array_equal(chain.theta_hat[s == 0.0], theta[s == 0.0])
    # Reversed signal: leaves the bounds at once, along ρ s.
    stuck = chain.theta_hat.copy()
    chain.s *= -1.0
    np.testing.assert_allclose(chain.adapt(dt), stuck - rho * s * dt, rtol=0, atol=1e-15)
    chain.reset()
    np.testing.assert_array_equal(chain.theta_hat, theta)
    assert not chain.tau_od.any()


def test_default_bounds_are_the_papers():
    model = arm("paper_2dof")
    chain = RigidLinkChain(model)
    theta = chain.theta_nominal
    big = np.abs(theta) > 1e-6
    lo = np.minimum(0.6 * theta, 1.8 * theta)
    hi = np.maximum(0.6 * theta, 1.8 * theta)
    assert np.all(chain.theta_lower[big] <= lo[big] + 1e-15)
    assert np.all(chain.theta_upper[big] >= hi[big] - 1e-15)
    np.testing.assert_allclose(chain.theta_lower[:, 0], 0.6 * theta[:, 0])
    np.testing.assert_allclose(chain.theta_upper[:, 0], 1.8 * theta[:, 0])
    zero = theta == 0.0
    assert zero.any()
    assert np.all(chain.theta_lower[zero] < 0.0) and np.all(chain.theta_upper[zero] > 0.0)
    np.testing.assert_allclose(spatial_inertia(theta), chain.inertias, atol=1e-15)


def test_rejects_bad_settings():
    model = arm("paper_2dof")
    with pytest.raises(ConfigError, match="gain"):
        RigidLinkChain(model, gain=np.ones(3))
    with pytest.raises(ConfigError, match="adaptation_rate"):
        RigidLinkChain(model, adaptation_rate=-1.0)
    theta = nominal_parameters(model)
    with pytest.raises(ConfigError, match="outside its bounds"):
        RigidLinkChain(model, theta_init=3.0 * theta)
    with pytest.raises(ConfigError, match="shape"):
        RigidLinkChain(model).update(np.zeros(3), np.zeros(2), np.zeros(2), np.zeros(2))
    with pytest.raises(ConfigError, match="time step"):
        RigidLinkChain(model).adapt(-1.0)


def test_rejects_joints_with_several_dofs():
    model = pin.Model()
    model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    with pytest.raises(RobotModelError, match="one degree of freedom"):
        RigidLinkChain(model)
    model = pin.Model()
    model.addJoint(0, pin.JointModelHX(), pin.SE3.Identity(), "screw")
    with pytest.raises(RobotModelError, match="not supported"):
        RigidLinkChain(model)


@pytest.mark.parametrize("name", ["panda", "kinova", "mixed", "tree"])
def test_rates_of_tau_od_are_its_derivatives_along_the_motion(name, tmp_path):
    """The forward-mode rates against central differences of tau_od along a motion with the
    given rates: q(t) = q ⊕ (v t + a t²/2 + j t³/6), q̇_r(t) likewise, θ̂ at its rate ρκs."""
    model = all_models(tmp_path)[name]
    rng = np.random.default_rng(21)
    nominal = RigidLinkChain(model).theta_nominal
    chain = RigidLinkChain(
        model,
        gain=rng.uniform(1.0, 5.0, (model.nv, 6)),
        adaptation_rate=0.1,
        theta_init=nominal,
        theta_lower=nominal - 10.0,
        theta_upper=nominal + 10.0,
    )
    q0, v, v_r, a = random_state(model, rng)
    j, a_r, j_r, snap_r = rng.normal(scale=2.0, size=(4, model.nv))
    chain.update(q0, v, v_r, a_r, a=a, j_r=j_r, j=j, snap_r=snap_r)
    rate, second = chain.dtau_od.copy(), chain.ddtau_od.copy()
    theta_rate = chain.theta_rate.copy()
    assert np.abs(theta_rate).max() > 1e-2  # the moving estimates take part

    def tau_od(t):
        chain.reset(nominal + t * theta_rate)
        q = pin.integrate(model, q0, v * t + a * t**2 / 2 + j * t**3 / 6)
        return chain.update(
            q,
            v + a * t + j * t**2 / 2,
            v_r + a_r * t + j_r * t**2 / 2 + snap_r * t**3 / 6,
            a_r + j_r * t + snap_r * t**2 / 2,
        ).copy()

    h = 1e-4
    numeric = (tau_od(h) - tau_od(-h)) / (2 * h)
    np.testing.assert_allclose(rate, numeric, rtol=0, atol=1e-6 * np.abs(rate).max())
    h = 1e-3
    numeric = (tau_od(h) - 2 * tau_od(0.0) + tau_od(-h)) / h**2
    np.testing.assert_allclose(second, numeric, rtol=0, atol=1e-4 * np.abs(second).max())
