"""What a study's report page holds beyond its tables: the 3-D replay (``--no-replay`` leaves
it out) and the interactive figures (``--no-interactive``)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from vdcpin.failures import not_shown
from vdcpin.report.page import NotShown
from vdcpin.result import Result
from vdcpin.robot import Robot

if TYPE_CHECKING:  # meshcat is imported only when a replay is built
    from vdcpin.visualization.local_server import ServerLaunch


def add_report_options(parser: argparse.ArgumentParser) -> None:
    """Add ``--no-replay`` and ``--no-interactive``."""
    parser.add_argument(
        "--no-replay",
        action="store_true",
        help="leave the 3-D replay out of report.html (it takes a few seconds to build)",
    )
    parser.add_argument(
        "--no-interactive",
        action="store_true",
        help="leave the interactive figures (plotly, 4.8 MB of script) out of report.html",
    )


def interactive_runs(args: argparse.Namespace, results: dict[str, Result]) -> dict | None:
    """The runs for the report's interactive figures, unless ``--no-interactive``."""
    return None if args.no_interactive else results


def launch_replay_server(args: argparse.Namespace, *, wanted: bool = False) -> ServerLaunch | None:
    """The meshcat server of :func:`replay_page`, launched now if a replay will be built (it
    starts while the runs go); ``None`` otherwise, or if it cannot be launched (the replay
    then says why)."""
    if args.no_replay and not wanted:
        return None
    try:
        from vdcpin.visualization.local_server import launch_local_server

        return launch_local_server()
    except Exception:  # noqa: BLE001 - replay_page tries again and reports the failure
        return None


def replay_page(
    args: argparse.Namespace,
    robot: Robot,
    results: dict[str, Result],
    *,
    wanted: bool = False,
    server: ServerLaunch | None = None,
) -> str | None:
    """The replay's page (:func:`vdcpin.visualization.playback.replay_html`), unless
    ``--no-replay`` was given and nothing else (``wanted``) needs it; on the ``server``
    :func:`launch_replay_server` launched, if any.

    A replay that cannot be built (every run diverged at its start, no meshcat server, ...)
    is a :class:`~vdcpin.report.page.NotShown` page saying why, and a warning: the report
    is written all the same.
    """
    if args.no_replay and not wanted:
        return None
    try:
        from vdcpin.visualization.playback import replay_html  # meshcat only when asked

        return replay_html(robot, results, server=server)
    except Exception as error:  # any: the runs are done, their report must not be lost
        return NotShown(not_shown("replay", error))
