"""Tests of vdcpin.elastic: the sidecar format, its checks, the defaults and the shipped files."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml
from builders import reference_defaults

import vdcpin
from vdcpin.elastic import parse_elasticity

REPO_ROBOTS = Path(__file__).resolve().parents[1] / "robots"

#: A valid entry for one joint of paper_2dof; each bad case below breaks one thing.
GOOD = "stiffness: 1.0e+4\n    motor_inertia: 2.0\n    motor_friction: 1.0"


def sidecar(tmp_path: Path, text: str, name: str = "arm.elastic.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def two_joints(joint1: str, joint2: str = GOOD) -> str:
    return f"joints:\n  joint1:\n    {joint1}\n  joint2:\n    {joint2}\n"


def expect_config_error(path: Path, joint: str | None, key: str | None, *, source="paper_2dof"):
    """Load ``source`` with the sidecar ``path``; return the error after checking what it names."""
    with pytest.raises(vdcpin.ConfigError) as info:
        vdcpin.load_robot(source, elastic=path)
    error = info.value
    message = str(error)
    assert (error.file, error.joint, error.key) == (str(path), joint, key)
    assert message.startswith(f"{path}: ")
    if joint is not None:
        assert f"joint '{joint}'" in message
    if key is not None:
        assert f"key '{key}'" in message
    return error


BAD_JOINT_ENTRIES = [
    pytest.param(
        "motor_inertia: 2.0\n    motor_friction: 1.0",
        "stiffness",
        "missing value",
        id="no-stiffness",
    ),
    pytest.param(
        "stiffness: 1.0e+4\n    motor_friction: 1.0",
        "motor_inertia",
        "missing value",
        id="no-inertia",
    ),
    pytest.param(f"{GOOD}\n    stifness: 3.0", "stifness", "unknown key", id="unknown-key"),
    pytest.param(GOOD.replace("1.0e+4", "0.0"), "stiffness", "must be positive", id="zero-K"),
    pytest.param(GOOD.replace("1.0e+4", "-5.0"), "stiffness", "must be positive", id="neg-K"),
    pytest.param(
        GOOD.replace("motor_inertia: 2.0", "motor_inertia: 0"),
        "motor_inertia",
        "must be positive, got 0",
        id="zero-J",
    ),
    pytest.param(
        GOOD.replace("motor_inertia: 2.0", "motor_inertia: -2.0"),
        "motor_inertia",
        "must be positive, got -2",
        id="neg-J",
    ),
    pytest.param(
        GOOD.replace("motor_friction: 1.0", "motor_friction: -0.1"),
        "motor_friction",
        "must not be negative, got -0.1",
        id="neg-f",
    ),
    pytest.param(
        f"{GOOD}\n    link_damping: -1", "link_damping", "must not be negative", id="neg-damping"
    ),
    pytest.param(
        f"{GOOD}\n    torque_limit: 0", "torque_limit", "must be positive", id="zero-limit"
    ),
    pytest.param(
        f"{GOOD}\n    rotor_inertia: 1.0e-4",
        "rotor_inertia",
        "give either motor_inertia or rotor_inertia with gear_ratio, not both",
        id="both-inertias",
    ),
    pytest.param(
        "stiffness: 1.0e+4\n    rotor_inertia: 1.0e-4\n    motor_friction: 1.0",
        "gear_ratio",
        "missing value",
        id="rotor-without-ratio",
    ),
    pytest.param(
        "stiffness: 1.0e+4\n    rotor_inertia: -1.0e-4\n    gear_ratio: 100\n"
        "    motor_friction: 1.0",
        "rotor_inertia",
        "must be positive, got -0.0001",  # the value written, not rotor * ratio²
        id="neg-rotor",
    ),
    pytest.param(
        "stiffness: 1.0e+4\n    rotor_inertia: 1.0e-4\n    gear_ratio: 0\n    motor_friction: 1.0",
        "gear_ratio",
        "must be positive",
        id="zero-ratio",
    ),
    pytest.param(
        GOOD.replace("1.0e+4", "stiff"), "stiffness", "must be a number, got 'stiff'", id="text"
    ),
    pytest.param(GOOD.replace("1.0e+4", "true"), "stiffness", "must be a number", id="bool"),
    pytest.param(GOOD.replace("1.0e+4", "[1, 2]"), "stiffness", "must be a number", id="list"),
    pytest.param(GOOD.replace("1.0e+4", ".inf"), "stiffness", "must be finite", id="inf"),
    pytest.param(GOOD.replace("1.0e+4", ".nan"), "stiffness", "must be finite", id="nan"),
]


@pytest.mark.parametrize(("entry", "key", "message"), BAD_JOINT_ENTRIES)
def test_bad_joint_entry_names_file_joint_and_key(tmp_path, entry, key, message):
    path = sidecar(tmp_path, two_joints(entry))
    error = expect_config_error(path, "joint1", key)
    assert message in str(error)


def test_bad_value_in_defaults_names_the_joint_it_reaches(tmp_path):
    path = sidecar(
        tmp_path,
        "defaults:\n  stiffness: -1.0\n  motor_inertia: 1.0\n  motor_friction: 0.1\n",
    )
    expect_config_error(path, "joint1", "stiffness")


def test_unknown_key_in_defaults(tmp_path):
    path = sidecar(tmp_path, f"defaults:\n  inertia: 1.0\n{two_joints(GOOD)}")
    expect_config_error(path, "defaults", "inertia")


def test_joint_that_does_not_exist(tmp_path):
    path = sidecar(tmp_path, two_joints(GOOD) + f"  joint3:\n    {GOOD}\n")
    error = expect_config_error(path, "joint3", None)
    assert "no such joint" in str(error) and "joint1, joint2" in str(error)


def test_sidecar_of_another_robot(tmp_path):
    error = expect_config_error(
        REPO_ROBOTS / "ur5.elastic.yaml", "shoulder_pan_joint", None, source="panda"
    )
    assert "is this file for another robot?" in str(error)


def test_a_sidecar_for_another_robot_with_the_same_joints_is_refused(tmp_path):
    """ur5's joints have ur10's names: only the sidecar's ``robot`` tells them apart."""
    text = "robot: ur5\n" + (REPO_ROBOTS / "ur5.elastic.yaml").read_text()
    path = sidecar(tmp_path, text, "ur5.elastic.yaml")
    error = expect_config_error(path, None, "robot", source="ur10")
    assert "written for robot 'ur5', not for this one (ur10)" in str(error)
    assert vdcpin.load_robot("ur5", elastic=path).elasticity.source == str(path)


