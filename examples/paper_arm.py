#!/usr/bin/env python3
"""The paper's 2-DoF arm: VDC on the indirect EKF, motor encoders only, on eq. (59)."""

import vdcpin
from vdcpin.metrics import compute_metrics
from vdcpin.observers import IndirectEKF
from vdcpin.trajectories import paper_trajectory

robot = vdcpin.load_robot("paper_2dof")  # robots/paper_2dof.urdf and its sidecar
controller = vdcpin.VDCController(robot, dt=1e-3)  # gains: robots/paper_2dof.gains.yaml
observer = IndirectEKF(robot, dt=1e-3)

result = vdcpin.simulate(
    robot, controller, paper_trajectory(), duration=3.0, observer=observer, plant_dt=5e-4
)
metrics = compute_metrics(result)
print(f"RMS of e:            {metrics.rms * 1e3} x 1e-3 rad")
print(f"RMS of e after 1 s:  {metrics.rms_after * 1e3} x 1e-3 rad")
print(f"peak torque after 1 s: {metrics.max_torque_after} N·m (the paper: 46.33, 14.39)")
