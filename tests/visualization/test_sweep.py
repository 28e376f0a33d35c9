"""Tests of the joint sweep that ``vdcpin view`` animates."""

from __future__ import annotations

import numpy as np
import pytest

from vdcpin.exceptions import ConfigError
from vdcpin.visualization.sweep import joint_ranges, joint_sweep


@pytest.mark.parametrize("name", ["paper_2dof", "panda"])
def test_each_joint_in_turn_reaches_both_limits_and_never_leaves_them(robot_named, name):
    robot = robot_named(name)
    sweep = joint_sweep(robot, duration=robot.nv * 1.0, rate=1000.0)
    q, t = sweep["q"], sweep["t"]
    lower, upper = joint_ranges(robot).T
    np.testing.assert_allclose(lower, robot.model.lowerPositionLimit)
    np.testing.assert_allclose(upper, robot.model.upperPositionLimit)
    assert np.all(q >= lower - 1e-12) and np.all(q <= upper + 1e-12)
    np.testing.assert_allclose(q.min(axis=0), lower, atol=1e-3)
    np.testing.assert_allclose(q.max(axis=0), upper, atol=1e-3)
    home = q[0]
    np.testing.assert_allclose(q[-1], home, atol=1e-12)
    moving = np.abs(q - home) > 1e-12
    assert moving.sum(axis=1).max() == 1  # one joint at a time
    for j in range(robot.nv):  # joint j moves during the j-th second only
        assert np.all((t[moving[:, j]] > j) & (t[moving[:, j]] < j + 1))
    assert np.abs(np.diff(q, axis=0)).max() < 0.02  # smooth: no jump at 1 kHz


def test_home_is_inside_the_limits(robot_named):
    robot = robot_named("panda")  # panda_joint4 in [-3.07, -0.07]: rests at the middle
    home = joint_sweep(robot, duration=7.0)["q"][0]
    assert home[3] == pytest.approx(np.mean(joint_ranges(robot)[3]))
    assert np.all(home[[0, 1, 2, 4, 5, 6]] == 0.0)


def test_joints_whose_limits_were_never_set_turn_by_plus_and_minus_pi(robot_named):
    robot = robot_named("double_pendulum")  # its URDF: lower="0" upper="0"
    np.testing.assert_array_equal(joint_ranges(robot), np.tile([-np.pi, np.pi], (2, 1)))
    q = joint_sweep(robot, duration=2.0, rate=1000.0)["q"]
    np.testing.assert_allclose(q.min(axis=0), -np.pi, atol=1e-3)
    np.testing.assert_allclose(q.max(axis=0), np.pi, atol=1e-3)


def test_continuous_joints_turn_by_plus_and_minus_pi(robot_named):
    robot = robot_named("kinova")  # joints 1, 4 and 6 continuous: (cos, sin) in q
    q = joint_sweep(robot, duration=6.0, rate=200.0)["q"]
    angle = np.arctan2(q[:, 1], q[:, 0])  # joint 1
    assert angle.max() == pytest.approx(np.pi, abs=1e-3)
    assert angle.min() == pytest.approx(-np.pi, abs=1e-3)
    np.testing.assert_allclose(np.hypot(q[:, 0], q[:, 1]), 1.0)


@pytest.mark.parametrize(("duration", "rate"), [(0.0, 60.0), (np.nan, 60.0), (1.0, -1.0)])
def test_bad_duration_or_rate_is_a_config_error(paper_2dof, duration, rate):
    with pytest.raises(ConfigError, match="positive"):
        joint_sweep(paper_2dof, duration, rate=rate)