@pytest.mark.parametrize(
    ("text", "key", "message"),
    [
        pytest.param("joints: [joint1, joint2]\n", "joints", "must map joint names", id="joints"),
        pytest.param("robots: paper\n", "robots", "unknown key", id="top-key"),
        pytest.param(f"gravity: [0, -9.81]\n{two_joints(GOOD)}", "gravity", "three", id="g-size"),
        pytest.param(f"gravity: [0, a, 1]\n{two_joints(GOOD)}", "gravity", "number", id="g-text"),
    ],
)
def test_bad_top_level_names_file_and_key(tmp_path, text, key, message):
    path = sidecar(tmp_path, text)
    error = expect_config_error(path, None, key)
    assert message in str(error)


def test_entry_that_is_not_a_mapping(tmp_path):
    path = sidecar(tmp_path, "joints:\n  joint1: 1.0e+4\n")
    error = expect_config_error(path, "joint1", None)
    assert "must be a mapping" in str(error)


def test_document_that_is_not_a_mapping(tmp_path):
    path = sidecar(tmp_path, "- joint1\n- joint2\n")
    assert "must be a mapping" in str(expect_config_error(path, None, None))


def test_invalid_yaml_names_the_file(tmp_path):
    path = sidecar(tmp_path, "joints:\n  joint1: {stiffness: 1.0\n  joint2: [\n")
    error = expect_config_error(path, None, None)
    assert "not valid YAML" in str(error)
    assert "line" in str(error)


