"""Tests of the viewer's link geometry: capsules for a URDF without meshes, meshes otherwise."""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import coal
import numpy as np
import pytest
from chain_urdf import chain_urdf
from replay_reading import robots_object

import vdcpin
from vdcpin.apps.cli import main
from vdcpin.visualization.geometry import (
    CAPSULE_COLOR,
    CAPSULE_RADIUS_PER_REACH,
    capsule_model,
    chain_length,
    end_effector_frame,
    robot_geometry,
)
from vdcpin.visualization.meshes import rgb_int


def test_paper_2dof_gets_one_capsule_per_link_from_joint_to_joint_and_tip(paper_2dof):
    assert paper_2dof.visual_model.ngeoms == 0
    geometry = robot_geometry(paper_2dof)
    assert geometry.ngeoms == paper_2dof.nv == 2
    assert chain_length(paper_2dof) == pytest.approx(1.0)
    for joint, capsule in enumerate(geometry.geometryObjects, start=1):
        assert isinstance(capsule.geometry, coal.Capsule)
        assert capsule.parentJoint == joint
        assert capsule.geometry.halfLength == pytest.approx(0.25)  # links of 0.5 m
        assert capsule.geometry.radius == pytest.approx(CAPSULE_RADIUS_PER_REACH)
        np.testing.assert_allclose(capsule.placement.translation, [0.25, 0.0, 0.0], atol=1e-12)
        np.testing.assert_allclose(capsule.placement.rotation[:, 2], [1.0, 0.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_capsules_follow_any_chain_one_per_link(robot_named, name):
    robot = robot_named(name)
    assert capsule_model(robot).ngeoms == robot.nv


@pytest.mark.parametrize(("name", "frame"), [("paper_2dof", "tip"), ("ur5", "tool0")])
def test_end_effector_is_the_last_frame_of_the_chain(robot_named, name, frame):
    robot = robot_named(name)
    assert robot.model.frames[end_effector_frame(robot)].name == frame


def test_end_effector_is_the_tip_when_one_is_given(robot_named):
    robot = robot_named("panda")  # tip panda_hand by default
    assert robot.model.frames[end_effector_frame(robot)].name == "panda_hand"


def test_ur5_meshes_resolve_from_example_robot_data(ur5):
    geometry = robot_geometry(ur5)
    assert geometry.ngeoms == 7
    for mesh in geometry.geometryObjects:
        assert Path(mesh.meshPath).is_file(), mesh.meshPath


UR5_MESH = "ur_description/meshes/ur5/collision/shoulder.stl"
"""A mesh of example-robot-data, below its robots directory."""


def _capsules_drawn(html: str) -> bool:
    """Whether the replay draws its robot in the capsules' colour only."""
    colors = {material["color"] for material in robots_object(html)["materials"]}
    return colors == {rgb_int(CAPSULE_COLOR)}


def test_a_urdf_copied_out_of_its_package_is_viewed_as_capsules_with_one_warning(tmp_path):
    urdf = chain_urdf(tmp_path / "copied" / "arm.urdf", 2, mesh="package://arm/meshes/l.stl")
    page = tmp_path / "arm.html"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main(["view", str(urdf), "--html", str(page)]) == 0
    said = [str(w.message) for w in caught if type(w.message) is UserWarning]
    looked = ", ".join(str(p) for p in urdf.parents)
    assert said == [
        f"mesh 'package://arm/meshes/l.stl' not found: package:// was looked up in {looked}; "
        "the robot is drawn as capsules"
    ]
    assert _capsules_drawn(page.read_text(encoding="utf-8"))


def _mesh_elsewhere(tmp_path: Path, ur5) -> Path:
    """A copy of a ur5 mesh in ``tmp_path/secret``, outside the URDF's package ``pkg``."""
    secret = tmp_path / "secret" / "m.stl"
    secret.parent.mkdir()
    shutil.copy(ur5.urdf_path.parents[2] / UR5_MESH, secret)
    return secret


@pytest.mark.parametrize("how", ["absolute", "file", "up", "package"])
def test_a_mesh_outside_the_urdfs_package_is_not_read(tmp_path, ur5, how):
    secret = _mesh_elsewhere(tmp_path, ur5)
    mesh = {
        "absolute": str(secret),
        "file": secret.as_uri(),
        "up": "../secret/m.stl",
        "package": "package://secret/m.stl",  # found in tmp_path, which holds no package
    }[how]
    robot = vdcpin.load_robot(chain_urdf(tmp_path / "pkg" / "arm.urdf", 2, mesh=mesh))
    with pytest.warns(UserWarning, match="drawn as capsules") as caught:
        geometry = robot_geometry(robot)
    assert len(caught) == 1 and mesh in str(caught[0].message)
    assert all(isinstance(g.geometry, coal.Capsule) for g in geometry.geometryObjects)


def test_a_mesh_of_a_ros_package_beside_the_urdfs_is_read(tmp_path, ur5):
    secret = _mesh_elsewhere(tmp_path, ur5)
    (secret.parent / "package.xml").write_text("<package><name>secret</name></package>")
    urdf = chain_urdf(tmp_path / "pkg" / "arm.urdf", 2, mesh="package://secret/m.stl")
    geometry = robot_geometry(vdcpin.load_robot(urdf))
    assert [Path(g.meshPath) for g in geometry.geometryObjects] == [secret, secret]
