"""Tests of ``vdcpin init-gains``: the gains file it writes reads back as the defaults."""

from __future__ import annotations

import re
from dataclasses import fields

import numpy as np
import pytest
import yaml

import vdcpin
from vdcpin.apps.cli import main
from vdcpin.baselines import BASELINE_CLASSES, read_baseline_gains
from vdcpin.vdc.gains import default_gains, load_gains

#: A written gain is the default to this relative error: rounded to 6 significant digits, it
#: moves by half a unit of the 6th at most.
ROUNDING = 5e-6


@pytest.mark.parametrize("name", ["paper_2dof", "ur5", "kinova"])
def test_the_written_gains_read_back_as_the_defaults(tmp_path, capsys, name):
    output = tmp_path / "gains.yaml"
    assert main(["init-gains", name, "-o", str(output)]) == 0
    assert f"wrote {output}" in capsys.readouterr().out
    robot = vdcpin.load_robot(name)
    written, expected = load_gains(output, robot), default_gains(robot)
    np.testing.assert_allclose(written.k_B, expected.k_B, rtol=ROUNDING)
    np.testing.assert_allclose(written.rho, expected.rho, rtol=ROUNDING)
    assert written.bounds == expected.bounds
    for item in fields(expected.joints):
        np.testing.assert_allclose(
            getattr(written.joints, item.name), getattr(expected.joints, item.name), rtol=ROUNDING
        )
    document = yaml.safe_load(output.read_text())  # every gain written out, to be tuned
    assert set(document["joints"]) == set(robot.joint_names)
    assert all(len(entry) == 10 for entry in document["joints"].values())


@pytest.mark.parametrize("baselines", [[], ["--baselines"]])
def test_the_written_gains_are_short_decimals(tmp_path, baselines):
    """Not the 6.026999999999999 of the defaults' arithmetic (ur5's k_p)."""
    output = tmp_path / "gains.yaml"
    assert main(["init-gains", "ur5", *baselines, "-o", str(output)]) == 0
    mantissas = re.findall(r"(\d+\.\d+)(?:e[-+]?\d+)?", output.read_text())
    assert len(mantissas) > 50
    assert max(len(m.replace(".", "").lstrip("0")) for m in mantissas) <= 6


def test_a_tree_needs_its_tip_and_a_file_is_not_overwritten(tmp_path, capsys):
    output = tmp_path / "baxter.gains.yaml"
    assert main(["init-gains", "baxter", "-o", str(output)]) == 2
    assert "--tip" in capsys.readouterr().err
    assert main(["init-gains", "baxter", "--tip", "left_gripper", "-o", str(output)]) == 0
    assert main(["init-gains", "baxter", "--tip", "left_gripper", "-o", str(output)]) == 2
    assert "exists already; pass --force" in capsys.readouterr().err
    arguments = ["init-gains", "baxter", "--tip", "left_gripper", "-o", str(output), "--force"]
    assert main(arguments) == 0


@pytest.mark.parametrize("name", ["paper_2dof", "ur5"])
def test_the_written_baselines_file_reads_back_as_every_baselines_defaults(tmp_path, name):
    output = tmp_path / "arm.baselines.yaml"
    assert main(["init-gains", name, "--baselines", "-o", str(output)]) == 0
    robot = vdcpin.load_robot(name)
    assert set(yaml.safe_load(output.read_text())) == {"robot", *BASELINE_CLASSES}
    for baseline in BASELINE_CLASSES.values():
        written = read_baseline_gains(robot, baseline, output)
        expected = baseline.default_gains(robot)
        for item in fields(expected):
            np.testing.assert_allclose(
                getattr(written, item.name), getattr(expected, item.name), rtol=ROUNDING
            )