def test_missing_sidecar_file_names_it(tmp_path):
    error = expect_config_error(tmp_path / "none.elastic.yaml", None, None)
    assert "cannot read sidecar" in str(error)


def test_empty_sidecar_reports_the_first_missing_value(tmp_path):
    expect_config_error(sidecar(tmp_path, ""), "joint1", "stiffness")


def test_yaml_1_2_numbers_are_numbers(tmp_path):
    """PyYAML alone reads ``3e4`` and ``3.0e4`` as strings; the sidecar loader does not."""
    path = sidecar(
        tmp_path,
        "joints:\n"
        "  joint1: {stiffness: 3e4, motor_inertia: 2.0, motor_friction: 1.0}\n"
        "  joint2: {stiffness: 2.5E4, rotor_inertia: 7.0e-5, gear_ratio: 1e2,"
        " motor_friction: 5e-1}\n",
    )
    assert yaml.safe_load(path.read_text())["joints"]["joint1"]["stiffness"] == "3e4"
    robot = vdcpin.load_robot("paper_2dof", elastic=path)
    np.testing.assert_array_equal(robot.stiffness, [3e4, 2.5e4])
    np.testing.assert_allclose(robot.motor_inertia, [2.0, 7.0e-5 * 100**2])
    np.testing.assert_array_equal(robot.motor_friction, [1.0, 0.5])


def test_defaults_fill_unlisted_joints_and_missing_keys(tmp_path):
    path = sidecar(
        tmp_path,
        "defaults:\n"
        "  stiffness: 5.0e+3\n  motor_inertia: 0.3\n  motor_friction: 0.2\n  torque_limit: 40\n"
        "joints:\n"
        "  joint2:\n    stiffness: 8.0e+3\n    link_damping: 0.05\n",
    )
    robot = vdcpin.load_robot("paper_2dof", elastic=path)
    np.testing.assert_array_equal(robot.stiffness, [5.0e3, 8.0e3])
    np.testing.assert_array_equal(robot.motor_inertia, [0.3, 0.3])
    np.testing.assert_array_equal(robot.motor_friction, [0.2, 0.2])
    np.testing.assert_array_equal(robot.link_damping, [0.0, 0.05])
    np.testing.assert_array_equal(robot.torque_limit, [40.0, 40.0])
    assert robot.elasticity.source == str(path)


def test_rotor_inertia_is_reflected_through_the_gear_squared(tmp_path):
    path = sidecar(
        tmp_path,
        "defaults: {stiffness: 1.0e+4, motor_friction: 0.5, gear_ratio: 50}\n"
        "joints:\n"
        "  joint1: {rotor_inertia: 2.0e-4, gear_ratio: 101}\n"
        "  joint2: {rotor_inertia: 3.0e-4}\n",
    )
    robot = vdcpin.load_robot("paper_2dof", elastic=path)
    np.testing.assert_allclose(robot.motor_inertia, [2.0e-4 * 101**2, 3.0e-4 * 50**2], rtol=1e-15)


def test_a_joint_chooses_its_own_way_of_giving_the_inertia(tmp_path):
    rotor_defaults = sidecar(
        tmp_path,
        "defaults: {stiffness: 1.0e+4, motor_friction: 0.5, rotor_inertia: 1.0e-4, "
        "gear_ratio: 100}\n"
        "joints:\n  joint2: {motor_inertia: 0.7}\n",
        name="rotor.elastic.yaml",
    )
    robot = vdcpin.load_robot("paper_2dof", elastic=rotor_defaults)
    np.testing.assert_allclose(robot.motor_inertia, [1.0, 0.7])
    motor_defaults = sidecar(
        tmp_path,
        "defaults: {stiffness: 1.0e+4, motor_friction: 0.5, motor_inertia: 0.7}\n"
        "joints:\n  joint2: {rotor_inertia: 1.0e-4, gear_ratio: 200}\n",
        name="motor.elastic.yaml",
    )
    robot = vdcpin.load_robot("paper_2dof", elastic=motor_defaults)
    np.testing.assert_allclose(robot.motor_inertia, [0.7, 4.0])


