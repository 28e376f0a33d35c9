# The same sweep as robustness.yaml with every controller's default gains, matched to each
# robot's bandwidth (vdcpin/bandwidth.py), and the EKF's defaults (docs/studies/run.sh).
robots: [paper_2dof, ur5, panda]
controllers: [vdc-ekf, fl+ekf, sp+ekf, torque-pd+ekf, ct-pd-stable+ekf, ct+ekf, pd-gravity+ekf]
cases: 40
seed: 0
duration: 3.0
perturbation:
  mass: 0.3
  inertia: 0.3
  payload: [0.0, 2.0]
  stiffness: 0.3
  motor_inertia: 0.3
  motor_friction: [0.5, 2.0]
# encoders: the real ones by default (vdcpin.sensors: 2π/2¹⁸ rad, 0.01 rad/s)
