"""Metrics (paper eq. 61-62) against closed-form signals."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from vdcpin import ConfigError, load_robot
from vdcpin.metrics import compute_metrics, transient_end
from vdcpin.result import Result
from vdcpin.simulation import simulate
from vdcpin.trajectories import paper_trajectory

DT = 1e-3


def _result(e: np.ndarray, u: np.ndarray | None = None, dphi: np.ndarray | None = None):
    """A run of ``len(e)`` ticks of ``DT`` from t = 0; unset signals are zero."""
    e = np.asarray(e, dtype=float).reshape(len(e), -1)
    zeros = np.zeros_like(e)
    signals = {
        "t": DT * np.arange(len(e)),
        "e": e,
        "u": zeros if u is None else np.asarray(u, dtype=float).reshape(e.shape),
        "dphi": zeros if dphi is None else np.asarray(dphi, dtype=float).reshape(e.shape),
    }
    return Result(signals)


def _times(duration: float) -> np.ndarray:
    return DT * np.arange(int(round(duration / DT)))


def test_rms_of_sinusoids_over_whole_periods():
    t = _times(2.0)
    e = np.column_stack([0.3 * np.sin(2 * math.pi * t), 0.2 * np.sin(2 * math.pi * 3 * t + 0.4)])
    metrics = compute_metrics(_result(e))
    np.testing.assert_allclose(metrics.rms, [0.3 / math.sqrt(2), 0.2 / math.sqrt(2)], rtol=1e-12)
    np.testing.assert_allclose(metrics.rms_norm, math.sqrt((0.3**2 + 0.2**2) / 2), rtol=1e-12)
    assert metrics.duration == pytest.approx(2.0, rel=1e-12)


def test_rms_norm_of_sine_and_cosine_is_the_amplitude():
    t = _times(2.0)
    e = 0.5 * np.column_stack([np.sin(2 * math.pi * t), np.cos(2 * math.pi * t)])
    assert compute_metrics(_result(e)).rms_norm == pytest.approx(0.5, rel=1e-12)


def test_rms_after_ignores_the_transient():
    t = _times(3.0)
    e = np.where(t < 1.0, 0.7, 0.01 * np.sin(2 * math.pi * t))
    metrics = compute_metrics(_result(e), after=1.0)
    np.testing.assert_allclose(metrics.rms_after, [0.01 / math.sqrt(2)], rtol=1e-9)
    assert metrics.rms_norm_after == pytest.approx(0.01 / math.sqrt(2), rel=1e-9)
    assert metrics.rms[0] > 0.3


def test_settling_time_of_a_decaying_exponential():
    """A monotone decay enters the band once and stays: both definitions agree."""
    e0, tau, band = 0.1, 0.05, 1.15e-3
    t = _times(2.0)
    e = np.column_stack([e0 * np.exp(-t / tau), -e0 * np.exp(-t / (2 * tau))])
    metrics = compute_metrics(_result(e), band=band)
    expected = np.array([tau, 2 * tau]) * math.log(e0 / band)
    for settling in (metrics.settling_time, metrics.settling_time_stay):
        assert np.all(settling >= expected) and np.all(settling < expected + DT)


def test_settling_time_is_the_first_entry_and_the_stay_time_counts_a_late_excursion():
    """The paper's definition (the error enters the band) against the usual one (it stays)."""
    t = _times(3.0)
    e = np.where(t < 0.4, 0.01, 1e-4)  # enters at 0.4 s ...
    e = np.where((t >= 2.0) & (t < 2.5), -0.01, e)  # ... leaves at 2 s, back at 2.5 s
    metrics = compute_metrics(_result(e))
    assert metrics.settling_time[0] == pytest.approx(0.4, abs=DT / 2)
    assert metrics.settling_time_stay[0] == pytest.approx(2.5, abs=DT / 2)


def test_an_overshooting_oscillation_enters_the_band_before_it_settles():
    """e = e0 cos(w t) exp(-t / tau): first inside near the first zero crossing, pi / (2 w),
    settled when the envelope falls to the band, tau ln(e0 / band), to a half period."""
    e0, w, tau, band = 0.05, 2 * math.pi * 2.0, 0.3, 1.15e-3
    t = _times(4.0)
    metrics = compute_metrics(_result(e0 * np.cos(w * t) * np.exp(-t / tau)), band=band)
    crossing = math.pi / (2 * w)
    assert crossing - 0.01 < metrics.settling_time[0] <= crossing
    envelope = tau * math.log(e0 / band)
    assert envelope - math.pi / w <= metrics.settling_time_stay[0] <= envelope


def test_settling_times_are_zero_inside_and_inf_when_never_in_the_band():
    t = _times(2.0)
    e = np.column_stack([np.zeros_like(t), np.full_like(t, 0.01)])
    metrics = compute_metrics(_result(e))
    data = metrics.to_dict()
    for name in ("settling_time", "settling_time_stay"):
        assert getattr(metrics, name)[0] == 0.0
        assert getattr(metrics, name)[1] == math.inf
        assert data[name] == [0.0, None]
    json.dumps(data, allow_nan=False)  # finite-or-null throughout


