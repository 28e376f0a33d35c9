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

from .observers import DirectEKF, IndirectEKF
from .plant import FlexibleJointPlant
from .robot import Robot, load_robot, model_default_elasticity
from .state import JointState
from .trajectories import Sinusoid
from .vdc.controller import VDCController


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
class BenchRow:
    """One robot's cost of a vdcpin call beside a Pinocchio yardstick, both in µs."""

    robot: str
    nv: int
    cost_us: float
    pinocchio_us: float

    @property
    def ratio(self) -> float:
        """vdcpin's cost over the yardstick's."""
        return self.cost_us / self.pinocchio_us


def bench_plant(
    names: tuple[str, ...] = ("paper_2dof", "ur5", "panda"), dt: float = 1e-4
) -> list[BenchRow]:
    """Cost of one :meth:`FlexibleJointPlant.step` and of the 4 ABA calls it makes."""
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

        plant.reset(q=q)
        rows.append(BenchRow(name, model.nv, cost(step), cost(pinocchio_calls)))
    return rows


def first_call_seconds() -> float:
    """Time to load (or, the first time on a machine, compile and cache) the numba kernels."""
    started = timeit.default_timer()
    plant = FlexibleJointPlant(load_robot("paper_2dof"))
    plant.step(np.zeros(2), 1e-4)
    return timeit.default_timer() - started


def format_plant_table(rows: list[BenchRow]) -> str:
    """The rows as a text table."""
    lines = [
        "plant step (RK4: 4 x aba + the compiled kernels)",
        f"{'robot':<12}{'nv':>4}{'step µs':>10}{'pinocchio µs':>14}{'ratio':>8}",
    ]
    lines += [
        f"{r.robot:<12}{r.nv:>4}{r.cost_us:>10.2f}{r.pinocchio_us:>14.2f}{r.ratio:>8.2f}"
        for r in rows
    ]
    return "\n".join(lines)


def chain_robot(n: int) -> Robot:
    """A serial chain of ``n`` revolute links (axes alternating z, y), default elasticity.

    Each link is a 1 kg, 0.2 m slender body; the next joint sits at its end.
    """
    model = pin.Model()
    parent = 0
    for k in range(n):
        joint = pin.JointModelRZ() if k % 2 == 0 else pin.JointModelRY()
        placement = pin.SE3(np.eye(3), np.array([0.2 if k else 0.0, 0.0, 0.0]))
        parent = model.addJoint(parent, joint, placement, f"joint{k + 1}")
        inertia = pin.Inertia(1.0, np.array([0.1, 0.0, 0.0]), np.diag([1e-3, 4e-3, 4e-3]))
        model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
        model.addBodyFrame(f"link{k + 1}", parent, pin.SE3.Identity(), 0)
    return Robot(f"chain{n}", model, model_default_elasticity(model), urdf_path=None)


def bench_vdc(robots: list[Robot], dt: float = 1e-3) -> list[BenchRow]:
    """Cost of one :meth:`VDCController.update` (full state) and of one ``pinocchio.rnea``."""
    rows = []
    rng = np.random.default_rng(0)
    for robot in robots:
        model, data = robot.model, robot.model.createData()
        controller = VDCController(robot, dt=dt)
        plant = FlexibleJointPlant(robot)
        q = pin.neutral(model)
        v = 0.1 * rng.standard_normal(model.nv)
        plant.reset(q=q, v=v)
        K = robot.stiffness
        state = JointState(
            plant.q, plant.v, plant.phi, plant.dphi, plant.tau, K * (plant.dphi - v)
        )
        ones = np.ones(robot.nv)
        reference = Sinusoid(plant.phi, 0.1 * ones, ones, np.zeros(robot.nv))(0.1)

        def tick(controller=controller, reference=reference, state=state):
            controller.update(0.1, reference, state)

        def rnea(model=model, data=data, q=q, v=v):
            pin.rnea(model, data, q, v, v)

        rows.append(BenchRow(robot.name, model.nv, cost(tick), cost(rnea)))
    return rows


