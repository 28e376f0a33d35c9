"""Test models that several test modules build (``pythonpath`` in pyproject puts this folder
on the import path)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin

import vdcpin


def mixed_model(tree: bool = False, armature: bool = False) -> pin.Model:
    """A model built with Pinocchio: every supported joint type, random axes, placements and
    inertias, and a gravity off every axis.

    Args:
        tree: The last joint hangs from the second one instead of the one before it.
        armature: Random armature, 0.1 to 1 (kg·m² or kg), on every joint.
    """
    rng = np.random.default_rng(7)
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.3, -2.0, -9.5]), np.zeros(3))
    axes = rng.normal(size=(2, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    joints = [
        pin.JointModelRevoluteUnaligned(axes[0]),
        pin.JointModelPrismaticUnaligned(axes[1]),
        pin.JointModelPY(),
        pin.JointModelRUBX(),
        pin.JointModelRevoluteUnboundedUnaligned(),  # axis x: the binding cannot set it
        pin.JointModelPZ(),
        pin.JointModelRX(),
    ]
    parent = 0
    for k, joint in enumerate(joints):
        if tree and k == len(joints) - 1:
            parent = 2
        parent = model.addJoint(parent, joint, pin.SE3.Random(), f"joint{k}")
        model.appendBodyToJoint(parent, pin.Inertia.Random(), pin.SE3.Identity())
    if armature:
        model.armature = rng.uniform(0.1, 1.0, model.nv)
    return model


def with_elasticity(robot: vdcpin.Robot, **changes) -> vdcpin.Robot:
    """The robot with some elastic arrays replaced (scalars broadcast)."""
    arrays = {k: np.broadcast_to(v, (robot.nv,)).astype(float) for k, v in changes.items()}
    return dataclasses.replace(robot, elasticity=dataclasses.replace(robot.elasticity, **arrays))


def paper_vdc_ekf_run(duration: float, **options) -> vdcpin.Result:
    """The paper's case run by ``simulate``: VDC on the indirect EKF at 1 kHz, eq. (59),
    ``options`` passed on (sensors, faults, limits, streaming, ...)."""
    from vdcpin.observers import IndirectEKF
    from vdcpin.simulation import simulate
    from vdcpin.trajectories import paper_trajectory
    from vdcpin.vdc.controller import VDCController

    robot = vdcpin.load_robot("paper_2dof")
    controller, observer = VDCController(robot, dt=1e-3), IndirectEKF(robot, dt=1e-3)
    return simulate(
        robot, controller, paper_trajectory(), duration=duration, observer=observer, **options
    )


def reference_defaults(model: pin.Model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The documented default stiffness, motor inertia and motor friction of ``model``
    (vdcpin.elastic), from Pinocchio's mass matrix at the neutral posture and the gravity
    torque bound (tested on its own against Pinocchio's gravity)."""
    mass = pin.crba(model, model.createData(), pin.neutral(model))
    mass = np.triu(mass) + np.triu(mass, 1).T
    free, locked = 1.0 / np.linalg.inv(mass).diagonal(), mass.diagonal()
    inertia = np.maximum(np.sqrt(free * locked), 1e-3)
    omega = 2.0 * np.pi * 15.0
    stiffness = np.maximum(inertia * omega**2, vdcpin.robot.gravity_torque_bound(model) / 0.05)
    return stiffness, inertia, 0.2 * np.sqrt(stiffness * inertia)