def test_locked_joint_entry_is_accepted_and_ignored():
    arm = {f"panda_joint{i}": {"stiffness": 1000.0 * i} for i in range(1, 8)}
    content = {
        "defaults": {"motor_inertia": 0.1, "motor_friction": 0.1},
        "joints": {**arm, "panda_finger_joint1": {"stiffness": 2.0e3}},
    }
    robot = vdcpin.load_robot("panda", elastic=content)
    assert "panda_finger_joint1" in robot.locked_joints
    np.testing.assert_array_equal(robot.stiffness, [1000.0 * i for i in range(1, 8)])
    # a locked joint's keys are still checked
    content["joints"]["panda_finger_joint1"] = {"stifness": 2.0e3}
    with pytest.raises(vdcpin.ConfigError) as info:
        vdcpin.load_robot("panda", elastic=content)
    assert (info.value.joint, info.value.key) == ("panda_finger_joint1", "stifness")


def test_numpy_numbers_are_accepted_in_a_mapping():
    content = {"defaults": {"stiffness": np.int64(5000), "motor_inertia": np.float32(0.5)}}
    content["defaults"]["motor_friction"] = np.float64(0.1)
    robot = vdcpin.load_robot("paper_2dof", elastic=content)
    np.testing.assert_array_equal(robot.stiffness, [5000.0, 5000.0])


def test_parse_elasticity_keeps_chain_order():
    content = {
        "joints": {
            "b": {"stiffness": 2.0, "motor_inertia": 0.2, "motor_friction": 0.0},
            "a": {"stiffness": 1.0, "motor_inertia": 0.1, "motor_friction": 0.0},
        }
    }
    elasticity, gravity = parse_elasticity(content, ["a", "b"], {"a", "b"}, file="x.yaml")
    np.testing.assert_array_equal(elasticity.stiffness, [1.0, 2.0])
    np.testing.assert_array_equal(elasticity.motor_inertia, [0.1, 0.2])
    assert gravity is None
    assert elasticity.source == "x.yaml"


# -- defaults without a sidecar ---------------------------------------------------------------


def test_robot_without_sidecar_warns_and_gets_the_defaults():
    with pytest.warns(
        UserWarning, match=r"xarm7: no elasticity sidecar found.*init-elastic xarm7"
    ) as record:
        robot = vdcpin.load_robot("xarm7")
    assert record[0].filename == __file__  # the warning points at the caller of load_robot
    stiffness, inertia, friction = reference_defaults(pin.buildModelFromUrdf(str(robot.urdf_path)))
    np.testing.assert_allclose(robot.stiffness, stiffness, rtol=1e-12)
    np.testing.assert_allclose(robot.motor_inertia, inertia, rtol=1e-12)
    np.testing.assert_allclose(robot.motor_friction, friction, rtol=1e-12)
    np.testing.assert_array_equal(robot.link_damping, np.zeros(7))
    assert np.all(np.isinf(robot.torque_limit))
    assert robot.elasticity.source == "defaults"
    np.testing.assert_array_equal(robot.gravity, [0.0, 0.0, -9.81])


def test_light_link_gets_the_inertia_floor(tmp_path):
    urdf = tmp_path / "light.urdf"
    urdf.write_text(
        '<robot name="light"><link name="base"/><link name="l1"><inertial><mass value="0.01"/>'
        '<inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        "</robot>"
    )
    with pytest.warns(UserWarning, match="light: no elasticity sidecar"):
        robot = vdcpin.load_robot(urdf)
    np.testing.assert_array_equal(robot.motor_inertia, [1e-3])
    np.testing.assert_allclose(robot.stiffness, reference_defaults(robot.model)[0])


