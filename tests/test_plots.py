"""The PNG and SVG figures of runs: bounded in time for many joints, and a figure that cannot
be drawn leaves a figure saying why."""

from __future__ import annotations

import time

import numpy as np
import pytest
from PIL import Image

import vdcpin.plots
from vdcpin.plots import MAX_PANELS, plot_joint_signal, plot_topic
from vdcpin.result import Result

DPI = 120
"""The figures' resolution, px per inch."""


def chain_run(joints: int, ticks: int = 2000) -> Result:
    """A run of a ``joints``-joint chain: a sine of its own amplitude on each joint."""
    t = np.arange(ticks) * 1e-3
    return Result({"t": t, "e": np.outer(np.sin(t), np.arange(1, joints + 1))})


def test_a_200_joint_chain_draws_at_most_max_panels_in_seconds(tmp_path):
    names = [f"joint{k}" for k in range(1, 201)]
    start = time.perf_counter()
    (png,) = plot_topic(
        {"ct": chain_run(200)}, "e", tmp_path / "e", panel_names=names, formats=("png",)
    )
    elapsed = time.perf_counter() - start
    height = Image.open(png).size[1] / DPI  # inches: 1.2 + 1.8 per panel
    assert MAX_PANELS == 12 and height == pytest.approx(1.2 + 1.8 * MAX_PANELS, abs=0.05)
    assert elapsed < 10.0  # 4.5 s measured (2 cores, load 10); 200 panels took over 6 min


def test_a_figure_that_fails_is_a_figure_that_says_why(tmp_path, monkeypatch):
    def fail(*args, **kwargs):
        raise RuntimeError("no font")

    monkeypatch.setattr(vdcpin.plots, "_draw", fail)
    with pytest.warns(UserWarning, match="figure 'e' not shown: RuntimeError: no font"):
        (png,) = plot_topic(
            {"ct": chain_run(2)}, "e", tmp_path / "e", panel_names=["a", "b"], formats=("png",)
        )
    pixels = np.asarray(Image.open(png).convert("RGB")).astype(int)
    red = (pixels[..., 0] > 120) & (pixels[..., 1] < 80) & (pixels[..., 2] < 80)
    assert red.sum() > 200  # the reason, written in red


def test_a_joint_signal_drawn_until_a_time_holds_only_the_samples_up_to_it(tmp_path, monkeypatch):
    """Fig. 3-6 of a 50 s run show its first seconds; the axis says so."""
    figures = []
    monkeypatch.setattr(vdcpin.plots, "_save", lambda figure, *args: figures.append(figure))
    run = chain_run(2, ticks=5000)  # 0 to 4.999 s
    plot_joint_signal({"ct": run}, "e", 1, tmp_path / "e", until=3.0)
    (figure,) = figures
    (line,) = figure.axes[0].lines
    np.testing.assert_array_equal(line.get_xdata(), run["t"][run["t"] <= 3.0])
    np.testing.assert_array_equal(line.get_ydata(), run["e"][run["t"] <= 3.0, 1])
    assert figure.axes[0].get_xlabel() == "time [s] (the first 3 s)"
