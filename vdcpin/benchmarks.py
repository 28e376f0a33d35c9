"""Benchmarks: vdcpin's costs beside Pinocchio's, measured in the same run.

Figures are ratios to Pinocchio on the same machine, so they travel between machines better than
absolute times. Per robot, :func:`bench_robot` measures

- the VDC tick (:meth:`VDCController.update`, full state) beside one ``pinocchio.rnea``;
- one update of each EKF (predict + correct) beside one ``pinocchio.aba``;
- one plant step (RK4) beside the four ``pinocchio.aba`` calls it makes.

:func:`real_time_factor` times the paper's case (:func:`vdcpin.reproduce` with VDC + indirect
EKF at its default rates), and :func:`first_call_seconds` the loading (or, the first time on a
machine, compiling and caching on disk) of the compiled kernels.
"""

from __future__ import annotations

import timeit
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields, replace

import numpy as np
import pinocchio as pin

from .observers import DirectEKF, IndirectEKF
from .plant import FlexibleJointPlant
from .reproduction import ReproductionSettings, reproduce
from .robot import Robot, load_robot, model_default_elasticity
from .state import JointState
from .trajectories import Sinusoid
from .vdc.controller import VDCController

#: Parts of :func:`bench_robot`, each with the Pinocchio yardstick its ratio divides by.
PARTS = {"vdc": "rnea", "ekf": "aba", "ekf_direct": "aba", "plant": "plant_pinocchio"}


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
class SpeedRow:
    """One robot's costs, µs; a part not measured is ``None``.

    ``vdc``: one VDC tick; ``ekf``, ``ekf_direct``: one update of the indirect and the direct
    EKF; ``plant``: one plant step; ``rnea``, ``aba``: one call of each on the same model;
    ``plant_pinocchio``: the four ``aba`` calls of a plant step.
    """

    robot: str
    nv: int
    rnea: float
    aba: float
    plant_pinocchio: float
    vdc: float | None = None
    ekf: float | None = None
    ekf_direct: float | None = None
    plant: float | None = None

    def ratio(self, part: str) -> float | None:
        """The part's cost over its yardstick's (see :data:`PARTS`)."""
        value = getattr(self, part)
        return None if value is None else value / getattr(self, PARTS[part])

    def to_dict(self) -> dict:
        """The costs and the ratios, for JSON."""
        entry = asdict(self)
        entry["ratios"] = {part: self.ratio(part) for part in PARTS}
        return entry


#: Position limit of every joint of :func:`chain_robot`, rad.
CHAIN_JOINT_RANGE = 0.15


