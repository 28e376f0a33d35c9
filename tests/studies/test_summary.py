"""The sweep's summary on a hand-made table: failures counted as the worst, intervals, paired
comparisons on the same plants."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy.stats import beta

from vdcpin.studies.sweep import summarise

NAN = float("nan")


def table() -> pd.DataFrame:
    """Ten plants (cases) of one robot, two controllers: ``a`` tracks 1..8e-3 rad and fails
    twice (a divergence on case 8, a lost reference on case 9); ``b`` tracks 2e-3 rad
    everywhere and one of its runs raised (case 0)."""
    a_rms = [1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 7e-3, 8e-3, NAN, 9e-2]
    rows = [
        {
            "key": f"a{case}",
            "robot": "arm",
            "controller": "a",
            "case": case,
            "rms_after": a_rms[case],
            "diverged": case == 8,
            "failed": case >= 8,
            "error": None,
        }
        for case in range(10)
    ]
    rows += [
        {
            "key": f"b{case}",
            "robot": "arm",
            "controller": "b",
            "case": case,
            "rms_after": NAN if case == 0 else 2e-3,
            "diverged": None if case == 0 else False,
            "failed": None if case == 0 else False,
            "error": "RunTimeLimitExceeded: slow" if case == 0 else None,
        }
        for case in range(10)
    ]
    return pd.DataFrame(rows)


def test_every_failure_counts_with_its_clopper_pearson_interval():
    summary = summarise(table())
    a, b = summary.loc[("arm", "a")], summary.loc[("arm", "b")]
    assert (a["failed"], a["diverged"], a["lost"], a["raised"]) == (2, 1, 1, 0)
    assert (b["failed"], b["diverged"], b["lost"], b["raised"]) == (1, 0, 0, 1)
    for entry, k in ((a, 2), (b, 1)):  # the exact interval from the beta distribution
        assert entry["failure_rate"] == k / 10
        assert entry["failure_low"] == pytest.approx(beta.ppf(0.025, k, 10 - k + 1), rel=1e-9)
        assert entry["failure_high"] == pytest.approx(beta.ppf(0.975, k + 1, 10 - k), rel=1e-9)


def test_the_median_and_p95_count_a_failed_run_as_the_worst():
    """a: 1..8e-3 then two failures: the median is the 5th of ten, 5e-3 (of the eight that
    stayed it would be 4.5e-3), the 95th percentile a failure; b: 2e-3 and a failure."""
    summary = summarise(table())
    a, b = summary.loc[("arm", "a")], summary.loc[("arm", "b")]
    assert a["median"] == 5e-3 and math.isinf(a["p95"])
    assert b["median"] == 2e-3 and math.isinf(b["p95"])
    for entry in (a, b):
        assert entry["median_low"] <= entry["median"] <= entry["median_high"]
    again = summarise(table()).loc[("arm", "a")]
    assert again["median_low"] == a["median_low"]  # a fixed seed: the same interval


def test_the_paired_comparison_is_run_by_run_on_the_same_plants():
    """a against b case by case: a wins on case 0 (1e-3 against b's run that raised), ties on
    case 1 (2e-3 both), loses on cases 2-9 (3e-3..8e-3, then its two failures): 1 win, 8
    losses; the sign test's p is 2 P(X <= 1), X ~ B(9, 1/2)."""
    summary = summarise(table(), reference="b")
    a, b = summary.loc[("arm", "a")], summary.loc[("arm", "b")]
    assert (a["wins"], a["losses"]) == (1, 8)
    assert a["win_rate"] == pytest.approx(1 / 9)
    assert a["sign_p"] == pytest.approx(2 * (1 + 9) / 2**9)
    assert np.isnan(b["wins"])  # nothing against itself
