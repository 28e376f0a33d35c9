"""``vdcpin demo``: load the bundled paper robot, simulate it, print a summary."""

from __future__ import annotations

import argparse
import time

import numpy as np

from vdcpin.plant import FlexibleJointPlant
from vdcpin.robot import load_robot
from vdcpin.simulation import control_ticks

from .help import DefaultsShown, counted, finite, positive


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``demo`` sub-command."""
    parser = commands.add_parser(
        "demo", formatter_class=DefaultsShown, help="simulate the paper's arm open loop"
    )
    parser.add_argument("--robot", default="paper_2dof", help="robot name or .urdf path")
    parser.add_argument("--duration", type=positive, default=1.0, help="simulated time, s")
    parser.add_argument("--dt", type=positive, default=1e-4, help="plant step, s")
    parser.add_argument(
        "--torque", type=finite, default=5.0, help="constant motor torque on every joint, N·m"
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Simulate a constant-torque step response from rest and print what happened."""
    robot = load_robot(args.robot)
    plant = FlexibleJointPlant(robot)
    u = np.full(robot.nv, args.torque)
    joints = counted(robot.nv, "elastic joint")
    print(f"robot {robot.name}: {joints}, gravity {robot.gravity} m/s²")
    print(f"  elasticity from {robot.elasticity.source}")
    for i, name in enumerate(robot.joint_names):
        print(
            f"  {name:<20} K = {robot.stiffness[i]:10.4g} N·m/rad  J = "
            f"{robot.motor_inertia[i]:8.4g} kg·m²  f = {robot.motor_friction[i]:8.4g} N·m·s/rad"
        )
    steps, _ = control_ticks(args.duration, args.dt, args.dt)  # one plant step a tick
    start = time.perf_counter()
    for _ in range(steps):
        plant.step(u, args.dt)
    wall = time.perf_counter() - start
    print(f"step response to u = {args.torque} N·m for {plant.t:.3f} s ({steps} RK4 steps):")
    np.set_printoptions(precision=5, suppress=True)
    print(f"  q   = {plant.q} rad\n  v   = {plant.v} rad/s")
    print(f"  phi = {plant.phi} rad\n  tau = {plant.tau} N·m")
    print(f"  wall time {wall:.3f} s, {plant.t / wall:.1f}x real time")
    return 0
