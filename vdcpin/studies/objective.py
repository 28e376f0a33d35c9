r"""The one score every controller is tuned on, and the runs it is measured on.

A run **fails** when it diverges numerically (:class:`~vdcpin.exceptions.SimulationDiverged`)
or when it **loses the reference**: its link error exceeds :attr:`Objective.lost_error`
(:data:`LOST_ERROR`, 0.1 rad, about 6°, some hundred times what the controllers leave on the
bundled arms) on some joint at some tick; :math:`t_f` is when it diverged, or the first such
tick. A run that stays is scored by

.. math::

    j = \|e\|_{RMS, t \ge t_a} + w_u \frac{1}{T}\int_0^T u^T u\, dt + p_{sat}\, s,
    \qquad J = \frac{j}{1 + j} \in [0, 1),

and a failed one by :math:`J = 1 + p_{fail}\,(1 - t_f / T) \in [1, 1 + p_{fail}]`, so that
every run that stays beats every run that fails, and a late failure beats an early one (the
map :math:`j \mapsto j / (1 + j)` keeps the order of the runs that stay). Here
:math:`\|e\|_{RMS, t \ge t_a}` is the norm of the per-joint RMS link error after the transient
(rad; :func:`vdcpin.metrics.compute_metrics`), :math:`w_u` the energy weight (rad per N²·m²,
default 10⁻⁹: 100 N·m on each of six joints adds 6×10⁻⁵ rad), :math:`s` the share of ticks at
which some motor rides its torque limit, weighted by :math:`p_{sat}` (0.1 rad), and
:math:`p_{fail}` the failure penalty (1). Lower is better.

Tuning evaluates :math:`J` on the training run (``vdcpin compare``'s trajectory and start) and
reports it on a held-out run: another excitation inside the joint limits (a different
fundamental frequency, four components instead of three), so that gains fitted to one curve
show it.

**Robust tuning** scores a trial on :attr:`Robustness.plants` perturbed plants (4 by default)
with the objective's encoders (:attr:`Objective.phi_noise`, :attr:`Objective.dphi_noise`,
:attr:`Objective.phi_resolution`: real ones by default):
plant :math:`i` is drawn with :func:`~vdcpin.studies.perturbation.draw_case` from
:attr:`Robustness.perturbation` (by default :data:`TUNING_PERTURBATION`, the sweeps' ranges of
``docs/studies/robustness.yaml``) and the random generator seeded ``(seed, i)``, which then
seeds that plant's sensor noise: the same plants for every controller and every trial, the
controller and its observer always knowing the nominal robot. The trial's value is the **mean
of** :math:`J` over the plants; its 90th percentile (linear interpolation,
:func:`numpy.percentile`) and the number of failed runs are recorded beside it
(:class:`PlantsScore`). The held-out score is the same statistic on as many other plants
(seed :attr:`Robustness.held_out_seed`) on the held-out motion.

Every run is bounded in wall time (:attr:`Objective.wall_time_limit`): by default
:data:`WALL_TIME_BASE` plus :data:`WALL_TIME_PER_SECOND` per simulated second, far above what a
run takes, so that only a run that cannot make progress meets it (it raises
:class:`~vdcpin.exceptions.RunTimeLimitExceeded`: a failed trial, a sweep's row that raised).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from ..baselines import BASELINE_CLASSES
from ..comparison import FADE_IN, desired_motion
from ..config_file import positive_time
from ..controllers import make_controller
from ..exceptions import ConfigError, SimulationDiverged
from ..failures import first_line
from ..metrics import compute_metrics
from ..result import Result
from ..robot import Robot
from ..sensors import ENCODER_RESOLUTION, VELOCITY_NOISE, Sensors
from ..simulation import simulate
from ..trajectories import Trajectory, default_excitation
from .perturbation import Perturbation, draw_case, perturbed_robot

#: The default failure criterion: a run whose link error exceeds this on some joint at some tick
#: has lost the reference, rad.
LOST_ERROR = 0.1
#: The default wall-time limit of a run, s: this much...
WALL_TIME_BASE = 60.0
#: ... plus this much per simulated second, s/s. A 3 s run takes 0.16-1.8 s (paper_2dof, ur5
#: and panda with vdc-ekf and fl+ekf, measured on 2 cores at a load of 6): 50 times that, for a
#: loaded machine and a first run that loads its compiled kernels.
WALL_TIME_PER_SECOND = 10.0
#: The plants robust tuning draws from by default: the sweeps' ranges
#: (``docs/studies/robustness.yaml``), without their encoders (the objective's are used).
TUNING_PERTURBATION = Perturbation(
    mass=0.3,
    inertia=0.3,
    payload=(0.0, 2.0),
    stiffness=0.3,
    motor_inertia=0.3,
    motor_friction=(0.5, 2.0),
)


@dataclass(frozen=True)
class Objective:
    """How a run is scored (see the module docstring).

    Attributes:
        duration: Simulated time of each run, s.
        after: Start of the after-transient window, s; ``None``: as
            :func:`vdcpin.metrics.transient_end`.
        energy_weight: :math:`w_u`, rad per N²·m².
        saturation_penalty: :math:`p_{sat}`, rad per share of ticks on the limit.
        failure_penalty: :math:`p_{fail}`, how much an early failure scores above a late one.
        lost_error: The failure criterion, rad (:data:`LOST_ERROR`).
        control_dt: Control period, s.
        phi_noise: Motor encoder noise, rad (standard deviation), before quantisation.
        dphi_noise: Motor velocity noise, rad/s (:data:`~vdcpin.sensors.VELOCITY_NOISE`).
        phi_resolution: Encoder quantisation step, rad
            (:data:`~vdcpin.sensors.ENCODER_RESOLUTION`): real encoders by default.
        wall_time_limit: Largest wall time of a run, s; ``None``: :data:`WALL_TIME_BASE` plus
            :data:`WALL_TIME_PER_SECOND` times ``duration``.
    """

    duration: float = 3.0
    after: float | None = None
    energy_weight: float = 1e-9
    saturation_penalty: float = 0.1
    failure_penalty: float = 1.0
    lost_error: float = LOST_ERROR
    control_dt: float = 1e-3
    phi_noise: float = 0.0
    dphi_noise: float = VELOCITY_NOISE
    phi_resolution: float = ENCODER_RESOLUTION
    wall_time_limit: float | None = None

    def __post_init__(self) -> None:
        for key in ("duration", "control_dt"):
            if not getattr(self, key) > 0.0:
                raise ConfigError(f"must be positive, got {getattr(self, key)}", key=key)
        if not self.lost_error > 0.0:
            raise ConfigError(f"must be positive, got {self.lost_error}", key="lost_error")
        for key in ("energy_weight", "saturation_penalty", "failure_penalty"):
            if not getattr(self, key) >= 0.0:
                raise ConfigError(f"must not be negative, got {getattr(self, key)}", key=key)
        if self.wall_time_limit is not None:
            positive_time(self.wall_time_limit, "wall_time_limit")

    def run_time_limit(self) -> float:
        """The wall-time limit of each run, s (see :attr:`wall_time_limit`)."""
        if self.wall_time_limit is not None:
            return self.wall_time_limit
        return WALL_TIME_BASE + WALL_TIME_PER_SECOND * self.duration


def training_motion(robot: Robot, duration: float) -> tuple[Trajectory, np.ndarray]:
    """The training run's trajectory and start: ``vdcpin compare``'s."""
    _, trajectory, start = desired_motion(robot, "auto", duration)
    return trajectory, start


def held_out_motion(robot: Robot, duration: float) -> tuple[Trajectory, np.ndarray]:
    """The held-out run's: an excitation at 0.27 Hz with four components (the training
    excitation's is 0.2 Hz with three), inside the joint limits, from rest, faded in as
    the training run's."""
    trajectory = default_excitation(
        robot, duration=duration, ramp=FADE_IN, frequency=0.27, components=4
    )
    return trajectory, pin.integrate(robot.model, pin.neutral(robot.model), trajectory.start)


