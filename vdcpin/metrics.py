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
    t0, last_dt = float(t[0]), float(t[-1] - t[-2])
    stored = result.info.get("metrics")
    if stored is not None:  # a log of every k-th tick: the run computed them on every tick
        return _stored_metrics(stored, band, after)
    totals = MetricsAccumulator(
        signals[0].shape[1], t.size, float(t[-1] - t0) + last_dt, band=band, after=after
    )
    for start in range(0, t.size, BLOCK):  # a block at a time: a long run's arrays may be
        stop = min(start + BLOCK, t.size)  # memory-mapped files (Result.load_stream)
        times = np.asarray(t[start : min(stop + 1, t.size)], dtype=float)
        dt = np.diff(times) if stop < t.size else np.append(np.diff(times), last_dt)
        if not np.all(dt > 0.0):
            raise ConfigError(f"needs at least two increasing ticks, got {t.size}", key="t")
        e, u, dphi = (np.asarray(x[start:stop], dtype=float) for x in signals)
        totals.add(times[: stop - start], dt, e, u, dphi)
    return totals.metrics()


#: Ticks per block of :func:`compute_metrics`.
BLOCK = 1 << 16


class MetricsAccumulator:
    """:func:`compute_metrics` of a run handed in consecutive blocks of ticks: what a run
    that logs only every k-th tick computes on every tick as it goes.

    Args:
        nv: Joints.
        ticks: Ticks of the whole run.
        duration: :math:`T = \\sum_k \\Delta t_k`, s.
        band: As for :func:`compute_metrics`.
        after: As for :func:`compute_metrics`.
    """

    def __init__(
        self,
        nv: int,
        ticks: int,
        duration: float,
        *,
        band: float = 1.15e-3,
        after: float | None = None,
    ) -> None:
        if not (math.isfinite(band) and band > 0.0):
            raise ConfigError(f"must be a positive angle in rad, got {band}", key="band")
        self.band, self.ticks, self.duration = float(band), ticks, duration
        self.after = transient_end(duration, after)
        self.square, self.square_after = np.zeros(nv), np.zeros(nv)
        self.steady_time = self.energy = 0.0
        self.max_torque, self.max_torque_after = np.zeros(nv), np.zeros(nv)
        self.max_speed = np.zeros(nv)
        self.entered = np.full(nv, np.inf)  # time of the first tick inside the band
        self.last_outside = np.full(nv, -1)  # the last tick outside it, and the next time
        self.next_time = np.zeros(nv)
        self.count, self.t0 = 0, math.nan

    def add(
        self, t: np.ndarray, dt: np.ndarray, e: np.ndarray, u: np.ndarray, dphi: np.ndarray
    ) -> None:
        """The next ticks: times ``t`` and their ``dt`` (s), ``e``, ``u``, ``dphi`` rows."""
        if self.count == 0:
            self.t0 = float(t[0])
        steady = t - self.t0 > self.after - 0.5 * dt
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
        inside = np.abs(e) <= self.band
        first = np.where(inside.any(axis=0), t[np.argmax(inside, axis=0)], np.inf)
        self.entered = np.where(np.isfinite(self.entered), self.entered, first)
        outside = ~inside
        last = len(t) - 1 - np.argmax(outside[::-1], axis=0)
        moved = outside.any(axis=0)
        self.last_outside = np.where(moved, self.count + last, self.last_outside)
        self.next_time = np.where(moved, t[last] + dt[last], self.next_time)
        self.count += len(t)

    def metrics(self) -> Metrics:
        """The metrics of the ticks added (all ``ticks`` of the run)."""
        if not (self.after >= 0.0 and self.steady_time > 0.0):
            raise ConfigError(
                f"{self.after} s is not within the run's {self.duration:.6g} s", key="after"
            )
        settled = np.where(self.last_outside >= self.ticks - 1, np.inf, self.next_time)
        return Metrics(
            rms=np.sqrt(self.square / self.duration),  # eq. 61
            rms_norm=float(np.sqrt(self.square.sum() / self.duration)),  # eq. 62
            rms_after=np.sqrt(self.square_after / self.steady_time),
            rms_norm_after=float(np.sqrt(self.square_after.sum() / self.steady_time)),
            settling_time=self.entered - self.t0,
            settling_time_stay=np.where(self.last_outside >= 0, settled - self.t0, 0.0),
            max_torque=self.max_torque,
            max_torque_after=self.max_torque_after,
            control_energy=float(self.energy),
            max_motor_speed=self.max_speed,
            duration=self.duration,
            band=self.band,
            after=float(self.after),
        )


def _stored_metrics(stored: dict, band: float, after: float | None) -> Metrics:
    """The metrics a run computed on every tick, if asked with the ``band`` and ``after`` it
    used."""
    after = transient_end(stored["duration"], after)
    if band != stored["band"] or after != stored["after"]:
        raise ConfigError(
            f"this run logged every {stored['log_every']}th tick; its metrics were computed "
            f"as it ran, with band {stored['band']} rad and after {stored['after']} s: ask for "
            "those, or run it again with the ones wanted",
            key="band" if band != stored["band"] else "after",
        )
    values = {}
    for item in fields(Metrics):
        value = stored[item.name]
        array = np.array(value, dtype=float) if isinstance(value, list) else value
        values[item.name] = (
            np.where(np.isnan(array), np.inf, array)
            if isinstance(value, list)
            else (math.inf if value is None else value)
        )
    return Metrics(**values)


def _finite_or_none(value: float | np.ndarray) -> float | list[float | None] | None:
    if np.ndim(value) > 0:
        return [_finite_or_none(item) for item in value]
    value = float(value)
    return value if math.isfinite(value) else None


#: Why a run has no settling time (:func:`report_entry`).
STARTS_ON_REFERENCE = "the run starts on the reference (inside the band): nothing to settle"


def report_entry(result: Result, *, band: float = 1.15e-3, after: float | None = None) -> dict:
    """A run's entry in the JSON reports (RMS in rad, times in s, torques in N·m; ``after``
    as in :func:`compute_metrics`, the window's start recorded).

    A diverged run has ``"diverged": true`` with the time; its metrics are ``null``. A run
    that starts on the reference (every joint's error inside the band at the first tick) has
    no settling to measure: its ``settling_time`` is ``null``, with ``settling_time_reason``
    (:data:`STARTS_ON_REFERENCE`); per joint, ``null`` is a joint that never enters the band.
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
    computed = compute_metrics(result, band=band, after=after)
    metrics = computed.to_dict()
    settling = {"settling_time": metrics["settling_time"]}
    if not np.any(computed.settling_time):  # every joint inside the band at the first tick
        settling = {"settling_time": None, "settling_time_reason": STARTS_ON_REFERENCE}
    return {
        "rms": metrics["rms"],
        "rms_norm": metrics["rms_norm"],
        **settling,
        "settling_time_stay": metrics["settling_time_stay"],
        "max_torque": metrics["max_torque"],
        "max_torque_after": metrics["max_torque_after"],
        "rms_after": metrics["rms_after"],
        "after": metrics["after"],
        "control_energy": metrics["control_energy"],
        "max_motor_speed": metrics["max_motor_speed"],
        "diverged": False,
    }
