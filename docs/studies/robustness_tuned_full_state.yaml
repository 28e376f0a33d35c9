# The same sweep with the gains tuned for full state (link sensors): the controllers alone,
# without the observer (docs/studies/run.sh).
robots: [paper_2dof, ur5, panda]
controllers:
  - {name: vdc, gains: "out/study/tune/{robot}-vdc/{robot}.gains.yaml"}
  - {name: fl, gains: "out/study/tune/{robot}-fl/{robot}.baselines.yaml"}
  - {name: sp, gains: "out/study/tune/{robot}-sp/{robot}.baselines.yaml"}
  - {name: torque-pd, gains: "out/study/tune/{robot}-torque-pd/{robot}.baselines.yaml"}
  - {name: ct-pd-stable, gains: "out/study/tune/{robot}-ct-pd-stable/{robot}.baselines.yaml"}
  - {name: ct, gains: "out/study/tune/{robot}-ct/{robot}.baselines.yaml"}
  - {name: pd-gravity, gains: "out/study/tune/{robot}-pd-gravity/{robot}.baselines.yaml"}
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
