"""The bandwidth every default is matched to (vdcpin.bandwidth); the defaults follow it."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

from vdcpin.bandwidth import bandwidth, matched_pole
from vdcpin.baselines import BASELINE_CLASSES
from vdcpin.robot import effective_inertia, load_robot
from vdcpin.vdc.gains import default_gains


@pytest.fixture(scope="module")
def ur5():
    return load_robot("ur5")


def test_the_bandwidth_is_three_tenths_of_the_lowest_locked_motor_resonance(ur5):
    # ur5's shoulder pan: K = 15000 N·m/rad against I = 4.123 kg·m² is its lowest sqrt(K/I)
    inertia = effective_inertia(ur5.model)
    assert np.argmin(np.sqrt(ur5.stiffness / inertia)) == 0
    assert bandwidth(ur5) == pytest.approx(0.3 * math.sqrt(15000.0 / inertia[0]), rel=1e-12)
    assert bandwidth(load_robot("paper_2dof")) == pytest.approx(20.0, abs=0.05)  # Table 3's λ


def test_stiff_springs_leave_the_bandwidth_at_its_ceiling(ur5):
    # 100 times stiffer: 0.3 sqrt(K/I) would be 181 rad/s, the ceiling is 40
    stiff = replace(ur5, elasticity=replace(ur5.elasticity, stiffness=100.0 * ur5.stiffness))
    assert bandwidth(stiff) == 40.0


@pytest.mark.parametrize("order", [1, 2, 4])
def test_a_matched_pole_leaves_a_tenth_of_an_initial_error_after_ln10_over_omega(order):
    # (d/dt + p)^n e = 0 from e(0) = 1 at rest: e = exp(-pt) sum_{k<n} (pt)^k / k!
    omega_b = 17.0
    t_10 = math.log(10.0) / omega_b

    def error(p):
        x = p * t_10
        return math.exp(-x) * sum(x**k / math.factorial(k) for k in range(order)) - 0.1

    assert matched_pole(omega_b, order) == pytest.approx(brentq(error, 1.0, 1e3), rel=1e-10)


def test_every_default_follows_the_bandwidth(ur5):
    # four times stiffer springs: twice the bandwidth, every rate twice, every stiffness gain
    # four times, the inertia scalings unchanged
    stiff = replace(ur5, elasticity=replace(ur5.elasticity, stiffness=4.0 * ur5.stiffness))
    assert bandwidth(stiff) == pytest.approx(2.0 * bandwidth(ur5), rel=1e-12)
    fl = BASELINE_CLASSES["fl"]
    assert fl.default_gains(stiff).poles == pytest.approx(2.0 * fl.default_gains(ur5).poles)
    for name in ("ct-pd", "ct-pd-stable", "ct", "pd-gravity", "sp", "torque-pd"):
        cls = BASELINE_CLASSES[name]
        soft, hard = cls.default_gains(ur5), cls.default_gains(stiff)
        assert hard.K_p == pytest.approx(4.0 * soft.K_p), name
        assert hard.K_v == pytest.approx(2.0 * soft.K_v), name
    # critically damped at the order-2 pole: K_v^2 = 4 K_p (I + J)
    ct = BASELINE_CLASSES["ct"].default_gains(ur5)
    total = effective_inertia(ur5.model) + ur5.motor_inertia
    p = matched_pole(bandwidth(ur5), 2)
    assert ct.K_p == pytest.approx(p**2 * total) and ct.K_v == pytest.approx(2 * p * total)
    # fl's four-fold pole and torque-pd's outer loop, from their closed forms
    omega_b = bandwidth(ur5)
    assert fl.default_gains(ur5).poles == pytest.approx(np.full(6, 2.901 * omega_b), rel=1e-3)
    torque_pd = BASELINE_CLASSES["torque-pd"].default_gains(ur5)
    scaled = effective_inertia(ur5.model) + 0.5 * ur5.motor_inertia
    assert torque_pd.K_p == pytest.approx(p**2 * scaled)
    assert torque_pd.K_v == pytest.approx(2 * p * scaled)
    soft, hard = default_gains(ur5).joints, default_gains(stiff).joints
    assert soft.lam == pytest.approx(np.full(6, bandwidth(ur5)))
    assert hard.lam == pytest.approx(2.0 * soft.lam)
    assert hard.k_p == pytest.approx(2.0 * soft.k_p)
    assert hard.k_I == pytest.approx(4.0 * soft.k_I)
