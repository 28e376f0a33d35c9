"""report.html of ``vdcpin tune``, from a hand-made study."""

from __future__ import annotations

import json

import pandas as pd
from page_reading import read_page

from vdcpin.report import write_tuning_report

TUNE = {
    "controller": "fl",
    "robot": "paper_2dof",
    "trials": 3,
    "gains_file": "out/paper_2dof.baselines.yaml",
    "start": {"training": 0.02, "held-out": 0.03},
    "best": {"training": 0.005, "held-out": 0.04, "factors": {"poles": 2.5}},
    "space": [{"gain": "poles", "low": 0.1, "high": 10.0}],
}

TRIALS = pd.DataFrame(
    {
        "number": [0, 1, 2],
        "value": [0.02, 0.005, float("nan")],
        "state": ["COMPLETE", "COMPLETE", "FAIL"],
        "params_poles": [1.0, 2.5, 7.0],
        "user_attrs_error": [float("nan"), float("nan"), "RunTimeLimitExceeded: run stopped"],
    }
)


def test_the_tuning_report_shows_both_scores_the_factors_and_every_trial(tmp_path):
    page = read_page(write_tuning_report(TUNE, TRIALS, [], tmp_path / "report.html"))
    assert json.loads(page.json) == TUNE
    cells = page.cells
    scores = cells.index("start")
    assert cells[scores : scores + 6] == ["start", "0.02", "0.03", "tuned", "0.005", "0.04"]
    # Marked: the tuned gains on the training motion, the start on the held-out one.
    assert page.classes[scores : scores + 6] == ["", "", "best", "", "best", ""]
    gains = cells.index("poles")
    assert cells[gains : gains + 3] == ["poles", "2.5", "0.1 – 10"]
    trials = cells.index("trial")
    assert cells[trials : trials + 5] == ["trial", "state", "J", "poles", "error"]
    assert cells[trials + 5 : trials + 10] == ["0", "COMPLETE", "0.02", "1", "–"]
    assert cells[trials + 15 : trials + 20] == [
        "2", "FAIL", "nan", "7", "RunTimeLimitExceeded: run stopped"
    ]  # fmt: skip
