"""What each controller achieves from an initial error (vdcpin.studies.bandwidth)."""

from pathlib import Path

import numpy as np
import pytest

from vdcpin.apps.cli import main
from vdcpin.robot import load_robot
from vdcpin.studies.bandwidth import recovery

DOCS = Path(__file__).resolve().parents[2] / "docs" / "baselines.md"


def test_feedback_linearisation_on_its_own_model_achieves_the_matched_bandwidth():
    # its error obeys (d/dt + p)^4 e = 0 exactly but for the hold: each joint's t_10 is
    # ln 10 / omega_b (measured: 19.9 and 21.1 against 20.04 rad/s)
    item = recovery(load_robot("paper_2dof"), "fl")
    assert np.all(np.abs(item.omega / item.omega_b - 1.0) < 0.08)
    assert item.peak == pytest.approx(1.0, abs=1e-6)  # it only decays


def test_the_docs_table_is_what_the_command_prints(capsys):
    assert main(["bandwidth"]) == 0
    table = capsys.readouterr().out.strip()
    assert table.count("\n") == 10  # header, rule, ω_b and a row per controller
    assert table in DOCS.read_text()
