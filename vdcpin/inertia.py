"""Whether a mass and a rotational inertia are those of a body (URDF ``<inertial>`` elements,
the sidecar's ``links`` section)."""

from __future__ import annotations

import math

import numpy as np

#: Relative slack of the inertia checks (of the sum of the principal moments), for inertias
#: rounded when they were written out.
TOLERANCE = 1e-6


def inertia_problem(mass: float, inertia: np.ndarray) -> str | None:
    """What makes ``mass`` and ``inertia`` no body's, or ``None`` if they are a body's.

    A body's mass is finite and not negative; its inertia is finite, its principal moments
    are not negative and each is at most the sum of the other two (the triangle inequality);
    without mass it has no inertia. Zero mass with zero inertia (a massless link) and a mass
    with zero inertia (a point mass) are bodies.

    Args:
        mass: kg.
        inertia: The symmetric 3×3 rotational inertia about the centre of mass, kg·m².
    """
    if not (math.isfinite(mass) and mass >= 0.0):
        return f"mass {mass:g} kg: a mass must be finite and not negative"
    if not np.all(np.isfinite(inertia)):
        return "inertia is not finite"
    moments = np.linalg.eigvalsh(inertia)
    slack = TOLERANCE * float(np.abs(moments).sum())
    text = ", ".join(f"{m:.6g}" for m in moments)
    if moments.min() < -slack:
        return f"inertia has a negative principal moment ({text} kg·m²): no body has one"
    if 2.0 * moments.max() > moments.sum() + slack:
        return (
            f"inertia breaks the triangle inequality (principal moments {text} kg·m²: each "
            "must be at most the sum of the other two)"
        )
    if mass == 0.0 and moments.max() > 0.0:
        return (
            "mass 0 with a non-zero inertia: give the link its mass, or zero inertia for a "
            "massless link"
        )
    return None
