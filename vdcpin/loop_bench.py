"""Closed-loop throughput: what a simulated second costs, and where it goes.

:func:`bench_loop` runs :func:`vdcpin.simulation.simulate` as ``vdcpin compare`` does (the same
trajectory, start and sensors, the plant at its default error control) and splits the wall
time of the fastest of a few runs into the blocks' own time (plant, observer, controller, each
timed by ``simulate``) and the loop's (references, sensors, logging, checks). It also runs the
same loop once with a fine fixed RK4 step as a reference and reports how far the link motion
of the default run is from it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .comparison import desired_motion
from .controllers import make_controller
from .exceptions import SimulationDiverged
from .result import Result
from .robot import Robot
from .simulation import simulate

#: The fixed plant step of the reference run, s.
REFERENCE_DT = 1e-5


@dataclass(frozen=True)
class LoopRow:
    """The figures of one robot and controller (best of ``runs`` runs).

    Attributes:
        robot: Robot name.
        controller: Controller name (:mod:`vdcpin.controllers`).
        duration: Simulated time of a run, s.
        runs: Runs timed; the fastest counts.
        real_time_factor: Simulated over wall-clock time.
        us_per_ms: Wall-clock µs per simulated ms.
        blocks_us_per_ms: Of which the plant, observer and controller calls, µs per simulated ms.
        plant_us_per_ms: The plant's part, µs per simulated ms.
        observer_us_per_ms: The observer's part, µs per simulated ms.
        controller_us_per_ms: The controller's part, µs per simulated ms.
        blocks_share: Blocks' time over the wall-clock time.
        loop_share: The loop's own time over the blocks' time (the target: at most 0.2).
        plant_steps_per_tick: Plant steps per control period, mean.
        deviation: Largest link-position difference from the reference run, rad (m).
        diverged_at: Time the run diverged, s; ``None`` if it did not.
    """

    robot: str
    controller: str
    duration: float
    runs: int
    real_time_factor: float | None = None
    us_per_ms: float | None = None
    blocks_us_per_ms: float | None = None
    plant_us_per_ms: float | None = None
    observer_us_per_ms: float | None = None
    controller_us_per_ms: float | None = None
    blocks_share: float | None = None
    loop_share: float | None = None
    plant_steps_per_tick: float | None = None
    deviation: float | None = None
    diverged_at: float | None = None

    def to_dict(self) -> dict:
        """Every figure, for JSON."""
        return asdict(self)


def _run(robot: Robot, controller: str, duration: float, **options) -> Result:
    _, trajectory, start = desired_motion(robot, "auto", duration)
    setup = make_controller(controller, robot, dt=1e-3)
    return simulate(
        robot,
        setup.controller,
        trajectory,
        duration=duration,
        observer=setup.observer,
        initial_q=start,
        progress=False,
        **options,
    )


def bench_loop(
    robot: Robot, controller: str = "vdc-ekf", *, duration: float = 3.0, runs: int = 3
) -> LoopRow:
    """Time ``runs`` closed-loop runs of ``duration`` s at 1 kHz and measure the fastest.

    .. math::

        \\text{loop share} = \\frac{T_{wall} - T_{plant} - T_{observer} - T_{controller}}
        {T_{plant} + T_{observer} + T_{controller}},
        \\qquad
        \\text{deviation} = \\max_{k, i} |e_{k,i} - e^{ref}_{k,i}|

    with :math:`e = q_d \\ominus q` of the default run and of the reference run (fixed RK4
    steps of :data:`REFERENCE_DT`).
    """
    row = {"robot": robot.name, "controller": controller, "duration": duration, "runs": runs}
    try:
        results = [_run(robot, controller, duration) for _ in range(runs)]
        reference = _run(robot, controller, duration, plant_dt=REFERENCE_DT)
    except SimulationDiverged as error:
        return LoopRow(**row, diverged_at=error.time)
    best = min(results, key=lambda result: result.info["wall_time"])
    wall, blocks = best.info["wall_time"], best.info["block_time"]
    spent = sum(blocks.values())
    per_ms = 1e6 / (1e3 * duration)  # s of wall time -> µs per simulated ms
    return LoopRow(
        **row,
        real_time_factor=duration / wall,
        us_per_ms=wall * per_ms,
        blocks_us_per_ms=spent * per_ms,
        plant_us_per_ms=blocks["plant"] * per_ms,
        observer_us_per_ms=blocks["observer"] * per_ms,
        controller_us_per_ms=blocks["controller"] * per_ms,
        blocks_share=spent / wall,
        loop_share=(wall - spent) / spent,
        plant_steps_per_tick=best.info["plant_steps"] / len(best["t"]),
        deviation=float(np.abs(best["e"] - reference["e"]).max()),
    )


def format_loop_table(rows: list[LoopRow]) -> str:
    """One line per run: the real-time factor, µs per simulated ms (all, blocks, each block),
    the blocks' and the loop's shares, plant steps per tick, deviation from the reference."""
    header = (
        f"{'robot':<12}{'controller':<11}{'x real':>7}{'us/ms':>7}{'blocks':>7}{'plant':>7}"
        f"{'obs.':>6}{'ctrl':>6}{'blocks %':>9}{'loop/blocks':>12}{'steps/tick':>11}"
        f"{'deviation':>11}"
    )
    lines = [
        f"closed loop at 1 kHz, best of the runs; deviation: from a {REFERENCE_DT:g} s fixed-step "
        "run, rad",
        header,
    ]
    for r in rows:
        start = f"{r.robot:<12}{r.controller:<11}"
        if r.diverged_at is not None:
            lines.append(f"{start}diverged at {r.diverged_at:.4g} s")
            continue
        lines.append(
            f"{start}{r.real_time_factor:>7.1f}{r.us_per_ms:>7.1f}{r.blocks_us_per_ms:>7.1f}"
            f"{r.plant_us_per_ms:>7.1f}{r.observer_us_per_ms:>6.1f}{r.controller_us_per_ms:>6.1f}"
            f"{100 * r.blocks_share:>9.0f}{100 * r.loop_share:>11.0f}%"
            f"{r.plant_steps_per_tick:>11.2f}{r.deviation:>11.1e}"
        )
    return "\n".join(lines)
