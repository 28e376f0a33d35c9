"""``vdcpin reproduce``: the paper's case, Table 4 beside the paper's, Fig. 3-6, JSON."""

from __future__ import annotations

import argparse
from dataclasses import fields
from pathlib import Path

from vdcpin.comparison import controller_names
from vdcpin.report import write_reproduction_report
from vdcpin.reproduction import (
    OBSERVER_STARTS,
    PLANES,
    RUN_LENGTHS,
    ReproductionSettings,
    choice_cases,
    choice_effects,
    explanations,
    format_choice_effects,
    reproduce,
    write_outputs,
)
from vdcpin.simulation import HOLDS
from vdcpin.starts import STARTS

from .help import DefaultsShown, non_negative, positive
from .log_size import MEMORY_LIMIT, check_log_size
from .report_options import (
    add_report_options,
    interactive_runs,
    launch_replay_server,
    replay_page,
)

PAPER_JOINTS = 2
"""Joints of the paper's arm, the robot of every run."""
#: The settings given as comma-separated names, not one option each: the start they run from.
LISTS = {"controllers": "--start", "beside_controllers": "--beside"}


def _lengths() -> str:
    return ", ".join(f"{start} {length:g} s" for start, length in RUN_LENGTHS.items())


#: Each setting's option: what it does, with its unit, and its choices or (a number) its type.
#: The default is shown by the formatter; a setting whose default is ``None`` says what it is.
OPTIONS = {
    "start": (
        "how the arm and the EKF start: paper (the arm at q = 0 moving at dq_d(0), the EKF told "
        "it is on the trajectory), rest (both at rest at q = 0) or on-trajectory",
        STARTS,
    ),
    "duration": (
        f"simulated time T, s (default: the start's, {_lengths()}; logs held at most "
        f"{MEMORY_LIMIT / 1e9:g} GB)",
        positive,
    ),
    "observer_start": (
        "the EKF's initial estimate: the start's, or from its first measurement",
        OBSERVER_STARTS,
    ),
    "beside": ("a second start whose Table 4 is shown beside", (*STARTS, "none")),
    "beside_duration": ("its simulated time, s (default: its start's)", positive),
    "control_dt": ("control and observer period, s", positive),
    "plant_dt": (
        "fixed RK4 plant step, s (default: the plant's own error-controlled steps)",
        positive,
    ),
    "plane": ("plane the arm moves in (gravity along the joint axes: horizontal)", PLANES),
    "band": ("settling band, rad", positive),
    "after": (
        "start of the after-transient window, s (default: 1, or half a run of 2 s or less)",
        non_negative,
    ),
    "derivatives": (
        "how VDC gets the derivatives it cannot measure: along the model's flow, the paper's"
        " filtered differences with the jerk from the model, or every one a filtered difference",
        ("model", "paper", "filtered"),
    ),
    "cutoff_hz": ("cut-off of the filters (--derivatives paper or filtered), Hz", positive),
    "derivative_model": (
        "the link parameters the model-based derivatives use",
        ("nominal", "estimate"),
    ),
    "initial_estimates": (
        "VDC's initial estimates, as a multiple of Table 1's values",
        non_negative,
    ),
    "adaptation_rate": (
        "adaptation rate rho of every parameter (default: Table 3's, 50 on every one)",
        non_negative,
    ),
    "motor_side": ("what VDC reads of the EKF's motor side", ("filtered", "measured")),
    "ct_pd_reading": ("accelerations of eq. (60)", ("actual", "desired")),
    "hold": ("how the motors hold each command over its period", HOLDS),
}


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``reproduce`` sub-command, one option per open choice of the paper."""
    parser = commands.add_parser(
        "reproduce",
        formatter_class=DefaultsShown,
        help="reproduce the paper's Table 4 and Fig. 3-6",
    )
    parser.add_argument(
        "--out",
        default="out/reproduce",
        help="directory of figures and runs (default: %(default)s)",
    )
    parser.add_argument("--json", help="write the figures as JSON here (default OUT/table4.json)")
    defaults = ReproductionSettings()
    for item in fields(ReproductionSettings):
        if item.name in (*LISTS, "choices_fixed_elsewhere"):
            continue
        value = getattr(defaults, item.name)
        text, kind = OPTIONS[item.name]
        choices = not callable(kind)  # the names, else a number's type
        parser.add_argument(
            f"--{item.name.replace('_', '-')}",
            type=str if choices else kind,
            default=value,
            choices=list(kind) if choices else None,
            help=text if value is None else f"{text} (default: %(default)s)",
        )
    for name, start in LISTS.items():
        parser.add_argument(
            f"--{name.replace('_', '-')}",
            default=",".join(getattr(defaults, name)),
            help=f"the controllers run from {start}, comma-separated: {controller_names()}",
        )
    parser.add_argument(
        "--choices",
        action="store_true",
        help="instead: VDC+EKF with each open choice of the paper flipped alone, one row each",
    )
    add_report_options(parser)
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run, print the table, write the files."""
    options = {
        item.name: getattr(args, item.name)
        for item in fields(ReproductionSettings)
        if item.name != "choices_fixed_elsewhere"
    }
    options.update((name, tuple(options[name].split(","))) for name in LISTS)
    options["beside"] = None if options["beside"] == "none" else options["beside"]
    settings = ReproductionSettings(**options)
    if args.choices:  # the choices' runs one at a time
        cases = choice_cases(settings).values()
        longest = max(cases, key=lambda case: case.run_length / case.control_dt)
        check_log_size(PAPER_JOINTS, 1, longest.run_length, longest.control_dt, streamable=False)
        print(format_choice_effects(choice_effects(settings)))
        return 0
    readings = [(settings.controllers, settings.run_length)]  # each one's runs held at once
    if settings.beside is not None:
        readings.append((settings.beside_controllers, settings.beside_run_length))
    for names, seconds in readings:
        check_log_size(PAPER_JOINTS, len(names), seconds, settings.control_dt, streamable=False)
    server = launch_replay_server(args)  # it starts while the runs go
    reproduction = reproduce(settings)
    print(reproduction.table())
    for line in explanations(reproduction.report):
        print(line)
    json_path = Path(args.json) if args.json else None
    written = write_outputs(reproduction, Path(args.out), json_path)
    for path in written:
        print(f"wrote {path}")
    pngs = [path for path in written if path.suffix == ".png"]
    replay = replay_page(args, reproduction.robot, reproduction.results, server=server)
    report = Path(args.out) / "report.html"
    write_reproduction_report(
        reproduction.report,
        pngs,
        report,
        replay_page=replay,
        results=interactive_runs(args, reproduction.results),
    )
    print(f"wrote {report}")
    return 0
