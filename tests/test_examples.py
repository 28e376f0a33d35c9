"""Every script of examples/ runs, start to end, as a user would run it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).parents[1] / "examples").glob("*.py"))

#: What each example prints when it worked.
PRINTS = {
    "paper_arm.py": "peak torque after 1 s",
    "your_own_urdf.py": "best of the column",
    "custom_trajectory.py": "RMS of e after 1 s",
    "own_loop.py": "RMS of e over the last second",
    "read_a_result.py": "wrote ",
    "paper_start.py": "start paper: peak torque",
}


def test_every_example_is_listed():
    assert sorted(PRINTS) == [path.name for path in EXAMPLES]


@pytest.mark.parametrize("path", EXAMPLES, ids=[path.name for path in EXAMPLES])
def test_the_example_runs(path, tmp_path):
    done = subprocess.run(
        [sys.executable, str(path)], cwd=tmp_path, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    assert PRINTS[path.name] in done.stdout
    assert "Traceback" not in done.stderr
