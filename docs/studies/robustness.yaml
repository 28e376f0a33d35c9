# The robustness study of docs/studies.md (docs/studies/run.sh): the tuned gains and EKF of
# each controller, the plant perturbed, the controllers keeping the nominal robot; every
# controller on the indirect EKF (motor encoders only, as VDC+EKF).
robots: [paper_2dof, ur5, panda]
controllers:
  - {name: vdc-ekf, gains: "out/study/tune/{robot}-vdc-ekf/{robot}.gains.yaml", observer: "out/study/tune/{robot}-vdc-ekf/{robot}.observer.yaml"}
  - {name: fl+ekf, gains: "out/study/tune/{robot}-fl+ekf/{robot}.baselines.yaml", observer: "out/study/tune/{robot}-fl+ekf/{robot}.observer.yaml"}
  - {name: sp+ekf, gains: "out/study/tune/{robot}-sp+ekf/{robot}.baselines.yaml", observer: "out/study/tune/{robot}-sp+ekf/{robot}.observer.yaml"}
  - {name: torque-pd+ekf, gains: "out/study/tune/{robot}-torque-pd+ekf/{robot}.baselines.yaml", observer: "out/study/tune/{robot}-torque-pd+ekf/{robot}.observer.yaml"}
  - {name: ct-pd-stable+ekf, gains: "out/study/tune/{robot}-ct-pd-stable+ekf/{robot}.baselines.yaml", observer: "out/study/tune/{robot}-ct-pd-stable+ekf/{robot}.observer.yaml"}
  - {name: ct+ekf, gains: "out/study/tune/{robot}-ct+ekf/{robot}.baselines.yaml", observer: "out/study/tune/{robot}-ct+ekf/{robot}.observer.yaml"}
  - {name: pd-gravity+ekf, gains: "out/study/tune/{robot}-pd-gravity+ekf/{robot}.baselines.yaml", observer: "out/study/tune/{robot}-pd-gravity+ekf/{robot}.observer.yaml"}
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
