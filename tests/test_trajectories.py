"""Trajectories: closed-form values and derivatives checked by finite differences."""

from __future__ import annotations

import math

import numpy as np

from vdcpin.trajectories import Sinusoid, paper_trajectory


def test_paper_trajectory_is_eq_59():
    trajectory = paper_trajectory()
    for t in (0.0, 0.1, 0.37):
        expected = (math.sin(2 * math.pi * t) + 0.088) / (2 * math.pi)
        np.testing.assert_allclose(trajectory(t).q, [expected, expected], rtol=1e-15)
    np.testing.assert_allclose(trajectory(0.0).dq, 1.0)  # d/dt sin(2πt)/(2π) at 0


def test_sinusoid_derivatives_match_finite_differences():
    trajectory = Sinusoid(
        np.array([0.1, -0.2]), np.array([0.5, 0.3]), np.array([0.7, 1.3]), np.array([0.2, 1.0])
    )
    t, h = 0.43, 1e-5
    plus, minus, mid = trajectory(t + h), trajectory(t - h), trajectory(t)
    for value, rate in (("q", "dq"), ("dq", "ddq"), ("ddq", "dddq"), ("dddq", "ddddq")):
        numeric = (getattr(plus, value) - getattr(minus, value)) / (2 * h)
        np.testing.assert_allclose(numeric, getattr(mid, rate), rtol=1e-7)
