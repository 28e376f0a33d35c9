"""Tests of vdcpin.robot: every supported robot against a model Pinocchio builds directly."""

from __future__ import annotations

import re
import shutil
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from builders import mixed_model, reference_defaults

import vdcpin
from vdcpin.benchmarks import chain_robot
from vdcpin.robot import fastest_spring_mode, load_robot_with_defaults

PANDA_ARM = [f"panda_joint{i}" for i in range(1, 8)]
BAXTER_LEFT_ARM = ["left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2"]

#: name -> (tip, controlled joints or None for every joint of the URDF, nq, nv)
ROBOTS = {
    "paper_2dof": (None, None, 2, 2),
    "ur3": (None, None, 6, 6),
    "ur5": (None, None, 6, 6),
    "ur10": (None, None, 6, 6),
    "panda": (None, PANDA_ARM, 7, 7),  # default tip panda_hand: fingers locked
    "z1": (None, None, 7, 7),
    "xarm7": (None, None, 7, 7),
    "so101": (None, None, 6, 6),
    "so100": (None, None, 6, 6),
    "talos_left_arm": (None, None, 7, 7),
    "kinova": (None, None, 9, 6),  # three continuous joints: (cos, sin) each
    "double_pendulum": (None, None, 2, 2),
    "double_pendulum_continuous": (None, None, 4, 2),
    "baxter": ("left_gripper", BAXTER_LEFT_ARM, 7, 7),
}

INERTIAL = (
    '<inertial><origin xyz="0.1 0 0"/><mass value="{mass}"/>'
    '<inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/></inertial>'
)
LIMIT = '<limit lower="-1" upper="1" effort="10" velocity="1"/>'


def joint_xml(name: str, kind: str, parent: str, child: str, axis: str = "0 0 1") -> str:
    limit = LIMIT if kind in ("revolute", "prismatic") else ""
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0.2 0 0"/><axis xyz="{axis}"/>{limit}</joint>'
    )


def links_xml(*names: str) -> str:
    return "".join(f'<link name="{n}">{INERTIAL.format(mass=1.0)}</link>' for n in names)


def write_urdf(tmp_path: Path, body: str, name: str = "arm.urdf") -> Path:
    path = tmp_path / name
    path.write_text(f'<robot name="test"><link name="base"/>{body}</robot>')
    return path


def direct_model(urdf_path: Path, chain: list[str] | None) -> pin.Model:
    """The reference: Pinocchio's own model, with the joints off ``chain`` locked at neutral."""
    full = pin.buildModelFromUrdf(str(urdf_path))
    if chain is None:
        return full
    locked = [full.getJointId(name) for name in list(full.names)[1:] if name not in chain]
    return pin.buildReducedModel(full, locked, pin.neutral(full))


@pytest.fixture(scope="module")
def robots() -> dict[str, vdcpin.Robot]:
    return {name: vdcpin.load_robot(name, tip=tip) for name, (tip, _, _, _) in ROBOTS.items()}


@pytest.mark.parametrize("name", list(ROBOTS))
def test_robot_matches_pinocchio(robots, name):
    tip, chain, nq, nv = ROBOTS[name]
    robot = robots[name]
    reference = direct_model(robot.urdf_path, chain)
    assert (robot.nq, robot.nv) == (nq, nv)
    assert (reference.nq, reference.nv) == (nq, nv)
    assert robot.joint_names == list(reference.names)[1:]
    if chain is not None:
        assert robot.joint_names == chain
    np.testing.assert_array_equal(robot.model.lowerPositionLimit, reference.lowerPositionLimit)
    np.testing.assert_array_equal(robot.model.effortLimit, reference.effortLimit)
    q = pin.randomConfiguration(reference, -np.ones(nq), np.ones(nq))
    v = np.linspace(-1.0, 1.0, nv)
    mass = pin.crba(robot.model, robot.model.createData(), q)
    np.testing.assert_allclose(mass, pin.crba(reference, reference.createData(), q), atol=1e-12)
    torque = pin.rnea(robot.model, robot.model.createData(), q, v, np.zeros(nv))
    expected = pin.rnea(reference, reference.createData(), q, v, np.zeros(nv))
    np.testing.assert_allclose(torque, expected, atol=1e-10)
    assert robot.tip == (tip if name != "panda" else "panda_hand")
    assert robot.name == name


