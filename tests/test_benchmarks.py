"""``vdcpin bench``: the table and the JSON hold what they claim (no timing is asserted)."""

from __future__ import annotations

import json
import math

import pytest

from vdcpin.apps.cli import main
from vdcpin.benchmarks import PARTS, SpeedRow, bench_robot, chain_growth, chain_robot


def test_growth_exponent_of_linear_and_quadratic_costs():
    rows = [
        SpeedRow(f"chain{n}", n, rnea=0.1 * n, aba=0.01 * n * n, plant_pinocchio=5.0)
        for n in (16, 32, 64)
    ]
    growth = chain_growth(rows)
    assert growth["rnea"] == pytest.approx(1.0)
    assert growth["aba"] == pytest.approx(2.0)
    assert growth["plant_pinocchio"] == pytest.approx(0.0, abs=1e-12)
    assert "vdc" not in growth  # not measured
    assert chain_growth(rows[:1]) == {}


def test_unknown_part_is_refused():
    with pytest.raises(ValueError, match="unknown benchmark parts.*'kalman'"):
        bench_robot(chain_robot(2), ("kalman",))


def test_bench_prints_one_table_and_writes_its_figures(tmp_path, capsys):
    path = tmp_path / "bench.json"
    argv = ["bench", "--chains", "2,3", "--robots", "paper_2dof", "--budget", "0.001"]
    argv += ["--loop", "paper_2dof:vdc", "--loop-duration", "0.05"]
    assert main([*argv, "--rtf-duration", "0.05", "--json", str(path)]) == 0
    out = capsys.readouterr().out
    report = json.loads(path.read_text())
    assert [row["robot"] for row in report["rows"]] == ["chain2", "chain3", "paper_2dof"]
    for row in report["rows"]:
        assert row["robot"] in out
        for part, yardstick in PARTS.items():
            assert math.isfinite(row[part]) and row[part] > 0
            assert row["ratios"][part] == pytest.approx(row[part] / row[yardstick])
    case = report["paper_case"]
    assert case["simulated_s"] == 0.05
    assert case["real_time_factor"] == pytest.approx(0.05 / case["wall_s"])
    assert f"{case['real_time_factor']:.1f}x real time" in out
    assert f"fastest of {case['runs']} runs" in out
    assert report["first_call_s"] > 0
    assert [row["robot"] for row in report["loop"]] == ["paper_2dof"]


def test_bench_of_one_part_leaves_the_others_out(tmp_path):
    path = tmp_path / "bench.json"
    argv = ["bench", "vdc", "--chains", "2", "--robots", "", "--budget", "0.001"]
    assert main([*argv, "--json", str(path)]) == 0
    (row,) = json.loads(path.read_text())["rows"]
    assert row["vdc"] > 0 and row["plant"] is None and row["ratios"]["ekf"] is None
    assert "paper_case" not in json.loads(path.read_text())
