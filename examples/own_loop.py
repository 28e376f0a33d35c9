#!/usr/bin/env python3
"""The blocks in a loop of your own at 1 kHz: plant -> sensors -> observer -> controller -> u.

``vdcpin.simulate`` wires exactly this (and logs it); write the loop yourself to put the
controller and the observer on a real robot, or between other blocks.
"""

import numpy as np
import pinocchio as pin

import vdcpin
from vdcpin.observers import IndirectEKF
from vdcpin.sensors import Sensors
from vdcpin.trajectories import paper_trajectory

DT = 1e-3  # s, the control period
robot = vdcpin.load_robot("paper_2dof")
plant = vdcpin.FlexibleJointPlant(robot)  # stands in for the robot
sensors = Sensors(phi_noise=1e-5, dphi_noise=1e-3)  # motor encoders, with noise
observer = IndirectEKF(robot, dt=DT)
controller = vdcpin.VDCController(robot, dt=DT)
trajectory = paper_trajectory()

plant.reset(q=pin.neutral(robot.model))
y = np.empty(2 * robot.nv)  # the encoders' reading [phi; dphi]
u = None  # no torque before the first tick
errors = []
for k in range(3000):  # 3 s at 1 kHz
    t = k * DT
    sensors.read_motors(plant, y)
    state = observer.update(u, y)  # the estimate after the last torque and this reading
    reference = trajectory(t)
    u = controller.update(t, reference, state)
    plant.advance(u, DT)  # u held over the period
    errors.append(reference.q - plant.q)

errors = np.array(errors)
print(f"RMS of e over the last second: {np.sqrt(np.mean(errors[-1000:] ** 2, axis=0))} rad")
