"""Derivatives for the flexible-joint law: along the model's flow, and the paper's filters."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from builders import mixed_model

import vdcpin
from vdcpin.vdc.derivatives import FilteredDerivatives, ModelDerivatives


@pytest.mark.parametrize("name", ["paper_2dof", "ur5", "kinova"])
def test_link_jerk_is_the_derivative_of_aba_along_the_flow(name):
    robot = vdcpin.load_robot(name)
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(3)
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    v, tau, dtau = (rng.standard_normal(model.nv) for _ in range(3))
    damping = 0.1 * np.ones(model.nv)
    ddq, dddq = ModelDerivatives(model, damping).link_motion(q, v, tau, dtau)
    np.testing.assert_allclose(ddq, pin.aba(model, data, q, v, tau - damping * v), rtol=1e-12)
    h = 1e-6

    def acc(sign):
        qs = pin.integrate(model, q, sign * h * v)
        vs = v + sign * h * ddq
        return pin.aba(model, data, qs, vs, tau + sign * h * dtau - damping * vs)

    numeric = (acc(1) - acc(-1)) / (2 * h)
    np.testing.assert_allclose(dddq, numeric, rtol=1e-5, atol=1e-6 * np.abs(numeric).max())


def test_filtered_differentiation_follows_a_slow_sinusoid_with_first_order_lag():
    dt, f, fc = 1e-3, 1.0, 50.0
    filtered = FilteredDerivatives(cutoff_hz=fc, dt=dt)
    w = 2 * np.pi * f
    first = None
    errors = []
    for k in range(3000):
        t = k * dt
        ddq, _ = filtered.link_motion(np.zeros(1), np.array([np.sin(w * t)]), None, None)
        if first is None:
            first = ddq.copy()
        if t > 1.0:  # after the filter's transient
            errors.append(ddq[0] - w * np.cos(w * t))
    np.testing.assert_array_equal(first, 0.0)  # no history at the first tick
    # a first-order filter lags by atan(f / fc) and the backward difference by dt / 2
    lag = np.arctan(f / fc) + w * dt / 2
    assert np.max(np.abs(errors)) < 1.2 * w * lag


@pytest.mark.parametrize("ratio", [0.1, 1.0, 10.0])
def test_filtered_derivatives_have_the_frequency_response_of_difference_then_low_pass(ratio):
    """Driven by a sinusoid at ``ratio`` times the cut-off, each first derivative settles to
    H(z) = (1 - 1/z)/dt · alpha / (1 - (1 - alpha)/z) at z = exp(j w dt), alpha = 1 - exp(-2 pi
    f_c dt), and each second derivative to H²: gain and phase fitted by least squares."""
    dt, fc = 1e-3, 20.0
    w = 2 * np.pi * ratio * fc
    filtered = FilteredDerivatives(cutoff_hz=fc, dt=dt)
    ticks, settled = 2000, 1000  # the transient decays as (1 - alpha)^k = 0.88^k
    outputs = np.empty((ticks, 4))
    for k in range(ticks):
        x = np.array([np.sin(w * k * dt)])
        ddq, dddq = filtered.link_motion(None, x, None, None)
        dtau, ddtau = filtered.torque_rates(x)
        outputs[k] = ddq[0], dddq[0], dtau[0], ddtau[0]
    t = dt * np.arange(settled, ticks)
    basis = np.column_stack([np.sin(w * t), np.cos(w * t)])  # Im(G e^{jwt}) = [Re G, Im G]
    (re, im), *_ = np.linalg.lstsq(basis, outputs[settled:], rcond=None)
    fitted = re + 1j * im
    alpha = 1.0 - np.exp(-2 * np.pi * fc * dt)
    z = np.exp(1j * w * dt)
    H = (1 - 1 / z) / dt * alpha / (1 - (1 - alpha) / z)
    expected = np.array([H, H**2, H, H**2])
    error = np.abs(fitted - expected).max() / np.abs(expected).max()
    assert error < 5e-14, error  # rounding: 1.6e-14 at most
    if ratio == 1.0:  # at the cut-off, close to jw / (1 + j): |H| = w / sqrt(2), 45° lag
        assert abs(H) == pytest.approx(w / np.sqrt(2), rel=2e-5)
        assert np.angle(H / (1j * w), deg=True) == pytest.approx(-45.0, abs=0.2)


def test_bad_settings_are_config_errors():
    with pytest.raises(vdcpin.ConfigError, match="cutoff"):
        FilteredDerivatives(cutoff_hz=0.0, dt=1e-3)


def test_link_motion_on_a_tree_with_armature_is_aba_and_its_rate():
    """The compiled articulated-body passes: branches, every joint type, armature (in M, not in
    the bracket)."""
    model = mixed_model(tree=True, armature=True)
    data = model.createData()
    rng = np.random.default_rng(12)
    damping = rng.uniform(0.0, 0.5, model.nv)
    derivatives = ModelDerivatives(model, damping)
    h = 1e-6
    for _ in range(5):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v, tau, dtau = (rng.standard_normal(model.nv) for _ in range(3))
        ddq, dddq = derivatives.link_motion(q, v, tau, dtau)
        expected = pin.aba(model, data, q, v, tau - damping * v)
        np.testing.assert_allclose(ddq, expected, rtol=1e-10, atol=1e-12 * np.abs(expected).max())

        def acc(sign, q=q, v=v, tau=tau, dtau=dtau, ddq=ddq):
            qs = pin.integrate(model, q, sign * h * v)
            vs = v + sign * h * ddq
            return pin.aba(model, data, qs, vs, tau + sign * h * dtau - damping * vs)

        numeric = (acc(1) - acc(-1)) / (2 * h)
        np.testing.assert_allclose(dddq, numeric, rtol=1e-5, atol=1e-6 * np.abs(numeric).max())
