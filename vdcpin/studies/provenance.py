"""Where a study's figures came from: the vdcpin version, its git commit, the libraries.

A study records :func:`provenance` beside its results (``vdcpin tune`` in the study's user
attributes and ``tune.json``) so that a figure can be traced to the code that produced it.
"""

from __future__ import annotations

import subprocess
from collections.abc import Sequence
from functools import cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

#: The libraries whose versions change a run's numbers.
LIBRARIES = ("optuna", "pin", "numpy", "numba", "scipy")


def provenance(libraries: Sequence[str] = LIBRARIES) -> dict:
    """The code a run of this process uses: a JSON-ready dict.

    Args:
        libraries: Distribution names whose versions are recorded.

    Returns:
        ``vdcpin`` (its version), ``commit`` (the git commit of the checkout vdcpin is
        imported from, with ``+dirty`` when it has uncommitted changes; ``None`` outside a git
        checkout or without git) and ``libraries`` (each version, ``None`` if not installed).
    """
    return {
        "vdcpin": _version("vdcpin"),
        "commit": _commit(),
        "libraries": {name: _version(name) for name in libraries},
    }


def _version(name: str) -> str | None:
    try:
        return version(name)
    except PackageNotFoundError:
        return None


@cache
def _commit() -> str | None:
    """The checkout's commit, once per process (two ``git`` calls)."""
    here = Path(__file__).resolve().parent

    def git(*argv: str) -> str:
        return subprocess.run(
            ["git", "-C", str(here), *argv], capture_output=True, text=True, check=True, timeout=10
        ).stdout.strip()

    try:
        commit = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):  # no git, or not a checkout
        return None
    return commit + ("+dirty" if dirty else "")
