"""Consistency of a filter: normalised estimation error squared (NEES) and its chi-square band."""

from __future__ import annotations

import math

import numpy as np


def nees(error: np.ndarray, P: np.ndarray) -> float:
    """Normalised estimation error squared :math:`e^T P^{-1} e` (1 per state dimension on average).

    Args:
        error: True state minus estimate.
        P: The filter's covariance of that error.
    """
    return float(error @ np.linalg.solve(P, error))


def chi2_quantile(p: float, dof: int) -> float:
    """Quantile of the chi-square distribution (Wilson-Hilferty, accurate to ~1e-3 for dof ≥ 10).

    Args:
        p: Probability, in (0, 1).
        dof: Degrees of freedom.
    """
    z = math.sqrt(2.0) * _erfinv(2.0 * p - 1.0)
    c = 2.0 / (9.0 * dof)
    return dof * (1.0 - c + z * math.sqrt(c)) ** 3


def nees_band(dim: int, runs: int, probability: float = 0.95) -> tuple[float, float]:
    """Two-sided band of the NEES averaged over ``runs`` independent runs.

    ``runs`` times the average is chi-square with ``runs * dim`` degrees of freedom.

    Args:
        dim: Size of the state.
        runs: Number of independent runs averaged.
        probability: Probability mass inside the band.
    """
    dof = dim * runs
    tail = (1.0 - probability) / 2.0
    return chi2_quantile(tail, dof) / runs, chi2_quantile(1.0 - tail, dof) / runs


def _erfinv(y: float) -> float:
    """Inverse error function by Newton's method on ``math.erf``."""
    x = 0.0
    for _ in range(60):
        step = (math.erf(x) - y) / (2.0 / math.sqrt(math.pi) * math.exp(-x * x))
        x -= step
        if abs(step) < 1e-15:
            break
    return x
