"""Results: a saved run loads back identical."""

from __future__ import annotations

import numpy as np
import pytest

import vdcpin
from vdcpin.observers import IndirectEKF
from vdcpin.result import Result
from vdcpin.simulation import simulate
from vdcpin.trajectories import paper_trajectory
from vdcpin.vdc.controller import VDCController


def test_a_saved_result_loads_back_identical(tmp_path):
    robot = vdcpin.load_robot("paper_2dof")
    result = simulate(
        robot,
        VDCController(robot, dt=1e-3),
        paper_trajectory(),
        duration=0.05,
        observer=IndirectEKF(robot, dt=1e-3),
        power_flows=True,
    )
    path = result.save(tmp_path / "run.npz")
    loaded = Result.load(path)
    assert loaded.info == result.info
    assert set(loaded.signals) == set(result.signals)
    for name, value in result.signals.items():
        np.testing.assert_array_equal(loaded[name], value)
        assert loaded[name].dtype == value.dtype
    assert {"theta_hat", "p_link", "e_hat", "q_hat"} <= set(loaded.signals)


def test_loading_something_else_names_the_file(tmp_path):
    path = tmp_path / "not.npz"
    path.write_bytes(b"no")
    with pytest.raises(vdcpin.ConfigError, match="not a vdcpin result"):
        Result.load(path)
