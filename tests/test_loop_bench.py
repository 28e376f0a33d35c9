"""Closed-loop throughput: the blocks' and the loop's time, and the plant's accuracy."""

from __future__ import annotations

import json

import pytest

import vdcpin
from vdcpin.apps.cli import main
from vdcpin.loop_bench import REFERENCE_DT, LoopRow, bench_loop, format_loop_table

#: Largest link-position difference of a 0.5 s VDC+EKF run at the plant's default error
#: control from the same run at a fixed 1e-5 s step, rad: measured 3.9e-8, 3.4e-10, 7.3e-10
#: and 5.7e-7 (ur5, panda and kinova on the excitation faded in over 0.75 s, which a 0.5 s run
#: never completes); each bound is at most 2.5 times that, all inside the documented 1e-6.
DEVIATION_BOUNDS = {"paper_2dof": 1e-7, "ur5": 8.5e-10, "panda": 1.8e-9, "kinova": 8.5e-7}


@pytest.mark.parametrize("name", list(DEVIATION_BOUNDS))
def test_the_default_plant_keeps_the_link_motion_of_a_fine_fixed_step_run(name):
    row = bench_loop(vdcpin.load_robot(name), "vdc-ekf", duration=0.5, runs=1)
    assert REFERENCE_DT == 1e-5
    assert row.deviation < DEVIATION_BOUNDS[name], row.deviation
    # not a fine step in disguise: 1.00-1.02, and 1.50 on kinova, whose default springs
    # hold its weight at 0.05 rad and resonate up to 87 Hz
    assert row.plant_steps_per_tick < 2.0


def test_bench_loop_splits_each_run_into_its_blocks_and_the_loop(tmp_path, capsys):
    path = tmp_path / "loop.json"
    argv = ["bench", "loop", "--loop", "paper_2dof:vdc-ekf,ur5:ct", "--loop-duration", "0.05"]
    assert main([*argv, "--json", str(path)]) == 0
    out = capsys.readouterr().out
    report = json.loads(path.read_text())
    assert set(report) == {"loop"}  # the tick table is another part
    assert [(r["robot"], r["controller"]) for r in report["loop"]] == [
        ("paper_2dof", "vdc-ekf"),
        ("ur5", "ct"),
    ]
    for row in report["loop"]:
        assert row["diverged_at"] is None and row["runs"] == 3 and row["duration"] == 0.05
        assert row["us_per_ms"] * row["real_time_factor"] == pytest.approx(1e3)
        parts = row["plant_us_per_ms"] + row["observer_us_per_ms"] + row["controller_us_per_ms"]
        assert parts == pytest.approx(row["blocks_us_per_ms"])
        assert 0 < row["blocks_share"] < 1
        assert row["blocks_share"] == pytest.approx(row["blocks_us_per_ms"] / row["us_per_ms"])
        spent = row["blocks_us_per_ms"]
        assert row["loop_share"] == pytest.approx((row["us_per_ms"] - spent) / spent)
        assert row["plant_steps_per_tick"] >= 1 and 0 <= row["deviation"] < 1e-6
        assert f"{row['real_time_factor']:.1f}" in out
    assert report["loop"][1]["observer_us_per_ms"] == 0.0  # ct reads the full state
    diverged = LoopRow("chain32", "vdc", 3.0, 3, diverged_at=0.004)
    assert "chain32     vdc        diverged at 0.004 s" in format_loop_table([diverged])
