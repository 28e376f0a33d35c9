"""Tests of ``vdcpin init-elastic``: the template sidecar it writes and its errors."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from builders import reference_defaults

import vdcpin
from vdcpin.apps.cli import main


def load_quietly(source, **kwargs) -> vdcpin.Robot:
    """load_robot, failing on any warning: a written template must be found or accepted."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return vdcpin.load_robot(source, **kwargs)


def assert_defaults(robot: vdcpin.Robot) -> None:
    """The robot's elasticity is the default of vdcpin.elastic.default_elasticity."""
    stiffness, inertia, friction = reference_defaults(robot.model)
    np.testing.assert_allclose(robot.motor_inertia, inertia, rtol=1e-5)
    np.testing.assert_allclose(robot.stiffness, stiffness, rtol=1e-5)
    np.testing.assert_allclose(robot.motor_friction, friction, rtol=1e-5)
    np.testing.assert_array_equal(robot.link_damping, np.zeros(robot.nv))
    assert np.all(np.isinf(robot.torque_limit))


@pytest.mark.parametrize("name", ["ur5", "kinova", "paper_2dof"])
def test_template_is_accepted_and_reproduces_the_defaults(tmp_path, capsys, name):
    output = tmp_path / f"{name}.yaml"
    assert main(["init-elastic", name, "-o", str(output)]) == 0
    assert capsys.readouterr().out == f"wrote {output}\n"
    robot = load_quietly(name, elastic=output)
    assert robot.elasticity.source == str(output)
    assert_defaults(robot)
    content = yaml.safe_load(output.read_text(encoding="utf-8"))
    assert content["robot"] == name
    assert list(content["joints"]) == robot.joint_names


def test_template_for_a_tree_needs_the_tip(tmp_path, capsys):
    output = tmp_path / "baxter.elastic.yaml"
    assert main(["init-elastic", "baxter", "-o", str(output)]) == 2
    err = capsys.readouterr().err
    assert "candidate tips:" in err and not output.exists()
    assert main(["init-elastic", "baxter", "--tip", "left_gripper", "-o", str(output)]) == 0
    robot = load_quietly("baxter", tip="left_gripper", elastic=output)
    assert robot.nv == 7
    assert_defaults(robot)


def test_template_beside_a_urdf_is_found_by_load_robot(tmp_path, capsys, monkeypatch):
    urdf = tmp_path / "slider.urdf"
    urdf.write_text(
        '<robot name="slider"><link name="base"/><link name="cart"><inertial>'
        '<mass value="2"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/>'
        '</inertial></link><joint name="slide" type="prismatic"><parent link="base"/>'
        '<child link="cart"/><axis xyz="1 0 0"/>'
        '<limit lower="-1" upper="1" effort="50" velocity="1"/></joint></robot>'
    )
    monkeypatch.chdir(tmp_path)
    assert main(["init-elastic", str(urdf)]) == 0  # default output: <name>.elastic.yaml here
    assert (tmp_path / "slider.elastic.yaml").is_file()
    robot = load_quietly(urdf)
    assert robot.elasticity.source == str(tmp_path / "slider.elastic.yaml")
    assert robot.motor_inertia == pytest.approx([2.0])  # the cart's 2 kg
    assert_defaults(robot)


def test_refuses_to_overwrite_without_force(tmp_path, capsys):
    output = tmp_path / "ur5.elastic.yaml"
    output.write_text("mine\n")
    assert main(["init-elastic", "ur5", "-o", str(output)]) == 2
    err = capsys.readouterr().err
    assert (
        err == f"vdcpin init-elastic: error: {output}: exists already; pass --force to overwrite\n"
    )
    assert output.read_text() == "mine\n"
    assert main(["init-elastic", "ur5", "-o", str(output), "--force"]) == 0
    assert_defaults(load_quietly("ur5", elastic=output))


def test_broken_sidecar_beside_the_urdf_does_not_stop_the_template(tmp_path, capsys):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(
        '<robot name="arm"><link name="base"/><link name="l1"><inertial><mass value="1"/>'
        '<inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="5" velocity="1"/></joint></robot>'
    )
    sidecar = tmp_path / "arm.elastic.yaml"
    sidecar.write_text("joints:\n  j1: {stiffness: -1}\n")
    with pytest.raises(vdcpin.ConfigError):
        vdcpin.load_robot(urdf)
    assert main(["init-elastic", str(urdf), "-o", str(sidecar), "--force"]) == 0
    assert_defaults(load_quietly(urdf))


def test_dash_writes_to_stdout(capsys):
    assert main(["init-elastic", "paper_2dof", "-o", "-"]) == 0
    out = capsys.readouterr().out
    content = yaml.safe_load(out)
    assert list(content["joints"]) == ["joint1", "joint2"]
    robot = vdcpin.load_robot("paper_2dof", elastic=content)
    assert_defaults(robot)


@pytest.mark.parametrize(
    ("argv", "start"),
    [
        (["init-elastic", "ur6"], "vdcpin init-elastic: error: unknown robot 'ur6'"),
        (
            ["init-elastic", "missing.urdf"],
            "vdcpin init-elastic: error: missing.urdf: no such URDF",
        ),
        (["init-elastic", "ur5", "--tip", "nowhere"], "vdcpin init-elastic: error: "),
    ],
)
def test_user_error_is_one_line_and_status_2(tmp_path, capsys, monkeypatch, argv, start):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith(start)
    assert captured.err.count("\n") == 1
    assert "Traceback" not in captured.err
    assert list(Path(tmp_path).iterdir()) == []


def test_unwritable_output_is_a_user_error(tmp_path, capsys):
    output = tmp_path / "no" / "such" / "dir.yaml"
    assert main(["init-elastic", "paper_2dof", "-o", str(output)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"vdcpin init-elastic: error: {output}: cannot write")
    assert err.count("\n") == 1
