"""Shared robots, synthetic runs and HTML exports of the visualisation tests."""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import vdcpin
from vdcpin.result import Result
from vdcpin.visualization import write_html

RUN_SECONDS = 1.0
"""Length of the synthetic runs, s."""

FPS = 30.0
"""Animation rate of the exports, 1/s."""


_load_once = functools.cache(vdcpin.load_robot)


def _synthetic_run(robot: vdcpin.Robot, gain: float) -> Result:
    t = np.linspace(0.0, RUN_SECONDS, 11)
    q_d = np.outer(0.6 * np.sin(0.5 * np.pi * t / RUN_SECONDS), np.ones(robot.nv))
    return Result({"t": t, "q": gain * q_d, "q_d": q_d})


@pytest.fixture(scope="session")
def robot_named() -> Callable[[str], vdcpin.Robot]:
    """load_robot by name, each robot loaded once."""
    return _load_once


@pytest.fixture(scope="session")
def synthetic_run() -> Callable[[vdcpin.Robot, float], Result]:
    """A run of 11 samples over 1 s: q_d rises smoothly to 0.6 rad, q = gain q_d."""
    return _synthetic_run


@pytest.fixture(scope="session")
def paper_2dof() -> vdcpin.Robot:
    return _load_once("paper_2dof")


@pytest.fixture(scope="session")
def ur5() -> vdcpin.Robot:
    return _load_once("ur5")


@pytest.fixture(scope="session")
def paper_html(tmp_path_factory, paper_2dof) -> Path:
    """Two runs of paper_2dof (capsules) exported to HTML."""
    runs = {"vdc-ekf": _synthetic_run(paper_2dof, 0.8), "ct-pd": _synthetic_run(paper_2dof, 1.2)}
    return write_html(paper_2dof, runs, tmp_path_factory.mktemp("html") / "paper.html", fps=FPS)


@pytest.fixture(scope="session")
def ur5_html(tmp_path_factory, ur5) -> Path:
    """One run of ur5 (example-robot-data meshes) exported to HTML."""
    runs = {"vdc": _synthetic_run(ur5, 0.8)}
    return write_html(ur5, runs, tmp_path_factory.mktemp("html") / "ur5.html", fps=FPS)


@pytest.fixture(scope="session")
def kinova_html(tmp_path_factory) -> Path:
    """Three runs of kinova (Collada meshes, 3 continuous joints) over 2 s logged at 1 kHz,
    exported to HTML: the issue's replay-size case."""
    kinova = _load_once("kinova")
    t = np.linspace(0.0, 2.0, 2001)
    runs = {}
    for number, name in enumerate(("vdc-ekf", "ct", "ct-pd-stable")):
        q_d = np.outer(0.5 * np.sin(np.pi * t), np.ones(kinova.nv))
        x = (1.0 + 0.1 * number) * q_d
        q = np.array([pin.integrate(kinova.model, pin.neutral(kinova.model), v) for v in x])
        runs[name] = Result({"t": t, "q": q, "q_d": q_d})
    return write_html(kinova, runs, tmp_path_factory.mktemp("html") / "kinova.html", fps=FPS)
