#!/usr/bin/env python3
"""A trajectory of your own: a class that returns the reference and its four derivatives."""

import numpy as np

import vdcpin
from vdcpin.metrics import compute_metrics
from vdcpin.trajectories import Reference


class Circle:
    """Both joints of the paper's arm on a circle in joint space: radius 0.3 rad, 0.5 Hz.

    ``q_d(t) = c + r (cos wt, sin wt)``; a simulation asks for ``trajectory(t)`` (and uses
    ``sample(times)`` where a trajectory has it, to sample a block of instants at once).
    """

    def __init__(self, centre=(0.3, 0.3), radius=0.3, hz=0.5):
        self.centre, self.radius, self.w = np.array(centre), radius, 2 * np.pi * hz

    def __call__(self, t: float) -> Reference:
        w, r = self.w, self.radius
        c, s = np.cos(w * t), np.sin(w * t)
        ring = [np.array([c, s]), np.array([-s, c]), np.array([-c, -s]), np.array([s, -c])]
        q = self.centre + r * ring[0]
        return Reference(q, *(r * w**k * ring[k % 4] for k in range(1, 5)))


robot = vdcpin.load_robot("paper_2dof")
trajectory = Circle()
start = trajectory(0.0).q  # start at rest on the circle's first point
result = vdcpin.simulate(
    robot, vdcpin.VDCController(robot, dt=1e-3), trajectory, duration=3.0, initial_q=start
)
print(f"RMS of e after 1 s: {compute_metrics(result).rms_after} rad")
