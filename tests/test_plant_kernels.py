"""The plant's compiled kernels against Pinocchio's own configuration-space operations."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import vdcpin
from vdcpin import plant_kernels as kernels


@pytest.mark.parametrize("name", ["ur5", "kinova", "double_pendulum_continuous"])
def test_integrate_and_deflections_match_pinocchio(name):
    robot = vdcpin.load_robot(name)
    plant = vdcpin.FlexibleJointPlant(robot)
    model = robot.model
    rng = np.random.default_rng(4)
    for _ in range(20):
        q = pin.randomConfiguration(model, -3 * np.ones(model.nq), 3 * np.ones(model.nq))
        step = 2.0 * rng.standard_normal(model.nv)
        out = np.empty(model.nq)
        kernels.integrate(q, step, plant._layout, out)
        np.testing.assert_allclose(out, pin.integrate(model, q, step), atol=1e-14)
        phi = plant.joint_positions(q) + 0.3 * rng.standard_normal(model.nv) + 2 * np.pi
        delta = np.empty(model.nv)
        kernels.deflections(q, phi, plant._layout, delta)
        target = pin.integrate(model, pin.neutral(model), phi)
        expected = pin.difference(model, q, target) if model.nq != model.nv else phi - q
        np.testing.assert_allclose(delta, expected, atol=1e-12)
