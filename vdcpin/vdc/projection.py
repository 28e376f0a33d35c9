r"""Zhu's P function: an integral that stops at its bounds.

VDC updates its parameter estimates (paper eq. 10) and the bounded integral term of the
flexible-joint law (eq. 21) with the same operator. For each component,

.. math::

    \hat\theta(t) = \hat\theta(0) + \int_0^t \rho\, \kappa\, s \,\mathrm{d}t,
    \qquad
    \kappa = \begin{cases}
        0 & \text{if } \hat\theta \le \theta^- \text{ and } s \le 0, \\
        0 & \text{if } \hat\theta \ge \theta^+ \text{ and } s \ge 0, \\
        1 & \text{otherwise,}
    \end{cases}

with :math:`s` the driving signal, :math:`\rho \ge 0` the rate and
:math:`[\theta^-, \theta^+]` the bounds. The stability proofs only need
:math:`(\theta - \hat\theta)(s - \dot{\hat\theta}/\rho) \le 0` for any true value inside the
bounds, which this gate gives.

In discrete time (one step of length ``dt``) the rate is evaluated at the start of the step
(explicit Euler) and the result clamped to the bounds, so the estimate never leaves them; inside
the bounds the update is exactly the Euler sum of :math:`\rho s\,\mathrm{d}t`.

The functions below are broadcasting NumPy ufuncs compiled from the scalar P function of
:mod:`vdcpin.vdc.kernels`, which the controller tick runs per estimate.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..exceptions import ConfigError
from . import kernels


def projection_gate(
    value: np.ndarray, s: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> np.ndarray:
    r"""The gate :math:`\kappa \in \{0, 1\}` of the P function, elementwise.

    Args:
        value: Current estimates :math:`\hat\theta`.
        s: Driving signals.
        lower: Lower bounds :math:`\theta^-`.
        upper: Upper bounds :math:`\theta^+`.

    Returns:
        ``0.0`` where the estimate sits on a bound and ``s`` pushes it out, ``1.0`` elsewhere.
    """
    return kernels.gate_ufunc(value, s, lower, upper)


def projected_rate(
    value: np.ndarray, s: np.ndarray, rate: ArrayLike, lower: np.ndarray, upper: np.ndarray
) -> np.ndarray:
    r"""Time derivative :math:`\dot{\hat\theta} = \rho \kappa s` of the P function (eq. 10).

    Args:
        value: Current estimates :math:`\hat\theta`.
        s: Driving signals.
        rate: Rates :math:`\rho \ge 0` (scalar or same shape).
        lower: Lower bounds :math:`\theta^-`.
        upper: Upper bounds :math:`\theta^+`.

    Returns:
        The rate of the estimates, per second.
    """
    return kernels.projected_rate_ufunc(value, s, rate, lower, upper)


def projected_step(
    value: np.ndarray,
    s: np.ndarray,
    rate: ArrayLike,
    lower: np.ndarray,
    upper: np.ndarray,
    dt: float,
    out: np.ndarray | None = None,
) -> np.ndarray:
    r"""One explicit step of the P function, clamped to the bounds.

    .. math::

        \hat\theta_{k+1} = \mathrm{clip}(\hat\theta_k + \rho\, \kappa_k\, s_k\, \Delta t,
        \theta^-, \theta^+)

    Args:
        value: Current estimates, inside ``[lower, upper]``.
        s: Driving signals over the step.
        rate: Rates :math:`\rho \ge 0`.
        lower: Lower bounds.
        upper: Upper bounds.
        dt: Step length, s.
        out: Where to write the result (may be ``value`` itself); a new array if ``None``.

    Returns:
        The updated estimates.
    """
    if out is None:
        return kernels.projected_step_ufunc(value, s, rate, lower, upper, dt)
    return kernels.projected_step_ufunc(value, s, rate, lower, upper, dt, out=out)


def check_bounds(
    lower: np.ndarray, upper: np.ndarray, value: np.ndarray | None = None, *, name: str = "value"
) -> None:
    """Raise :class:`vdcpin.ConfigError` unless ``lower <= value <= upper`` everywhere.

    Infinite bounds are allowed (``-inf``, ``inf``: a side without projection); NaN is not.

    Args:
        lower: Lower bounds.
        upper: Upper bounds.
        value: Initial values to check, if any.
        name: What the values are, for the message.
    """
    lower, upper = np.broadcast_arrays(np.atleast_1d(lower), np.atleast_1d(upper))
    if np.isnan(lower).any() or np.isnan(upper).any():
        raise ConfigError(f"bounds of {name} must be numbers (infinite ones are allowed)")
    bad = np.argwhere(lower > upper)
    if bad.size:
        where = tuple(bad[0])
        raise ConfigError(
            f"lower bound of {name} above its upper bound at index {where}: "
            f"{lower[where]:.6g} > {upper[where]:.6g}"
        )
    if value is not None:
        value = np.broadcast_to(np.atleast_1d(value), lower.shape)
        bad = np.argwhere((value < lower) | (value > upper) | ~np.isfinite(value))
        if bad.size:
            where = tuple(bad[0])
            raise ConfigError(
                f"{name} at index {where} is {value[where]:.6g}, outside its bounds "
                f"[{lower[where]:.6g}, {upper[where]:.6g}]"
            )


class ProjectedIntegrator:
    r"""State of a P function: an integral of :math:`\rho s` that stops at its bounds.

    Used for the bounded integral term :math:`t_s` of the flexible-joint law (eq. 21, with
    :math:`s = \dot q_r - \dot q`, :math:`\rho = k_I`) and by
    :class:`vdcpin.vdc.RigidLinkChain` for the parameter estimates (eq. 10).

    Args:
        lower: Lower bounds :math:`\theta^-` (scalar or array).
        upper: Upper bounds :math:`\theta^+`, same shape or broadcastable.
        rate: Rates :math:`\rho \ge 0`, broadcastable.
        initial: Initial value, inside the bounds; zero (clamped to the bounds) if ``None``.

    Attributes:
        value: Current value, an array of the broadcast shape.
        initial: Value restored by :meth:`reset`.
        lower: Lower bounds.
        upper: Upper bounds.
        rate: Rates.
    """

    def __init__(
        self,
        lower: ArrayLike,
        upper: ArrayLike,
        rate: ArrayLike,
        initial: ArrayLike | None = None,
    ) -> None:
        lower_, upper_, rate_ = np.broadcast_arrays(
            np.asarray(lower, dtype=float),
            np.asarray(upper, dtype=float),
            np.asarray(rate, dtype=float),
        )
        self.lower = lower_.copy()
        self.upper = upper_.copy()
        self.rate = rate_.copy()
        if np.any(self.rate < 0.0) or not np.all(np.isfinite(self.rate)):
            raise ConfigError(f"P-function rates must be finite and >= 0, got {self.rate}")
        check_bounds(self.lower, self.upper, name="P-function value")
        if initial is None:
            start = np.array(np.clip(np.zeros_like(self.lower), self.lower, self.upper))
        else:
            start = np.broadcast_to(np.asarray(initial, dtype=float), self.lower.shape).copy()
        check_bounds(self.lower, self.upper, start, name="P-function initial value")
        self.initial = start
        self._value = start.copy()

    @property
    def value(self) -> np.ndarray:
        """Current value (read-only attribute: it is updated in place, so kernels may hold its
        address; :meth:`reset` sets it)."""
        return self._value

    def rate_of_change(self, s: ArrayLike) -> np.ndarray:
        r"""Time derivative :math:`\rho \kappa s` at the current value, per second.

        Args:
            s: Driving signal.

        Returns:
            The rate, without changing the state.
        """
        return projected_rate(
            self.value, np.asarray(s, dtype=float), self.rate, self.lower, self.upper
        )

    def step(self, s: ArrayLike, dt: float) -> np.ndarray:
        """Integrate over one step of length ``dt`` with ``s`` held (see :func:`projected_step`).

        Args:
            s: Driving signal over the step.
            dt: Step length, s (>= 0).

        Returns:
            The updated value (the attribute itself, not a copy).
        """
        if not dt >= 0.0:
            raise ConfigError(f"time step must be >= 0 s, got {dt}")
        projected_step(
            self.value,
            np.asarray(s, dtype=float),
            self.rate,
            self.lower,
            self.upper,
            dt,
            out=self.value,
        )
        return self.value

    def reset(self, value: ArrayLike | None = None) -> None:
        """Restore the initial value, or set ``value`` (which must lie inside the bounds).

        Args:
            value: New value; :attr:`initial` if ``None``.
        """
        if value is None:
            self.value[...] = self.initial
            return
        new = np.broadcast_to(np.asarray(value, dtype=float), self.lower.shape)
        check_bounds(self.lower, self.upper, new, name="P-function value")
        self.value[...] = new