@pytest.mark.parametrize("name", list(ROBOTS))
def test_elastic_arrays_have_one_entry_per_joint(robots, name):
    robot = robots[name]
    for values in (
        robot.stiffness,
        robot.motor_inertia,
        robot.motor_friction,
        robot.link_damping,
        robot.torque_limit,
    ):
        assert values.shape == (robot.nv,)
    assert np.all(robot.stiffness > 0) and np.all(robot.motor_inertia > 0)


def test_locked_joints_are_the_ones_off_the_chain(robots):
    assert robots["panda"].locked_joints == ("panda_finger_joint1", "panda_finger_joint2")
    baxter = robots["baxter"]
    full = pin.buildModelFromUrdf(str(baxter.urdf_path))
    assert set(baxter.locked_joints) == set(full.names[1:]) - set(BAXTER_LEFT_ARM)
    assert robots["ur5"].locked_joints == ()


def test_baxter_left_hand_link_ends_the_same_arm(robots):
    assert vdcpin.load_robot("baxter", tip="left_hand_link").joint_names == BAXTER_LEFT_ARM
    assert robots["baxter"].joint_names == BAXTER_LEFT_ARM


def test_urdf_file_path_loads_like_the_name(robots, tmp_path):
    copy = tmp_path / "my_ur5.urdf"
    shutil.copy(robots["ur5"].urdf_path, copy)
    with pytest.warns(vdcpin.DefaultElasticityWarning, match="my_ur5: no elasticity sidecar"):
        robot = vdcpin.load_robot(str(copy))
    assert robot.name == "my_ur5"
    assert robot.urdf_path == copy.resolve()
    assert robot.joint_names == robots["ur5"].joint_names
    q = np.linspace(-1.0, 1.0, 6)
    data = robot.model.createData()
    np.testing.assert_allclose(
        pin.crba(robot.model, data, q), pin.crba(robots["ur5"].model, data, q), atol=1e-12
    )


def test_ur5_visual_meshes_exist(robots):
    robot = robots["ur5"]
    geometry = robot.visual_model
    reference = pin.buildGeomFromUrdf(
        direct_model(robot.urdf_path, None),
        str(robot.urdf_path),
        pin.GeometryType.VISUAL,
        package_dirs=[str(robot.urdf_path.parents[4])],  # holds example-robot-data/
    )
    assert geometry.ngeoms == reference.ngeoms > 0
    for obj in geometry.geometryObjects:
        assert Path(obj.meshPath).is_file(), obj.meshPath
        assert obj.meshPath.endswith(".dae")
    assert robot.visual_model is geometry  # loaded once


def test_panda_visual_model_follows_the_reduced_model(robots):
    robot = robots["panda"]
    geometry = robot.visual_model
    names = [obj.name for obj in geometry.geometryObjects]
    assert any("finger" in name for name in names)  # locked fingers still drawn, on the hand
    assert max(obj.parentJoint for obj in geometry.geometryObjects) == robot.model.njoints - 1
    for obj in geometry.geometryObjects:
        assert Path(obj.meshPath).is_file(), obj.meshPath


def test_robot_without_meshes_has_an_empty_visual_model(robots):
    assert robots["paper_2dof"].visual_model.ngeoms == 0


def test_branching_robot_without_tip_lists_candidate_tips():
    with pytest.raises(vdcpin.RobotModelError) as info:
        vdcpin.load_robot("baxter")
    message = str(info.value)
    assert "the kinematic tree branches" in message
    assert "candidate tips:" in message
    assert "left_gripper" in message and "right_gripper" in message
    assert info.value.file.endswith("baxter.urdf")


def test_branching_urdf_without_tip_lists_candidate_tips(tmp_path):
    path = write_urdf(
        tmp_path,
        links_xml("body", "arm_a", "arm_b")
        + joint_xml("j0", "revolute", "base", "body")
        + joint_xml("ja", "revolute", "body", "arm_a")
        + joint_xml("jb", "revolute", "body", "arm_b"),
    )
    with pytest.raises(vdcpin.RobotModelError, match="candidate tips: arm_a, arm_b$"):
        vdcpin.load_robot(path)
    robot = vdcpin.load_robot(path, tip="arm_b")
    assert robot.joint_names == ["j0", "jb"]
    assert robot.locked_joints == ("ja",)
    reference = direct_model(path, ["j0", "jb"])
    q = np.array([0.3, -0.7])
    np.testing.assert_allclose(
        pin.crba(robot.model, robot.model.createData(), q),
        pin.crba(reference, reference.createData(), q),
    )


