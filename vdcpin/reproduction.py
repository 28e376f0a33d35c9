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
from .exceptions import SimulationDiverged
from .metrics import report_entry
from .plots import plot_joint_signal
from .result import Result, strict_json
from .robot import Robot, load_robot
from .simulation import control_ticks, simulate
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


@dataclass(frozen=True)
class ReproductionSettings:
    """The paper's case and the choices it leaves open.

    Attributes:
        duration: Simulated time :math:`T` of eq. (61)-(62), s (not stated by the paper).
        control_dt: Control and observer period, s (the paper simulates in continuous time).
        plant_dt: Plant integration step, s. 5×10⁻⁴ s keeps the plant's energy test (drift
            below 10⁻⁶ over 2 s) and Table 4 within 10⁻⁷ relative of the run at 10⁻⁴ s (RMS),
            at a fifth of the cost.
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
        controllers: The runs.
        choices_fixed_elsewhere: Open choices settled in the robot's files, for the record.
    """

    duration: float = 3.0
    control_dt: float = 1e-3
    plant_dt: float = 5e-4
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
    controllers: tuple[str, ...] = (
        "vdc-ekf",
        "ct-pd",
        "ct-pd-stable",
        "fl+ekf",
        "sp+ekf",
        "torque-pd+ekf",
    )
    choices_fixed_elsewhere: dict = field(
        default_factory=lambda: {
            "I_o": "about the centre of mass (robots/paper_2dof.urdf)",
            "zero_posture": "both links along x at q = 0, start at rest there",
            "t_s_upper": "+500 N·m (robots/paper_2dof.gains.yaml)",
            "k_tau": "0.5, the stray cell of Table 3 (robots/paper_2dof.gains.yaml)",
            "observer": "indirect EKF, Q = 4 I, R = 0.1 I, P(0) = I, discretised Q dt, R / dt",
        }
    )


@dataclass
class Reproduction:
    """Runs and metrics of the paper's case."""

    settings: ReproductionSettings
    robot: Robot
    results: dict[str, Result]
    report: dict  # the JSON document

    def table(self) -> str:
        """Table 4, the paper's figures beside ours."""
        return format_table(self.report)


def reproduce(settings: ReproductionSettings | None = None) -> Reproduction:
    """Run the paper's case; a diverging controller is reported as such, the others go on."""
    settings = settings or ReproductionSettings()
    control_ticks(settings.duration, settings.control_dt, settings.plant_dt, least=2)
    require_distinct(settings.controllers)
    robot = load_robot("paper_2dof", gravity=PLANES[settings.plane])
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
    results, entries = {}, {}
    for name in settings.controllers:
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
                paper_trajectory(),
                duration=settings.duration,
                plant_dt=settings.plant_dt,
                observer=setup.observer,
                hold=settings.hold,
            )
        except SimulationDiverged as error:
            result = error.signals
        results[name] = result
        entries[name] = report_entry(result, band=settings.band, after=settings.after)
    explanation = {}
    if "ct-pd" in settings.controllers:
        literal = ComputedTorquePD(robot, dt=settings.control_dt, reading=settings.ct_pd_reading)
        eigenvalues = closed_loop_eigenvalues(robot, literal, np.zeros(robot.nv))
        explanation["ct-pd"] = {
            "linearisation_at_rest": "eigenvalues of the continuous closed loop at q = 0, 1/s",
            "largest_real_part": float(eigenvalues[0].real),
            "eigenvalues": [[float(z.real), float(z.imag)] for z in eigenvalues],
        }
    report = {
        "controllers": entries,
        "paper": PAPER_TABLE_4,
        "explanation": explanation,
        "settings": asdict(settings),
    }
    return Reproduction(settings, robot, results, report)


#: The open choices of the paper's case, each flipped alone from the defaults of
#: :class:`ReproductionSettings`: label, the settings changed.
OPEN_CHOICES = (
    ("theta(0) = 60 % of Table 1", {"initial_estimates": 0.6}),
    ("theta(0) = 180 % of Table 1", {"initial_estimates": 1.8}),
    ("VDC reads the encoders, not the EKF's phi", {"motor_side": "measured"}),
    ("control and EKF at 5 kHz", {"control_dt": 2e-4, "plant_dt": 1e-4}),
    ("rho = 0 (no adaptation)", {"adaptation_rate": 0.0}),
    ("rho = 5 on every parameter", {"adaptation_rate": 5.0}),
    ("derivatives from the estimates", {"derivative_model": "estimate"}),
    ("vertical plane", {"plane": "vertical"}),
)


