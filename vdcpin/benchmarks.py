"""Benchmarks: vdcpin's costs beside the Pinocchio calls they make, measured in the same run.

Figures are ratios to Pinocchio on the same machine, so they travel between machines better than
absolute times.
"""

from __future__ import annotations

import timeit
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .plant import FlexibleJointPlant
from .robot import load_robot


def cost(function: Callable[[], object], *, budget: float = 0.2, repeat: int = 5) -> float:
    """Best-of-``repeat`` cost of one call of ``function``, in µs.

    Each repeat runs the call for about ``budget`` seconds; the minimum over repeats is the
    figure least disturbed by the rest of the machine.
    """
    timer = timeit.Timer(function)
    number, _ = timer.autorange()
    number = max(1, int(number * budget / 0.2))
    return min(timer.repeat(repeat=repeat, number=number)) / number * 1e6


@dataclass(frozen=True)
class PlantBenchRow:
    """One robot's plant-step cost, in µs, beside the Pinocchio calls it makes."""

    robot: str
    nv: int
    step_us: float
    pinocchio_us: float

    @property
    def ratio(self) -> float:
        """Plant step over its Pinocchio calls (1 would be no overhead at all)."""
        return self.step_us / self.pinocchio_us


def bench_plant(
    names: tuple[str, ...] = ("paper_2dof", "ur5", "panda"), dt: float = 1e-4
) -> list[PlantBenchRow]:
    """Cost of one :meth:`FlexibleJointPlant.step` and of its 4 ABA + 4 integrate calls."""
    rows = []
    rng = np.random.default_rng(0)
    for name in names:
        robot = load_robot(name)
        plant = FlexibleJointPlant(robot)
        model, data = robot.model, robot.model.createData()
        q = pin.neutral(model)
        v = 0.1 * rng.standard_normal(model.nv)
        tau = rng.standard_normal(model.nv)
        u = plant.tau

        def step(plant=plant, u=u):
            plant.step(u, dt)

        def pinocchio_calls(model=model, data=data, q=q, v=v, tau=tau):
            for _ in range(4):
                pin.aba(model, data, q, v, tau)
                pin.integrate(model, q, v)

        plant.reset(q=q)
        step_us = cost(step)
        rows.append(PlantBenchRow(name, model.nv, step_us, cost(pinocchio_calls)))
    return rows


def format_plant_table(rows: list[PlantBenchRow]) -> str:
    """The rows as a text table."""
    lines = [
        "plant step (RK4: 4 x aba + 4 x integrate)",
        f"{'robot':<12}{'nv':>4}{'step µs':>10}{'pinocchio µs':>14}{'ratio':>8}",
    ]
    lines += [
        f"{r.robot:<12}{r.nv:>4}{r.step_us:>10.2f}{r.pinocchio_us:>14.2f}{r.ratio:>8.2f}"
        for r in rows
    ]
    return "\n".join(lines)
