#!/usr/bin/env python3
"""How a run starts: VDC on the indirect EKF on the paper's arm, from rest and from the paper's
start (the arm at q = 0 moving at the reference's speed, the EKF told it is on the reference)."""

import vdcpin
from vdcpin.metrics import compute_metrics
from vdcpin.observers import IndirectEKF
from vdcpin.trajectories import paper_trajectory

robot = vdcpin.load_robot("paper_2dof")
for start in ("rest", "paper"):  # or "on-trajectory", or a vdcpin.starts.Start of your own
    controller = vdcpin.VDCController(robot, dt=1e-3)
    observer = IndirectEKF(robot, dt=1e-3)  # its initial estimate: the start's
    result = vdcpin.simulate(
        robot, controller, paper_trajectory(), duration=3.0, observer=observer, start=start
    )
    metrics = compute_metrics(result)
    print(f"start {start}: peak torque {metrics.max_torque.round(2)} N·m, error in the band")
    print(f"  from {metrics.settling_time} s (the paper: 46.33, 14.39 N·m; 0.36, 0.37 s)")