@dataclass(frozen=True)
class Score:
    """A run's score and its parts.

    Attributes:
        value: :math:`J` (module docstring).
        rms_after: The after-transient RMS of :math:`\\|e\\|`, rad (``None`` if diverged).
        energy: :math:`\\frac1T\\int u^T u\\,dt`, N²·m² (``None`` if diverged).
        saturated: Share of ticks on a torque limit.
        diverged_at: When the run diverged, s, or ``None``.
        wall_time: Wall-clock time of the run, s.
        failed_at: When the run failed (diverged, or lost the reference), s, or ``None``.
        failure: Why it failed, one line, or ``None``.
        rms_joints: The after-transient RMS of each joint's error, rad (``None`` if
            diverged).
    """

    value: float
    rms_after: float | None
    energy: float | None
    saturated: float
    diverged_at: float | None
    wall_time: float
    failed_at: float | None = None
    failure: str | None = None
    rms_joints: tuple[float, ...] | None = None


def score_run(
    robot: Robot,
    controller: str,
    gains: object | None,
    motion: tuple[Trajectory, np.ndarray],
    objective: Objective,
    *,
    plant: Robot | None = None,
    seed: int = 0,
    observer_options: dict | None = None,
) -> Score:
    """Run ``controller`` with ``gains`` on ``motion`` and score it.

    Args:
        robot: The robot the controller (and its observer) knows.
        controller: A controller name.
        gains: VDC gains or a baseline's; ``None``: the files found, else the defaults.
        motion: Trajectory and start configuration.
        objective: How the run is scored.
        plant: The robot simulated, if not ``robot`` (a perturbed plant).
        seed: Seed of the sensors' noise.
        observer_options: Passed to the observer (the EKF's ``Q`` and ``R``), if the
            controller has one.

    Raises:
        RunTimeLimitExceeded: The run took longer than ``objective.run_time_limit()``.
    """
    trajectory, start = motion
    baseline = controller.partition("+")[0] in BASELINE_CLASSES
    options = {} if gains is None else {"baseline_gains" if baseline else "gains": gains}
    setup = make_controller(
        controller,
        robot,
        dt=objective.control_dt,
        observer_options=observer_options,
        **options,
    )
    truth = plant if plant is not None else robot
    sensors = Sensors(
        phi_noise=objective.phi_noise,
        dphi_noise=objective.dphi_noise,
        phi_resolution=objective.phi_resolution,
        seed=seed,
    )
    began = time.perf_counter()
    try:
        result = simulate(
            truth,
            setup.controller,
            trajectory,
            duration=objective.duration,
            control_dt=objective.control_dt,
            observer=setup.observer,
            noise=sensors,
            initial_q=start,
            after=objective.after,
            progress=False,
            wall_time_limit=objective.run_time_limit(),
        )
    except SimulationDiverged as error:
        wall = time.perf_counter() - began
        at = float(error.time)
        value = _failed(objective, at)
        return Score(value, None, None, 0.0, at, wall, at, f"diverged: {first_line(str(error))}")
    wall = time.perf_counter() - began
    metrics = compute_metrics(result, after=objective.after)
    limit = np.broadcast_to(truth.torque_limit, (truth.nv,))
    u = np.asarray(result["u"])
    saturated = float(np.mean(np.any(np.abs(u) >= limit * (1 - 1e-9), axis=1)))
    rms = float(np.linalg.norm(metrics.rms_after))
    joints = tuple(float(x) for x in metrics.rms_after)
    energy = metrics.control_energy / objective.duration
    j = rms + objective.energy_weight * energy + objective.saturation_penalty * saturated
    lost = lost_reference(result, objective.lost_error, truth.joint_names)
    if lost is not None:
        at, reason = lost
        return Score(
            _failed(objective, at), rms, energy, saturated, None, wall, at, reason, joints
        )
    return Score(j / (1.0 + j), rms, energy, saturated, None, wall, rms_joints=joints)