def growth_exponent(sizes: list[int], costs: list[float]) -> float:
    """Least-squares slope of log(cost) against log(size): 1 is linear growth."""
    return float(np.polyfit(np.log(sizes), np.log(costs), 1)[0])


def format_vdc_table(rows: list[BenchRow]) -> str:
    """The rows as a text table, with the growth of the tick over the chains.

    Besides the log-log exponent (pulled below 1 by a fixed cost per tick), the affine fit
    ``cost = a + b n`` separates the fixed cost ``a`` from the cost per link ``b``.
    """
    lines = [
        "VDC controller tick (rigid links + adaptation + flexible joints + derivatives)",
        f"{'robot':<12}{'nv':>4}{'tick µs':>11}{'rnea µs':>10}{'ratio':>9}",
    ]
    for r in rows:
        lines.append(
            f"{r.robot:<12}{r.nv:>4}{r.cost_us:>11.1f}{r.pinocchio_us:>10.2f}{r.ratio:>9.1f}"
        )
    chains = [r for r in rows if r.robot.startswith("chain")]
    if len(chains) >= 3:
        n = np.array([r.nv for r in chains], dtype=float)
        tick = np.array([r.cost_us for r in chains])
        per_link, fixed = np.polyfit(n, tick, 1)
        worst = np.max(np.abs(fixed + per_link * n - tick) / tick)
        big = n >= 16
        lines += [
            f"chains: tick = {fixed:.1f} µs + {per_link:.2f} µs x links "
            f"(largest deviation from the line {100 * worst:.1f} %)",
            f"growth exponent, 16-64 links: VDC tick {growth_exponent(n[big], tick[big]):.2f}, "
            f"rnea {growth_exponent(n[big], [r.pinocchio_us for r in chains if r.nv >= 16]):.2f}",
        ]
    return "\n".join(lines)


def bench_observers(
    names: tuple[str, ...] = ("paper_2dof", "ur5", "panda"), dt: float = 1e-3
) -> list[tuple[str, BenchRow]]:
    """Cost of one EKF update (predict + correct) beside the Pinocchio calls it makes.

    One update with one RK4 substep calls ``computeABADerivatives`` four times (the stages)
    and ``aba`` once (the acceleration of the estimate).
    """
    rows = []
    for name in names:
        robot = load_robot(name)
        model, data = robot.model, robot.model.createData()
        plant = FlexibleJointPlant(robot)
        y = np.concatenate([plant.phi, plant.dphi])
        u = plant.tau
        q, v = pin.neutral(model), np.zeros(model.nv)

        def pinocchio_calls(model=model, data=data, q=q, v=v, u=u):
            for _ in range(4):
                pin.computeABADerivatives(model, data, q, v, u)
            pin.aba(model, data, q, v, u)

        yardstick = cost(pinocchio_calls)
        for kind in (IndirectEKF, DirectEKF):
            observer = kind(robot, dt=dt)
            observer.update(None, y)

            def update(observer=observer, u=u, y=y):
                observer.update(u, y)

            rows.append((kind.__name__, BenchRow(name, model.nv, cost(update), yardstick)))
    return rows


def format_observer_table(rows: list[tuple[str, BenchRow]]) -> str:
    """The rows as a text table."""
    lines = [
        "EKF update (predict + correct; 4 x computeABADerivatives + 1 x aba)",
        f"{'observer':<13}{'robot':<12}{'nv':>4}{'update µs':>11}{'pinocchio µs':>14}{'ratio':>8}",
    ]
    for kind, r in rows:
        lines.append(
            f"{kind:<13}{r.robot:<12}{r.nv:>4}{r.cost_us:>11.1f}{r.pinocchio_us:>14.2f}"
            f"{r.ratio:>8.2f}"
        )
    return "\n".join(lines)