def test_unknown_tip_lists_candidate_tips():
    with pytest.raises(vdcpin.RobotModelError) as info:
        vdcpin.load_robot("panda", tip="panda_gripper")
    message = str(info.value)
    assert "tip link 'panda_gripper' is not in the URDF" in message
    assert "panda_leftfinger" in message and "panda_hand_tcp" in message


def test_prismatic_joint_is_an_elastic_joint(tmp_path):
    path = write_urdf(
        tmp_path,
        links_xml("carriage", "forearm")
        + joint_xml("slide", "prismatic", "base", "carriage", axis="1 0 0")
        + joint_xml("turn", "revolute", "carriage", "forearm"),
    )
    with pytest.warns(UserWarning, match="no elasticity sidecar"):
        robot = vdcpin.load_robot(path)
    assert robot.joint_names == ["slide", "turn"]
    assert (robot.nq, robot.nv) == (2, 2)
    assert robot.model.joints[1].shortname() == "JointModelPX"
    mass = pin.crba(robot.model, robot.model.createData(), np.zeros(2))
    assert mass[0, 0] == pytest.approx(2.0)  # both links slide along: 1 kg + 1 kg


def test_tip_on_a_serial_urdf_locks_the_joints_after_it(robots):
    z1 = vdcpin.load_robot("z1", tip="link06")
    assert z1.joint_names == [f"joint{i}" for i in range(1, 7)]
    assert z1.locked_joints == ("jointGripper",)
    reference = direct_model(z1.urdf_path, z1.joint_names)
    q = np.linspace(-0.5, 0.5, 6)
    np.testing.assert_allclose(
        pin.crba(z1.model, z1.model.createData(), q),
        pin.crba(reference, reference.createData(), q),
        atol=1e-12,
    )
    # the shipped sidecar's gripper entry is accepted and ignored
    np.testing.assert_array_equal(z1.stiffness, robots["z1"].stiffness[:6])
    assert z1.elasticity.source.endswith("z1.elastic.yaml")


def test_paper_arm_matches_table_1(robots):
    robot = robots["paper_2dof"]
    model = robot.model
    assert robot.joint_names == ["joint1", "joint2"]
    masses = [model.inertias[i].mass for i in (1, 2)]
    assert masses == pytest.approx([10.0, 4.0])
    for i in (1, 2):
        np.testing.assert_allclose(model.inertias[i].lever, [0.25, 0.0, 0.0])
        assert model.joints[i].shortname() == "JointModelRZ"
    np.testing.assert_allclose(model.jointPlacements[2].translation, [0.5, 0.0, 0.0])
    # Pinocchio stores the rotational inertia about the centre of mass: I_o of Table 1
    assert model.inertias[1].inertia[2, 2] == pytest.approx(1.0)
    assert model.inertias[2].inertia[2, 2] == pytest.approx(0.4)
    # at q = 0 the mass matrix of the planar arm is the textbook one
    m1, m2, l1, d, i1, i2 = 10.0, 4.0, 0.5, 0.25, 1.0, 0.4
    m22 = i2 + m2 * d**2
    m12 = m22 + m2 * l1 * d
    m11 = i1 + m1 * d**2 + m22 + m2 * (l1**2 + 2 * l1 * d)
    mass = pin.crba(model, model.createData(), np.zeros(2))
    np.testing.assert_allclose(np.triu(mass) + np.triu(mass, 1).T, [[m11, m12], [m12, m22]])


def test_paper_arm_matches_table_2(robots):
    robot = robots["paper_2dof"]
    np.testing.assert_array_equal(robot.stiffness, [1e4, 1e4])
    np.testing.assert_array_equal(robot.motor_inertia, [2.0, 0.5])
    np.testing.assert_array_equal(robot.motor_friction, [1.0, 0.5])
    np.testing.assert_array_equal(robot.link_damping, [0.0, 0.0])
    assert np.all(np.isinf(robot.torque_limit))
    np.testing.assert_array_equal(robot.gravity, [0.0, 0.0, -9.81])
    assert robot.elasticity.source.endswith("paper_2dof.elastic.yaml")


def test_gravity_override(robots):
    vertical = vdcpin.load_robot("paper_2dof", gravity=[0.0, -9.81, 0.0])
    np.testing.assert_array_equal(vertical.gravity, [0.0, -9.81, 0.0])
    np.testing.assert_array_equal(vertical.model.gravity.linear, [0.0, -9.81, 0.0])
    np.testing.assert_array_equal(robots["paper_2dof"].gravity, [0.0, 0.0, -9.81])
    # in the vertical plane, gravity pulls on the links at q = 0
    torque = pin.computeGeneralizedGravity(
        vertical.model, vertical.model.createData(), np.zeros(2)
    )
    assert torque == pytest.approx([9.81 * (10 * 0.25 + 4 * 0.75), 9.81 * 4 * 0.25])


