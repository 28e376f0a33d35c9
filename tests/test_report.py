"""report.html: one page that holds every metric and every figure of a comparison."""

from __future__ import annotations

import json
from html.parser import HTMLParser
from pathlib import Path

import pytest

from vdcpin.apps.cli import main


class Page(HTMLParser):
    """The page's table cells, images and embedded JSON."""

    def __init__(self) -> None:
        super().__init__()
        self.cells, self.images, self.best, self.json = [], [], 0, ""
        self._in_cell = self._in_json = False

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag in ("td", "th"):
            self._in_cell = True
            self.cells.append("")
            self.best += attrs.get("class") == "best"
        elif tag == "img":
            self.images.append(attrs["src"])
        elif tag == "script" and attrs.get("id") == "metrics":
            self._in_json = True

    def handle_endtag(self, tag):
        self._in_cell = self._in_cell and tag not in ("td", "th")
        self._in_json = self._in_json and tag != "script"

    def handle_data(self, data):
        if self._in_cell:
            self.cells[-1] += data
        if self._in_json:
            self.json += data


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
