"""Tests of vdcpin.dynamics_rates against finite differences of Pinocchio's RNEA and ABA."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from builders import mixed_model

import vdcpin
from vdcpin.dynamics_rates import RneaRates, flow_rates


def _models() -> dict[str, pin.Model]:
    mixed = mixed_model(armature=True)
    return {"mixed": mixed, "ur5": vdcpin.load_robot("ur5").model}


@pytest.mark.parametrize("name", ["mixed", "ur5"])
def test_rnea_rates_are_the_derivatives_of_rnea_along_a_quartic_motion(name):
    """tau, its rate and its second rate along q(t) = q + dq t + ... + q4 t^4/24, against
    pinocchio.rnea and central differences of it (h = 1e-4 s: truncation ~1e-8 relative)."""
    model = _models()[name]
    data = model.createData()
    rng = np.random.default_rng(3)
    q0 = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    rates = [rng.standard_normal(model.nv) for _ in range(4)]
    damping = rng.uniform(0.1, 1.0, model.nv)

    def torque(s: float) -> np.ndarray:
        dq, ddq, dddq, ddddq = rates
        step = s * dq + s**2 / 2 * ddq + s**3 / 6 * dddq + s**4 / 24 * ddddq
        v = dq + s * ddq + s**2 / 2 * dddq + s**3 / 6 * ddddq
        a = ddq + s * dddq + s**2 / 2 * ddddq
        return pin.rnea(model, data, pin.integrate(model, q0, step), v, a) + damping * v

    h = 1e-4
    plus, mid, minus = torque(h), torque(0.0), torque(-h)
    tau, dtau, ddtau = RneaRates(model, damping)(q0, tuple(rates))
    np.testing.assert_allclose(tau, mid, rtol=0, atol=1e-12 * np.abs(mid).max())
    scale = np.abs(ddtau).max()
    np.testing.assert_allclose(dtau, (plus - minus) / (2 * h), rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(ddtau, (plus - 2 * mid + minus) / h**2, rtol=0, atol=1e-4 * scale)


@pytest.mark.parametrize("name", ["mixed", "ur5"])
def test_flow_rates_are_the_acceleration_and_jerk_the_springs_drive(name):
    model = _models()[name]
    data = model.createData()
    rng = np.random.default_rng(4)
    q0 = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    v, tau, dtau = (rng.standard_normal(model.nv) for _ in range(3))
    damping = rng.uniform(0.1, 1.0, model.nv)
    ddq, dddq, inverse = flow_rates(model, data, q0, v, tau, dtau, damping)
    np.testing.assert_allclose(
        ddq, pin.aba(model, model.createData(), q0, v, tau - damping * v), rtol=1e-12
    )
    mass = pin.crba(model, model.createData(), q0)
    np.testing.assert_allclose(
        inverse @ (np.triu(mass) + np.triu(mass, 1).T), np.eye(model.nv), atol=1e-10
    )
    h = 1e-6

    def acceleration(s: float) -> np.ndarray:
        w = v + s * ddq
        return pin.aba(
            model, data, pin.integrate(model, q0, s * v), w, tau + s * dtau - damping * w
        )

    np.testing.assert_allclose(
        dddq,
        (acceleration(h) - acceleration(-h)) / (2 * h),
        rtol=0,
        atol=1e-6 * np.abs(dddq).max(),
    )