def test_gravity_is_a_copy(robots):
    robot = robots["paper_2dof"]
    robot.gravity[:] = 0.0
    np.testing.assert_array_equal(robot.model.gravity.linear, [0.0, 0.0, -9.81])


@pytest.mark.parametrize("gravity", [[0.0, -9.81], [0.0, 0.0, np.nan], "down", [[0, 0, -9.81]]])
def test_bad_gravity_is_refused(gravity):
    with pytest.raises(vdcpin.ConfigError, match="must be three finite numbers") as info:
        vdcpin.load_robot("paper_2dof", gravity=gravity)
    assert info.value.key == "gravity"


def test_sidecar_gravity_is_used_and_overridden(tmp_path):
    sidecar = tmp_path / "vertical.elastic.yaml"
    sidecar.write_text(
        "gravity: [0.0, -9.81, 0.0]\n"
        "defaults: {stiffness: 1.0e+4, motor_inertia: 1.0, motor_friction: 0.1}\n"
    )
    robot = vdcpin.load_robot("paper_2dof", elastic=sidecar)
    np.testing.assert_array_equal(robot.gravity, [0.0, -9.81, 0.0])
    robot = vdcpin.load_robot("paper_2dof", elastic=sidecar, gravity=[0.0, 0.0, -1.62])
    np.testing.assert_array_equal(robot.gravity, [0.0, 0.0, -1.62])


def test_sidecar_beside_the_urdf_is_found(tmp_path):
    path = write_urdf(tmp_path, links_xml("l1") + joint_xml("j1", "revolute", "base", "l1"))
    (tmp_path / "arm.elastic.yaml").write_text(
        "joints:\n  j1: {stiffness: 123.0, motor_inertia: 0.5, motor_friction: 0.25}\n"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot = vdcpin.load_robot(path)
    assert robot.elasticity.source == str(tmp_path / "arm.elastic.yaml")
    np.testing.assert_array_equal(robot.stiffness, [123.0])


def test_user_urdf_does_not_take_a_bundled_sidecar_by_its_stem(robots, tmp_path):
    """A file ``ur5.urdf`` is not the ur5 of example-robot-data: robots/ur5.elastic.yaml is
    not applied to it."""
    copy = tmp_path / "ur5.urdf"
    shutil.copy(robots["ur5"].urdf_path, copy)
    with pytest.warns(UserWarning, match="no elasticity sidecar"):
        robot = vdcpin.load_robot(copy)
    assert robot.elasticity.source == "defaults"
    assert robots["ur5"].elasticity.source.endswith("robots/ur5.elastic.yaml")


def test_elastic_mapping_and_path_give_the_same_robot(tmp_path):
    content = {"defaults": {"stiffness": 5.0e3, "motor_inertia": 0.2, "motor_friction": 0.1}}
    sidecar = tmp_path / "s.elastic.yaml"
    sidecar.write_text("defaults: {stiffness: 5e3, motor_inertia: 0.2, motor_friction: 0.1}\n")
    from_mapping = vdcpin.load_robot("paper_2dof", elastic=content)
    from_path = vdcpin.load_robot("paper_2dof", elastic=str(sidecar))
    np.testing.assert_array_equal(from_mapping.stiffness, from_path.stiffness)
    np.testing.assert_array_equal(from_mapping.stiffness, [5.0e3, 5.0e3])
    assert from_mapping.elasticity.source == "<elastic>"


def test_load_robot_with_defaults_ignores_the_sidecar(robots):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot = load_robot_with_defaults("paper_2dof")
    assert robot.elasticity.source == "defaults"
    assert robot.joint_names == robots["paper_2dof"].joint_names
    assert not np.array_equal(robot.stiffness, robots["paper_2dof"].stiffness)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        pytest.param('<robot name="r"><link name="a">\n</robot>', "not well-formed XML", id="xml"),
        pytest.param(
            '<robot name="r"><link name="base"/>'
            + links_xml("l1")
            + joint_xml("j1", "revolute", "base", "l1")
            + joint_xml("j2", "revolute", "l1", "l2")
            + "</robot>",
            "joint 'j2': refers to link 'l2', which is not defined",
            id="missing-link",
        ),
    ],
)
def test_broken_urdf_raises_robot_model_error_naming_the_file(tmp_path, text, message):
    path = tmp_path / "broken.urdf"
    path.write_text(text)
    with pytest.raises(vdcpin.RobotModelError) as info:
        vdcpin.load_robot(path)
    assert str(info.value).startswith(f"{path}: ")
    assert message in str(info.value)
    assert isinstance(info.value, vdcpin.ConfigError)


