"""The ``vdcpin`` command's entry point. Loading the commands takes seconds (Pinocchio, numba,
matplotlib), and a library that loads an optional part under a bare ``except`` would swallow
the ``KeyboardInterrupt`` of a Ctrl-C meanwhile: until they are loaded, Ctrl-C ends the
process at once, in one line."""

from __future__ import annotations

import os
import signal
import sys

INTERRUPTED = 130
"""Exit status of a command ended by Ctrl-C (128 + SIGINT, as shells report it)."""


def _interrupted_while_loading(signum: int, frame: object) -> None:
    print("vdcpin: interrupted", file=sys.stderr, flush=True)
    os._exit(INTERRUPTED)  # nothing is written yet: nothing to finish


def main() -> int:
    """Load the commands, then run ``vdcpin ...`` (:func:`vdcpin.apps.cli.main`, where Ctrl-C
    is a ``KeyboardInterrupt`` again)."""
    previous = signal.signal(signal.SIGINT, _interrupted_while_loading)
    try:
        from .cli import main as run
    finally:
        signal.signal(signal.SIGINT, previous)
    return run()
