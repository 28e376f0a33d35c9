"""Search spaces: their checks, and the gains a point gives."""

from __future__ import annotations

import numpy as np
import pytest

import vdcpin
from vdcpin.baselines import TorqueFeedbackPD
from vdcpin.observers.noise_file import observer_template, read_observer
from vdcpin.studies.space import VDC_GAINS, search_space
from vdcpin.vdc.controller import find_gains


@pytest.fixture(scope="module")
def robot():
    return vdcpin.load_robot("paper_2dof")


@pytest.mark.parametrize(
    ("low", "high"), [(0.0, 10.0), (-1.0, 2.0), (2.0, 2.0), (3.0, 1.0), (0.1, float("inf"))]
)
def test_bad_bounds_are_one_clear_error(robot, low, high):
    with pytest.raises(vdcpin.ConfigError, match=r"key 'bounds'.*need 0 < low < high"):
        search_space(robot, "vdc", low=low, high=high)


def test_an_unknown_controller_or_gain_is_one_clear_error(robot):
    with pytest.raises(vdcpin.ConfigError, match="key 'controller'.*unknown controller 'lqr'"):
        search_space(robot, "lqr")
    with pytest.raises(vdcpin.ConfigError, match=r"unknown gains \['K_z'\] for torque-pd"):
        search_space(robot, "torque-pd").gains({"K_z": 2.0})


def test_a_vdc_point_scales_its_gains_and_leaves_the_rest(robot):
    space = search_space(robot, "vdc-ekf")
    assert [f.name for f in space.factors] == [*VDC_GAINS, "ekf_Q", "ekf_R"]
    start = find_gains(robot)
    gains = space.gains({"k_I": 3.0, "k_B": 0.5})
    for key in ("k_I", "t_s_lower", "t_s_upper"):  # the integral's bounds go with k_I
        np.testing.assert_array_equal(getattr(gains.joints, key), 3.0 * getattr(start.joints, key))
    np.testing.assert_array_equal(gains.k_B, 0.5 * start.k_B)
    np.testing.assert_array_equal(gains.joints.k_p, start.joints.k_p)
    np.testing.assert_array_equal(gains.rho, start.rho)


def test_a_baseline_point_scales_the_fields_of_its_gains(robot):
    space = search_space(robot, "torque-pd+ekf")
    start = TorqueFeedbackPD.default_gains(robot)
    assert [f.name for f in space.factors] == ["K_p", "K_v", "B_ratio", "D_tau", "ekf_Q", "ekf_R"]
    gains = space.gains({"B_ratio": 0.4, "ekf_Q": 3.0})
    np.testing.assert_array_equal(gains.B_ratio, 0.4 * start.B_ratio)
    np.testing.assert_array_equal(gains.K_p, start.K_p)
    assert "K_d" not in [f.name for f in search_space(robot, "ct").factors]  # unused by ct


@pytest.mark.parametrize(
    ("controller", "observed"),
    [("vdc-ekf", True), ("vdc-direct-ekf", True), ("fl+ekf", True), ("vdc", False), ("fl", False)],
)
def test_only_a_controller_on_an_observer_tunes_its_q_and_r(robot, controller, observed):
    space = search_space(robot, controller, low=0.5, high=2.0)
    ekf = [(f.name, f.low, f.high) for f in space.factors if f.name.startswith("ekf_")]
    assert ekf == ([("ekf_Q", 0.01, 100.0), ("ekf_R", 0.01, 100.0)] if observed else [])
    observer = space.observer({"ekf_Q": 10.0, "ekf_R": 0.5} if observed else {})
    assert observer == ({"Q": 40.0, "R": 0.05} if observed else None)  # paper: Q = 4, R = 0.1


def test_an_observer_file_reads_back_and_a_bad_one_is_one_clear_error(robot, tmp_path):
    path = tmp_path / "paper_2dof.observer.yaml"
    path.write_text(observer_template(robot, "vdc-ekf", {"Q": 40.0, "R": 0.05}))
    assert read_observer(path) == {"Q": 40.0, "R": 0.05}
    for text, reason in [("Q: 4\n", "key 'R': missing"), ("Q: 4\nR: -1\n", "must be positive")]:
        path.write_text(text)
        with pytest.raises(vdcpin.ConfigError, match=f"{path.name}.*{reason}"):
            read_observer(path)
