"""Tests of the body-frame spatial algebra against Pinocchio's spatial classes."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from vdcpin.vdc.spatial import (
    coriolis_matrix,
    force_bar,
    force_cross,
    inertia_regressor,
    link_regressor,
    motion_cross,
    motion_cross_vector,
    spatial_inertia,
)

RNG = np.random.default_rng(11)
CASES = [(pin.Inertia.Random(), RNG.normal(size=6), RNG.normal(size=6)) for _ in range(20)]


@pytest.mark.parametrize(("inertia", "V", "U"), CASES)
def test_cross_products_match_pinocchio(inertia, V, U):
    motion = pin.Motion(V)
    np.testing.assert_allclose(motion_cross(V) @ U, motion.cross(pin.Motion(U)).vector, atol=1e-12)
    np.testing.assert_allclose(motion_cross_vector(V, U), motion.cross(pin.Motion(U)).vector)
    np.testing.assert_allclose(force_cross(V) @ U, motion.cross(pin.Force(U)).vector, atol=1e-12)
    np.testing.assert_allclose(force_bar(U) @ V, motion.cross(pin.Force(U)).vector, atol=1e-12)
    np.testing.assert_allclose(force_bar(U), -force_bar(U).T)


@pytest.mark.parametrize(("inertia", "V", "U"), CASES)
def test_spatial_inertia_and_regressor_match_pinocchio(inertia, V, U):
    theta = inertia.toDynamicParameters()
    np.testing.assert_allclose(spatial_inertia(theta), inertia.matrix(), atol=1e-12)
    # bodyRegressor(v, a) θ = I a + v ×* I v: zero velocity isolates the inertia regressor.
    np.testing.assert_allclose(
        inertia_regressor(U), pin.bodyRegressor(pin.Motion.Zero(), pin.Motion(U)), atol=1e-12
    )
    np.testing.assert_allclose(inertia_regressor(U) @ theta, inertia.matrix() @ U, atol=1e-12)


@pytest.mark.parametrize(("inertia", "V", "U"), CASES)
def test_coriolis_is_skew_and_gives_the_gyroscopic_wrench(inertia, V, U):
    M = inertia.matrix()
    C = coriolis_matrix(M, V)
    np.testing.assert_allclose(C + C.T, np.zeros((6, 6)), atol=1e-12)
    gyroscopic = pin.Motion(V).cross(inertia * pin.Motion(V)).vector  # V ×* M V
    np.testing.assert_allclose(C @ V, gyroscopic, atol=1e-12)
    assert U @ C @ U == pytest.approx(0.0, abs=1e-12)
    assert np.abs(C @ U - pin.Motion(V).cross(inertia * pin.Motion(U)).vector).max() > 1e-6


@pytest.mark.parametrize(("inertia", "V", "U"), CASES)
def test_link_regressor_matches_direct_evaluation(inertia, V, U):
    """Y(V, V_r, dV_r, g) θ = M (dV_r − g) + C_B(V) V_r, and Pinocchio's regressor at V_r = V."""
    theta = inertia.toDynamicParameters()
    M = inertia.matrix()
    dV_r = RNG.normal(size=6)
    g = np.concatenate((RNG.normal(size=3), np.zeros(3)))
    direct = M @ (dV_r - g) + coriolis_matrix(M, V) @ U
    np.testing.assert_allclose(link_regressor(V, U, dV_r, g) @ theta, direct, atol=1e-12)
    np.testing.assert_allclose(
        link_regressor(V, V, dV_r, g),
        pin.bodyRegressor(pin.Motion(V), pin.Motion(dV_r - g)),
        atol=1e-12,
    )


def test_batched_inputs_match_single_ones():
    thetas = np.array([inertia.toDynamicParameters() for inertia, _, _ in CASES])
    Vs = np.array([V for _, V, _ in CASES])
    Us = np.array([U for _, _, U in CASES])
    g = np.zeros((len(CASES), 6))
    batched = link_regressor(Vs, Us, Us, g)
    for k in range(len(CASES)):
        np.testing.assert_array_equal(batched[k], link_regressor(Vs[k], Us[k], Us[k], g[k]))
    Ms = spatial_inertia(thetas)
    np.testing.assert_allclose(
        coriolis_matrix(Ms, Vs)[3], coriolis_matrix(CASES[3][0].matrix(), Vs[3]), atol=1e-12
    )
