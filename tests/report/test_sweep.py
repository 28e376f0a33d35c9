"""report.html of ``vdcpin sweep``, from a hand-made table."""

from __future__ import annotations

import json
from dataclasses import asdict

import pandas as pd
from page_reading import read_page

from vdcpin.report import write_sweep_report
from vdcpin.studies.sweep import SweepSpec, summarise

SPEC = SweepSpec.parse(
    {"robots": ["paper_2dof"], "controllers": ["vdc-ekf", "ct"], "cases": 3, "seed": 4}
)

RESULTS = pd.DataFrame(
    {
        "key": [f"k{i}" for i in range(6)],
        "robot": ["paper_2dof"] * 6,
        "controller": ["vdc-ekf"] * 3 + ["ct"] * 3,
        "case": [0, 1, 2] * 2,
        "diverged": [False, False, True, False, False, None],
        "failed": [False, False, True, False, False, None],
        "rms_after": [1e-3, 3e-3, float("nan"), 2e-2, 4e-2, float("nan")],
        "error": [None] * 5 + ["ValueError: a bad case"],
    }
)


def refuse(constant):
    raise AssertionError(f"the page's JSON holds {constant}")


def test_the_sweep_report_counts_the_failed_and_marks_the_best_median(tmp_path):
    summary = summarise(RESULTS, reference="ct")
    path = write_sweep_report(
        asdict(SPEC), RESULTS, summary, [], tmp_path / "report.html", reference="ct"
    )
    page = read_page(path)
    cells = page.cells
    assert cells[cells.index("robots") + 1] == "paper_2dof"
    assert cells[cells.index("controllers") + 1] == "vdc-ekf, ct"
    assert cells[cells.index("cases per robot and controller") + 1] == "3"
    # Failures counted as the worst: vdc-ekf's runs 1e-3, 3e-3 and one diverged (its median
    # 3e-3, its 95th percentile a failure), ct's 2e-2, 4e-2 and one that raised. One of three
    # failed: Clopper-Pearson 0.84 % to 90.6 %. Against ct on the same plants: two wins, and
    # the two failures tie; the sign test of 2 of 2 has p = 2 x 0.5^2 = 0.5.
    header = cells.index("median RMS [rad]")
    row = cells.index("vdc-ekf", header)
    assert cells[row - 1 : row + 9] == [
        "paper_2dof", "vdc-ekf", "3", "1 (33 %; 1 %-91 %)", "1 / 0 / 0", "0.003",
        cells[row + 5], "failed", cells[row + 7], "2 / 0 (0.5)",
    ]  # fmt: skip
    assert page.classes[row + 4] == "best"
    row = cells.index("ct", header)
    assert cells[row - 1 : row + 9] == [
        "paper_2dof", "ct", "3", "1 (33 %; 1 %-91 %)", "0 / 0 / 1", "0.04",
        cells[row + 5], "failed", cells[row + 7], "–",
    ]  # fmt: skip
    assert page.classes[row + 4] == ""
    errors = cells.index("first run") + 1
    assert cells[errors:] == ["ValueError: a bad case", "1", "k5"]
    data = json.loads(page.json, parse_constant=refuse)  # strict: the infinite p95 is null
    assert data["spec"]["seed"] == 4 and len(data["summary"]) == 2
    assert data["summary"][0]["p95"] is None


def test_the_runs_that_raised_are_one_row_per_error_the_most_frequent_first(tmp_path):
    """2,100 runs that raised the same error are one row, not 2,100."""
    errors = [None, "B: once", "A: thrice", "A: thrice", None, "A: thrice"]
    raised = [False, None, None, None, False, None]
    results = RESULTS.assign(error=errors, diverged=raised, failed=raised)
    path = write_sweep_report(
        asdict(SPEC), results, summarise(results), [], tmp_path / "report.html"
    )
    cells = read_page(path).cells
    first = cells.index("first run") + 1
    assert cells[first:] == ["A: thrice", "3", "k2", "B: once", "1", "k1"]
