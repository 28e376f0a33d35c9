"""Tests of the nominal parameters and the default bounds of their estimates."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from vdcpin.exceptions import ConfigError
from vdcpin.vdc.parameters import nominal_parameters, parameter_bands, parameter_bounds


def test_nominal_parameters_round_trip_pinocchio():
    model = pin.buildSampleModelManipulator()
    theta = nominal_parameters(model)
    assert theta.shape == (model.njoints - 1, 10)
    for k, row in enumerate(theta):
        assert pin.Inertia.FromDynamicParameters(row).isApprox(model.inertias[k + 1])


def test_bounds_are_the_papers_away_from_zero():
    theta = np.array([[2.0, -0.8, 0.6, 0.0, 0.5, -0.05, 0.4, 1e-4, 0.0, 0.3]])
    lower, upper = parameter_bounds(theta)
    band = parameter_bands(theta)
    # Large enough values: exactly [0.6 θ, 1.8 θ], or [1.8 θ, 0.6 θ] when θ < 0.
    large = np.abs(theta) >= 2.5 * band
    assert large[0, 0] and large[0, 1] and large[0, 4]
    np.testing.assert_allclose(lower[large], np.minimum(0.6 * theta, 1.8 * theta)[large])
    np.testing.assert_allclose(upper[large], np.maximum(0.6 * theta, 1.8 * theta)[large])
    assert lower[0, 1] == pytest.approx(-1.44) and upper[0, 1] == pytest.approx(-0.48)
    # Zero and tiny values: at least ±b around the nominal value, b > 0.
    for j in (3, 7, 8):
        assert band[0, j] > 0.0
        assert lower[0, j] <= theta[0, j] - band[0, j] + 1e-15
        assert upper[0, j] >= theta[0, j] + band[0, j] - 1e-15
    assert np.all(lower <= theta) and np.all(theta <= upper)


def test_bands_scale_with_the_link():
    theta = pin.Inertia(3.0, np.array([0.1, 0.0, 0.2]), np.diag([0.1, 0.2, 0.3]))
    row = theta.toDynamicParameters()[None, :]
    band = parameter_bands(row, zero_band=0.1)
    Io = theta.inertia + 3.0 * (0.05 * np.eye(3) - np.outer([0.1, 0, 0.2], [0.1, 0, 0.2]))
    largest = np.linalg.eigvalsh(Io)[-1]
    assert band[0, 0] == 0.0
    np.testing.assert_allclose(band[0, 1:4], 0.1 * np.sqrt(3.0 * largest))
    np.testing.assert_allclose(band[0, 4:], 0.1 * largest)
    assert np.sqrt(largest / 3.0) >= np.hypot(0.1, 0.2)  # L bounds the centre of mass


def test_rejects_bad_ratios():
    with pytest.raises(ConfigError):
        parameter_bounds(np.ones((1, 10)), lower_ratio=1.2)
    with pytest.raises(ConfigError):
        parameter_bounds(np.ones((1, 10)), zero_band=-0.1)
