"""Link geometry for the viewer: the URDF's meshes, or capsules along a chain without any."""

from __future__ import annotations

import warnings

import coal
import numpy as np
import pinocchio as pin

from ..exceptions import ConfigError
from ..robot import Robot
from .mesh_files import mesh_problem

CAPSULE_COLOR = (0.95, 0.5, 0.1, 1.0)
"""RGBA of the capsules drawn for a URDF without meshes (orange)."""

CAPSULE_RADIUS_PER_REACH = 0.04
"""Capsule radius as a fraction of the chain's length (0.04 m on a 1 m arm)."""


def end_effector_frame(robot: Robot) -> int:
    """The frame whose trace is drawn: ``robot.tip``'s, else the chain's last body or fixed frame.

    Returns:
        Its index in ``robot.model.frames``.
    """
    model = robot.model
    if robot.tip is not None:
        if not model.existFrame(robot.tip):
            raise ConfigError(f"no frame named '{robot.tip}' in the model", key="tip")
        return model.getFrameId(robot.tip)
    last_joint = model.njoints - 1
    kinds = (pin.FrameType.BODY, pin.FrameType.FIXED_JOINT)
    candidates = [
        i
        for i, frame in enumerate(model.frames)
        if frame.parentJoint == last_joint and frame.type in kinds
    ]
    return candidates[-1]


def chain_segments(robot: Robot) -> list[tuple[int, np.ndarray]]:
    """One segment per joint: from its origin to the next joint's origin, or to the tip.

    Returns:
        ``(joint index, end point in that joint's frame, m)`` for joints 1 to ``njoints - 1``.
    """
    model = robot.model
    tip = model.frames[end_effector_frame(robot)]
    ends = [model.jointPlacements[i + 1].translation for i in range(1, model.njoints - 1)]
    ends.append(tip.placement.translation)
    return [(i, np.array(end)) for i, end in enumerate(ends, start=1)]


def chain_length(robot: Robot) -> float:
    """Length of the chain from the base to the end effector at neutral, in m.

    The sum of the distances between consecutive joint origins, base and end effector included;
    never below 0.1 m, so that a chain of coincident joints still gets a visible size.
    """
    base = np.linalg.norm(robot.model.jointPlacements[1].translation)
    links = sum(np.linalg.norm(end) for _, end in chain_segments(robot))
    return max(float(base + links), 0.1)


def capsule_model(robot: Robot) -> pin.GeometryModel:
    """Capsules (``coal.Capsule``) along :func:`chain_segments`, one per link, in orange.

    The radius is :data:`CAPSULE_RADIUS_PER_REACH` times :func:`chain_length`; a segment of
    zero length gives a sphere at the joint.
    """
    radius = CAPSULE_RADIUS_PER_REACH * chain_length(robot)
    geometry = pin.GeometryModel()
    for joint, end in chain_segments(robot):
        length = float(np.linalg.norm(end))
        axis = end / length if length > 0.0 else np.array([0.0, 0.0, 1.0])
        rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), axis).matrix()
        placement = pin.SE3(rotation, end / 2.0)
        capsule = pin.GeometryObject(
            f"{robot.model.names[joint]}_capsule",
            joint,
            placement,
            coal.Capsule(radius, length),
        )
        capsule.meshColor = np.array(CAPSULE_COLOR)
        geometry.addGeometryObject(capsule)
    return geometry


def robot_geometry(robot: Robot) -> pin.GeometryModel:
    """The robot's visual meshes, or :func:`capsule_model` if its URDF has none.

    Where a mesh cannot be read (not on disk, as when a URDF is copied out of its ROS
    package, or outside the URDF's package: :mod:`.mesh_files`), the capsules stand in for the
    whole robot, with one warning that names the mesh.
    """
    problem = mesh_problem(robot)
    if problem is None:
        try:
            visual = robot.visual_model
        except ConfigError as error:
            problem = str(error)
    if problem is not None:
        warnings.warn(f"{problem}; the robot is drawn as capsules", stacklevel=2)
        return capsule_model(robot)
    return visual if visual.ngeoms > 0 else capsule_model(robot)