def _failed(objective: Objective, at: float) -> float:
    """:math:`J` of a run that failed at ``at`` s (module docstring)."""
    late = min(max(at / objective.duration, 0.0), 1.0)
    return 1.0 + objective.failure_penalty * (1.0 - late)


def lost_reference(result: Result, bound: float, joints: list[str]) -> tuple[float, str] | None:
    """When and how a run lost the reference: the first tick at which some joint's error
    :math:`|e_i|` exceeds ``bound`` (rad), and a line saying where; ``None`` if it never did.

    Args:
        result: The run (``t``, s, and ``e``, rad).
        bound: The failure criterion, rad.
        joints: The joints' names, in the order of ``e``'s columns.
    """
    e = np.abs(np.asarray(result["e"]))
    beyond = np.flatnonzero(np.any(e > bound, axis=1))
    if not beyond.size:
        return None
    tick = int(beyond[0])
    joint = int(np.argmax(e[tick]))
    at = float(result["t"][tick])
    return at, (
        f"lost the reference: |e| = {e[tick, joint]:.3g} rad on joint {joints[joint]!r} at "
        f"t = {at:.3g} s (the criterion: {bound:g} rad)"
    )


@dataclass(frozen=True)
class Robustness:
    """The perturbed plants a tuning trial is scored on (see the module docstring).

    Four plants by default: one trial of four 3 s runs took 0.6 s (vdc-ekf), 1.1 s
    (torque-pd) and 2.2 s (fl+ekf) of CPU on paper_2dof, 1.1 s, 1.6 s and 3.4 s on ur5
    (measured on the 2-core machine, default gains).

    Attributes:
        plants: How many plants, N (at least 1).
        plants_seed: Seed of the training plants: plant ``i`` from ``(plants_seed, i)``.
        held_out_seed: Seed of the held-out plants (another than ``plants_seed``).
        perturbation: The ranges they are drawn from; its encoders are set aside (kept as
            ideal), as a trial's runs read the objective's.
    """

    plants: int = 4
    plants_seed: int = 0
    held_out_seed: int = 1
    perturbation: Perturbation = TUNING_PERTURBATION

    def __post_init__(self) -> None:
        if not (isinstance(self.plants, int) and self.plants >= 1):
            raise ConfigError(f"must be a whole number from 1, got {self.plants}", key="plants")
        ideal = replace(self.perturbation, phi_noise=0.0, dphi_noise=0.0, phi_resolution=0.0)
        object.__setattr__(self, "perturbation", ideal)  # what is recorded is what is used
        if self.plants_seed == self.held_out_seed:
            raise ConfigError(
                f"the held-out plants need another seed than the training ones "
                f"({self.plants_seed})",
                key="held_out_seed",
            )

    def draw(self, robot: Robot, *, held_out: bool = False) -> list[tuple[Robot, int]]:
        """The plants and the seeds of their sensor noise: the training plants, or the
        held-out ones."""
        seed = self.held_out_seed if held_out else self.plants_seed
        plants = []
        for i in range(self.plants):
            rng = np.random.default_rng([seed, i])
            case = draw_case(self.perturbation, robot.nv, rng)
            plants.append((perturbed_robot(robot, case), int(rng.integers(2**31))))
        return plants


@dataclass(frozen=True)
class PlantsScore:
    """A trial's score over its plants.

    Attributes:
        value: The mean of :math:`J` over the plants.
        p90: Their 90th percentile.
        failures: How many runs failed (diverged or lost the reference).
        scores: Each plant's :class:`Score`, in the plants' order.
    """

    value: float
    p90: float
    failures: int
    scores: tuple[Score, ...]


def score_plants(
    robot: Robot,
    controller: str,
    gains: object | None,
    motion: tuple[Trajectory, np.ndarray],
    objective: Objective,
    plants: list[tuple[Robot, int]],
    *,
    observer_options: dict | None = None,
) -> PlantsScore:
    """:func:`score_run` on each of ``plants`` (from :meth:`Robustness.draw`), the controller
    knowing ``robot``, and the statistics of the module docstring."""
    scores = tuple(
        score_run(
            robot,
            controller,
            gains,
            motion,
            objective,
            plant=plant,
            seed=seed,
            observer_options=observer_options,
        )
        for plant, seed in plants
    )
    values = np.array([score.value for score in scores])
    return PlantsScore(
        float(np.mean(values)),
        float(np.percentile(values, 90)),
        sum(score.failed_at is not None for score in scores),
        scores,
    )