def _fastest_mode_hz(model: pin.Model, elasticity) -> float:
    """Highest natural frequency of the flexible robot linearised at neutral, no friction."""
    mass = pin.crba(model, model.createData(), pin.neutral(model))
    mass = np.triu(mass) + np.triu(mass, 1).T
    n = model.nv
    inertia = np.block(
        [[mass, np.zeros((n, n))], [np.zeros((n, n)), np.diag(elasticity.motor_inertia)]]
    )
    K = np.diag(elasticity.stiffness)
    spring = np.block([[K, -K], [-K, K]])
    squared = np.linalg.eigvals(np.linalg.solve(inertia, spring)).real
    return float(np.sqrt(squared.max()) / (2 * np.pi))


def _sampled_gravity(model: pin.Model, samples: int = 2000) -> np.ndarray:
    """The largest |g_i(q)| over random postures inside the joint limits (±π where none)."""
    rng = np.random.default_rng(0)
    data = model.createData()
    lower, upper = vdcpin.trajectories.joint_limits(model)
    lower, upper = np.maximum(lower, -np.pi), np.minimum(upper, np.pi)
    worst = np.zeros(model.nv)
    for _ in range(samples):
        q = pin.integrate(model, pin.neutral(model), rng.uniform(lower, upper))
        worst = np.maximum(worst, np.abs(pin.computeGeneralizedGravity(model, data, q)))
    return worst


BOUND_ROBOTS = ["ur5", "panda", "kinova", "z1", "so101", "xarm7", "talos_left_arm", "baxter"]


def _limited_mixed_model() -> pin.Model:
    """Every joint type, random axes, gravity off every axis; joints within ±0.5."""
    model = mixed_model()
    model.lowerPositionLimit, model.upperPositionLimit = (
        -0.5 * np.ones(model.nq),
        0.5 * np.ones(model.nq),
    )
    return model


@pytest.mark.parametrize("name", [*BOUND_ROBOTS, "chain16", "chain32", "mixed"])
def test_gravity_torque_bound_holds_in_every_posture_and_is_tight(robots, name):
    """Never below Pinocchio's gravity torque at sampled postures, and, on real arms and the
    benchmark chains, at most 4 times the worst of them (measured 1.0-2.6; 4.2 on the first
    joint of the random mixed model, whose offsets point every way)."""
    if name == "mixed":
        model = _limited_mixed_model()
    elif name.startswith("chain"):
        model = chain_robot(int(name[5:])).model
        model.lowerPositionLimit[:], model.upperPositionLimit[:] = -np.inf, np.inf  # every posture
    else:
        model = robots[name].model
    bound, worst = vdcpin.robot.gravity_torque_bound(model), _sampled_gravity(model)
    assert np.all(bound >= worst - 1e-9 * worst.max())
    loaded = worst > 1e-3 * worst.max()
    assert name == "mixed" or np.all(bound[loaded] <= 4.0 * worst[loaded])
    assert np.all(bound[~loaded] <= 1e-3 * worst.max())  # the vertical base axes: zero


def test_gravity_torque_bound_of_an_outstretched_planar_arm_is_its_closed_form():
    """Two links turning about horizontal axes: the worst torque, outstretched, exactly;
    a third joint about the vertical after them gets no factor of its own (its axis tilts)."""
    model = pin.Model()
    lengths, masses, centres = (0.5, 0.4, 0.3), (2.0, 1.5, 1.0), (0.2, 0.15, 0.1)
    parent = 0
    for k, joint in enumerate((pin.JointModelRY(), pin.JointModelRY(), pin.JointModelRZ())):
        offset = np.array([lengths[k - 1] if k else 0.0, 0.0, 0.0])
        parent = model.addJoint(parent, joint, pin.SE3(np.eye(3), offset), f"j{k}")
        com = np.array([centres[k], 0.0, 0.0])
        model.appendBodyToJoint(
            parent, pin.Inertia(masses[k], com, 1e-3 * np.eye(3)), pin.SE3.Identity()
        )
    g = 9.81
    expected = [
        g
        * (
            masses[0] * centres[0]
            + masses[1] * (lengths[0] + centres[1])
            + masses[2] * (lengths[0] + lengths[1] + centres[2])
        ),
        g * (masses[1] * centres[1] + masses[2] * (lengths[1] + centres[2])),
        g * masses[2] * centres[2],
    ]
    bound = vdcpin.robot.gravity_torque_bound(model)
    np.testing.assert_allclose(bound, expected, rtol=1e-12)
    data = model.createData()  # outstretched along x: the first two are reached
    np.testing.assert_allclose(
        np.abs(pin.computeGeneralizedGravity(model, data, np.zeros(3)))[:2],
        expected[:2],
        rtol=1e-12,
    )


