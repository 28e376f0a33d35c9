"""EKF state observers that need only motor-side position and velocity (paper section 4)."""

from .consistency import nees, nees_band
from .ekf import DirectEKF, Estimate, FlexibleJointEKF, IndirectEKF
from .models import DirectModel, IndirectModel

__all__ = [
    "DirectEKF",
    "DirectModel",
    "Estimate",
    "FlexibleJointEKF",
    "IndirectEKF",
    "IndirectModel",
    "nees",
    "nees_band",
]
