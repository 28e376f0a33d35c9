r"""One closed-loop bandwidth per robot: what every controller's default gains are set from.

A loop closed through an elastic joint can be no faster than the spring lets the link follow;
the bound is the link's resonance against the spring with the motor held,
:math:`\omega_{a,i} = \sqrt{K_i / I_i}` (:math:`I_i` the effective link inertia
:math:`1/(M^{-1})_{ii}` at the neutral posture). Every default law of vdcpin is designed for
the one bandwidth

.. math::

    \omega_b = \min\Big(\beta \min_i \sqrt{K_i / I_i},\ \omega_{max}\Big), \qquad
    \beta = 0.3, \quad \omega_{max} = 40 \text{ rad/s}

(:data:`BANDWIDTH_FRACTION`, :data:`BANDWIDTH_CEILING`): 20.0 rad/s on the paper's arm, the
paper's own :math:`\lambda = 20`, 18.1 on ur5, 29.4 on panda. The ceiling holds for stiff
joints, where the spring no longer bounds the loop but the control period does: at 40 rad/s
the fastest default loop (VDC's velocity loop, at :math:`5\omega_b`) turns 0.2 rad per period
of 1 ms, vdcpin's default.

**Matched** means: from an initial error, every nominal loop brings it below a tenth of itself
in the time a first-order loop at :math:`\omega_b` takes, :math:`t_{10} = \ln 10 / \omega_b`.
A law whose error obeys :math:`(d/dt + p)^n e = 0` reaches a tenth at :math:`p\,t = x_n`,
the root of :math:`e^{-x}\sum_{k<n} x^k / k! = 1/10` (:func:`matched_pole`: :math:`x_1 =
2.30`, :math:`x_2 = 3.89`, :math:`x_4 = 6.68`), so its pole goes to :math:`p = \omega_b x_n /
\ln 10`: 1.69 :math:`\omega_b` for the computed-torque laws (critically damped, :math:`n = 2`),
2.90 :math:`\omega_b` for feedback linearisation (:math:`n = 4`), :math:`\omega_b` for VDC's
first-order position loop (:math:`\dot e + \lambda e = s`, its velocity loop five times
faster). What each loop achieves on the full flexible plant is measured by ``vdcpin
bandwidth`` (:mod:`vdcpin.studies.bandwidth`; docs/baselines.md).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import gammainccinv

from .robot import Robot, effective_inertia

#: :math:`\beta`: the bandwidth as a fraction of the lowest locked-motor link resonance.
BANDWIDTH_FRACTION = 0.3

#: :math:`\omega_{max}`, rad/s: the bandwidth of a robot whose springs would allow more.
BANDWIDTH_CEILING = 40.0

#: The fraction of an initial error a matched loop leaves after :math:`t_{10}`.
RECOVERED = 0.1


def bandwidth(robot: Robot) -> float:
    r""":math:`\omega_b = \min(\beta \min_i \sqrt{K_i / I_i}, \omega_{max})`, rad/s: the
    closed-loop bandwidth every default law of ``robot`` is designed for."""
    resonance = np.sqrt(robot.stiffness / effective_inertia(robot.model))
    return float(min(BANDWIDTH_FRACTION * resonance.min(), BANDWIDTH_CEILING))


def matched_pole(omega_b: float, order: int) -> float:
    r"""The pole :math:`p` (rad/s) of error dynamics :math:`(d/dt + p)^n e = 0` of order
    :math:`n` that leaves a tenth of an initial error (at rest) after :math:`t_{10} = \ln 10 /
    \omega_b`: :math:`p = \omega_b x_n / \ln 10`, :math:`x_n` the root of
    :math:`Q(n, x) = 1/10` (the regularised upper incomplete gamma function, which is
    :math:`e^{-x}\sum_{k<n} x^k/k!`)."""
    return omega_b * float(gammainccinv(order, RECOVERED)) / math.log(1.0 / RECOVERED)
