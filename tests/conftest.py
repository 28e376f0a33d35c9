"""Every test starts from the same state of Pinocchio's random generator (``randomConfiguration``,
``SE3.Random``, ``Inertia.Random`` draw from it), so that a run repeats exactly. tqdm's monitor
thread is off: waking every 10 s in the test process, it allocated inside the allocation tests'
measurements (an EKF update "allocating" 1,972 bytes once on a clean clone)."""

from __future__ import annotations

import pinocchio as pin
import pytest
import tqdm

tqdm.tqdm.monitor_interval = 0


@pytest.fixture(autouse=True)
def _seed_pinocchio():
    pin.seed(0)