@pytest.mark.parametrize("name", [*BOUND_ROBOTS, "so100", "ur10", "chain16", "chain32", "chain64"])
def test_default_springs_hold_every_robot_up(name):
    """The static deflection g_i(q) / K_i of the default springs is at most 0.05 rad at every
    sampled posture."""
    tip = ROBOTS.get(name, (None,))[0]
    robot = (
        chain_robot(int(name[5:]))
        if name.startswith("chain")
        else load_robot_with_defaults(name, tip=tip)
    )
    assert np.max(_sampled_gravity(robot.model) / robot.stiffness) <= 0.05


def test_default_springs_follow_the_gravity_the_robot_is_loaded_with():
    """Twice Earth's gravity: the springs the weight sizes are twice as stiff."""
    with pytest.warns(UserWarning, match="no elasticity sidecar"):
        robot = vdcpin.load_robot("xarm7", gravity=[0.0, 0.0, -19.62])
    np.testing.assert_allclose(robot.stiffness, reference_defaults(robot.model)[0], rtol=1e-12)
    earth = load_robot_with_defaults("xarm7")
    assert np.any(robot.stiffness > 1.9 * earth.stiffness)


@pytest.mark.parametrize("links", [2, 8, 32, 64])
def test_default_springs_of_long_chains_stay_between_the_control_rates(links):
    """Sized to the geometric mean of the free and locked inertias, a chain's fastest spring
    mode stays below the 500 Hz a 1 kHz controller can see (measured 467 Hz at 64 links;
    the locked inertia gave 8.3 kHz, and VDC then lost the chain at rest), and its base
    springs are stiffer than the free inertia alone would make them."""
    robot = chain_robot(links)
    assert _fastest_mode_hz(robot.model, robot.elasticity) < 500.0
    free = vdcpin.elastic.default_elasticity(vdcpin.robot.effective_inertia(robot.model))
    assert np.all(robot.stiffness >= free.stiffness)


POINT_MASS = (  # a mass on its joint's axis (the z axis through the link origin), no inertia
    '<inertial><origin xyz="0 0 0.1"/><mass value="2.0"/>'
    '<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>'
)


@pytest.mark.parametrize(
    ("links", "message"),
    [
        (  # kinematics only, as toolbox exports of industrial arms come
            '<link name="l1"/><link name="l2"/>',
            r"joint 'j1': moves no mass or inertia \(the links it carries have no mass: l1, l2\)",
        ),
        (  # a massless tip beyond a link that has mass
            f'<link name="l1">{INERTIAL.format(mass=1.0)}</link><link name="l2"/>',
            r"joint 'j2': moves no mass or inertia \(the links it carries have no mass: l2\)",
        ),
        (  # the tip holds its mass on the axis of its joint, with no inertia
            f'<link name="l1">{INERTIAL.format(mass=1.0)}</link>'
            f'<link name="l2">{POINT_MASS}</link>',
            r"joint 'j2': moves no mass or inertia \(the links it carries hold their mass on "
            "its axis",
        ),
    ],
)
def test_links_without_mass_or_inertia_are_one_clear_error_and_never_nan(tmp_path, links, message):
    body = (
        links + joint_xml("j1", "revolute", "base", "l1") + joint_xml("j2", "revolute", "l1", "l2")
    )
    path = write_urdf(tmp_path, body)
    for load in (vdcpin.load_robot, load_robot_with_defaults):
        with pytest.raises(vdcpin.RobotModelError, match=message) as info:
            load(path)
        assert str(path) in str(info.value) and "add <inertial> elements" in str(info.value)
    sound = links_xml("l1", "l2") + joint_xml("j1", "revolute", "base", "l1")
    sound += joint_xml("j2", "revolute", "l1", "l2")
    robot = load_robot_with_defaults(write_urdf(tmp_path, sound, "sound.urdf"))
    assert np.all(np.isfinite(robot.stiffness)) and np.all(robot.motor_inertia > 0)


