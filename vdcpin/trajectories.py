"""Desired joint trajectories and the reference a controller tracks at one instant."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import ClassVar, Protocol

import numpy as np
import pinocchio as pin

from .exceptions import ConfigError
from .robot import Robot


@dataclass(frozen=True)
class Reference:
    """Desired joint motion at one instant and its time derivatives up to the fourth.

    VDC for flexible joints needs :math:`q_d \\in C^3` (paper section 3.1); its model-based
    derivatives of :math:`\\tau_r` also use the fourth derivative.

    Attributes:
        q: Desired position :math:`q_d`, rad (m); joint coordinates, size ``nv``.
        dq: :math:`\\dot q_d`, rad/s.
        ddq: :math:`\\ddot q_d`, rad/s².
        dddq: :math:`q_d^{(3)}`, rad/s³.
        ddddq: :math:`q_d^{(4)}`, rad/s⁴.
    """

    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    dddq: np.ndarray
    ddddq: np.ndarray

    @classmethod
    def of(
        cls, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray, dddq: np.ndarray, ddddq: np.ndarray
    ) -> Reference:
        """A reference from its fields, without the frozen dataclass's per-field
        ``object.__setattr__`` (what a simulation does at every tick)."""
        reference = object.__new__(cls)
        reference.__dict__.update(q=q, dq=dq, ddq=ddq, dddq=dddq, ddddq=ddddq)
        return reference


_DERIVATIVES = ("q", "dq", "ddq", "dddq", "ddddq")  # the fields of Reference


class Trajectory(Protocol):
    """Desired motion: the reference at any instant."""

    def __call__(self, t: float) -> Reference:
        """The reference at time ``t`` (s)."""


def sample_references(trajectory: Trajectory, times: np.ndarray) -> Reference:
    """The references at many instants at once, each field of shape ``(len(times), nv)``.

    A trajectory with a ``sample(times)`` method evaluates them in one vectorised call (what a
    simulation needs for its every tick; every trajectory of this module has one); any other
    is called at each instant.

    Args:
        trajectory: The desired motion.
        times: Instants, s, shape ``(N,)``.
    """
    times = np.asarray(times, dtype=float)
    sample = getattr(trajectory, "sample", None)
    if sample is not None:
        return sample(times)
    rows = [trajectory(t) for t in times.tolist()]
    return Reference(
        *(np.array([getattr(row, name) for row in rows], dtype=float) for name in _DERIVATIVES)
    )


@dataclass(frozen=True)
class Sinusoid:
    """Per-joint sinusoids :math:`q_d = c + a \\sin(2\\pi f t + p)`.

    Attributes:
        offset: :math:`c`, rad (m), size ``nv``.
        amplitude: :math:`a`, rad (m).
        frequency: :math:`f`, Hz.
        phase: :math:`p`, rad.
    """

    offset: np.ndarray
    amplitude: np.ndarray
    frequency: np.ndarray
    phase: np.ndarray

    def __post_init__(self) -> None:
        shapes = {}
        for item in fields(self):
            value = np.asarray(getattr(self, item.name), dtype=float)
            bad = np.flatnonzero(~np.isfinite(value))
            if bad.size:
                raise ConfigError(
                    f"entry {int(bad[0])} is {value.flat[bad[0]]}, not a finite number",
                    key=item.name,
                )
            object.__setattr__(self, item.name, value)
            shapes[item.name] = value.shape
        common: tuple[int, ...] = ()
        for name, shape in shapes.items():  # the first field that does not fit the ones before
            try:
                common = np.broadcast_shapes(common, shape)
            except ValueError:
                detail = ", ".join(f"{n} {s}" for n, s in shapes.items())
                raise ConfigError(f"the shapes do not match: {detail}", key=name) from None

    def __call__(self, t: float | np.ndarray) -> Reference:
        """The reference at time ``t`` (s); a column of times ``(N, 1)`` gives rows ``(N, nv)``."""
        w = 2.0 * math.pi * self.frequency
        angle = w * t + self.phase
        s, c = self.amplitude * np.sin(angle), self.amplitude * np.cos(angle)
        return Reference(self.offset + s, w * c, -(w**2) * s, -(w**3) * c, w**4 * s)

    def sample(self, times: np.ndarray) -> Reference:
        """The references at the instants ``times`` (s, shape ``(N,)``), fields ``(N, nv)``."""
        return self(np.asarray(times, dtype=float)[:, None])


def paper_trajectory(nv: int = 2) -> Sinusoid:
    """The paper's eq. (59): :math:`q_{d,i}(t) = (\\sin(2\\pi t) + 0.088) / (2\\pi)` rad.

    Args:
        nv: Number of joints (the paper has two), each with the same desired motion.
    """
    ones = np.ones(nv)
    return Sinusoid(
        offset=0.088 / (2.0 * math.pi) * ones,
        amplitude=ones / (2.0 * math.pi),
        frequency=ones,
        phase=np.zeros(nv),
    )


# Smoothsteps p(s) on [0, 1], p(0) = 0, p(1) = 1, coefficients of s^0, s^1, ...
# Quintic: p' = 30 s² (1 - s)²; nonic: p' = 630 s⁴ (1 - s)⁴.
_QUINTIC = np.array([0.0, 0.0, 0.0, 10.0, -15.0, 6.0])
_NONIC = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 126.0, -420.0, 540.0, -315.0, 70.0])
_NONIC_PEAK_SLOPE = 630.0 / 256.0  # max p' = p'(1/2)


def _derivative_table(coefficients: np.ndarray) -> np.ndarray:
    """Rows: the coefficients of :math:`p, p', ..., p^{(4)}` (zero-padded)."""
    table = np.zeros((5, coefficients.size))
    for n in range(5):
        derivative = np.polynomial.polynomial.polyder(coefficients, n)
        table[n, : derivative.size] = derivative
    return table


def _smoothstep(table: np.ndarray, s: np.ndarray) -> np.ndarray:
    """:math:`p(s)` and :math:`p^{(n)}(s)`, n = 1..4, shape ``(5, N)`` for ``s`` of shape
    ``(N,)``; :math:`p = 0` for s ≤ 0, 1 for s ≥ 1 (``table`` from :func:`_derivative_table`)."""
    clipped = np.clip(s, 0.0, 1.0)
    values = np.polynomial.polynomial.polyval(clipped, table.T)  # Horner, every row at once
    outside = (s <= 0.0) | (s >= 1.0)
    values[1:, outside] = 0.0
    values[0, s <= 0.0], values[0, s >= 1.0] = 0.0, 1.0
    return values


_QUINTIC_TABLE, _NONIC_TABLE = _derivative_table(_QUINTIC), _derivative_table(_NONIC)


@dataclass(frozen=True)
class _PolynomialMove:
    """:math:`q_d(t) = q_0 + (q_1 - q_0)\\, p((t - t_0) / T)`, constant outside the move."""

    q_start: np.ndarray
    q_goal: np.ndarray
    t_start: float
    duration: float
    _shape: ClassVar[np.ndarray]

    def __post_init__(self) -> None:
        q_start = np.atleast_1d(np.asarray(self.q_start, dtype=float))
        q_goal = np.atleast_1d(np.asarray(self.q_goal, dtype=float))
        if q_goal.shape != q_start.shape:
            raise ConfigError(
                f"size {q_goal.size} differs from q_start's ({q_start.size})", key="q_goal"
            )
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            raise ConfigError(f"must be a positive time in s, got {self.duration}", key="duration")
        object.__setattr__(self, "q_start", q_start)
        object.__setattr__(self, "q_goal", q_goal)

    def __call__(self, t: float) -> Reference:
        """The reference at time ``t`` (s)."""
        return _row(self.sample(np.array([t], dtype=float)))

    def sample(self, times: np.ndarray) -> Reference:
        """The references at the instants ``times`` (s, shape ``(N,)``), fields ``(N, nv)``."""
        s = (np.asarray(times, dtype=float) - self.t_start) / self.duration
        p = _smoothstep(self._shape, s)[:, :, None]
        delta = self.q_goal - self.q_start
        rates = [delta * p[n] / self.duration**n for n in range(1, 5)]
        return Reference(self.q_start + delta * p[0], *rates)


@dataclass(frozen=True)
class QuinticMove(_PolynomialMove):
    """Point-to-point move :math:`q_d = q_0 + (q_1 - q_0)(10 s^3 - 15 s^4 + 6 s^5)`.

    :math:`s = (t - t_0) / T` clipped to [0, 1]: at rest at ``q_start`` before ``t_start``
    and at ``q_goal`` after ``t_start + duration``, zero velocity and acceleration at both ends.
    The jerk jumps from 0 to :math:`60 (q_1 - q_0) / T^3` at the start (and back at the end):
    :math:`q_d \\in C^2` only, not the :math:`C^3` VDC assumes; use :class:`NonicMove` then.

    Attributes:
        q_start: :math:`q_0`, rad (m), joint coordinates.
        q_goal: :math:`q_1`, rad (m).
        t_start: :math:`t_0`, s.
        duration: :math:`T`, s.
    """

    _shape: ClassVar[np.ndarray] = _QUINTIC_TABLE


@dataclass(frozen=True)
class NonicMove(_PolynomialMove):
    """Point-to-point move :math:`q_d = q_0 + (q_1 - q_0)\\, p(s)`, 9th-degree, :math:`C^4`.

    :math:`p(s) = 126 s^5 - 420 s^6 + 540 s^7 - 315 s^8 + 70 s^9`, :math:`p'(s) = 630 s^4
    (1 - s)^4`, :math:`s = (t - t_0) / T` clipped to [0, 1]: velocity, acceleration, jerk and
    snap are zero at both ends, so :math:`q_d` and its four derivatives are continuous (the
    fifth jumps). Peak speed :math:`(630/256) |q_1 - q_0| / T`.

    Attributes:
        q_start: :math:`q_0`, rad (m), joint coordinates.
        q_goal: :math:`q_1`, rad (m).
        t_start: :math:`t_0`, s.
        duration: :math:`T`, s.
    """

    _shape: ClassVar[np.ndarray] = _NONIC_TABLE


@dataclass(frozen=True)
class Excitation:
    """Sums of sinusoids around a start posture, faded in and out by a :math:`C^4` window.

    .. math::

        q_d(t) = c + w(t) \\sum_k a_k \\sin(2\\pi f_k t + \\psi_k), \\qquad
        w(t) = p(t / T_r)\\, p((D - t) / T_r)

    with :math:`p` the nonic smoothstep of :class:`NonicMove`, so :math:`w` and its first four
    derivatives vanish at :math:`t = 0` and :math:`t = D`: the motion starts and ends at rest at
    :math:`c`, and :math:`q_d = c` outside :math:`[0, D]`. Since :math:`0 \\le w \\le 1`,
    :math:`|q_d - c| \\le \\sum_k |a_k|`. The fade-in :math:`T_r` is a time, whatever
    :math:`D`: for :math:`D \\ge 2 T_r` the window is 1 in :math:`[T_r, D - T_r]`; a shorter
    run never reaches the full amplitude, and its motion is no faster than a long run's
    fade-in (:math:`|\\dot w| \\le \\max |p'| / T_r` either way, the two factors' slopes being
    of opposite signs).

    Attributes:
        start: :math:`c`, rad (m), joint coordinates, size ``nv``: where a simulation starts.
        amplitude: :math:`a_k`, rad (m), shape (``nv``, K).
        frequency: :math:`f_k`, Hz, shape (``nv``, K).
        phase: :math:`\\psi_k`, rad, shape (``nv``, K).
        duration: :math:`D`, s.
        ramp: :math:`T_r`, s, the fade-in and the fade-out.
    """

    start: np.ndarray
    amplitude: np.ndarray
    frequency: np.ndarray
    phase: np.ndarray
    duration: float
    ramp: float

    def __post_init__(self) -> None:
        # the components, checked and built once rather than at every instant
        wave = Sinusoid(0.0, self.amplitude, self.frequency, self.phase)
        object.__setattr__(self, "_components", wave)

    def __call__(self, t: float) -> Reference:
        """The reference at time ``t`` (s)."""
        return _row(self.sample(np.array([t], dtype=float)))

    def sample(self, times: np.ndarray) -> Reference:
        """The references at the instants ``times`` (s, shape ``(N,)``), fields ``(N, nv)``."""
        t = np.asarray(times, dtype=float)
        components = self._components(t[:, None, None])  # (N, nv, K)
        wave = [getattr(components, name).sum(axis=2) for name in _DERIVATIVES]
        scale = (1.0 / self.ramp) ** np.arange(5)[:, None]
        fade_in = _smoothstep(_NONIC_TABLE, t / self.ramp) * scale
        fade_out = _smoothstep(_NONIC_TABLE, (self.duration - t) / self.ramp) * scale
        fade_out[1::2] *= -1.0  # d/dt of p((D - t) / T_r)
        window = np.array(_leibniz(fade_in, fade_out))[:, :, None]
        motion = _leibniz(window, wave)
        return Reference(self.start + motion[0], *motion[1:])


def _leibniz(f: np.ndarray, g: np.ndarray) -> list[np.ndarray]:
    """:math:`(f g)^{(n)} = \\sum_j \\binom{n}{j} f^{(j)} g^{(n - j)}`, n = 0..4, from the
    derivatives of ``f`` and ``g`` (first axis: the order)."""
    return [sum(math.comb(n, j) * f[j] * g[n - j] for j in range(n + 1)) for n in range(5)]


def _row(references: Reference) -> Reference:
    """The first instant of sampled references."""
    return Reference(*(getattr(references, name)[0] for name in _DERIVATIVES))


def joint_limits(model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """Position limits in joint coordinates :math:`\\theta` (``q = integrate(neutral, θ)``).

    Returns:
        Lower and upper limits, rad (m), size ``nv``: the URDF's limits minus the neutral
        value for revolute and prismatic joints, :math:`\\mp\\infty` for continuous joints
        (``nq != nv``), joints without finite limits and joints whose two limits are equal
        (URDF exporters write ``lower="0" upper="0"`` for a joint whose limits were never
        set).
    """
    lower, upper = np.full(model.nv, -np.inf), np.full(model.nv, np.inf)
    neutral = pin.neutral(model)
    for joint in model.joints[1:]:
        if joint.nq != joint.nv:
            continue
        q = slice(joint.idx_q, joint.idx_q + joint.nq)
        v = slice(joint.idx_v, joint.idx_v + joint.nv)
        lower[v] = model.lowerPositionLimit[q] - neutral[q]
        upper[v] = model.upperPositionLimit[q] - neutral[q]
    with np.errstate(over="ignore"):  # ±max double: no limit
        unlimited = ~np.isfinite(upper - lower) | (upper == lower)  # or 0 / 0
    lower[unlimited], upper[unlimited] = -np.inf, np.inf
    return lower, upper


def default_excitation(
    robot: Robot,
    *,
    duration: float = 10.0,
    amplitude_fraction: float = 0.5,
    margin: float = 0.05,
    frequency: float = 0.2,
    ramp: float = 2.0,
    max_half_range: float = math.pi,
    components: int = 3,
) -> Excitation:
    """An :class:`Excitation` of every joint of any robot, inside its URDF limits.

    Joint :math:`i` (0-based, of ``nv``) starts at :math:`c_i`, the neutral posture moved into
    the middle half of its range :math:`[l_i, h_i]`: :math:`c_i = \\mathrm{clip}(0,\\ l_i +
    r_i/4,\\ h_i - r_i/4)`, :math:`r_i = h_i - l_i` (:math:`c_i = 0` without limits). Its
    room is :math:`\\rho_i = \\min(c_i - l_i - m r_i,\\ h_i - m r_i - c_i,\\ \\rho_{max})`,
    :math:`m` the ``margin`` (:math:`\\rho_i = \\rho_{max}` for a continuous or unlimited
    joint), and its amplitude :math:`A_i = \\alpha \\rho_i`, so :math:`q_{d,i}` stays in
    :math:`[l_i + m r_i,\\ h_i - m r_i]`. Component :math:`k = 1..K`: amplitude :math:`a_{ik}
    = A_i (1/k) / \\sum_j (1/j)`, frequency :math:`f_{ik} = f k (1 + i / (2 n_v))` (distinct
    across joints and components), Schroeder phase :math:`\\psi_k = -\\pi k (k - 1) / K`.
    Where the URDF gives a speed limit :math:`\\bar v_i > 0`, :math:`A_i` is also reduced to
    keep the bound :math:`|\\dot q_{d,i}| \\le A_i (2.461 / T_r + 2\\pi f (1 + i/(2 n_v)) K /
    \\sum_j (1/j))` within :math:`(1 - 2m) \\bar v_i`.

    Args:
        robot: The robot; its ``model``'s position and velocity limits are used.
        duration: :math:`D`, s: the motion fades in over ``[0, ramp]``, out over
            ``[D - ramp, D]``, and rests at the start posture outside ``[0, D]``.
        amplitude_fraction: :math:`\\alpha \\in (0, 1]`, share of the room used.
        margin: :math:`m \\in [0, 1/4)`, share of each limit's range kept free at both ends.
        frequency: :math:`f`, fundamental frequency, Hz.
        ramp: :math:`T_r > 0`, fade-in and fade-out time, s, whatever the duration (a run
            shorter than :math:`2 T_r` fades out before it is fully in).
        max_half_range: :math:`\\rho_{max}`, rad (m): the room of a continuous joint, and the
            cap on any joint's.
        components: :math:`K`, sinusoids per joint.

    Returns:
        The excitation; its ``start`` is :math:`q_d(0)`, at rest.
    """
    _check_positive("duration", duration)
    _check_positive("frequency", frequency)
    _check_positive("max_half_range", max_half_range)
    if not 0.0 < amplitude_fraction <= 1.0:
        raise ConfigError(f"must be in (0, 1], got {amplitude_fraction}", key="amplitude_fraction")
    if not 0.0 <= margin < 0.25:
        raise ConfigError(f"must be in [0, 0.25), got {margin}", key="margin")
    _check_positive("ramp", ramp)
    if components < 1:
        raise ConfigError(f"must be at least 1, got {components}", key="components")
    model, nv = robot.model, robot.nv
    lower, upper = joint_limits(model)
    for name, low, high in zip(robot.joint_names, lower, upper, strict=True):
        if not low < high:
            raise ConfigError(
                f"lower limit {low} is above the upper limit {high}", joint=name, key="limit"
            )
    limited = np.isfinite(upper - lower)
    span = np.where(limited, upper - lower, 0.0)
    start = np.where(limited, np.clip(0.0, lower + span / 4, upper - span / 4), 0.0)
    room = np.minimum(start - lower - margin * span, upper - margin * span - start)
    amplitude = amplitude_fraction * np.minimum(room, max_half_range)
    k = np.arange(1, components + 1)
    spread = 1.0 + np.arange(nv) / (2.0 * nv)
    speed_per_amplitude = _NONIC_PEAK_SLOPE / ramp + 2 * math.pi * frequency * spread * (
        components / np.sum(1.0 / k)
    )
    speed_limit = np.asarray(model.velocityLimit, dtype=float)
    capped = np.isfinite(speed_limit) & (speed_limit > 0.0)
    speed_cap = (1.0 - 2.0 * margin) * np.where(capped, speed_limit, np.inf)
    amplitude = np.minimum(amplitude, speed_cap / speed_per_amplitude)
    return Excitation(
        start=start,
        amplitude=amplitude[:, None] * (1.0 / k) / np.sum(1.0 / k),
        frequency=frequency * spread[:, None] * k,
        phase=np.broadcast_to(-math.pi * k * (k - 1) / components, (nv, components)).copy(),
        duration=float(duration),
        ramp=float(ramp),
    )


def _check_positive(key: str, value: float) -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise ConfigError(f"must be positive and finite, got {value}", key=key)
