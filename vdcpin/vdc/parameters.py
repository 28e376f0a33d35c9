r"""Dynamic parameters of the links and the bounds of their adaptive estimates.

Each link has Pinocchio's ten dynamic parameters (see :mod:`vdcpin.vdc.spatial`):
:math:`\theta = [m, m c, I_{xx}, I_{xy}, I_{yy}, I_{xz}, I_{yz}, I_{zz}]` with the rotational
inertia about the link frame's origin (kg, kg·m, kg·m²).

Bounds of the P function (eq. 10). The paper lets each estimate range over 60 % to 180 % of
its true value: :math:`[0.6\,\theta, 1.8\,\theta]`, or :math:`[1.8\,\theta, 0.6\,\theta]` when
:math:`\theta < 0`. That interval is empty for a parameter whose nominal value is zero (a
centre of mass on an axis, a vanishing product of inertia) and needlessly narrow for tiny ones,
so vdcpin widens it to at least :math:`\theta \pm b`, with a band :math:`b` scaled to the link:

- mass: :math:`b = 0` (the relative interval only; a massless link keeps its zero parameters);
- first moments :math:`m c`: :math:`b = \beta\, m L` with :math:`L = \sqrt{\lambda_{max}(I_o) / m}`
  the link's radius of gyration about its frame origin (:math:`L \ge |c|`);
- rotational inertia: :math:`b = \beta\, \lambda_{max}(I_o)`, the largest principal inertia;

with :math:`\beta` = ``zero_band`` (default 0.1). Parameters with :math:`|\theta| \ge 2.5\, b`
get exactly the paper's interval.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..exceptions import ConfigError
from .spatial import NUM_PARAMETERS


def nominal_parameters(model: pin.Model) -> np.ndarray:
    """Dynamic parameters of the links of ``model``, from ``model.inertias``.

    Args:
        model: Pinocchio model; link ``k`` is the body of joint ``k + 1``.

    Returns:
        Array of shape ``(njoints - 1, 10)``, Pinocchio's order.
    """
    return np.array(
        [model.inertias[j].toDynamicParameters() for j in range(1, model.njoints)], dtype=float
    ).reshape(-1, NUM_PARAMETERS)


def parameter_bands(theta: np.ndarray, zero_band: float = 0.1) -> np.ndarray:
    r"""Absolute band :math:`b` of each parameter (see the module docstring).

    Args:
        theta: Dynamic parameters, shape ``(n, 10)``.
        zero_band: Fraction :math:`\beta` of the link's scale.

    Returns:
        Bands, shape ``(n, 10)``, in the parameters' units.
    """
    theta = np.asarray(theta, dtype=float)
    bands = np.zeros_like(theta)
    for k, row in enumerate(theta):
        inertia = pin.Inertia.FromDynamicParameters(row)
        rotational = inertia.inertia + inertia.mass * (
            inertia.lever @ inertia.lever * np.eye(3) - np.outer(inertia.lever, inertia.lever)
        )
        largest = max(float(np.linalg.eigvalsh(rotational)[-1]), 0.0)
        mass = max(float(row[0]), 0.0)
        bands[k, 1:4] = zero_band * np.sqrt(mass * largest)  # β m L, L = sqrt(λ_max / m)
        bands[k, 4:] = zero_band * largest
    return bands


def parameter_bounds(
    theta: np.ndarray,
    *,
    lower_ratio: float = 0.6,
    upper_ratio: float = 1.8,
    zero_band: float = 0.1,
) -> tuple[np.ndarray, np.ndarray]:
    r"""Bounds :math:`[\theta^-, \theta^+]` of the adaptive estimates (see the module docstring).

    Args:
        theta: Nominal dynamic parameters, shape ``(n, 10)``.
        lower_ratio: Lower end of the relative interval (paper: 0.6).
        upper_ratio: Upper end of the relative interval (paper: 1.8).
        zero_band: Fraction :math:`\beta` of the link's scale that the interval covers at least
            on each side of the nominal value.

    Returns:
        ``(lower, upper)``, each of shape ``(n, 10)``, with ``lower <= theta <= upper``.
    """
    if not 0.0 <= lower_ratio <= 1.0 <= upper_ratio:
        raise ConfigError(
            f"parameter bound ratios need 0 <= lower <= 1 <= upper, got {lower_ratio}, "
            f"{upper_ratio}"
        )
    if not zero_band >= 0.0:
        raise ConfigError(f"zero_band must be >= 0, got {zero_band}")
    theta = np.asarray(theta, dtype=float)
    a = lower_ratio * theta
    b = upper_ratio * theta
    band = parameter_bands(theta, zero_band)
    lower = np.minimum(np.minimum(a, b), theta - band)
    upper = np.maximum(np.maximum(a, b), theta + band)
    return lower, upper
