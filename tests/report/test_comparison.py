"""report.html: one page that holds every metric and every figure of a comparison."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from chain_urdf import chain_urdf
from page_reading import Page, read_page
from replay_reading import ROBOTS, animation_clips, robots_object

import vdcpin.apps.compare
import vdcpin.report.comparison
import vdcpin.visualization.playback
from vdcpin.apps.cli import main
from vdcpin.comparison import COLUMNS, compare
from vdcpin.report.comparison import metrics_table
from vdcpin.visualization.geometry import CAPSULE_COLOR
from vdcpin.visualization.meshes import rgb_int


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


ONE_RUN = ["compare", "--robot", "paper_2dof", "--controllers", "ct", "--duration", "0.05"]
"""A compare of one short run."""


def test_a_urdf_without_its_meshes_gets_its_report_with_capsules(tmp_path, capsys):
    urdf = chain_urdf(tmp_path / "copied" / "arm.urdf", 2, mesh="package://arm/meshes/l.stl")
    argv = ["compare", "--robot", str(urdf), "--controllers", "ct", "--duration", "0.05"]
    with pytest.warns(UserWarning, match="'package://arm/meshes/l.stl' not found"):
        assert main([*argv, "--out", str(tmp_path / "out")]) == 0
    (replay,) = read_page(tmp_path / "out" / "report.html").frames
    colors = {material["color"] for material in robots_object(replay)["materials"]}
    assert rgb_int(CAPSULE_COLOR) in colors


def test_an_html_path_that_is_a_directory_gets_the_replay_in_it(tmp_path, capsys):
    (tmp_path / "views").mkdir()
    assert main([*ONE_RUN, "--out", str(tmp_path), "--html", str(tmp_path / "views")]) == 0
    assert f"wrote {tmp_path / 'views' / 'replay.html'}" in capsys.readouterr().out
    assert animation_clips((tmp_path / "views" / "replay.html").read_text(encoding="utf-8"))
    assert len(read_page(tmp_path / "report.html").frames) == 1


def test_a_replay_that_fails_leaves_the_page_saying_why(tmp_path, monkeypatch):
    def fail(*args, **kwargs):
        raise RuntimeError("no WebGL")

    monkeypatch.setattr(vdcpin.visualization.playback, "build_scene", fail)
    with pytest.warns(UserWarning, match="replay not shown: RuntimeError: no WebGL"):
        assert main([*ONE_RUN, "--out", str(tmp_path)]) == 0
    text = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert "<p class='not-shown'>replay not shown: RuntimeError: no WebGL</p>" in text
    page = read_page(tmp_path / "report.html")
    assert page.frames == [] and len(page.images) == 2 and "ct" in page.cells  # the rest


def _diverged_at_start(compare):
    """``compare`` whose every run diverged before its first tick (no row logged)."""

    def diverged(*args, **kwargs):
        comparison = compare(*args, **kwargs)
        for name, result in comparison.results.items():
            result.signals.update({k: v[:0] for k, v in result.signals.items()})
            result.info.update(diverged=True, diverged_at=0.0)
            comparison.report["controllers"][name].update(diverged=True, diverged_at=0.0)
        return comparison

    return diverged


def test_every_run_diverged_at_the_start_still_gets_its_report(tmp_path, monkeypatch):
    monkeypatch.setattr(vdcpin.apps.compare, "compare", _diverged_at_start(compare))
    argv = [*ONE_RUN, "--controllers", "ct,torque-pd", "--out", str(tmp_path)]
    with pytest.warns(UserWarning, match="replay not shown"):
        assert main(argv) == 0
    text = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert (
        "replay not shown: ConfigError: no run to show: every run diverged before its first tick"
        in text
    )
    assert "diverged at 0 s" in read_page(tmp_path / "report.html").cells


def test_a_metric_that_is_none_shows_as_a_dash_never_best(monkeypatch):
    figures = {"ct": [0.1] * len(COLUMNS), "vdc": [0.2] * len(COLUMNS)}
    figures["ct"][2] = None  # settling of a run that starts on the reference
    best = [0.1] * len(COLUMNS)
    best[2] = 0.2
    monkeypatch.setattr(vdcpin.report.comparison, "table_figures", lambda report: (figures, best))
    page = Page()
    page.feed(metrics_table({"controllers": {}}))
    row = page.cells.index("ct")
    assert page.cells[row + 3] == "–" and page.classes[row + 3] == ""
    assert page.classes[page.cells.index("vdc") + 3] == "best"
