r"""What bandwidth each controller achieves: the recovery from an initial error, measured.

The defaults are matched on paper (:mod:`vdcpin.bandwidth`): each nominal loop should bring an
initial error below a tenth of itself in :math:`t_{10} = \ln 10 / \omega_b`. This measures it on
the full flexible-joint plant: the reference holds the start posture :math:`q_0`
(:func:`~vdcpin.comparison.desired_motion`'s), the plant starts at rest at :math:`q_0 + \delta`
on every joint (:data:`OFFSET`, small enough for the loop to be linear), full state, ideal
sensors, the zero-order hold; :math:`t_{10,i}` is the last tick at which joint :math:`i`'s
error exceeds :math:`\delta / 10`, and the achieved bandwidth :math:`\omega_i = \ln 10 /
t_{10,i}` (rad/s), reported for the slowest joint. A matched loop reads :math:`\omega_b`;
feedback linearisation on its own model does so exactly but for the hold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..bandwidth import RECOVERED, bandwidth
from ..comparison import desired_motion
from ..controllers import make_controller
from ..exceptions import SimulationDiverged
from ..robot import Robot
from ..simulation import simulate
from ..trajectories import Sinusoid

#: :math:`\delta`, the initial error on every joint, rad.
OFFSET = 1e-3

#: How long each recovery runs, in units of :math:`t_{10}` at :math:`\omega_b`: a loop three
#: times slower than matched still recovers inside it.
SPAN = 8.0


@dataclass(frozen=True)
class Recovery:
    """How one controller recovered from the initial error.

    Attributes:
        controller: Its name.
        omega_b: The bandwidth it was matched to, rad/s.
        omega: The achieved bandwidth per joint, :math:`\\ln 10 / t_{10,i}`, rad/s; NaN for a
            joint that did not recover within the run (or a run that diverged).
        peak: The largest error on any joint over the run, in units of :math:`\\delta`.
    """

    controller: str
    omega_b: float
    omega: np.ndarray
    peak: float


def recovery(robot: Robot, controller: str, *, control_dt: float = 1e-3) -> Recovery:
    """Measure ``controller``'s recovery on ``robot`` (module docstring), its gains those
    ``vdcpin compare`` takes (the files found for the robot, else the matched defaults)."""
    omega_b = bandwidth(robot)
    t_10 = math.log(1.0 / RECOVERED) / omega_b
    _, _, q0 = desired_motion(robot, "excitation", 1.0)
    hold = Sinusoid(q0, np.zeros(robot.nv), np.zeros(robot.nv), np.zeros(robot.nv))
    setup = make_controller(controller, robot, dt=control_dt)
    try:
        result = simulate(
            robot,
            setup.controller,
            hold,
            duration=SPAN * t_10,
            observer=setup.observer,
            initial_q=q0 + OFFSET,
            progress=False,
        )
    except SimulationDiverged:
        return Recovery(controller, omega_b, np.full(robot.nv, np.nan), math.inf)
    t, e = np.asarray(result["t"]), np.abs(np.asarray(result["e"]))
    omega = np.full(robot.nv, np.nan)
    for i in range(robot.nv):
        above = np.flatnonzero(e[:, i] > RECOVERED * OFFSET)
        k = above[-1]
        if k + 1 < t.size:  # below the tenth from the next tick on: the crossing, linear
            level, (a, b) = RECOVERED * OFFSET, e[k : k + 2, i]
            crossing = t[k] + (t[k + 1] - t[k]) * (a - level) / (a - b)
            omega[i] = math.log(1.0 / RECOVERED) / crossing
    return Recovery(controller, omega_b, omega, float(e.max() / OFFSET))


def _cell(item: Recovery) -> str:
    if not math.isfinite(item.peak):
        return "diverged"
    if np.isnan(item.omega).any():
        return f"not recovered ({np.isnan(item.omega).sum()} joints)"
    low, high = float(np.min(item.omega)), float(np.max(item.omega))
    return f"{low:.1f}–{high:.1f}"


def recovery_table(recoveries: dict[str, list[Recovery]]) -> str:
    """A Markdown table: a column per robot (its :math:`\\omega_b` in the first row), a row per
    controller, each cell the achieved bandwidth of its slowest and fastest joint, rad/s."""
    robots = list(recoveries)
    controllers = [item.controller for item in recoveries[robots[0]]]
    lines = [
        "| controller | " + " | ".join(robots) + " |",
        "|---" * (len(robots) + 1) + "|",
        "| ω_b (matched) | "
        + " | ".join(f"{recoveries[r][0].omega_b:.1f}" for r in robots)
        + " |",
    ]
    for k, name in enumerate(controllers):
        lines.append(f"| {name} | " + " | ".join(_cell(recoveries[r][k]) for r in robots) + " |")
    return "\n".join(lines)
