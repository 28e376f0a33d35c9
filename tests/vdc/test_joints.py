"""The flexible-joint law (eq. 18-23) against its own definitions, by finite differences."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from vdcpin.vdc.joints import FlexibleJoints, JointGains, JointSignals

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


#: One tick's inputs with every error non-zero: s, its rates, tau_od and its rates, the
#: link motion, and a motor that is neither at phi_d nor at the required velocity.
TICK = dict(
    s=np.array([0.03, -0.02]),
    ds=np.array([0.5, 0.4]),
    dds=np.array([-3.0, 2.0]),
    tau_od=np.array([12.0, -4.0]),
    dtau_od=np.array([30.0, 9.0]),
    ddtau_od=np.array([-200.0, 150.0]),
    dq=np.array([0.7, -0.3]),
    ddq=np.array([2.0, -1.5]),
    dphi=np.array([0.6, -0.25]),
    dtau=np.array([25.0, 7.0]),
)
Q, PHI = np.array([0.2, -0.1]), np.array([0.2011, -0.0996])
TS0 = np.array([40.0, -15.0])


def eq_18_to_23(gains: JointGains, ts: np.ndarray) -> dict[str, np.ndarray]:
    """Law (18)-(23) written out from the paper, P gate open: tau = k (phi - q) (17)."""
    g, x = gains, TICK
    tau = K * (PHI - Q)
    tau_r = x["tau_od"] + g.k_p * x["s"] + ts  # (20)
    dtau_r = x["dtau_od"] + g.k_p * x["ds"] + g.k_I * x["s"]  # (21): dt_s/dt = k_I s
    ddtau_r = x["ddtau_od"] + g.k_p * x["dds"] + g.k_I * x["ds"]
    phi_d = Q + tau_r / K  # (22)
    dphi_d, ddphi_d = x["dq"] + dtau_r / K, x["ddq"] + ddtau_r / K
    dphi_r = dphi_d + g.lam_q * x["s"] + g.lam_phi * (phi_d - PHI) + g.lam_tau * (tau_r - tau)
    ddphi_r = (
        ddphi_d
        + g.lam_q * x["ds"]
        + g.lam_phi * (dphi_d - x["dphi"])
        + g.lam_tau * (dtau_r - x["dtau"])
    )  # d/dt (23)
    u = J * ddphi_r + F * dphi_r + g.k_phi * (dphi_r - x["dphi"]) + tau_r
    u = u + g.k_tau * (tau_r - tau)  # (18)
    return dict(tau_r=tau_r, dtau_r=dtau_r, ddtau_r=ddtau_r, phi_d=phi_d, dphi_r=dphi_r, u=u)


def law_signals(gains: JointGains, dt: float = 0.0) -> JointSignals:
    law = FlexibleJoints(K, J, F, gains)
    law.t_s.reset(TS0)
    return law.control(**TICK, phi=PHI, tau=K * (PHI - Q), dt=dt)


@pytest.mark.parametrize(
    "gain", [None, "k_p", "k_I", "lam_q", "lam_phi", "lam_tau", "k_phi", "k_tau"]
)
def test_the_law_is_eq_18_to_23_with_every_error_and_gain_active(gain):
    """Against the law written out by hand; each gain changed alone (tripled) moves u as
    the equations say, and by a visible amount."""
    gains = paper_gains()
    if gain is not None:
        gains = replace(gains, **{gain: 3.0 * getattr(gains, gain)})
    signals = law_signals(gains)
    expected = eq_18_to_23(gains, TS0)
    for name, value in expected.items():
        np.testing.assert_allclose(getattr(signals, name), value, rtol=1e-12, err_msg=name)
    if gain is not None:
        base = eq_18_to_23(paper_gains(), TS0)["u"]
        assert np.all(np.abs(signals.u - base) > 1e-3 * np.abs(base)), gain


def test_at_a_bound_the_integral_term_moves_at_the_rate_of_its_step():
    """t_s half a step short of t_s+ (joint 1) and t_s- (joint 2): the rate in tau_r's rates
    is the finite difference of t_s over the tick, half of k_I s, and its own rate is zero."""
    gains = paper_gains()
    dt = 1e-3
    bound = np.where(TICK["s"] > 0, gains.t_s_upper, gains.t_s_lower)
    start = bound - 0.5 * gains.k_I * TICK["s"] * dt
    law = FlexibleJoints(K, J, F, gains)
    law.t_s.reset(start)
    signals = law.control(**TICK, phi=PHI, tau=K * (PHI - Q), dt=dt)
    law.advance(TICK["s"], dt)
    np.testing.assert_array_equal(law.t_s.value, bound)
    dts = signals.dtau_r - TICK["dtau_od"] - gains.k_p * TICK["ds"]
    np.testing.assert_allclose(dts, (law.t_s.value - start) / dt, rtol=1e-9)
    np.testing.assert_allclose(dts, 0.5 * gains.k_I * TICK["s"], rtol=1e-9)
    ddts = signals.ddtau_r - TICK["ddtau_od"] - gains.k_p * TICK["dds"]
    np.testing.assert_allclose(ddts, 0.0, atol=1e-9 * np.abs(signals.ddtau_r).max())
    inside = law_signals(gains, dt=dt)  # far from the bounds: the free rate k_I s
    np.testing.assert_allclose(inside.dtau_r, eq_18_to_23(gains, TS0)["dtau_r"], rtol=1e-12)
