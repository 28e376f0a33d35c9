"""Tracking metrics of a run (paper eq. 61-62): RMS errors, settling time, peak torques, energy.

Every integral over the run is the rectangle rule on the control ticks,
:math:`\\int_0^T f\\,dt \\approx \\sum_k f(t_k)\\, \\Delta t_k`, with
:math:`\\Delta t_k = t_{k+1} - t_k` and the last tick lasting as long as the one before it.
It is exact for the zero-order-held torque :math:`u`, and :math:`T = \\sum_k \\Delta t_k` is
the simulated duration (``N`` ticks of :math:`\\Delta t`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from .exceptions import ConfigError
from .result import Result

_JOINT_SIGNALS = ("e", "u", "dphi")


@dataclass(frozen=True)
class Metrics:
    """The metrics of one run; per-joint arrays have size ``nv``.

    Attributes:
        rms: :math:`\\sqrt{\\frac{1}{T}\\int_0^T e_i^2\\,dt}` per joint, rad (eq. 61).
        rms_norm: :math:`\\sqrt{\\frac{1}{T}\\int_0^T \\|e\\|^2\\,dt}`, rad (eq. 62).
        rms_after: ``rms`` over the ticks from ``after`` on, rad.
        rms_norm_after: ``rms_norm`` over the ticks from ``after`` on, rad.
        settling_time: Per joint, the paper's settling time (after eq. 62): the first tick at
            which the error enters the band, :math:`|e_i| \\le` ``band``, s from the first
            tick; 0 if it starts inside, ``inf`` if it never enters.
        settling_time_stay: Per joint, the usual settling time: the first tick from which
            :math:`|e_i| \\le` ``band`` for the rest of the run, s from the first tick;
            ``inf`` if the last tick is outside. Never below :attr:`settling_time`.
        max_torque: :math:`\\max_t |u_i|` over the run, N·m.
        max_torque_after: :math:`\\max_{t \\ge t_a} |u_i|`, N·m.
        control_energy: :math:`\\int_0^T u^T u\\,dt`, N²·m²·s.
        max_motor_speed: :math:`\\max_t |\\dot\\varphi_i|`, rad/s.
        duration: :math:`T`, s.
        band: Settling band, rad.
        after: :math:`t_a`, start of the steady-state window, s from the first tick.
    """

    rms: np.ndarray
    rms_norm: float
    rms_after: np.ndarray
    rms_norm_after: float
    settling_time: np.ndarray
    settling_time_stay: np.ndarray
    max_torque: np.ndarray
    max_torque_after: np.ndarray
    control_energy: float
    max_motor_speed: np.ndarray
    duration: float
    band: float
    after: float

    def to_dict(self) -> dict[str, float | list[float | None] | None]:
        """Plain numbers for JSON: arrays as lists, every non-finite value as ``None``."""
        return {item.name: _finite_or_none(getattr(self, item.name)) for item in fields(self)}


def transient_end(duration: float, after: float | None = None) -> float:
    """Start of the after-transient window of a run of ``duration`` s: ``after``, or by
    default 1 s, or half the run for runs of 2 s or less, s."""
    return min(1.0, 0.5 * duration) if after is None else float(after)


def compute_metrics(
    result: Result, *, band: float = 1.15e-3, after: float | None = None
) -> Metrics:
    """The paper's metrics (eq. 61-62) and more, from the logged ``t``, ``e``, ``u``, ``dphi``.

    .. math::

        \\mathrm{RMS}[e_i] = \\sqrt{\\sum_k e_{i,k}^2 \\Delta t_k \\Big/ \\sum_k \\Delta t_k},
        \\qquad
        \\mathrm{RMS}[e] = \\sqrt{\\sum_k \\|e_k\\|^2 \\Delta t_k \\Big/ \\sum_k \\Delta t_k}

    Args:
        result: A run: ``t`` (s, N ticks, increasing, at least two), ``e`` (:math:`q_d - q`,
            rad), ``u`` (N·m) and ``dphi`` (rad/s), each of shape (N, ``nv``).
        band: Settling band :math:`\\pm` ``band`` on each joint's error, rad (the paper's
            1.15e-3 rad).
        after: Start of the steady-state window of ``rms_after`` and ``max_torque_after``, s
            from the first tick (the first tick within half a tick of it counts); by default
            :func:`transient_end` of the run.

    Returns:
        The metrics.

    Raises:
        ConfigError: A signal is missing, empty or misshapen (``key`` names it), or ``band``
            or ``after`` is out of range.
    """
    for name in ("t", *_JOINT_SIGNALS):
        if name not in result.signals:
            raise ConfigError("the result does not log this signal", key=name)
    t = np.asarray(result["t"], dtype=float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.diff(t) > 0.0):
        raise ConfigError(f"needs at least two increasing ticks, got {t.size}", key="t")
    e, u, dphi = (np.asarray(result[name], dtype=float) for name in _JOINT_SIGNALS)
    for name, signal in zip(_JOINT_SIGNALS, (e, u, dphi), strict=True):
        if signal.ndim != 2 or signal.shape[0] != t.size:
            raise ConfigError(f"shape {signal.shape} is not ({t.size}, nv)", key=name)
    if not (math.isfinite(band) and band > 0.0):
        raise ConfigError(f"must be a positive angle in rad, got {band}", key="band")
    dt = np.diff(t, append=2.0 * t[-1] - t[-2])
    duration = float(dt.sum())
    after = transient_end(duration, after)
    steady = t - t[0] > after - 0.5 * dt
    if not (after >= 0.0 and steady.any()):
        raise ConfigError(f"{after} s is not within the run's {duration:.6g} s", key="after")
    square_norm = np.sum(e**2, axis=1)
    return Metrics(
        rms=_rms(e**2, dt),  # eq. 61
        rms_norm=float(_rms(square_norm, dt)),  # eq. 62
        rms_after=_rms(e[steady] ** 2, dt[steady]),
        rms_norm_after=float(_rms(square_norm[steady], dt[steady])),
        settling_time=_entry_time(t, e, band),
        settling_time_stay=_stay_time(t, e, band),
        max_torque=np.max(np.abs(u), axis=0),
        max_torque_after=np.max(np.abs(u[steady]), axis=0),
        control_energy=float(dt @ np.sum(u**2, axis=1)),
        max_motor_speed=np.max(np.abs(dphi), axis=0),
        duration=duration,
        band=float(band),
        after=float(after),
    )


def _rms(square: np.ndarray, dt: np.ndarray) -> np.ndarray:
    """:math:`\\sqrt{\\sum_k x_k \\Delta t_k / \\sum_k \\Delta t_k}` along the first axis."""
    return np.sqrt(dt @ square / dt.sum())


def _entry_time(t: np.ndarray, e: np.ndarray, band: float) -> np.ndarray:
    """Per joint, the first tick inside the band (inf if none is)."""
    inside = np.abs(e) <= band
    entered = np.append(t, np.inf)[np.where(inside.any(axis=0), np.argmax(inside, axis=0), -1)]
    return entered - t[0]


def _stay_time(t: np.ndarray, e: np.ndarray, band: float) -> np.ndarray:
    """Per joint, the tick after the last one outside the band (inf if it is the last)."""
    outside = np.abs(e) > band
    last_outside = t.size - 1 - np.argmax(outside[::-1], axis=0)
    settled = np.append(t, np.inf)[last_outside + 1] - t[0]
    return np.where(outside.any(axis=0), settled, 0.0)


def _finite_or_none(value: float | np.ndarray) -> float | list[float | None] | None:
    if np.ndim(value) > 0:
        return [_finite_or_none(item) for item in value]
    value = float(value)
    return value if math.isfinite(value) else None


def report_entry(result: Result, *, band: float = 1.15e-3, after: float | None = None) -> dict:
    """A run's entry in the JSON reports (RMS in rad, times in s, torques in N·m; ``after``
    as in :func:`compute_metrics`, the window's start recorded).

    A diverged run has ``"diverged": true`` with the time; its metrics are ``null``.
    """
    if result.diverged:
        return {
            "rms": None,
            "rms_norm": None,
            "settling_time": None,
            "settling_time_stay": None,
            "max_torque": None,
            "max_torque_after": None,
            "diverged": True,
            "diverged_at": result.info["diverged_at"],
            "divergence": result.info["divergence"],
        }
    metrics = compute_metrics(result, band=band, after=after).to_dict()
    return {
        "rms": metrics["rms"],
        "rms_norm": metrics["rms_norm"],
        "settling_time": metrics["settling_time"],
        "settling_time_stay": metrics["settling_time_stay"],
        "max_torque": metrics["max_torque"],
        "max_torque_after": metrics["max_torque_after"],
        "rms_after": metrics["rms_after"],
        "after": metrics["after"],
        "control_energy": metrics["control_energy"],
        "max_motor_speed": metrics["max_motor_speed"],
        "diverged": False,
    }