def choice_effects(
    settings: ReproductionSettings | None = None, controller: str = "vdc-ekf"
) -> dict[str, dict]:
    """``controller``'s report entry with the defaults (``"as chosen"``) and with each of
    :data:`OPEN_CHOICES` flipped alone, by label."""
    base = replace(settings or ReproductionSettings(), controllers=(controller,))
    cases = {"as chosen": base}
    cases.update((label, replace(base, **changes)) for label, changes in OPEN_CHOICES)
    return {
        label: reproduce(case).report["controllers"][controller] for label, case in cases.items()
    }


def format_choice_effects(effects: dict[str, dict]) -> str:
    """One row per choice: RMS (10⁻³ rad), settling (enters / stays, s), peak torques (N·m)."""
    header = (
        f"{'choice':<44}{'RMS e1':>8}{'RMS e2':>8}{'enter 1/2 [s]':>15}{'stay 1/2 [s]':>14}"
        f"{'max u 1/2':>17}{'after':>15}"
    )
    lines = [header]
    for label, entry in effects.items():
        if entry["diverged"]:
            lines.append(f"{label:<44}diverged at {entry['diverged_at']:.3g} s")
            continue
        rms = [1e3 * x for x in entry["rms"]]
        enter, stay = entry["settling_time"], entry["settling_time_stay"]
        peak, after = entry["max_torque"], entry["max_torque_after"]
        lines.append(
            f"{label:<44}{rms[0]:>8.3f}{rms[1]:>8.3f}"
            f"{_pair(enter, '.2f'):>15}{_pair(stay, '.2f'):>14}"
            f"{_pair(peak, '.0f'):>17}{_pair(after, '.2f'):>15}"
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
    """One line per controller whose closed loop was linearised at rest: its largest real part
    (1/s), and whether that is why it diverges."""
    return [
        f"{name}: the closed loop linearised at rest has an eigenvalue with real part "
        f"{entry['largest_real_part']:+.3g} 1/s"
        + (" (unstable: this is why it diverges)" if entry["largest_real_part"] > 0 else "")
        for name, entry in report["explanation"].items()
    ]


def table4(report: dict) -> tuple[list[str], list[tuple[str, list[str]]]]:
    """Table 4: the paper's columns beside ours (RMS in 10⁻³ rad).

    Returns:
        The column headers and, per row, its label and one cell per column.
    """
    ours = report["controllers"]
    paper = report["paper"]
    columns = [(f"{n} paper", paper[n]) for n in ("vdc-ekf", "ct-pd") if n in paper]
    columns += [(f"{n} ours", entry) for n, entry in ours.items()]
    rows = [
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
    ]
    cells = [
        (
            label,
            [
                _cell(entry, key, joint, scale) if key in entry or entry.get("diverged") else "-"
                for _, entry in columns
            ],
        )
        for label, key, joint, scale in rows
    ]
    return [header for header, _ in columns], cells


def format_table(report: dict) -> str:
    """Table 4 as text: the paper's columns beside ours (RMS in 10⁻³ rad)."""
    headers, rows = table4(report)
    width = max(18, *(len(c) + 2 for c in headers))
    lines = [f"{'Table 4':<26}" + "".join(f"{c:>{width}}" for c in headers)]
    for label, cells in rows:
        lines.append(f"{label:<26}" + "".join(f"{c:>{width}}" for c in cells))
    return "\n".join(lines)


def write_outputs(reproduction: Reproduction, out: Path, json_path: Path | None) -> list[Path]:
    """Fig. 3-6 as PNG, each run's ``Result``, and the JSON report; returns the files."""
    out.mkdir(parents=True, exist_ok=True)
    results = reproduction.results
    figures = [  # the torques start with a short, very large peak: clip it to show the rest
        ("fig3_error_link1", "e", 0, 0.0),
        ("fig4_error_link2", "e", 1, 0.0),
        ("fig5_torque_joint1", "u", 0, 0.1),
        ("fig6_torque_joint2", "u", 1, 0.1),
    ]
    written = []
    for stem, signal, joint, start in figures:
        written += plot_joint_signal(results, signal, joint, out / stem, range_from=start)
    for name, result in results.items():
        written.append(result.save(out / f"run_{name}.npz"))
    json_path = json_path or out / "table4.json"
    json_path.parent.mkdir(parents=True, exist_ok=True)
    json_path.write_text(strict_json(reproduction.report, indent=2))
    written.append(json_path)
    return written
