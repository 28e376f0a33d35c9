"""Tests of Zhu's P function: bounded integration."""

from __future__ import annotations

import numpy as np
import pytest

from vdcpin.exceptions import ConfigError
from vdcpin.vdc.projection import (
    ProjectedIntegrator,
    projected_rate,
    projected_step,
    projection_gate,
)


def test_gate_truth_table():
    lower, upper = -1.0, 2.0
    value = np.array([-1.0, -1.0, -1.0, 2.0, 2.0, 2.0, 0.5, 0.5, -1.5, 2.5])
    s = np.array([-1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, -1.0, -1.0, 1.0])
    expected = np.array([0, 0, 1, 0, 0, 1, 1, 1, 0, 0], dtype=float)
    np.testing.assert_array_equal(projection_gate(value, s, lower, upper), expected)
    np.testing.assert_array_equal(projected_rate(value, s, 3.0, lower, upper), 3.0 * expected * s)


def test_integrates_freely_inside_the_bounds():
    rng = np.random.default_rng(0)
    dt, rate = 1e-3, np.array([0.5, 2.0, 50.0])
    s = rng.normal(size=(5000, 3))
    integrator = ProjectedIntegrator(-1e6, 1e6, rate, initial=[1.0, -2.0, 0.0])
    history = np.array([integrator.step(row, dt).copy() for row in s])
    plain = np.array([1.0, -2.0, 0.0]) + np.cumsum(rate * s * dt, axis=0)
    np.testing.assert_allclose(history, plain, rtol=0, atol=1e-9)
    # Continuous signal: the Euler sum of ρ sin(t) approaches ρ (1 − cos t).
    integrator = ProjectedIntegrator(-10.0, 10.0, 2.0)
    t = np.arange(0, 3.0, 1e-4)
    for tk in t:
        integrator.step(np.sin(tk), 1e-4)
    assert integrator.value == pytest.approx(2.0 * (1.0 - np.cos(t[-1] + 1e-4)), abs=1e-3)


def test_never_leaves_its_bounds():
    rng = np.random.default_rng(1)
    lower = np.array([-1.0, 0.0, 3.0, -5.0])
    upper = np.array([1.0, 0.5, 3.0, -4.0])
    integrator = ProjectedIntegrator(lower, upper, 100.0, initial=[0.0, 0.25, 3.0, -4.5])
    hits = np.zeros(4, dtype=int)
    for _ in range(5000):
        value = integrator.step(rng.normal(scale=10.0, size=4), rng.uniform(0.0, 0.1))
        assert np.all(value >= lower) and np.all(value <= upper)
        hits += (value == lower) | (value == upper)
    assert np.all(hits > 100)  # the bounds were reached often, and held


def test_stops_at_the_bounds_and_leaves_them_at_once():
    """Constant s > 0: θ = min(θ0 + ρ s t, θ⁺); then s < 0 moves it down at once."""
    rho, s, dt = 4.0, 0.5, 1e-3
    integrator = ProjectedIntegrator(-1.0, 1.0, rho, initial=0.2)
    for k in range(1, 1001):
        integrator.step(s, dt)
        assert integrator.value == pytest.approx(min(0.2 + rho * s * k * dt, 1.0), abs=1e-12)
    assert integrator.value == 1.0
    assert integrator.rate_of_change(s) == 0.0
    assert integrator.rate_of_change(-s) == -rho * s
    integrator.step(-s, dt)
    assert integrator.value == pytest.approx(1.0 - rho * s * dt, abs=1e-15)
    for _ in range(2000):
        integrator.step(-s, dt)
    assert integrator.value == -1.0
    integrator.reset()
    assert integrator.value == 0.2


def test_step_in_place_and_functional_agree():
    rng = np.random.default_rng(2)
    value = rng.uniform(-1, 1, size=(3, 10))
    s = rng.normal(size=(3, 10))
    out = value.copy()
    expected = projected_step(value, s, 5.0, -1.0, 1.0, 0.3)
    projected_step(out, s, 5.0, -1.0, 1.0, 0.3, out=out)
    np.testing.assert_array_equal(out, expected)
    assert np.all(np.abs(expected) <= 1.0)


def test_rejects_bad_settings():
    with pytest.raises(ConfigError, match="above its upper bound"):
        ProjectedIntegrator(1.0, -1.0, 1.0)
    with pytest.raises(ConfigError, match="outside its bounds"):
        ProjectedIntegrator(-1.0, 1.0, 1.0, initial=2.0)
    with pytest.raises(ConfigError, match="rates"):
        ProjectedIntegrator(-1.0, 1.0, -1.0)
    with pytest.raises(ConfigError, match="time step"):
        ProjectedIntegrator(-1.0, 1.0, 1.0).step(1.0, -0.1)
    with pytest.raises(ConfigError, match="outside its bounds"):
        ProjectedIntegrator(-1.0, 1.0, 1.0).reset(5.0)
    # zero is clamped into bounds that exclude it
    assert ProjectedIntegrator(2.0, 3.0, 1.0).value == 2.0
