"""report.html: one page that holds every metric and every figure of a comparison."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from page_reading import Page
from replay_reading import ROBOTS, animation_clips, robots_object

from vdcpin.apps.cli import main


@pytest.fixture(scope="module", params=["paper_2dof", "ur5"])
def compared(request, tmp_path_factory) -> tuple[Path, list[str]]:
    out = tmp_path_factory.mktemp(request.param)
    controllers = ["vdc-ekf", "torque-pd", "ct"]
    argv = ["compare", "--robot", request.param, "--controllers", ",".join(controllers)]
    assert main([*argv, "--duration", "0.3", "--out", str(out)]) == 0
    return out, controllers


def test_the_report_holds_every_metric_and_every_figure(compared):
    out, controllers = compared
    page = Page()
    page.feed((out / "report.html").read_text(encoding="utf-8"))
    metrics = json.loads((out / "metrics.json").read_text())
    assert json.loads(page.json) == metrics
    keys = {key for entry in metrics["controllers"].values() for key in entry}
    assert keys <= set(page.cells)  # a row per metric
    assert set(controllers) <= set(page.cells)
    pngs = sorted(out.glob("*.png"))
    assert len(pngs) >= 5 and len(page.images) == len(pngs)
    assert all(src.startswith("data:image/png;base64,") for src in page.images)
    assert page.best >= 8  # the best of each column marked
    rms = metrics["controllers"]["ct"]["rms_norm"]
    assert f"{rms:.4g}" in page.cells


def test_the_report_frames_the_replay_of_every_run(compared):
    out, controllers = compared
    page = Page()
    page.feed((out / "report.html").read_text(encoding="utf-8"))
    (replay,) = page.frames  # the page's own, unescaped by the parser
    copies = [copy["name"] for copy in robots_object(replay)["object"]["children"]]
    assert copies == [f"run{i}_{part}" for i in range(3) for part in ("actual", "desired")]
    clips = animation_clips(replay)
    assert ROBOTS in clips
    assert {f"/meshcat/runs/{name}/tip" for name in controllers} <= set(clips)
    assert f"left to right: {', '.join(controllers)}" in replay


def test_the_report_holds_the_interactive_figures(compared):
    out, controllers = compared
    text = (out / "report.html").read_text(encoding="utf-8")
    assert "<h2>Interactive figures</h2>" in text and text.count("Plotly.newPlot") == 2


def test_the_replay_and_the_interactive_figures_can_be_left_out(tmp_path):
    argv = ["compare", "--robot", "paper_2dof", "--controllers", "ct", "--duration", "0.1"]
    assert main([*argv, "--out", str(tmp_path), "--no-replay", "--no-interactive"]) == 0
    text = (tmp_path / "report.html").read_text(encoding="utf-8")
    page = Page()
    page.feed(text)
    assert page.frames == [] and len(page.images) >= 2  # ct has no estimates to plot
    assert "Interactive figures" not in text


def test_an_html_file_in_no_directory_is_refused_before_the_runs(tmp_path, capsys):
    argv = ["compare", "--robot", "paper_2dof", "--controllers", "ct", "--duration", "0.1"]
    html = tmp_path / "missing" / "view.html"
    assert main([*argv, "--out", str(tmp_path / "out"), "--html", str(html)]) == 2
    assert capsys.readouterr().err.strip() == (
        f"vdcpin compare: error: key 'html': no directory {html.parent}"
    )
    assert not (tmp_path / "out").exists()  # nothing ran
