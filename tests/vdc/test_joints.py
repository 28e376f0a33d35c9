"""The flexible-joint law (eq. 18-23) against its own definitions, by finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from vdcpin.vdc.joints import FlexibleJoints, JointGains

K, J, F = np.array([1e4, 2e4]), np.array([2.0, 0.5]), np.array([1.0, 0.5])
C = np.array([1.0, -0.7])
S_COEF = (0.1, -0.3, 0.5, 0.2, -0.1)
TAU_OD_COEF = (5.0, 2.0, -1.0, 0.5, 0.3)
Q_COEF = (0.2, 0.4, -0.2, 0.1, 0.05)
TAU_COEF = (4.0, 1.0, 0.7, -0.2, 0.1)


def paper_gains() -> JointGains:
    values = dict(
        lam=[20.0, 20.0],
        k_p=[350.0, 200.0],
        k_I=[2000.0, 2000.0],
        t_s_lower=[-500.0, -500.0],
        t_s_upper=[500.0, 500.0],
        lam_q=[0.8, 0.5],
        lam_phi=[20.0, 10.0],
        lam_tau=[0.005, 0.005],
        k_phi=[200.0, 100.0],
        k_tau=[0.5, 0.5],
    )
    return JointGains(**{k: np.array(v, dtype=float) for k, v in values.items()})


def poly(coefficients, t):
    """A quartic times C: value, two derivatives and the integral from 0, exactly."""
    a = coefficients
    value = sum(a[i] * t**i for i in range(5))
    d1 = sum(i * a[i] * t ** (i - 1) for i in range(1, 5))
    d2 = sum(i * (i - 1) * a[i] * t ** (i - 2) for i in range(2, 5))
    integral = sum(a[i] * t ** (i + 1) / (i + 1) for i in range(5))
    return C * value, C * d1, C * d2, C * integral


def law_at(law: FlexibleJoints, t: float, ts0: np.ndarray):
    """The law at ``t`` along smooth signals, with t_s the exact integral of k_I s."""
    s, ds, dds, s_integral = poly(S_COEF, t)
    law.t_s.reset(ts0 + law.gains.k_I * s_integral)
    tau_od, dtau_od, ddtau_od, _ = poly(TAU_OD_COEF, t)
    q, dq, ddq, _ = poly(Q_COEF, t)
    tau, dtau, _, _ = poly(TAU_COEF, t)
    signals = law.control(
        s=s,
        ds=ds,
        dds=dds,
        tau_od=tau_od,
        dtau_od=dtau_od,
        ddtau_od=ddtau_od,
        dq=dq,
        ddq=ddq,
        phi=q + tau / K,
        dphi=dq + dtau / K,
        tau=tau,
        dtau=dtau,
    )
    return signals, q


@pytest.mark.parametrize(
    ("value", "rate"), [("tau_r", "dtau_r"), ("dtau_r", "ddtau_r"), ("dphi_r", "ddphi_r")]
)
def test_the_law_differentiates_its_signals_exactly(value, rate):
    law = FlexibleJoints(K, J, F, paper_gains())
    ts0 = np.array([30.0, -20.0])
    t, h = 0.4, 1e-4
    mid, _ = law_at(law, t, ts0)
    plus, _ = law_at(law, t + h, ts0)
    minus, _ = law_at(law, t - h, ts0)
    numeric = (getattr(plus, value) - getattr(minus, value)) / (2 * h)
    np.testing.assert_allclose(numeric, getattr(mid, rate), rtol=1e-6)


def test_desired_motor_position_is_eq_22():
    law = FlexibleJoints(K, J, F, paper_gains())
    signals, q = law_at(law, 0.3, np.zeros(2))
    np.testing.assert_allclose(signals.phi_d, q + signals.tau_r / K, rtol=1e-12)


def test_on_the_required_motion_the_law_inverts_the_motor_dynamics():
    """With every error zero, u is eq. (16) solved for the required motor motion."""
    law = FlexibleJoints(K, J, F, paper_gains())
    zero = np.zeros(2)
    tau_od, dtau_od, ddtau_od = np.array([5.0, -2.0]), np.array([1.0, 3.0]), np.array([-4.0, 2])
    dq, ddq = np.array([0.3, -0.1]), np.array([1.0, 2.0])
    q = np.array([0.2, 0.1])
    tau, dtau = tau_od, dtau_od  # the spring already gives what the links ask
    signals = law.control(
        s=zero,
        ds=zero,
        dds=zero,
        tau_od=tau_od,
        dtau_od=dtau_od,
        ddtau_od=ddtau_od,
        dq=dq,
        ddq=ddq,
        phi=q + tau / K,
        dphi=dq + dtau / K,
        tau=tau,
        dtau=dtau,
    )
    ddphi = ddq + ddtau_od / K  # motor acceleration that keeps tau = tau_od
    np.testing.assert_allclose(signals.dphi_r, dq + dtau / K, rtol=1e-12)
    np.testing.assert_allclose(signals.ddphi_r, ddphi, rtol=1e-12)
    np.testing.assert_allclose(signals.u, J * ddphi + F * signals.dphi_r + tau, rtol=1e-12)


def test_bounded_integral_stays_in_its_bounds():
    law = FlexibleJoints(K, J, F, paper_gains())
    for _ in range(1000):
        law.advance(np.array([50.0, -50.0]), 1e-3)
    np.testing.assert_array_equal(law.t_s.value, [500.0, -500.0])
    law.advance(np.array([-1.0, 1.0]), 1e-3)  # leaves the bound as soon as s turns
    np.testing.assert_allclose(law.t_s.value, [498.0, -498.0])
