#!/usr/bin/env python3
"""Any serial URDF with a sidecar of joint elasticity, compared across controllers.

Replace ``URDF`` with your file; the sidecar is given here as a mapping (a YAML file beside the
URDF, ``<stem>.elastic.yaml``, is found by itself; ``vdcpin init-elastic my_arm.urdf`` writes a
template).
"""

from vdcpin.comparison import ComparisonSettings, compare, format_comparison_table
from vdcpin.robot import load_robot
from vdcpin.robot_sources import resolve_source

URDF = resolve_source("ur5").urdf_path  # a URDF file on disk: put yours here
SIDECAR = {
    "defaults": {"stiffness": 3000.0, "motor_inertia": 0.5, "motor_friction": 5.0},
    "joints": {"shoulder_lift_joint": {"stiffness": 6000.0}},  # one joint stiffer
}

robot = load_robot(URDF, elastic=SIDECAR)
print(f"{robot.name}: joints {robot.joint_names}")
print(f"stiffness {robot.stiffness} N·m/rad")

settings = ComparisonSettings(
    controllers=("vdc-ekf", "torque-pd+ekf", "ct-pd-stable+ekf", "ct+ekf"), duration=3.0
)
comparison = compare(robot, settings)
print(format_comparison_table(comparison.report))
