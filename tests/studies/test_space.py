"""Search spaces: their checks, and the gains a point gives."""

from __future__ import annotations

import numpy as np
import pytest

import vdcpin
from vdcpin.baselines import TorqueFeedbackPD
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
    assert [f.name for f in space.factors] == list(VDC_GAINS)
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
    assert [f.name for f in space.factors] == ["K_p", "K_v", "B_ratio", "D_tau"]
    gains = space.gains({"B_ratio": 0.4})
    np.testing.assert_array_equal(gains.B_ratio, 0.4 * start.B_ratio)
    np.testing.assert_array_equal(gains.K_p, start.K_p)
    assert "K_d" not in [f.name for f in search_space(robot, "ct").factors]  # unused by ct
