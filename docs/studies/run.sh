#!/usr/bin/env bash
# The study of docs/studies.md: every controller tuned with the same budget per gain on each
# robot, on the EKF and with full state, each trial scored on 4 perturbed plants with real
# encoders; then the robustness sweeps of 50 other plants per robot and controller on the
# held-out motion: tuned and default gains, on the EKF and with full state. Resumable: run it
# again and only what is missing runs. TRIALS_PER_GAIN (default 10) sets the budget; the
# tables of docs/studies.md come from what it leaves, copied to docs/studies/data/ by
# docs/studies/tables.py --collect.
set -euo pipefail
cd "$(dirname "$0")/../.."
TRIALS_PER_GAIN=${TRIALS_PER_GAIN:-10}
for robot in paper_2dof ur5 panda; do
    for controller in vdc-ekf fl+ekf sp+ekf torque-pd+ekf ct-pd-stable+ekf ct+ekf pd-gravity+ekf \
        vdc fl sp torque-pd ct-pd-stable ct pd-gravity; do
        .venv/bin/vdcpin tune --robot "$robot" --controller "$controller" \
            --trials-per-gain "$TRIALS_PER_GAIN" --out "out/study/tune/$robot-$controller"
    done
done
for sweep in robustness robustness_default robustness_full_state robustness_tuned_full_state; do
    .venv/bin/vdcpin sweep "docs/studies/$sweep.yaml" --out "out/study/$sweep"
done
