"""Observer models: Jacobians of the discrete models against central finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from builders import with_elasticity

import vdcpin
from vdcpin.observers import DirectModel, IndirectModel
from vdcpin.observers.discretization import NystromModel


def damped(name):
    """The robot with link damping, so that every term of the models is at work."""
    return with_elasticity(vdcpin.load_robot(name), link_damping=0.3)


def random_state(model, rng):
    nv = model.nv
    theta = 0.3 * rng.standard_normal(nv)
    v = rng.standard_normal(nv)
    phi = theta + 1e-3 * rng.standard_normal(nv)
    dphi = v + 1e-2 * rng.standard_normal(nv)
    return model.state(theta, v, phi, dphi)


@pytest.mark.parametrize("kind", [DirectModel, IndirectModel])
@pytest.mark.parametrize("name", ["paper_2dof", "ur5", "panda", "kinova"])
@pytest.mark.parametrize("substeps", [1, 3])
def test_discrete_jacobians_match_central_differences(kind, name, substeps):
    robot = damped(name)
    model = kind(robot)
    rng = np.random.default_rng(7)
    x = random_state(model, rng)
    u = rng.standard_normal(robot.nv)
    dt = 1e-3
    discrete = NystromModel(model, dt, substeps)
    _, F, G = discrete.map(x, u)
    F_num = np.zeros_like(F)
    for i in range(x.size):
        h = 1e-6 * max(1.0, abs(x[i]))
        e = np.zeros(x.size)
        e[i] = h
        plus = discrete.map(x + e, u)[0]
        minus = discrete.map(x - e, u)[0]
        F_num[:, i] = (plus - minus) / (2 * h)
    G_num = np.zeros_like(G)
    for i in range(u.size):
        e = np.zeros(u.size)
        e[i] = 1e-6
        plus = discrete.map(x, u + e)[0]
        minus = discrete.map(x, u - e)[0]
        G_num[:, i] = (plus - minus) / 2e-6
    assert np.abs(F - F_num).max() <= 1e-6 * np.abs(F).max()
    assert np.abs(G - G_num).max() <= 1e-6 * np.abs(G).max()


@pytest.mark.parametrize("kind", [DirectModel, IndirectModel])
@pytest.mark.parametrize("name", ["ur5", "kinova"])
def test_models_describe_the_same_motion_as_the_plant(kind, name):
    """Both state choices give the plant's accelerations (eq. 24-25), link damping included."""
    robot = damped(name)
    model = kind(robot)
    rng = np.random.default_rng(2)
    x = random_state(model, rng)
    u = rng.standard_normal(robot.nv)
    theta, v, tau, dtau = model.link_state(x)
    xdot, _ = model.derivative(x, u)
    plant = vdcpin.FlexibleJointPlant(robot)
    n = robot.nv
    phi, dphi = x[2 * n : 3 * n], x[3 * n :]
    a, ddphi = plant.dynamics(model.configuration(theta), v, phi, dphi, u)
    np.testing.assert_allclose(xdot[3 * n :], ddphi, rtol=1e-12)
    np.testing.assert_allclose(xdot[2 * n : 3 * n], dphi, rtol=1e-12)
    if kind is IndirectModel:  # tau'' = K (phi'' - q'')
        np.testing.assert_allclose(xdot[n : 2 * n], robot.stiffness * (ddphi - a), rtol=2e-13)
        np.testing.assert_allclose(dtau, robot.stiffness * (dphi - v), rtol=1e-12)
    else:  # rounding: kinova's worst entry is 7e-14 off
        np.testing.assert_allclose(xdot[n : 2 * n], a, rtol=2e-13)


@pytest.mark.parametrize("kind", [DirectModel, IndirectModel])
@pytest.mark.parametrize("name", ["paper_2dof", "kinova"])
def test_continuous_jacobian_matches_central_differences(kind, name):
    robot = damped(name)
    model = kind(robot)
    rng = np.random.default_rng(3)
    x = random_state(model, rng)
    u = rng.standard_normal(robot.nv)
    _, A = model.derivative(x, u)
    A_num = np.zeros_like(A)
    for i in range(x.size):
        h = 1e-6 * max(1.0, abs(x[i]))
        e = np.zeros(x.size)
        e[i] = h
        A_num[:, i] = (model.derivative(x + e, u)[0] - model.derivative(x - e, u)[0]) / (2 * h)
    assert np.abs(A - A_num).max() <= 1e-6 * np.abs(A).max()


@pytest.mark.parametrize("kind", [DirectModel, IndirectModel])
def test_the_step_is_third_order_for_the_spring_mode(kind):
    """Halving the step divides the error over a fixed time by about 2^3 (Nyström's order)."""
    robot = vdcpin.load_robot("paper_2dof")
    model = kind(robot)
    rng = np.random.default_rng(5)
    x0 = random_state(model, rng)
    u = rng.standard_normal(robot.nv)

    def final(substeps):
        return NystromModel(model, 4e-3, substeps).map(x0, u)[0]

    reference = final(64)
    errors = [np.abs(final(s) - reference).max() for s in (4, 8)]
    assert 2**2.5 < errors[0] / errors[1] < 2**3.5, errors
