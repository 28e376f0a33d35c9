"""Compare controllers on any robot: same trajectory, same plant, same sensors.

:func:`compare` runs each controller of :data:`vdcpin.controllers.CONTROLLER_NAMES` asked for,
keeps going when one diverges, and reports the metrics with the same JSON shape as
``vdcpin reproduce``; :func:`write_comparison` writes the table, the JSON, the figures (one per
topic, one curve per controller, PNG and SVG) and each run's :class:`~vdcpin.result.Result`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from .controllers import CONTROLLER_NAMES, make_controller, require_distinct, uses_observer
from .exceptions import ConfigError, SimulationDiverged
from .metrics import STARTS_ON_REFERENCE, report_entry, transient_end
from .observers.noise_file import read_observer
from .plots import plot_topic
from .result import Result, strict_json
from .robot import Robot
from .sensors import ENCODER_RESOLUTION, VELOCITY_NOISE, Sensors
from .simulation import control_ticks, simulate
from .trajectories import Trajectory, default_excitation, paper_trajectory
from .vdc.gains import link_names, load_gains

TRAJECTORIES = ("auto", "paper", "excitation")
#: Fade-in (and fade-out) of the default excitation, s, whatever the run's duration: a short
#: run then stays as gentle as a long run's start instead of fading in over a quarter of it.
#: 0.75 s is what the 3 s runs of the docs and the studies had (a quarter of 3 s), so they
#: are unchanged.
FADE_IN = 0.75


@dataclass(frozen=True)
class ComparisonSettings:
    """What every controller of a comparison shares.

    Attributes:
        controllers: Names (see :mod:`vdcpin.controllers`).
        trajectory: ``"paper"`` (eq. 59 on every joint, from rest at the neutral posture),
            ``"excitation"`` (:func:`vdcpin.trajectories.default_excitation`, inside the
            joint limits, from rest, faded in over :data:`FADE_IN` s), or ``"auto"``: the
            paper's on ``paper_2dof``, the excitation elsewhere.
        duration: Simulated time, s.
        start: How the plant and the observers start (:mod:`vdcpin.starts`): ``"rest"``
            (at rest where the trajectory starts, each observer from its first measurement),
            ``"paper"`` (there, moving at the trajectory's initial velocity, the observers
            told the state on the trajectory) or ``"on-trajectory"``.
        control_dt: Control and observer period, s.
        plant_dt: Fixed plant step, s (RK4); ``None``: the plant's own error-controlled steps.
        band: Settling band, rad.
        after: Start of the after-transient window, s; ``None``: 1 s, or half a run of 2 s
            or less (:func:`vdcpin.metrics.transient_end`).
        phi_noise: Motor encoder noise, rad (standard deviation), before quantisation.
        dphi_noise: Motor velocity noise, rad/s; by default
            :data:`~vdcpin.sensors.VELOCITY_NOISE`.
        phi_resolution: Motor encoder quantisation step, rad; by default
            :data:`~vdcpin.sensors.ENCODER_RESOLUTION` (0: none). Set both to 0 for ideal
            encoders.
        noise_seed: Seed of the encoder noise (the same sequence for every controller).
        torque_limit: Motor torque limits, N·m (N): one number or one per joint, at most the
            robot's own (:func:`vdcpin.simulation.simulate`), applied to every run and told
            to the controllers; ``None``: the robot's own. ``inf`` (no limit, where the robot
            has none) is written ``null`` in the JSON.
        gains: A VDC gains file for the VDC controllers; by default
            :func:`~vdcpin.vdc.controller.find_gains`.
        observer: An observer file (``vdcpin tune``'s ``ROBOT.observer.yaml``,
            :mod:`vdcpin.observers.noise_file`): the EKF's Q and R for every controller on the
            EKF; by default the EKF's own (the paper's).
        baseline_gains: A baselines file for the baselines (a block each); by default
            :func:`~vdcpin.baselines.gains.find_baselines_file`.
        log_every: Keep every k-th tick of each run (the metrics still take every tick).
        sensor_faults: Faults of the motor encoders (:mod:`vdcpin.faults`), for every run.
        motor_faults: Faults of the motors (:class:`vdcpin.faults.MotorFault`).
        hold: How the motors hold each command (:data:`vdcpin.simulation.HOLDS`).
        stream: Write each run's log to ``run_<name>/`` under the output directory as the
            run goes (:class:`vdcpin.result.ResultWriter`), so that memory stays flat
            whatever the duration; the results are then memory-mapped from there.
    """

    controllers: tuple[str, ...] = (
        "vdc-ekf",
        "vdc",
        "fl",
        "sp",
        "torque-pd",
        "ct-pd",
        "ct",
        "pd-gravity",
    )
    trajectory: str = "auto"
    duration: float = 5.0
    start: str = "rest"
    control_dt: float = 1e-3
    plant_dt: float | None = None
    band: float = 1.15e-3
    after: float | None = None
    phi_noise: float = 0.0
    dphi_noise: float = VELOCITY_NOISE
    phi_resolution: float = ENCODER_RESOLUTION
    noise_seed: int = 0
    torque_limit: float | tuple[float, ...] | None = None
    gains: str | None = None
    baseline_gains: str | None = None
    observer: str | None = None
    log_every: int = 1
    sensor_faults: tuple = ()
    motor_faults: tuple = ()
    hold: str = "zoh"
    stream: bool = False


@dataclass
class Comparison:
    """Runs and report of a comparison."""

    robot: Robot
    settings: ComparisonSettings
    results: dict[str, Result]
    report: dict


def desired_motion(robot: Robot, kind: str, duration: float) -> tuple[str, Trajectory, np.ndarray]:
    """The trajectory ``kind`` of :class:`ComparisonSettings` (``"auto"`` resolved) for a run
    of ``duration`` s, and the configuration the run starts from, at rest on it."""
    if kind not in TRAJECTORIES:
        raise ConfigError(
            f"unknown trajectory {kind!r}; choose from {', '.join(TRAJECTORIES)}",
            key="trajectory",
        )
    if kind == "auto":
        kind = "paper" if robot.name == "paper_2dof" else "excitation"
    neutral = pin.neutral(robot.model)
    if kind == "paper":
        return kind, paper_trajectory(robot.nv), neutral
    trajectory = default_excitation(robot, duration=duration, ramp=FADE_IN)
    return kind, trajectory, pin.integrate(robot.model, neutral, trajectory.start)


def compare(
    robot: Robot,
    settings: ComparisonSettings | None = None,
    *,
    out: Path | None = None,
    on_run: Callable[[str, Result, dict], None] | None = None,
) -> Comparison:
    """Run every controller of ``settings`` on ``robot``; diverged runs are reported as such.

    Args:
        robot: The robot, plant and controllers alike.
        settings: The runs; :class:`ComparisonSettings` by default.
        out: A directory where each run is saved (``run_<name>.npz``, or ``run_<name>/``
            when streamed) as soon as it ends, so that an interrupted comparison keeps the
            runs that finished.
        on_run: Called as each run ends (saved), with its controller's name, its result and
            its entry of the report: what an interrupted caller keeps.
    """
    settings = settings or ComparisonSettings()
    if settings.stream and out is None:
        raise ConfigError("a streamed comparison needs an output directory", key="stream")
    control_ticks(settings.duration, settings.control_dt, settings.plant_dt, least=2)
    require_distinct(settings.controllers)
    options = {} if settings.gains is None else {"gains": load_gains(settings.gains, robot)}
    options["baseline_gains"] = settings.baseline_gains
    if settings.observer is not None:
        if not any(uses_observer(name) for name in settings.controllers):
            raise ConfigError(
                "none of the controllers runs on the EKF: an observer file has nothing to set",
                key="observer",
            )
        options["observer_options"] = read_observer(settings.observer)
    for name in settings.controllers:  # every name checked before the runs
        make_controller(name, robot, dt=settings.control_dt, **options)
    kind, trajectory, start = desired_motion(robot, settings.trajectory, settings.duration)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    results, entries = {}, {}
    for name in settings.controllers:
        setup = make_controller(name, robot, dt=settings.control_dt, **options)
        sensors = Sensors(
            phi_noise=settings.phi_noise,
            dphi_noise=settings.dphi_noise,
            phi_resolution=settings.phi_resolution,
            seed=settings.noise_seed,
            faults=settings.sensor_faults,
        )
        try:
            result = simulate(
                robot,
                setup.controller,
                trajectory,
                duration=settings.duration,
                plant_dt=settings.plant_dt,
                observer=setup.observer,
                noise=sensors,
                initial_q=None if settings.start == "on-trajectory" else start,
                start=settings.start,
                torque_limit=settings.torque_limit,
                motor_faults=settings.motor_faults,
                hold=settings.hold,
                log_every=settings.log_every,
                stream=out / f"run_{name}" if settings.stream else None,
                band=settings.band,
                after=settings.after,
                power_flows=True,  # a figure of the comparison
            )
        except SimulationDiverged as error:
            result = error.signals
        result.info["controller"] = name
        if out is not None and not settings.stream:  # a streamed run is on disk already
            result.save(out / f"run_{name}.npz")
        results[name] = result
        entries[name] = report_entry(result, band=settings.band, after=settings.after)
        if on_run is not None:
            on_run(name, result, entries[name])
    report = {
        "controllers": entries,
        "settings": {
            **asdict(replace(settings, sensor_faults=(), motor_faults=())),
            "sensor_faults": [repr(fault) for fault in settings.sensor_faults],
            "motor_faults": [repr(fault) for fault in settings.motor_faults],
            "robot": robot.name,
            "trajectory_used": kind,
        },
    }
    return Comparison(robot, settings, results, report)


#: Table columns: header, how to get the figure from an entry, lower is better.
COLUMNS = (
    ("RMS |e| [rad]", lambda e: e["rms_norm"]),
    ("RMS |e| after [rad]", lambda e: math.sqrt(sum(x * x for x in e["rms_after"]))),
    ("settling [s]", lambda e: None if e["settling_time"] is None else _worst(e["settling_time"])),
    ("settled [s]", lambda e: _worst(e["settling_time_stay"])),
    ("max |u| [N·m]", lambda e: max(e["max_torque"])),
    ("max |u| after [N·m]", lambda e: max(e["max_torque_after"])),
    ("energy [N²m²s]", lambda e: e["control_energy"]),
    ("max motor speed [rad/s]", lambda e: max(e["max_motor_speed"])),
)


def _worst(values: list[float | None]) -> float:
    return math.inf if any(v is None for v in values) else max(values)


def _cell(value: float | None) -> str:
    if value is None:
        return "–"  # not measured: the footnote says why
    return "never" if math.isinf(value) else f"{value:.4g}"


def table_figures(report: dict) -> tuple[dict[str, list[float] | None], list[float]]:
    """The figures of :data:`COLUMNS` per controller (``None`` for a diverged run; a figure
    ``None`` where it is not measured) and the best (lowest) of each column."""
    figures = {
        name: None if entry["diverged"] else [get(entry) for _, get in COLUMNS]
        for name, entry in report["controllers"].items()
    }
    finite = [f for f in figures.values() if f is not None]
    columns = [[v for v in column if v is not None] for column in zip(*finite, strict=True)]
    return figures, [min(column, default=None) for column in columns]


def format_comparison_table(report: dict) -> str:
    """One row per controller, one column per metric; ``*`` marks the best of each column."""
    entries = report["controllers"]
    figures, best = table_figures(report)
    widths = [len(header) + 2 for header, _ in COLUMNS]
    lines = [
        f"{'controller':<18}"
        + "".join(f"{h:>{w}}" for (h, _), w in zip(COLUMNS, widths, strict=True))
    ]
    for name, values in figures.items():
        if values is None:
            lines.append(f"{name:<18}  diverged at {entries[name]['diverged_at']:.3g} s")
            continue
        cells = [
            _cell(v) + ("*" if v == b and v is not None else " ")
            for v, b in zip(values, best, strict=True)
        ]
        lines.append(
            f"{name:<18}" + "".join(f"{c:>{w}}" for c, w in zip(cells, widths, strict=True))
        )
    lines.append("* best of the column; 'after' is from the after-transient time on")
    unsettled = [name for name, entry in entries.items() if entry.get("settling_time_reason")]
    if unsettled:
        lines.append(f"– settling of {', '.join(unsettled)}: {STARTS_ON_REFERENCE}")
    return "\n".join(lines)


def write_comparison(comparison: Comparison, out: Path) -> list[Path]:
    """The table (text), the JSON, the figures and every run, in ``out``; returns the files."""
    out.mkdir(parents=True, exist_ok=True)
    robot, results = comparison.robot, comparison.results
    written = []
    table = out / "table.txt"
    table.write_text(format_comparison_table(comparison.report) + "\n")
    report = out / "metrics.json"
    report.write_text(strict_json(comparison.report, indent=2))
    written += [table, report]
    joints, links = robot.joint_names, link_names(robot.model)
    after = transient_end(comparison.settings.duration, comparison.settings.after)
    for signal, panels, start in (
        ("e", joints, 0.0),
        ("u", joints, min(0.1, after)),
        ("e_hat", joints, 0.0),
        ("theta_hat", links, 0.0),
        ("p_link", links, min(0.1, after)),
    ):
        written += plot_topic(
            results, signal, out / f"{signal}", panel_names=panels, range_from=start
        )
    if not comparison.settings.stream:  # a streamed run is in run_<name>/ already
        written += [result.save(out / f"run_{name}.npz") for name, result in results.items()]
    return written


def controller_names() -> str:
    """The accepted names, for help texts."""
    return ", ".join(CONTROLLER_NAMES) + " (a baseline with +ekf reads the indirect EKF)"
