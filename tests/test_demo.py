"""vdcpin demo: the open-loop step response, and its errors."""

from __future__ import annotations

import re

import numpy as np
import pytest

from vdcpin.apps.cli import main


def printed_vector(text: str, name: str) -> np.ndarray:
    match = re.search(rf"^\s*{name}\s*= \[([^\]]*)\]", text, re.MULTILINE)
    assert match, text
    return np.array(match.group(1).split(), dtype=float)


def test_demo_prints_the_step_response_of_the_paper_arm(capsys):
    assert main(["demo", "--duration", "0.05", "--torque", "5"]) == 0
    out = capsys.readouterr().out
    assert "joint1" in out and "joint2" in out and "(500 RK4 steps)" in out
    phi, tau = printed_vector(out, "phi"), printed_vector(out, "tau")
    assert np.all(phi > 0.0)  # the motors turn the way they are pushed
    assert np.all(np.abs(tau) > 0.0)  # and wind the springs


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--dt", "0"], "argument --dt: must be more than 0, got 0"),
        (["--duration", "-1"], "argument --duration: must be more than 0, got -1"),
        (["--duration", "nan"], "argument --duration: must be a finite number, got nan"),
    ],
)
def test_demo_rejects_times_that_are_not_positive(capsys, arguments, message):
    with pytest.raises(SystemExit) as info:
        main(["demo", *arguments])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
