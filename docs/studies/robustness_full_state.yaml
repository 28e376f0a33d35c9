# The same sweep with the default gains and full state (link sensors): the controllers alone,
# without the observer (docs/studies/run.sh).
robots: [paper_2dof, ur5, panda]
controllers: [vdc, fl, sp, torque-pd, ct-pd-stable, ct, pd-gravity]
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
