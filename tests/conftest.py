"""Every test starts from the same state of Pinocchio's random generator (``randomConfiguration``,
``SE3.Random``, ``Inertia.Random`` draw from it), so that a run repeats exactly."""

from __future__ import annotations

import pinocchio as pin
import pytest


@pytest.fixture(autouse=True)
def _seed_pinocchio():
    pin.seed(0)