def test_the_fastest_spring_mode_of_one_joint_is_its_closed_form(tmp_path):
    """One revolute link (mass 1 kg, centre of mass 0.1 m off the axis, izz 0.03 kg·m²) on a
    spring k against a motor J: omega² = k (1/M + 1/J), M = izz + m c²."""
    path = write_urdf(tmp_path, links_xml("l1") + joint_xml("j1", "revolute", "base", "l1"))
    elastic = {"joints": {"j1": {"stiffness": 500.0, "motor_inertia": 0.2, "motor_friction": 0.0}}}
    robot = vdcpin.load_robot(path, elastic=elastic)
    M = 0.03 + 1.0 * 0.1**2
    assert fastest_spring_mode(robot) == pytest.approx(
        np.sqrt(500.0 * (1 / M + 1 / 0.2)), rel=1e-12
    )


def inertial_xml(mass: float, com: str, inertia: tuple[float, ...]) -> str:
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return (
        f'<inertial><origin xyz="{com}"/><mass value="{mass}"/><inertia ixx="{ixx}" '
        f'iyy="{iyy}" izz="{izz}" ixy="{ixy}" ixz="{ixz}" iyz="{iyz}"/></inertial>'
    )


def test_a_sidecar_gives_the_mass_properties_a_urdf_lacks(tmp_path):
    """A kinematics-only URDF plus the sidecar's links section is the robot of the same URDF
    with those <inertial> elements, as Pinocchio reads it: a tool on a fixed joint included."""
    masses = {
        "l1": (2.0, [0.1, 0.0, 0.02], (0.02, 0.03, 0.04, 0.001, 0.0, 0.002)),
        "l2": (1.0, [0.2, 0.01, 0.0], (0.01, 0.012, 0.015, 0.0, 0.001, 0.0)),
        "tool": (0.3, [0.0, 0.0, 0.05], (0.001, 0.001, 0.0015, 0.0, 0.0, 0.0)),
    }
    tool_joint = (
        '<joint name="mount" type="fixed"><parent link="l2"/><child link="tool"/>'
        '<origin xyz="0.3 0 0" rpy="0 0.5 0"/></joint>'
    )
    joints = (
        joint_xml("j1", "revolute", "base", "l1")
        + joint_xml("j2", "revolute", "l1", "l2", axis="0 1 0")
        + tool_joint
    )
    bare = write_urdf(
        tmp_path, "".join(f'<link name="{n}"/>' for n in masses) + joints, "bare.urdf"
    )
    full_links = "".join(
        f'<link name="{n}">{inertial_xml(m, " ".join(map(str, c)), i)}</link>'
        for n, (m, c, i) in masses.items()
    )
    full = write_urdf(tmp_path, full_links + joints, "full.urdf")
    joint_entry = {"stiffness": 1e3, "motor_inertia": 0.1, "motor_friction": 0.0}
    elastic = {
        "joints": {"j1": joint_entry, "j2": joint_entry},
        "links": {n: {"mass": m, "com": c, "inertia": list(i)} for n, (m, c, i) in masses.items()},
    }
    given = vdcpin.load_robot(bare, elastic=elastic)
    reference = vdcpin.load_robot(full, elastic={"joints": elastic["joints"]})
    for a, b in zip(given.model.inertias, reference.model.inertias, strict=True):
        np.testing.assert_allclose(a.toDynamicParameters(), b.toDynamicParameters(), atol=1e-12)
    assert given.model.inertias[2].mass == pytest.approx(1.3)  # the tool rides on joint 2
    with pytest.raises(vdcpin.ConfigError, match="link 'l1' has an <inertial> in the URDF"):
        vdcpin.load_robot(full, elastic=elastic)
    bad = {
        **elastic,
        "links": {"l1": {"mass": 1.0, "com": [0, 0, 0], "inertia": [1, 1, 3, 0, 0, 0]}},
    }
    with pytest.raises(vdcpin.ConfigError, match="key 'inertia'.*not the inertia of a body"):
        vdcpin.load_robot(bare, elastic=bad)
    bad["links"] = {"l1": {"com": [0, 0, 0], "inertia": [1, 1, 1, 0, 0, 0]}}
    with pytest.raises(vdcpin.ConfigError, match="key 'mass'"):
        vdcpin.load_robot(bare, elastic=bad)
    bad["links"] = {"elbow": masses["l1"]}
    with pytest.raises(vdcpin.ConfigError, match="elbow"):
        vdcpin.load_robot(bare, elastic=bad)


