"""Virtual Decomposition Control: the rigid-link subsystems and the P function.

- :class:`RigidLinkChain`: one subsystem per link, the adaptive law (eq. 7-15) and its virtual
  power flows (eq. 1).
- :func:`inverse_dynamics`: the same recursion with exact parameters, equal to
  ``pinocchio.rnea``.
- :mod:`vdcpin.vdc.projection`: Zhu's P function (eq. 10, 21).
- :mod:`vdcpin.vdc.parameters`: nominal dynamic parameters and their bounds.
- :mod:`vdcpin.vdc.spatial`: body-frame spatial algebra, :math:`C_B` and the regressor.
- :mod:`vdcpin.vdc.kinematics`: joint transforms and motion subspaces.
"""

from .kinematics import ChainKinematics
from .links import RigidLinkChain, VirtualPowerFlows, inverse_dynamics
from .parameters import nominal_parameters, parameter_bands, parameter_bounds
from .projection import ProjectedIntegrator, projected_rate, projected_step, projection_gate
from .spatial import coriolis_matrix, link_regressor, spatial_inertia

__all__ = [
    "ChainKinematics",
    "ProjectedIntegrator",
    "RigidLinkChain",
    "VirtualPowerFlows",
    "coriolis_matrix",
    "inverse_dynamics",
    "link_regressor",
    "nominal_parameters",
    "parameter_bands",
    "parameter_bounds",
    "projected_rate",
    "projected_step",
    "projection_gate",
    "spatial_inertia",
]
