"""No allocation in the per-tick path after warm-up (issue 7), measured with tracemalloc.

NumPy reports its array buffers to tracemalloc, so an array created per call shows in the
peak. What a call may still allocate is bounded and does not grow with the robot: the
interpreter's own small objects (argument tuples, floats) and, for the plant, the vectors
Pinocchio's Python bindings return (``pinocchio.aba`` gives a fresh array). The observers'
update returns one estimate whose arrays it overwrites.
"""

from __future__ import annotations

import tracemalloc

import numpy as np
import pinocchio as pin
import pytest

from vdcpin.benchmarks import chain_robot
from vdcpin.observers import DirectEKF, IndirectEKF
from vdcpin.plant import FlexibleJointPlant
from vdcpin.state import JointState
from vdcpin.trajectories import Sinusoid
from vdcpin.vdc.controller import VDCController

SIZES = (8, 64)


def allocation(call, warm_up: int = 3000, calls: int = 1000) -> tuple[int, int]:
    """Bytes ``(peak above the start, kept at the end)`` over ``calls`` calls after warm-up
    (long enough for CPython's free lists to fill: they hold 2000 tuples of each size)."""
    for _ in range(warm_up):
        call()
    tracemalloc.start()
    try:
        start, _ = tracemalloc.get_traced_memory()
        for _ in range(calls):
            call()
        end, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return peak - start, end - start


@pytest.fixture(scope="module")
def blocks():
    """Per chain length: a plant near rest, a VDC controller, a state and a reference."""
    out = {}
    for n in SIZES:
        robot = chain_robot(n)
        plant = FlexibleJointPlant(robot)
        plant.reset(q=pin.neutral(robot.model), v=np.full(n, 0.1))
        state = JointState(plant.q, plant.v, plant.phi, plant.dphi, plant.tau, np.zeros(n))
        ones = np.ones(n)
        reference = Sinusoid(0 * ones, 0.1 * ones, ones, 0 * ones)(0.1)
        out[n] = robot, plant, state, reference
    return out


def test_vdc_tick_allocates_nothing_that_grows_with_the_robot(blocks):
    measured = {}
    for n, (robot, _, state, reference) in blocks.items():
        controller = VDCController(robot, dt=1e-3)
        measured[n] = allocation(lambda c=controller, s=state, r=reference: c.update(0.1, r, s))
    (peak_small, kept_small), (peak_big, kept_big) = measured[SIZES[0]], measured[SIZES[1]]
    assert peak_big == peak_small  # no array of the robot's size, not even a temporary
    assert peak_big < 4096  # the interpreter's small objects only
    assert max(kept_small, kept_big) < 256  # nothing accumulates


def test_plant_step_allocates_only_pinocchios_returned_vectors(blocks):
    measured = {}
    for n, (_, plant, _, _) in blocks.items():
        u = np.zeros(n)
        measured[n] = allocation(lambda p=plant, u=u: p.step(u, 1e-4))
    (peak_small, kept_small), (peak_big, kept_big) = measured[SIZES[0]], measured[SIZES[1]]
    vector = 8 * (SIZES[1] - SIZES[0])  # bytes an nv-vector grows by between the two chains
    assert peak_big - peak_small <= 2 * vector  # at most two of Pinocchio's vectors alive
    assert peak_big < 4096
    assert max(kept_small, kept_big) < 1024  # at most the last of them kept


@pytest.mark.parametrize("kind", [IndirectEKF, DirectEKF])
def test_ekf_update_allocates_nothing_that_grows_with_the_robot(kind):
    measured = {}
    for n in (4, 16):  # the update is O(n^3): small chains keep the test quick
        robot = chain_robot(n)
        plant = FlexibleJointPlant(robot)
        plant.reset(q=pin.neutral(robot.model))
        y, u = np.concatenate([plant.phi, plant.dphi]), np.zeros(n)
        observer = kind(robot, dt=1e-3)
        observer.update(None, y)
        measured[n] = allocation(lambda o=observer, u=u, y=y: o.update(u, y))
    (peak_small, kept_small), (peak_big, kept_big) = measured[4], measured[16]
    assert peak_big == peak_small  # not even a temporary vector or matrix
    assert peak_big < 4096
    assert max(kept_small, kept_big) < 256