def test_control_energy_of_constant_and_sinusoidal_torques():
    t = _times(2.0)
    constant = compute_metrics(_result(np.zeros((t.size, 2)), u=np.tile([3.0, 4.0], (t.size, 1))))
    assert constant.control_energy == pytest.approx(25.0 * 2.0, rel=1e-12)
    wave = compute_metrics(_result(np.zeros_like(t), u=6.0 * np.sin(2 * math.pi * t)))
    assert wave.control_energy == pytest.approx(36.0 * 2.0 / 2, rel=1e-12)


def test_max_torque_after_skips_an_early_spike():
    t = _times(3.0)
    u = 5.0 * np.sin(2 * math.pi * t)
    u[int(round(0.01 / DT))] = -100.0
    metrics = compute_metrics(_result(np.zeros_like(t), u=u), after=1.0)
    assert metrics.max_torque[0] == 100.0
    assert metrics.max_torque_after[0] == pytest.approx(5.0, rel=1e-12)


def test_max_motor_speed_is_per_joint_absolute():
    dphi = np.zeros((100, 2))
    dphi[10, 0], dphi[50, 1] = -7.0, 2.0
    metrics = compute_metrics(_result(np.zeros((100, 2)), dphi=dphi), after=0.05)
    np.testing.assert_array_equal(metrics.max_motor_speed, [7.0, 2.0])


def test_the_default_window_starts_at_1_s_or_half_a_short_run():
    assert transient_end(3.0) == 1.0 and transient_end(2.0) == 1.0
    assert transient_end(1.2) == pytest.approx(0.6) and transient_end(3.0, after=2.5) == 2.5
    t = _times(1.0)
    e = np.where(t < 0.5, 0.7, 0.01)
    metrics = compute_metrics(_result(e))  # a run of 1 s: the window starts at 0.5 s
    assert metrics.after == pytest.approx(0.5)
    np.testing.assert_allclose(metrics.rms_after, [0.01], rtol=1e-12)
    assert compute_metrics(_result(e), after=0.25).rms_after[0] > 0.3


def test_errors_name_the_field():
    run = _result(np.zeros((100, 2)))
    with pytest.raises(ConfigError, match="'t'"):
        compute_metrics(Result({name: value[:0] for name, value in run.signals.items()}))
    with pytest.raises(ConfigError, match="'u'"):
        compute_metrics(Result({k: v for k, v in run.signals.items() if k != "u"}))
    with pytest.raises(ConfigError, match="'dphi'"):
        compute_metrics(Result({**run.signals, "dphi": np.zeros((99, 2))}))
    with pytest.raises(ConfigError, match="'after'"):
        compute_metrics(run, after=0.2)  # the run lasts 0.1 s
    with pytest.raises(ConfigError, match="'after'"):
        compute_metrics(run, after=-0.1)
    with pytest.raises(ConfigError, match="'band'"):
        compute_metrics(run, band=0.0, after=0.05)


class _Hold:
    """Zero motor torque at 1 kHz."""

    dt = 1e-3

    def reset(self) -> None:
        pass

    def update(self, t, reference, state) -> np.ndarray:
        return np.zeros(2)


def test_metrics_of_a_simulated_run():
    robot = load_robot("paper_2dof")
    trajectory = paper_trajectory()
    result = simulate(robot, _Hold(), trajectory, duration=0.05, progress=False)
    metrics = compute_metrics(result, after=0.02)
    q_d = np.array([trajectory(t).q for t in result["t"]])
    np.testing.assert_allclose(metrics.rms, np.sqrt(np.mean((q_d - result["q"]) ** 2, axis=0)))
    assert metrics.duration == pytest.approx(0.05)
    assert metrics.control_energy == 0.0


def test_metrics_read_block_by_block_are_the_metrics_of_the_whole(monkeypatch):
    """Blocks of 7 ticks (the last one short) against one block: an excursion, an entry and a
    late exit of the band, a torque peak after the window's start, fall inside blocks."""
    from vdcpin import metrics as module

    t = _times(2.0)
    rng = np.random.default_rng(3)
    e = np.column_stack([0.05 * np.exp(-t / 0.1), np.where((t > 1.2) & (t < 1.3), 0.01, 1e-4)])
    e = e + 1e-5 * rng.standard_normal(e.shape)
    u = np.column_stack([np.sin(7 * t), np.where(t > 1.5, 3.0, 1.0)])
    whole = compute_metrics(_result(e, u=u, dphi=u), after=1.0)
    monkeypatch.setattr(module, "BLOCK", 7)
    blocks = compute_metrics(_result(e, u=u, dphi=u), after=1.0)
    for name, value in whole.to_dict().items():
        np.testing.assert_allclose(blocks.to_dict()[name], value, rtol=1e-12, err_msg=name)
    assert whole.settling_time_stay[1] == pytest.approx(1.3, abs=DT)
