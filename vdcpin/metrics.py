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
    t = result["t"]
    if t.ndim != 1 or t.size < 2:
        raise ConfigError(f"needs at least two increasing ticks, got {t.size}", key="t")
    signals = [result[name] for name in _JOINT_SIGNALS]
    for name, signal in zip(_JOINT_SIGNALS, signals, strict=True):
        if signal.ndim != 2 or signal.shape[0] != t.size:
            raise ConfigError(f"shape {signal.shape} is not ({t.size}, nv)", key=name)
    if not (math.isfinite(band) and band > 0.0):
        raise ConfigError(f"must be a positive angle in rad, got {band}", key="band")
    t0, last_dt = float(t[0]), float(t[-1] - t[-2])
    duration = float(t[-1] - t0) + last_dt
    after = transient_end(duration, after)
    sums = _Sums(signals[0].shape[1])
    for start in range(0, t.size, BLOCK):  # a block at a time: a long run's arrays may be
        stop = min(start + BLOCK, t.size)  # memory-mapped files (Result.load_stream)
        times = np.asarray(t[start : min(stop + 1, t.size)], dtype=float)
        dt = np.diff(times) if stop < t.size else np.append(np.diff(times), last_dt)
        if not np.all(dt > 0.0):
            raise ConfigError(f"needs at least two increasing ticks, got {t.size}", key="t")
        e, u, dphi = (np.asarray(x[start:stop], dtype=float) for x in signals)
        sums.add(start, times[: stop - start] - t0 > after - 0.5 * dt, dt, e, u, dphi, band)
    if not (after >= 0.0 and sums.steady_time > 0.0):
        raise ConfigError(f"{after} s is not within the run's {duration:.6g} s", key="after")
    return Metrics(
        rms=np.sqrt(sums.square / duration),  # eq. 61
        rms_norm=float(np.sqrt(sums.square.sum() / duration)),  # eq. 62
        rms_after=np.sqrt(sums.square_after / sums.steady_time),
        rms_norm_after=float(np.sqrt(sums.square_after.sum() / sums.steady_time)),
        settling_time=np.where(sums.entered >= 0, _time_of(t, sums.entered) - t0, np.inf),
        settling_time_stay=np.where(
            sums.last_outside >= 0, _time_of(t, sums.last_outside + 1) - t0, 0.0
        ),
        max_torque=sums.max_torque,
        max_torque_after=sums.max_torque_after,
        control_energy=float(sums.energy),
        max_motor_speed=sums.max_speed,
        duration=duration,
        band=float(band),
        after=float(after),
    )


#: Ticks per block of :func:`compute_metrics`.
BLOCK = 1 << 16


class _Sums:
    """Running sums and extremes of :func:`compute_metrics` over blocks of ticks."""

    def __init__(self, nv: int) -> None:
        self.square, self.square_after = np.zeros(nv), np.zeros(nv)
        self.steady_time = self.energy = 0.0
        self.max_torque, self.max_torque_after = np.zeros(nv), np.zeros(nv)
        self.max_speed = np.zeros(nv)
        self.entered = np.full(nv, -1)  # first tick inside the band, per joint
        self.last_outside = np.full(nv, -1)  # last tick outside it

    def add(self, start, steady, dt, e, u, dphi, band) -> None:
        """Ticks ``start .. start + len(dt)`` (``steady``: those in the after window)."""
        square = e**2
        self.square += dt @ square
        self.square_after += dt[steady] @ square[steady]
        self.steady_time += float(dt[steady].sum())
        self.energy += float(dt @ np.sum(u**2, axis=1))
        self.max_torque = np.maximum(self.max_torque, np.abs(u).max(axis=0))
        if steady.any():
            self.max_torque_after = np.maximum(
                self.max_torque_after, np.abs(u[steady]).max(axis=0)
            )
        self.max_speed = np.maximum(self.max_speed, np.abs(dphi).max(axis=0))
        inside = np.abs(e) <= band
        first = np.where(inside.any(axis=0), start + np.argmax(inside, axis=0), -1)
        self.entered = np.where(self.entered >= 0, self.entered, first)
        outside = ~inside
        last = start + len(dt) - 1 - np.argmax(outside[::-1], axis=0)
        self.last_outside = np.where(outside.any(axis=0), last, self.last_outside)


def _time_of(t: np.ndarray, ticks: np.ndarray) -> np.ndarray:
    """The times of the ``ticks`` (>= 0), s; ``inf`` for a tick past the last."""
    times = np.asarray(t[np.clip(ticks, 0, t.size - 1)], dtype=float)
    return np.where(ticks >= t.size, np.inf, times)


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