def two_link_urdf(tmp_path: Path, link2: str, axis2: str = "0 0 1") -> Path:
    """j1 moves l1 (1 kg), j2 moves l2 (``link2``: its <inertial>) about ``axis2``."""
    body = f'<link name="l1">{INERTIAL.format(mass=1.0)}</link><link name="l2">{link2}</link>'
    body += joint_xml("j1", "revolute", "base", "l1")
    return write_urdf(tmp_path, body + joint_xml("j2", "revolute", "l1", "l2", axis=axis2))


BODY = (0.01, 0.02, 0.03, 0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    ("link2", "axis2", "message"),
    [
        pytest.param(
            inertial_xml(-1.0, "0 0 0", BODY),
            "0 0 1",
            "joint 'j2': its child link 'l2': <inertial> mass -1 kg: a mass must be finite and "
            "not negative",
            id="negative-mass",
        ),
        pytest.param(
            inertial_xml(float("nan"), "0 0 0", BODY),
            "0 0 1",
            "joint 'j2': its child link 'l2': <inertial> mass nan kg",
            id="nan-mass",
        ),
        pytest.param(  # a traceback from deep in the VDC gains before
            inertial_xml(0.0, "0.1 0 0", BODY),
            "0 0 1",
            "joint 'j2': its child link 'l2': <inertial> mass 0 with a non-zero inertia",
            id="no-mass-but-inertia",
        ),
        pytest.param(  # izz above ixx + iyy: no body
            inertial_xml(1.0, "0.1 0 0", (0.01, 0.01, 0.05, 0.0, 0.0, 0.0)),
            "0 0 1",
            "joint 'j2': its child link 'l2': <inertial> inertia breaks the triangle inequality "
            "(principal moments 0.01, 0.01, 0.05 kg·m²",
            id="triangle",
        ),
        pytest.param(  # [[a, b], [b, a]] has the moments a - b and a + b
            inertial_xml(1.0, "0.1 0 0", (0.01, 0.01, 0.01, 0.02, 0.0, 0.0)),
            "0 0 1",
            "joint 'j2': its child link 'l2': <inertial> inertia has a negative principal "
            "moment (-0.01, 0.01, 0.03 kg·m²)",
            id="not-positive",
        ),
        pytest.param(
            INERTIAL.format(mass=1.0),
            "0 0 0",
            "joint 'j2': its <axis> has no direction (0 0 0)",
            id="zero-axis",
        ),
    ],
)
def test_a_link_or_axis_no_body_has_names_its_own_joint_and_link(tmp_path, link2, axis2, message):
    """Before, a bad link 2 was blamed on joint 1 ("moves no mass"), or simulated."""
    path = two_link_urdf(tmp_path, link2, axis2)
    for load in (vdcpin.load_robot, load_robot_with_defaults):
        with pytest.raises(vdcpin.RobotModelError) as info:
            load(path)
        assert str(info.value).startswith(f"{path}: {message}")


def test_a_massless_link_between_links_with_mass_is_a_robot(tmp_path):
    """Mass 0 and zero inertia: a massless link (a frame), as many URDFs have."""
    path = write_urdf(
        tmp_path,
        f'<link name="l1">{inertial_xml(0.0, "0 0 0", (0.0,) * 6)}</link>'
        f'<link name="l2">{INERTIAL.format(mass=1.0)}</link>'
        + joint_xml("j1", "revolute", "base", "l1", axis="0 1 0")
        + joint_xml("j2", "revolute", "l1", "l2"),
    )
    robot = load_robot_with_defaults(path)
    assert robot.model.inertias[1].mass == 0.0 and robot.model.inertias[2].mass == 1.0


def test_the_robots_doc_links_only_files_of_the_repository():
    """docs/robots.md pointed at ``../shared/paper/NOTES.md``, outside the repository."""
    root = Path(__file__).resolve().parents[1]
    text = (root / "docs" / "robots.md").read_text()
    targets = re.findall(r"\]\(([^)#\s]+)[^)]*\)", text) + re.findall(r"`(\.\./[^`]+)`", text)
    assert targets
    for target in targets:
        if "://" in target:
            continue
        path = (root / "docs" / target).resolve()
        assert path.is_relative_to(root) and path.is_file(), target
