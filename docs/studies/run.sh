#!/usr/bin/env bash
# The study of docs/studies.md: every controller tuned with the same budget per gain on each
# robot, on the EKF and with full state, each trial scored on 4 perturbed plants with real
# encoders; then the robustness sweeps of 40 other plants per robot and controller on the
# held-out motion: tuned and default gains, on the EKF and with full state. Resumable: run it
# again and only what is missing runs (the EKF's half first). EKF_TRIALS_PER_GAIN (default 10)
# and FULL_TRIALS_PER_GAIN (default 5) set the budgets: the study of docs/studies.md ran both
# halves at 5, then the EKF's again at 10, which resumed its tunings (a resumed study draws what
# one run would have). docs/studies_tables.py --collect copies what it leaves into
# docs/data/studies/.
set -euo pipefail
cd "$(dirname "$0")/../.."
EKF_TRIALS_PER_GAIN=${EKF_TRIALS_PER_GAIN:-10}
FULL_TRIALS_PER_GAIN=${FULL_TRIALS_PER_GAIN:-5}
tune_all() {
    local per_gain=$1
    shift
    for robot in paper_2dof ur5 panda; do
        for controller in "$@"; do
            .venv/bin/vdcpin tune --robot "$robot" --controller "$controller" \
                --trials-per-gain "$per_gain" --out "out/study/tune/$robot-$controller"
        done
    done
}
sweep() {
    .venv/bin/vdcpin sweep "docs/studies/$1.yaml" --out "out/study/$1"
}
tune_all "$EKF_TRIALS_PER_GAIN" vdc-ekf fl+ekf sp+ekf torque-pd+ekf ct-pd-stable+ekf ct+ekf pd-gravity+ekf
sweep robustness
sweep robustness_default
sweep robustness_full_state
tune_all "$FULL_TRIALS_PER_GAIN" vdc fl sp torque-pd ct-pd-stable ct pd-gravity
sweep robustness_tuned_full_state
