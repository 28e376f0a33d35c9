"""The paper's case (section 6) in one call: runs, Table 4 beside the paper's, Fig. 3-6, JSON.

Every choice the paper leaves open is a field of :class:`ReproductionSettings` with the default
documented there; ``docs/paper.md`` discusses the evidence behind each.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from .analysis import closed_loop_eigenvalues
from .baselines import ComputedTorquePD
from .controllers import make_controller, require_distinct
from .exceptions import ConfigError, SimulationDiverged
from .metrics import report_entry
from .plots import plot_joint_signal
from .result import Result, strict_json
from .robot import Robot, load_robot
from .simulation import control_ticks, simulate
from .starts import STARTS, initial_state, trajectory_state
from .trajectories import paper_trajectory
from .vdc.controller import find_gains
from .vdc.parameters import nominal_parameters

#: Table 4 as printed; RMS read as 10⁻³ rad (the print gives no unit), times in s, N·m.
PAPER_TABLE_4 = {
    "vdc-ekf": {
        "rms": [0.649e-3, 0.619e-3],
        "rms_norm": 0.900e-3,
        "settling_time": [0.36, 0.37],
        "max_torque": [46.33, 14.39],
    },
    "ct-pd": {
        "rms": [2.20e-3, 1.60e-3],
        "rms_norm": 2.72e-3,
        "settling_time": [1.30, 1.34],
        "max_torque": [66.20, 19.64],
    },
}

PLANES = {"horizontal": [0.0, 0.0, -9.81], "vertical": [0.0, -9.81, 0.0]}
#: The EKF's initial estimate (:attr:`ReproductionSettings.observer_start`).
OBSERVER_STARTS = ("start", "measurement")


#: The run length of each start, s (:attr:`ReproductionSettings.duration` ``None``). The paper
#: reading's printed RMS needs :math:`T \\ge e(0)^2 / (2 \\lambda\\,\\mathrm{RMS}^2)`, about 12 s,
#: and its RMS of joint 1 is met at about 50 s (docs/paper.md); 3 s from rest and on the
#: trajectory (the transient is over by 1 s).
RUN_LENGTHS = {"paper": 50.0, "rest": 3.0, "on-trajectory": 3.0}

#: The controllers of each reading by default: the paper's two in the paper reading, and the
#: standard flexible-joint laws beside them from rest.
PAPER_CONTROLLERS = ("vdc-ekf", "ct-pd")
AT_REST_CONTROLLERS = ("vdc-ekf", "ct-pd", "ct-pd-stable", "fl+ekf", "sp+ekf", "torque-pd+ekf")


@dataclass(frozen=True)
class ReproductionSettings:
    """The paper's case and the choices it leaves open.

    Two readings of the paper's start are run, each at its run length: ``start`` (the paper
    reading by default) and ``beside`` (from rest by default), Table 4 shown for each.

    Attributes:
        start: How plant and observer start (:mod:`vdcpin.starts`): ``"paper"`` (the arm at
            :math:`q = 0` moving at :math:`\\dot q_d(0)`, the EKF told the state on the
            trajectory: the reading that reproduces Table 4), ``"rest"`` (both at rest at
            :math:`q = 0`, the EKF from its first measurement) or ``"on-trajectory"``.
        duration: Simulated time :math:`T` of eq. (61)-(62), s (not stated by the paper);
            ``None``: the start's :data:`RUN_LENGTHS`.
        observer_start: The EKF's initial estimate: ``"start"`` (the start's, as above) or
            ``"measurement"`` (from its first measurement whatever the start).
        beside: A second start whose Table 4 is shown beside (``None``: none).
        beside_duration: Its run length, s; ``None``: its :data:`RUN_LENGTHS`.
        control_dt: Control and observer period, s (the paper simulates in continuous time).
        plant_dt: Plant integration step, s (fixed RK4); ``None``: the plant's own
            error-controlled steps (:meth:`vdcpin.plant.FlexibleJointPlant.advance`), which
            keep Table 4 within 5×10⁻⁶ relative of fixed steps of 10⁻⁴ s in both readings
            (5×10⁻⁴ s fixed: 2×10⁻⁶) at 60 % of the cost of 5×10⁻⁴ s.
        plane: ``"horizontal"`` (gravity along the joint axes, the evidence's reading) or
            ``"vertical"``.
        band: Settling band, rad (paper: 1.15e-3).
        after: Start of the window of the after-transient peak torques, s; ``None``: 1 s, or
            half a run of 2 s or less (:func:`vdcpin.metrics.transient_end`).
        derivatives: How VDC gets the derivatives it cannot measure: ``"model"``,
            ``"paper"`` (the paper's filtered differences, the jerk from the model) or
            ``"filtered"`` (every one a filtered difference); see
            :mod:`vdcpin.vdc.derivatives`.
        cutoff_hz: Cut-off of the filters when ``derivatives`` is ``"paper"`` or
            ``"filtered"``, Hz.
        derivative_model: The parameters the model-based derivatives use: ``"nominal"``
            (the URDF's: Table 1) or ``"estimate"`` (VDC's current estimates).
        initial_estimates: :math:`\\hat\\theta(0)` as a multiple of Table 1's parameters (1:
            the true values; the paper does not say).
        adaptation_rate: :math:`\\rho` of every parameter, overriding Table 3's; ``None``:
            Table 3 (50 on all ten parameters of each link).
        motor_side: What VDC reads of the EKF's motor side: ``"filtered"`` (its estimate
            :math:`\\hat\\phi, \\hat{\\dot\\phi}`) or ``"measured"`` (the encoders).
        ct_pd_reading: Accelerations of eq. (60): ``"actual"`` or ``"desired"``.
        hold: How the motors hold each command: ``"zoh"`` (a zero-order hold, as a digital
            controller's output is) or ``"extrapolated"`` (:func:`vdcpin.simulation.simulate`).
        controllers: The runs of ``start``.
        beside_controllers: The runs of ``beside``.
        choices_fixed_elsewhere: Open choices settled in the robot's files, for the record.
    """

    start: str = "paper"
    duration: float | None = None
    observer_start: str = "start"
    beside: str | None = "rest"
    beside_duration: float | None = None
    control_dt: float = 1e-3
    plant_dt: float | None = None
    plane: str = "horizontal"
    band: float = 1.15e-3
    after: float | None = None
    derivatives: str = "model"
    cutoff_hz: float = 50.0
    derivative_model: str = "nominal"
    initial_estimates: float = 1.0
    adaptation_rate: float | None = None
    motor_side: str = "filtered"
    ct_pd_reading: str = "actual"
    hold: str = "zoh"
    controllers: tuple[str, ...] = PAPER_CONTROLLERS
    beside_controllers: tuple[str, ...] = AT_REST_CONTROLLERS
    choices_fixed_elsewhere: dict = field(
        default_factory=lambda: {
            "I_o": "about the centre of mass (robots/paper_2dof.urdf)",
            "zero_posture": "both links along x at q = 0, where every start but on-trajectory "
            "begins",
            "t_s_upper": "+500 N·m (robots/paper_2dof.gains.yaml)",
            "k_tau": "0.5, the stray cell of Table 3 (robots/paper_2dof.gains.yaml)",
            "observer": "indirect EKF, Q = 4 I, R = 0.1 I, P(0) = I, discretised Q dt, R / dt",
        }
    )

    @property
    def run_length(self) -> float:
        """:attr:`duration`, or the start's :data:`RUN_LENGTHS`, s."""
        return RUN_LENGTHS[self.start] if self.duration is None else self.duration

    @property
    def beside_run_length(self) -> float | None:
        """:attr:`beside_duration`, or its start's :data:`RUN_LENGTHS`, s (``None``: no
        second reading)."""
        if self.beside is None:
            return None
        return RUN_LENGTHS[self.beside] if self.beside_duration is None else self.beside_duration


@dataclass
class Reproduction:
    """Runs and metrics of the paper's case."""

    settings: ReproductionSettings
    robot: Robot
    results: dict[str, Result]
    report: dict  # the JSON document
    beside: dict[str, Result] = field(default_factory=dict)  # the runs of the second reading

    def table(self) -> str:
        """Table 4 of each reading, the paper's figures beside ours, and the deviations."""
        return format_table(self.report)


def reproduce(settings: ReproductionSettings | None = None) -> Reproduction:
    """Run the paper's case; a diverging controller is reported as such, the others go on."""
    settings = settings or ReproductionSettings()
    for name, value in (("start", settings.start), ("beside", settings.beside)):
        if value is not None and value not in STARTS:
            raise ConfigError(f"must be one of {', '.join(STARTS)}, got {value!r}", key=name)
    if settings.observer_start not in OBSERVER_STARTS:
        raise ConfigError(
            f"must be one of {', '.join(OBSERVER_STARTS)}, got {settings.observer_start!r}",
            key="observer_start",
        )
    readings = [(settings.start, settings.run_length, settings.controllers)]
    if settings.beside is not None:
        readings.append((settings.beside, settings.beside_run_length, settings.beside_controllers))
    for _, duration, names in readings:
        control_ticks(duration, settings.control_dt, settings.plant_dt, least=2)
        require_distinct(names)
    robot = load_robot("paper_2dof", gravity=PLANES[settings.plane])
    runs = [_reading(robot, settings, *reading) for reading in readings]
    (results, entries), *others = runs
    explanation = {}
    if any("ct-pd" in names for _, _, names in readings):
        literal = ComputedTorquePD(robot, dt=settings.control_dt, reading=settings.ct_pd_reading)
        eigenvalues = closed_loop_eigenvalues(robot, literal, np.zeros(robot.nv))
        explanation["ct-pd"] = {
            "linearisation_at_rest": "eigenvalues of the continuous closed loop at q = 0, 1/s",
            "largest_real_part": float(eigenvalues[0].real),
            "eigenvalues": [[float(z.real), float(z.imag)] for z in eigenvalues],
        }
    explanation["vdc"] = first_tick_torque(robot, settings)
    explanation["run_length"] = run_length_bound(robot, settings)
    report = {
        "reading": {"start": settings.start, "duration": settings.run_length},
        "controllers": entries,
        "deviation_percent": deviations(entries),
        "beside": None,
        "paper": PAPER_TABLE_4,
        "explanation": explanation,
        "settings": asdict(settings),
    }
    beside = {}
    if others:
        beside, beside_entries = others[0]
        report["beside"] = {
            "start": settings.beside,
            "duration": settings.beside_run_length,
            "controllers": beside_entries,
            "deviation_percent": deviations(beside_entries),
        }
    return Reproduction(settings, robot, results, report, beside)


def _reading(
    robot: Robot,
    settings: ReproductionSettings,
    start: str,
    duration: float,
    controllers: tuple[str, ...],
) -> tuple[dict[str, Result], dict[str, dict]]:
    """The runs of one start and their report entries, by controller."""
    gains = find_gains(robot)
    if settings.adaptation_rate is not None:
        gains = replace(gains, rho=np.full_like(gains.rho, settings.adaptation_rate))
    vdc_options = {
        "gains": gains,
        "derivatives": settings.derivatives,
        "cutoff_hz": settings.cutoff_hz,
        "derivative_model": settings.derivative_model,
        "theta_init": settings.initial_estimates * nominal_parameters(robot.model),
    }
    observer_options = {"motor_side": settings.motor_side}
    trajectory = paper_trajectory()
    initial = initial_state(robot, start, trajectory(0.0))
    if settings.observer_start == "measurement":
        initial = replace(initial, estimate=None)
    results, entries = {}, {}
    for name in controllers:
        setup = make_controller(
            name,
            robot,
            dt=settings.control_dt,
            observer_options=observer_options,
            **vdc_options,
        )
        if name == "ct-pd":
            setup.controller.reading = settings.ct_pd_reading
        try:
            result = simulate(
                robot,
                setup.controller,
                trajectory,
                duration=duration,
                plant_dt=settings.plant_dt,
                observer=setup.observer,
                start=initial,
                hold=settings.hold,
            )
        except SimulationDiverged as error:
            result = error.signals
        results[name] = result
        entries[name] = report_entry(result, band=settings.band, after=settings.after)
    return results, entries


#: The shift of the arm of :func:`first_tick_torque`, rad: its torque is linear in it to 10⁻⁴
#: relative from 10⁻⁵ to 1.2×10⁻³ rad.
SHIFT = 1e-4


def first_tick_torque(robot: Robot, settings: ReproductionSettings) -> dict:
    """How hard VDC's first tick answers an error it sees, N·m per rad: the torque of its
    first tick from the state on the trajectory with the arm (links and motors, the springs
    as they are) shifted back by :data:`SHIFT` on one joint, less the torque on the
    trajectory, over the shift,

    .. math:: \\partial u(0) / \\partial e_j(0) \\approx (u(e_j = s) - u(0)) / s,

    and the error :math:`e_1(0)` above which the first tick alone exceeds the paper's peak
    torque of joint 1 (:data:`PAPER_TABLE_4`), rad.
    """
    reference = paper_trajectory()(0.0)
    on = trajectory_state(robot, reference)
    slopes = np.empty((robot.nv, robot.nv))  # [torque of joint i, shift of joint j]
    torques = []
    for joint in range(-1, robot.nv):
        shift = np.zeros(robot.nv)
        if joint >= 0:
            shift[joint] = SHIFT
        controller = make_controller("vdc", robot, dt=settings.control_dt).controller
        controller.reset()
        seen = replace(on, q=on.q - shift, phi=on.phi - shift)
        torques.append(controller.update(0.0, reference, seen).copy())
        if joint >= 0:
            slopes[:, joint] = (torques[-1] - torques[0]) / SHIFT
    peak = PAPER_TABLE_4["vdc-ekf"]["max_torque"][0]
    return {
        "first_tick_torque_per_rad": "du_i(0)/de_j(0) [i][j], N·m/rad, the arm shifted on joint j",
        "slopes": slopes.tolist(),
        "torque_on_the_trajectory": torques[0].tolist(),
        "largest_unseen_error_1": float((peak - abs(torques[0][0])) / abs(slopes[0, 0])),
    }


def run_length_bound(robot: Robot, settings: ReproductionSettings) -> dict:
    """The shortest run whose RMS can be the paper's, per joint, s. An error that starts at
    :math:`e(0)` and decays at most as fast as :math:`e^{-\\lambda t}` (λ of eq. 19, the
    fastest decay the law asks for) has :math:`\\int_0^T e^2\\,dt \\ge e(0)^2 / (2\\lambda)`
    once the decay is over, so the printed RMS needs

    .. math:: T \\ge e(0)^2 / (2 \\lambda\\, \\mathrm{RMS}^2).
    """
    e0 = np.abs(paper_trajectory()(0.0).q)  # the arm starts at q = 0
    lam = find_gains(robot).joints.lam
    rms = np.asarray(PAPER_TABLE_4["vdc-ekf"]["rms"])
    return {
        "bound": "T >= e(0)^2 / (2 lambda RMS^2), s, with the paper's RMS of VDC+EKF",
        "e0": e0.tolist(),
        "lambda": np.asarray(lam, dtype=float).tolist(),
        "shortest": (e0**2 / (2.0 * lam * rms**2)).tolist(),
    }


#: The figures of Table 4 whose deviation from the print is reported (keys of the entries).
PRINTED_FIGURES = ("rms", "rms_norm", "settling_time", "max_torque")


def deviations(entries: dict[str, dict]) -> dict[str, dict]:
    """Each printed figure's deviation from :data:`PAPER_TABLE_4`, per cent,
    :math:`100\\,(x - x_{paper}) / x_{paper}`, for the controllers the paper prints (``None``
    where ours is not measured: diverged, or never settled)."""
    out = {}
    for name, printed in PAPER_TABLE_4.items():
        entry = entries.get(name)
        if entry is None:
            continue
        out[name] = {
            key: _percent(None if entry["diverged"] else entry[key], printed[key])
            for key in PRINTED_FIGURES
        }
    return out


def _percent(ours, printed):
    if isinstance(printed, list):
        ours = [None] * len(printed) if ours is None else ours
        return [_percent(x, p) for x, p in zip(ours, printed, strict=True)]
    return None if ours is None else 100.0 * (ours - printed) / printed


#: The open choices of the paper's case, each flipped alone from the defaults of
#: :class:`ReproductionSettings`: label, the settings changed.
OPEN_CHOICES = (
    ("start from rest (T = 3 s)", {"start": "rest", "duration": 3.0}),
    ("start on the trajectory (T = 3 s)", {"start": "on-trajectory", "duration": 3.0}),
    ("the EKF starts from its first measurement", {"observer_start": "measurement"}),
    ("T = 12 s", {"duration": 12.0}),
    ("T = 100 s", {"duration": 100.0}),
    ("theta(0) = 60 % of Table 1", {"initial_estimates": 0.6}),
    ("theta(0) = 180 % of Table 1", {"initial_estimates": 1.8}),
    ("VDC reads the encoders, not the EKF's phi", {"motor_side": "measured"}),
    ("control and EKF at 5 kHz", {"control_dt": 2e-4, "plant_dt": 1e-4}),
    ("rho = 0 (no adaptation)", {"adaptation_rate": 0.0}),
    ("rho = 5 on every parameter", {"adaptation_rate": 5.0}),
    ("derivatives from the estimates", {"derivative_model": "estimate"}),
    ("the paper's filtered derivatives", {"derivatives": "paper"}),
    ("vertical plane", {"plane": "vertical"}),
)


def choice_effects(
    settings: ReproductionSettings | None = None, controller: str = "vdc-ekf"
) -> dict[str, dict]:
    """``controller``'s report entry in each of :func:`choice_cases`, by label; each entry
    holds its run length ``T`` (s)."""
    return {
        label: {**reproduce(case).report["controllers"][controller], "T": case.run_length}
        for label, case in choice_cases(settings, controller).items()
    }


def choice_cases(
    settings: ReproductionSettings | None = None, controller: str = "vdc-ekf"
) -> dict[str, ReproductionSettings]:
    """The settings (``"as chosen"``) and each of :data:`OPEN_CHOICES` flipped alone, by
    label: ``controller`` alone, in ``start``'s reading only (no ``beside``)."""
    base = replace(settings or ReproductionSettings(), controllers=(controller,), beside=None)
    cases = {"as chosen": base}
    cases.update((label, replace(base, **changes)) for label, changes in OPEN_CHOICES)
    return cases


def format_choice_effects(effects: dict[str, dict]) -> str:
    """One row per choice: run length (s), RMS (10⁻³ rad), settling (enters / stays, s), peak
    torques (N·m, whole run and after the transient), RMS after the transient (10⁻³ rad)."""
    header = (
        f"{'choice':<44}{'T [s]':>7}{'RMS e1':>8}{'RMS e2':>8}{'enter 1/2 [s]':>15}"
        f"{'stay 1/2 [s]':>15}{'max u 1/2':>20}{'after':>17}{'RMS after':>18}"
    )
    lines = [header]
    for label, entry in effects.items():
        if entry["diverged"]:
            lines.append(f"{label:<44}{entry['T']:>7g} diverged at {entry['diverged_at']:.3g} s")
            continue
        rms = [1e3 * x for x in entry["rms"]]
        enter, stay = entry["settling_time"], entry["settling_time_stay"]
        peak, after = entry["max_torque"], entry["max_torque_after"]
        lines.append(
            f"{label:<44}{entry['T']:>7g}{rms[0]:>8.3f}{rms[1]:>8.3f}"
            f"{_pair(enter, '.2f'):>15}{_pair(stay, '.2f'):>15}"
            f"{_pair(peak, '.2f'):>20}{_pair(after, '.2f'):>17}"
            f"{_pair([1e3 * x for x in entry['rms_after']], '.4f'):>18}"
        )
    return "\n".join(lines)


def _pair(values: list[float | None] | None, spec: str) -> str:
    if values is None:
        return "–"  # not measured (settling of a run that starts on the reference)
    return " / ".join("never" if x is None else format(x, spec) for x in values)


def _cell(entry: dict, key: str, joint: int | None, scale: float = 1.0) -> str:
    if entry.get("diverged"):
        return f"diverged {entry['diverged_at']:.3g} s"
    value = entry[key]
    if value is None:
        return "–"  # not measured (settling of a run that starts on the reference)
    value = value if joint is None else value[joint]
    return "never" if value is None else f"{value * scale:.3f}"


def explanations(report: dict) -> list[str]:
    """What the report measured beside Table 4, one line each: the linearised closed loop of
    CT+PD at rest (its largest real part, 1/s, and whether that is why it diverges), VDC's
    first-tick torque per rad of error it sees, and the shortest run the paper's RMS allows."""
    explanation = report["explanation"]
    lines = []
    if "ct-pd" in explanation:
        part = explanation["ct-pd"]["largest_real_part"]
        lines.append(
            f"ct-pd: the closed loop linearised at rest has an eigenvalue with real part "
            f"{part:+.3g} 1/s" + (" (unstable: this is why it diverges)" if part > 0 else "")
        )
    if "vdc" in explanation:
        vdc = explanation["vdc"]
        lines.append(
            f"vdc: its first tick asks {vdc['slopes'][0][0]:.3g} N·m of joint 1 per rad of "
            "error it sees there: above "
            f"{1e3 * vdc['largest_unseen_error_1']:.3g} mrad, more than the paper's peak"
        )
    if "run_length" in explanation:
        shortest = " / ".join(f"{x:.3g}" for x in explanation["run_length"]["shortest"])
        lines.append(f"the paper's RMS needs a run of at least {shortest} s (joint 1 / 2)")
    return lines


#: Table 4's rows: label, the entry's key, the joint (``None``: the norm), the scale.
TABLE_4_ROWS = (
    ("RMS e1 [1e-3 rad]", "rms", 0, 1e3),
    ("RMS e2 [1e-3 rad]", "rms", 1, 1e3),
    ("RMS |e| [1e-3 rad]", "rms_norm", None, 1e3),
    ("settling 1 [s] (enters)", "settling_time", 0, 1.0),
    ("settling 2 [s] (enters)", "settling_time", 1, 1.0),
    ("settled 1 [s] (stays)", "settling_time_stay", 0, 1.0),
    ("settled 2 [s] (stays)", "settling_time_stay", 1, 1.0),
    ("max torque 1 [N·m]", "max_torque", 0, 1.0),
    ("max torque 2 [N·m]", "max_torque", 1, 1.0),
    ("max torque 1, t >= after", "max_torque_after", 0, 1.0),
    ("max torque 2, t >= after", "max_torque_after", 1, 1.0),
)


def readings(report: dict) -> list[tuple[str, dict]]:
    """The readings of a report: a title (the start and its run length) and the part of the
    report with its ``controllers`` and ``deviation_percent``, the main reading first."""
    parts = [(report["reading"], report)]
    if report.get("beside"):
        parts.append((report["beside"], report["beside"]))
    return [(f"start {r['start']}, T = {r['duration']:g} s", part) for r, part in parts]


#: A table: its column headers and, per row, its label and one cell per column.
Table = tuple[list[str], list[tuple[str, list[str]]]]


def table4(report: dict, part: dict | None = None) -> Table:
    """Table 4 of one reading (``part``, by default the main one; :func:`readings`): the
    paper's columns beside ours (RMS in 10⁻³ rad).

    Returns:
        The column headers and, per row, its label and one cell per column.
    """
    ours = (part or report)["controllers"]
    paper = report["paper"]
    columns = [(f"{n} paper", paper[n]) for n in ("vdc-ekf", "ct-pd") if n in paper]
    columns += [(f"{n} ours", entry) for n, entry in ours.items()]
    cells = [
        (
            label,
            [
                _cell(entry, key, joint, scale) if key in entry or entry.get("diverged") else "-"
                for _, entry in columns
            ],
        )
        for label, key, joint, scale in TABLE_4_ROWS
    ]
    return [header for header, _ in columns], cells


def deviation_table(part: dict) -> Table:
    """The deviation of each printed figure from the print, per cent, one column per
    controller the paper prints (``–``: not measured)."""
    deviation = part["deviation_percent"]
    rows = [row for row in TABLE_4_ROWS if row[1] in PRINTED_FIGURES]
    cells = [
        (
            label.split(" [")[0] + " [%]",
            [_signed(_at(figures[key], joint)) for figures in deviation.values()],
        )
        for label, key, joint, _ in rows
    ]
    return [f"{name} vs paper" for name in deviation], cells


def _at(value, joint: int | None):
    return value if joint is None else value[joint]


def _signed(percent: float | None) -> str:
    return "–" if percent is None else f"{percent:+.1f}"


def _text_table(title: str, headers: list[str], rows: list[tuple[str, list[str]]]) -> str:
    width = max(18, *(len(c) + 2 for c in headers))
    lines = [f"{title:<26}" + "".join(f"{c:>{width}}" for c in headers)]
    for label, cells in rows:
        lines.append(f"{label:<26}" + "".join(f"{c:>{width}}" for c in cells))
    return "\n".join(lines)


def format_table(report: dict) -> str:
    """Table 4 of each reading as text, the paper's columns beside ours (RMS in 10⁻³ rad),
    each followed by the deviations from the print."""
    blocks = []
    for title, part in readings(report):
        blocks.append(f"Table 4, {title}")
        blocks.append(_text_table("Table 4", *table4(report, part)))
        if part["deviation_percent"]:
            blocks.append(_text_table("deviation", *deviation_table(part)))
    return "\n".join(blocks)


#: The time Fig. 3-6 show, s: the transient and two periods of the reference after it (a
#: run of 50 s drawn whole shows neither).
FIGURE_SPAN = 3.0


def write_outputs(reproduction: Reproduction, out: Path, json_path: Path | None) -> list[Path]:
    """Fig. 3-6 of the main reading (its first :data:`FIGURE_SPAN`) as PNG, each run's
    ``Result`` (``run_<name>.npz``, and ``run_<start>_<name>.npz`` for the second reading),
    and the JSON report; returns the files."""
    out.mkdir(parents=True, exist_ok=True)
    results = reproduction.results
    # a start from rest opens with a short, very large peak: clip it to show the rest
    clip = 0.1 if reproduction.settings.start == "rest" else 0.0
    figures = [
        ("fig3_error_link1", "e", 0, 0.0),
        ("fig4_error_link2", "e", 1, 0.0),
        ("fig5_torque_joint1", "u", 0, clip),
        ("fig6_torque_joint2", "u", 1, clip),
    ]
    written = []
    for stem, signal, joint, start in figures:
        written += plot_joint_signal(
            results, signal, joint, out / stem, range_from=start, until=FIGURE_SPAN
        )
    for name, result in results.items():
        written.append(result.save(out / f"run_{name}.npz"))
    for name, result in reproduction.beside.items():
        written.append(result.save(out / f"run_{reproduction.settings.beside}_{name}.npz"))
    json_path = json_path or out / "table4.json"
    json_path.parent.mkdir(parents=True, exist_ok=True)
    json_path.write_text(strict_json(reproduction.report, indent=2))
    written.append(json_path)
    return written