def chain_robot(n: int) -> Robot:
    """A serial chain of ``n`` revolute links (axes alternating z, y), default elasticity.

    Each link is a 1 kg, 0.2 m slender body; the next joint sits at its end. Each joint
    turns within ±``CHAIN_JOINT_RANGE`` rad, as a hyper-redundant arm's short-range joints
    do: ``vdcpin compare``'s excitation (half of that room, on every joint) is then a motion
    a 64-link chain on its default springs can follow; at ±π, the default's room for an
    unlimited joint, no controller keeps a 16-link chain's springs within a radian.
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
    model.lowerPositionLimit = np.full(n, -CHAIN_JOINT_RANGE)
    model.upperPositionLimit = np.full(n, CHAIN_JOINT_RANGE)
    return Robot(f"chain{n}", model, model_default_elasticity(model), urdf_path=None)


def bench_robot(
    robot: Robot,
    parts: tuple[str, ...] = tuple(PARTS),
    *,
    control_dt: float = 1e-3,
    plant_dt: float = 1e-4,
    budget: float = 0.2,
) -> SpeedRow:
    """Costs of ``parts`` (names of :data:`PARTS`) and of the yardsticks, on a state near rest.

    Args:
        robot: The robot.
        parts: What to measure.
        control_dt: Period of the controller and the observers, s.
        plant_dt: Plant step, s.
        budget: Seconds per repeat of each measurement (:func:`cost`).
    """
    unknown = set(parts) - set(PARTS)
    if unknown:
        raise ValueError(f"unknown benchmark parts {sorted(unknown)}; choose from {list(PARTS)}")
    rng = np.random.default_rng(0)
    model, data = robot.model, robot.model.createData()
    plant = FlexibleJointPlant(robot)
    plant.reset(q=pin.neutral(model), v=0.1 * rng.standard_normal(model.nv))
    q, v, tau = plant.q, plant.v, plant.tau
    u = tau.copy()

    def timed(function: Callable[[], object]) -> float:
        return cost(function, budget=budget)

    def rnea() -> None:
        pin.rnea(model, data, q, v, v)

    def aba() -> None:
        pin.aba(model, data, q, v, tau)

    def four_aba() -> None:
        for _ in range(4):
            pin.aba(model, data, q, v, tau)

    costs = {}
    if "vdc" in parts:
        controller = VDCController(robot, dt=control_dt)
        state = JointState(q, v, plant.phi, plant.dphi, tau, robot.stiffness * (plant.dphi - v))
        ones = np.ones(robot.nv)
        reference = Sinusoid(plant.phi, 0.1 * ones, ones, np.zeros(robot.nv))(0.1)
        costs["vdc"] = timed(lambda: controller.update(0.1, reference, state))
    y = np.concatenate([plant.phi, plant.dphi])
    for part, kind in (("ekf", IndirectEKF), ("ekf_direct", DirectEKF)):
        if part in parts:
            observer = kind(robot, dt=control_dt)
            observer.update(None, y)
            costs[part] = timed(lambda observer=observer: observer.update(u, y))
    if "plant" in parts:
        costs["plant"] = timed(lambda: plant.step(u, plant_dt))
    return SpeedRow(robot.name, model.nv, timed(rnea), timed(aba), timed(four_aba), **costs)


def growth_exponent(sizes: list[int], costs: list[float]) -> float:
    """Least-squares slope of log(cost) against log(size): 1 is linear growth."""
    return float(np.polyfit(np.log(sizes), np.log(costs), 1)[0])


def chain_growth(rows: list[SpeedRow], smallest: int = 16) -> dict[str, float]:
    """Growth exponent of every measured part and yardstick over the chains of ``smallest``
    links or more (at least two chains needed, else empty)."""
    chains = [r for r in rows if r.robot.startswith("chain") and r.nv >= smallest]
    if len(chains) < 2:
        return {}
    sizes = [r.nv for r in chains]
    names = [f.name for f in fields(SpeedRow)][2:]
    return {
        name: growth_exponent(sizes, [getattr(r, name) for r in chains])
        for name in names
        if all(getattr(r, name) is not None for r in chains)
    }


def first_call_seconds() -> float:
    """Seconds to build the paper robot's plant, VDC controller and EKFs and call each once:
    mostly loading the compiled kernels from numba's on-disk cache (compiling them, the first
    time on a machine)."""
    started = timeit.default_timer()
    robot = load_robot("paper_2dof")
    plant = FlexibleJointPlant(robot)
    plant.step(np.zeros(2), 1e-4)
    state = JointState(plant.q, plant.v, plant.phi, plant.dphi, plant.tau, np.zeros(2))
    ones = np.ones(2)
    reference = Sinusoid(0.0 * ones, 0.1 * ones, ones, 0.0 * ones)(0.0)
    VDCController(robot, dt=1e-3).update(0.0, reference, state)
    y = np.concatenate([plant.phi, plant.dphi])
    for kind in (IndirectEKF, DirectEKF):
        observer = kind(robot, dt=1e-3)
        observer.update(None, y)
        observer.update(np.zeros(2), y)
    return timeit.default_timer() - started


#: The paper's case :func:`real_time_factor` times: VDC + indirect EKF, from rest, 1 kHz,
#: fixed plant steps of 5×10⁻⁴ s, no second reading.
SPEED_CASE = ReproductionSettings(
    start="rest", controllers=("vdc-ekf",), beside=None, control_dt=1e-3, plant_dt=5e-4
)


def real_time_factor(duration: float = 10.0, repeat: int = 3) -> dict[str, float]:
    """Simulated over wall-clock seconds of the paper's case with VDC + indirect EKF from rest,
    at 1 kHz with fixed plant steps of 5×10⁻⁴ s (:data:`SPEED_CASE`: the case is fixed, so that
    its figure compares across versions), from the fastest of ``repeat`` runs (as :func:`cost`:
    the run least disturbed by the machine)."""
    settings = replace(SPEED_CASE, duration=duration)
    walls = []
    for _ in range(repeat):
        started = timeit.default_timer()
        reproduce(settings)
        walls.append(timeit.default_timer() - started)
    wall = min(walls)
    return {
        "simulated_s": duration,
        "wall_s": wall,
        "real_time_factor": duration / wall,
        "runs": repeat,
        "control_dt": settings.control_dt,
        "plant_dt": settings.plant_dt,
    }


def _cell(value: float | None, width: int, digits: int) -> str:
    return f"{'-':>{width}}" if value is None else f"{value:>{width}.{digits}f}"


def format_table(rows: list[SpeedRow]) -> str:
    """The rows as one text table (µs, and each part's ratio to its yardstick), with the
    chains' growth exponents and the affine fit of the VDC tick."""
    header = (
        f"{'robot':<11}{'nv':>3}{'rnea':>7}{'aba':>7}"
        f"{'VDC tick':>10}{'/rnea':>6}{'EKF':>8}{'/aba':>6}{'EKF dir.':>9}{'/aba':>6}"
        f"{'plant':>8}{'/4aba':>6}"
    )
    lines = ["costs in µs; ratios to Pinocchio measured in the same run", header]
    for r in rows:
        lines.append(
            f"{r.robot:<11}{r.nv:>3}{r.rnea:>7.2f}{r.aba:>7.2f}"
            f"{_cell(r.vdc, 10, 1)}{_cell(r.ratio('vdc'), 6, 1)}"
            f"{_cell(r.ekf, 8, 1)}{_cell(r.ratio('ekf'), 6, 1)}"
            f"{_cell(r.ekf_direct, 9, 1)}{_cell(r.ratio('ekf_direct'), 6, 1)}"
            f"{_cell(r.plant, 8, 1)}{_cell(r.ratio('plant'), 6, 2)}"
        )
    growth = chain_growth(rows)
    if growth:
        lines.append(
            "growth exponent over the chains of 16+ links: "
            + ", ".join(f"{name} {value:.2f}" for name, value in growth.items())
        )
    chains = [r for r in rows if r.robot.startswith("chain") and r.vdc is not None]
    if len(chains) >= 3:
        n = np.array([r.nv for r in chains], dtype=float)
        tick = np.array([r.vdc for r in chains])
        per_link, fixed = np.polyfit(n, tick, 1)
        worst = np.max(np.abs(fixed + per_link * n - tick) / tick)
        lines.append(
            f"VDC tick over the chains: {fixed:.1f} µs + {per_link:.2f} µs x links "
            f"(largest deviation from the line {100 * worst:.1f} %)"
        )
    return "\n".join(lines)
