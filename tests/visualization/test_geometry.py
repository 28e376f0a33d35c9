"""Tests of the viewer's link geometry: capsules for a URDF without meshes, meshes otherwise."""

from __future__ import annotations

from pathlib import Path

import coal
import numpy as np
import pytest

from vdcpin.visualization.geometry import (
    CAPSULE_RADIUS_PER_REACH,
    capsule_model,
    chain_length,
    end_effector_frame,
    robot_geometry,
)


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
