"""``vdcpin view SOURCE``: the model in the browser, each joint swept through its range."""

from __future__ import annotations

import argparse
import time

from vdcpin.result import Result
from vdcpin.robot import Robot, load_robot
from vdcpin.visualization import joint_sweep, serve, write_html
from vdcpin.visualization.geometry import end_effector_frame

from .help import DefaultsShown, frame_rate, number_in

SECONDS_PER_JOINT = 2.0
"""Default length of one joint's sweep, s."""

MAX_DURATION = 600.0
"""Longest sweep, s: its frames are all in the page (600 s at 30 frames a second on ur5: a
10 MB page, written in 9 s)."""


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``view`` sub-command."""
    parser = commands.add_parser(
        "view",
        formatter_class=DefaultsShown,
        help="show a robot in the browser, sweeping each joint through its range",
    )
    parser.add_argument("source", help="robot name or path to a .urdf")
    parser.add_argument("--tip", help="end link of the chain, for branching trees")
    parser.add_argument("--elastic", help="elasticity sidecar (default: found beside the URDF)")
    parser.add_argument(
        "--html", help="write this self-contained HTML file instead of serving the viewer"
    )
    parser.add_argument(
        "--duration",
        type=number_in(0.0, MAX_DURATION, low_open=True),
        help=f"length of the whole sweep, s, at most {MAX_DURATION:g} (default: "
        f"{SECONDS_PER_JOINT:g} s per joint)",
    )
    parser.add_argument("--fps", type=frame_rate, default=30.0, help="animation frames per second")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Write the HTML file, or serve the viewer on 127.0.0.1 until interrupted."""
    robot = load_robot(args.source, elastic=args.elastic, tip=args.tip)
    duration = args.duration if args.duration is not None else SECONDS_PER_JOINT * robot.nv
    results = {robot.name: joint_sweep(robot, duration)}
    tip = robot.model.frames[end_effector_frame(robot)].name
    print(f"{robot.name}: joints {', '.join(robot.joint_names)}; end effector '{tip}'")
    if args.html is not None:
        print(f"wrote {write_html(robot, results, args.html, fps=args.fps)}")
        return 0
    return serve_until_interrupted(robot, results, fps=args.fps)


def serve_until_interrupted(robot: Robot, results: dict[str, Result], *, fps: float = 30.0) -> int:
    """Serve the replay of ``results`` on 127.0.0.1 and keep it served until Ctrl-C (the
    server lives in this process); returns the exit code, 0."""
    print(f"meshcat viewer at {serve(robot, results, fps=fps)} (Ctrl-C to stop)", flush=True)
    try:
        while True:
            time.sleep(3600.0)
    except KeyboardInterrupt:
        return 0
