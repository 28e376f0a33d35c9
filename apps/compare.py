"""``vdcpin compare --robot NAME_OR_URDF``: every controller on the same task, side by side."""

from __future__ import annotations

import argparse
from pathlib import Path

from vdcpin.comparison import (
    TRAJECTORIES,
    ComparisonSettings,
    compare,
    controller_names,
    format_comparison_table,
    write_comparison,
)
from vdcpin.exceptions import ConfigError
from vdcpin.faults import Delay, Dropout, MotorFault, StuckEncoder
from vdcpin.report import write_comparison_report
from vdcpin.result import strict_json
from vdcpin.robot import load_robot
from vdcpin.simulation import HOLDS
from vdcpin.starts import STARTS

from .help import DefaultsShown, count, counted, non_negative, positive
from .log_size import MEMORY_LIMIT, check_log_size
from .report_options import (
    add_report_options,
    interactive_runs,
    launch_replay_server,
    replay_page,
)
from .view import serve_until_interrupted


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``compare`` sub-command."""
    defaults = ComparisonSettings()
    parser = commands.add_parser(
        "compare", formatter_class=DefaultsShown, help="compare controllers on a robot"
    )
    parser.add_argument("--robot", required=True, help="robot name or path to a .urdf")
    parser.add_argument("--elastic", help="elasticity sidecar (default: found, or defaults)")
    parser.add_argument("--tip", help="end link of the chain, for branching trees")
    parser.add_argument(
        "--gains", help="VDC gains file (default: <urdf stem>.gains.yaml beside the URDF, or ours)"
    )
    parser.add_argument(
        "--baseline-gains",
        help="baselines file, a block per baseline (default: <urdf stem>.baselines.yaml beside "
        "the URDF, or ours, or the defaults)",
    )
    parser.add_argument(
        "--observer",
        help="observer file, the EKF's Q and R for every controller on the EKF (vdcpin tune's "
        "ROBOT.observer.yaml; default: the paper's)",
    )
    parser.add_argument(
        "--controllers", default=",".join(defaults.controllers), help=controller_names()
    )
    parser.add_argument(
        "--trajectory",
        default=defaults.trajectory,
        choices=TRAJECTORIES,
        help="paper: eq. (59) on every joint; excitation: sums of sinusoids inside the joint "
        "limits; auto: the paper's on paper_2dof, the excitation elsewhere (default: auto)",
    )
    parser.add_argument(
        "--duration",
        type=positive,
        default=defaults.duration,
        help="simulated time of each run, s (the runs' logs held in memory at most "
        f"{MEMORY_LIMIT / 1e9:g} GB, streamed at most the disk's free space)",
    )
    parser.add_argument(
        "--start",
        default=defaults.start,
        choices=STARTS,
        help="rest: at rest where the trajectory starts, each observer from its first "
        "measurement; paper: there, moving at the trajectory's initial velocity, the observers "
        "told the state on the trajectory; on-trajectory: plant and observers on it",
    )
    parser.add_argument(
        "--control-dt",
        type=positive,
        default=defaults.control_dt,
        help="control and observer period, s",
    )
    parser.add_argument(
        "--plant-dt",
        type=positive,
        default=defaults.plant_dt,
        help="fixed plant step, s (default: the plant chooses its steps to its tolerance)",
    )
    parser.add_argument(
        "--after",
        type=non_negative,
        default=defaults.after,
        help="start of the after-transient window, s (default: 1, or half a run of 2 s or less)",
    )
    sensing = parser.add_argument_group(
        "motor encoders (default: 18 bits per turn and 0.01 rad/s velocity noise, as a real "
        "arm's; 0 for all three: ideal)"
    )
    sensing.add_argument(
        "--phi-noise",
        type=non_negative,
        default=defaults.phi_noise,
        help="encoder noise before quantisation, rad (standard deviation)",
    )
    sensing.add_argument(
        "--dphi-noise",
        type=non_negative,
        default=defaults.dphi_noise,
        help="velocity noise, rad/s (standard deviation)",
    )
    sensing.add_argument(
        "--phi-resolution",
        type=non_negative,
        default=defaults.phi_resolution,
        help="encoder quantisation step, rad",
    )
    sensing.add_argument(
        "--noise-seed", type=int, default=defaults.noise_seed, help="seed of the encoder noise"
    )
    parser.add_argument(
        "--torque-limit",
        help="motor torque limits, N·m: one number, or one per joint comma-separated "
        "(default: the robot's); applied by the drives and told to the controllers",
    )
    faults = parser.add_argument_group("faults (joints by index from 0, times in s)")
    faults.add_argument("--delay", type=count, help="motor encoder readings TICKS ticks late")
    faults.add_argument(
        "--dropout", metavar="START:TICKS[:PERIOD]", help="encoder readings held for TICKS ticks"
    )
    faults.add_argument(
        "--stuck", metavar="JOINT:START", help="a motor encoder stuck from START on"
    )
    faults.add_argument(
        "--motor-fault",
        metavar="JOINT:START:FRACTION",
        help="a motor that delivers FRACTION of its torque from START on",
    )
    parser.add_argument(
        "--hold",
        default=defaults.hold,
        choices=HOLDS,
        help="how the motors hold each command over its period: zoh (zero-order, the "
        "paper's) or extrapolated (to the middle of the period, no half-period delay)",
    )
    parser.add_argument(
        "--log-every",
        type=count,
        default=1,
        help="keep every k-th tick of each run (the metrics still take every tick)",
    )
    parser.add_argument(
        "--stream",
        action="store_true",
        help="write each run's log to OUT/run_<controller>/ as it goes (memory stays flat "
        "for long runs)",
    )
    parser.add_argument("--out", default="out/compare", help="directory of the results")
    add_report_options(parser)
    parser.add_argument("--html", help="also write the 3-D playback as one HTML file")
    parser.add_argument(
        "--view", action="store_true", help="play the runs back in the browser (127.0.0.1)"
    )
    parser.set_defaults(run=run)


def _numbers(text: str | None) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        return tuple(float(item) for item in text.split(","))
    except ValueError:
        raise ConfigError(f"not numbers: {text!r}", key="torque_limit") from None


def _faults(kind: type, key: str, spec: str | None, types: tuple, least: int = 0) -> tuple:
    """The fault of the ``--key`` option's ``A:B[:C]`` spec (at least ``least`` fields, all by
    default), as a tuple (empty if not given)."""
    if spec is None:
        return ()
    parts = spec.split(":")
    if not (least or len(types)) <= len(parts) <= len(types):
        raise ConfigError(f"expected fields {':'.join('X' * len(types))}, got {spec!r}", key=key)
    try:
        values = [cast(part) for cast, part in zip(types, parts, strict=False)]
    except ValueError:
        raise ConfigError(f"not numbers: {spec!r}", key=key) from None
    return (kind(*values),)


def _sensor_faults(args: argparse.Namespace) -> tuple:
    delay = () if args.delay is None else (Delay(args.delay),)
    dropout = _faults(Dropout, "dropout", args.dropout, (float, int, float), least=2)
    return delay + dropout + _faults(StuckEncoder, "stuck", args.stuck, (int, float))


def run(args: argparse.Namespace) -> int:
    """Run, print the table, write the files, optionally show the playback."""
    out = Path(args.out)
    html_dir = Path(args.html).parent if args.html else None
    if html_dir is not None and not (html_dir.is_dir() or html_dir.resolve() == out.resolve()):
        raise ConfigError(f"no directory {html_dir}", key="html")  # before the runs, not after
    robot = load_robot(args.robot, elastic=args.elastic, tip=args.tip)
    settings = ComparisonSettings(
        controllers=tuple(name.strip() for name in args.controllers.split(",")),
        trajectory=args.trajectory,
        duration=args.duration,
        start=args.start,
        control_dt=args.control_dt,
        plant_dt=args.plant_dt,
        after=args.after,
        gains=args.gains,
        baseline_gains=args.baseline_gains,
        observer=args.observer,
        phi_noise=args.phi_noise,
        dphi_noise=args.dphi_noise,
        phi_resolution=args.phi_resolution,
        noise_seed=args.noise_seed,
        torque_limit=_numbers(args.torque_limit),
        log_every=args.log_every,
        hold=args.hold,
        stream=args.stream,
        sensor_faults=_sensor_faults(args),
        motor_faults=_faults(MotorFault, "motor_fault", args.motor_fault, (int, float, float)),
    )
    runs = len(settings.controllers)
    stream = out if settings.stream else None
    check_log_size(
        robot.nv,
        runs,
        settings.duration,
        settings.control_dt,
        log_every=settings.log_every,
        stream=stream,
    )
    server = launch_replay_server(args, wanted=bool(args.html))  # it starts while the runs go
    finished = {}  # each run's report entry as it ends, for an interruption to keep
    try:
        comparison = compare(
            robot, settings, out=out, on_run=lambda name, _, entry: finished.update({name: entry})
        )
    except KeyboardInterrupt:
        _keep_finished(finished, out)
        raise
    controllers = counted(runs, "controller")
    print(f"{robot.name}: {controllers}, {settings.duration:g} s")
    print(format_comparison_table(comparison.report))
    written = write_comparison(comparison, out)
    for path in written:
        print(f"wrote {path}")
    pngs = [path for path in written if path.suffix == ".png"]
    title = f"vdcpin compare: {robot.name}, {controllers}"
    replay = replay_page(args, robot, comparison.results, wanted=bool(args.html), server=server)
    if args.html:
        from vdcpin.visualization.playback import save_page

        print(f"wrote {save_page(replay, args.html)}")
    report_path = out / "report.html"
    report = write_comparison_report(
        comparison.report,
        pngs,
        report_path,
        title=title,
        replay_page=None if args.no_replay else replay,
        results=interactive_runs(args, comparison.results),
    )
    print(f"wrote {report}")
    if args.view:
        return serve_until_interrupted(robot, comparison.results)
    return 0


def _keep_finished(entries: dict[str, dict], out: Path) -> None:
    """Write the table and ``metrics.json`` of the runs that finished (their logs are saved as
    each ends), and say so."""
    report = {"controllers": entries, "interrupted": True}
    out.mkdir(parents=True, exist_ok=True)  # interrupted before the first run began
    (out / "metrics.json").write_text(strict_json(report, indent=2))
    (out / "table.txt").write_text(format_comparison_table(report) + "\n")
    print(f"interrupted: kept {counted(len(entries), 'finished run')} in {out}", flush=True)