def test_branching_robot_without_sidecar_hints_the_tip():
    with pytest.warns(UserWarning, match="init-elastic baxter --tip left_gripper"):
        vdcpin.load_robot("baxter", tip="left_gripper")


# -- the shipped sidecars ---------------------------------------------------------------------

SHIPPED = {
    "ur5": ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint"]
    + [f"wrist_{i}_joint" for i in (1, 2, 3)],
    "panda": [f"panda_joint{i}" for i in range(1, 8)],
    "z1": [f"joint{i}" for i in range(1, 7)] + ["jointGripper"],
    "paper_2dof": ["joint1", "joint2"],
}


@pytest.fixture(scope="module")
def shipped() -> dict[str, vdcpin.Robot]:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # each has its sidecar: no warning
        return {name: vdcpin.load_robot(name) for name in SHIPPED}


@pytest.mark.parametrize("name", list(SHIPPED))
def test_shipped_sidecar_is_read_as_written(shipped, name):
    robot = shipped[name]
    path = REPO_ROBOTS / f"{name}.elastic.yaml"
    assert Path(robot.elasticity.source).resolve() == path.resolve()
    content = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert set(content["joints"]) == set(SHIPPED[name]) == set(robot.joint_names)
    defaults = content.get("defaults", {})
    for i, joint in enumerate(robot.joint_names):
        entry = {**defaults, **content["joints"][joint]}
        assert robot.stiffness[i] == float(entry["stiffness"])
        if "motor_inertia" in entry:
            assert robot.motor_inertia[i] == float(entry["motor_inertia"])
        else:
            expected = float(entry["rotor_inertia"]) * float(entry["gear_ratio"]) ** 2
            assert robot.motor_inertia[i] == pytest.approx(expected, rel=1e-15)
        assert robot.motor_friction[i] == float(entry["motor_friction"])
    np.testing.assert_array_equal(robot.gravity, [0.0, 0.0, -9.81])


@pytest.mark.parametrize("name", ["ur5", "panda", "z1"])
def test_shipped_torque_limits_are_the_urdf_effort_limits(shipped, name):
    robot = shipped[name]
    np.testing.assert_array_equal(robot.torque_limit, robot.model.effortLimit)


def test_ur5_sidecar_uses_rotor_inertia_and_gear_ratio(shipped):
    content = yaml.safe_load((REPO_ROBOTS / "ur5.elastic.yaml").read_text(encoding="utf-8"))
    entries = [{**content.get("defaults", {}), **e} for e in content["joints"].values()]
    assert all("rotor_inertia" in e and "gear_ratio" in e for e in entries)
    assert shipped["ur5"].motor_inertia[0] == pytest.approx(7.0e-5 * 101**2)


@pytest.mark.parametrize("name", ["ur5", "panda", "z1"])
def test_shipped_spring_modes_suit_rk4_at_0_1_ms(shipped, name):
    """sqrt(K (1/J + 1/M_ii)) below 400 rad/s wherever the arm goes within its joint limits."""
    robot = shipped[name]
    model = robot.model
    data = model.createData()
    rng = np.random.default_rng(7)
    lower = np.maximum(model.lowerPositionLimit, -np.pi)
    upper = np.minimum(model.upperPositionLimit, np.pi)
    postures = [pin.neutral(model)] + [rng.uniform(lower, upper) for _ in range(200)]
    fastest = 0.0
    for q in postures:
        diagonal = pin.crba(model, data, q).diagonal()
        omega = np.sqrt(robot.stiffness * (1.0 / robot.motor_inertia + 1.0 / diagonal))
        fastest = max(fastest, omega.max())
    assert fastest < 400.0
