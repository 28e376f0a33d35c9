"""The 3-D replay in a study's report page: the ``--no-replay`` option and the page it asks for."""

from __future__ import annotations

import argparse

from vdcpin.result import Result
from vdcpin.robot import Robot


def add_replay_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--no-replay``."""
    parser.add_argument(
        "--no-replay",
        action="store_true",
        help="leave the 3-D replay out of report.html (it takes a few seconds to build)",
    )


def replay_page(
    args: argparse.Namespace, robot: Robot, results: dict[str, Result], *, wanted: bool = False
) -> str | None:
    """The replay's page (:func:`vdcpin.visualization.playback.replay_html`), unless
    ``--no-replay`` was given and nothing else (``wanted``) needs it."""
    if args.no_replay and not wanted:
        return None
    from vdcpin.visualization.playback import replay_html  # meshcat only when asked

    return replay_html(robot, results)
