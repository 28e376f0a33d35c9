#!/usr/bin/env bash
# The study of docs/studies.md: every controller tuned with the same budget on each robot, then the
# robustness sweep of docs/studies/robustness.yaml with the tuned gains, and the same sweep
# with the default gains (robustness_default.yaml). Resumable: run it
# again and only what is missing runs. TRIALS (default 30) sets the budget.
set -euo pipefail
cd "$(dirname "$0")/../.."
TRIALS=${TRIALS:-30}
for robot in paper_2dof ur5 panda; do
    for controller in vdc-ekf fl+ekf sp+ekf torque-pd+ekf ct-pd-stable+ekf ct+ekf pd-gravity+ekf; do
        .venv/bin/vdcpin tune --robot "$robot" --controller "$controller" --trials "$TRIALS" \
            --out "out/study/tune/$robot-$controller"
    done
done
.venv/bin/vdcpin sweep docs/studies/robustness.yaml --out out/study/sweep
.venv/bin/vdcpin sweep docs/studies/robustness_default.yaml --out out/study/sweep_default
.venv/bin/vdcpin sweep docs/studies/robustness_full_state.yaml --out out/study/sweep_full_state
