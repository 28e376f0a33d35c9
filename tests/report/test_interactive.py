"""The report pages' interactive figures (plotly), from hand-made runs."""

from __future__ import annotations

import numpy as np
import pytest

import vdcpin.report.interactive as interactive_module
from vdcpin.plots import MAX_PANELS
from vdcpin.report.interactive import MAX_POINTS, interactive, joint_figure
from vdcpin.result import Result


def run(ticks: int, gain: float) -> Result:
    t = np.arange(ticks) * 1e-3
    e = gain * np.column_stack([np.sin(t), np.cos(t), t])
    return Result({"t": t, "e": e, "u": 10.0 * e})


def test_one_panel_per_joint_one_legend_entry_per_controller():
    runs = {"vdc-ekf": run(4000, 1e-3), "ct": run(4000, 2e-3)}
    figure = joint_figure(runs, "e", "link error", "e [10⁻³ rad]", 1e3)
    assert len(figure.data) == 2 * 3
    for trace in figure.data:
        assert trace.legendgroup == trace.name  # a click hides the controller on every panel
    assert [trace.name for trace in figure.data if trace.showlegend] == ["vdc-ekf", "ct"]
    # ct's third joint, every 3rd tick of 4000 (1334 <= 1500 points), in 10^-3 rad.
    trace = figure.data[5]
    assert trace.xaxis == "x3" and len(trace.x) == 1334 <= MAX_POINTS
    t = np.arange(4000)[::3] * 1e-3
    assert np.asarray(trace.x) == pytest.approx(t, rel=1e-6)
    assert np.asarray(trace.y) == pytest.approx(2e-3 * t * 1e3, rel=1e-6, abs=1e-9)


def test_a_run_without_the_signal_is_left_out_and_none_is_no_section():
    runs = {"vdc-ekf": run(100, 1.0), "sweep": Result({"t": np.arange(3.0)})}
    assert {trace.name for trace in joint_figure(runs, "u", "u", "u [N·m]").data} == {"vdc-ekf"}
    assert interactive(None) == [] and interactive({}) == []
    ((heading, html),) = interactive(runs)
    assert heading == "Interactive figures"
    assert html.count("Plotly.newPlot") == 2  # e and u


def test_a_diverged_run_is_drawn_but_left_out_of_each_panels_range():
    stayed, diverged = run(1000, 1e-3), run(1000, 1e-3)
    diverged.signals["e"][-10:] = 1e6  # its last ticks blew up
    diverged.info["diverged"] = True
    figure = joint_figure({"vdc": stayed, "ct": diverged}, "e", "e", "e [rad]")
    low, high = figure.layout.yaxis.range  # joint 1: sin t, t < 1 s, times 1e-3
    assert -1e-4 <= low <= 0.0 and 0.84e-3 <= high <= 1.0e-3
    assert [trace.name for trace in figure.data if trace.showlegend] == ["vdc", "ct (diverged)"]


def test_a_200_joint_chain_gets_at_most_max_panels():
    t = np.arange(100) * 1e-3
    runs = {"ct": Result({"t": t, "e": np.outer(t, np.ones(200))})}
    figure = joint_figure(runs, "e", "link error", "e [rad]")
    assert MAX_PANELS == 12 and len(figure.data) == MAX_PANELS
    assert "the first 12 of 200 joints" in figure.layout.title.text


def test_a_figure_that_fails_leaves_the_others_and_says_why(monkeypatch):
    runs = {"vdc-ekf": run(100, 1.0)}
    original = interactive_module.joint_figure

    def fail_on_u(results, signal, *args):
        if signal == "u":
            raise ValueError("bad axis")
        return original(results, signal, *args)

    monkeypatch.setattr(interactive_module, "joint_figure", fail_on_u)
    with pytest.warns(UserWarning, match="interactive figure of u not shown"):
        ((_, html),) = interactive(runs)
    assert html.count("Plotly.newPlot") == 1
    assert "interactive figure of u not shown: ValueError: bad axis" in html
