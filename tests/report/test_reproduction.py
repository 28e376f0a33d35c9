"""report.html of ``vdcpin reproduce``: Table 4 with the paper's figures beside ours."""

from __future__ import annotations

import json

from page_reading import read_page
from replay_reading import robots_object

from vdcpin.apps.cli import main


def test_the_report_puts_the_papers_figures_beside_ours(tmp_path):
    argv = ["reproduce", "--duration", "0.6", "--controllers", "vdc-ekf,ct-pd"]
    argv += ["--beside-duration", "0.6", "--beside-controllers", "vdc-ekf,ct-pd"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    page = read_page(tmp_path / "report.html")
    report = json.loads((tmp_path / "table4.json").read_text())
    assert json.loads(page.json) == report
    cells = dict(zip(page.cells, page.classes, strict=True))
    # Table 4 as printed in the paper (RMS e1, 1e-3 rad; the settling times; peak torques).
    for printed in ("0.649", "2.200", "0.360", "1.300", "46.330", "66.200"):
        assert cells[printed] == "paper"
    assert page.classes.count("paper") == 2 * 2 * 11  # two readings, two columns, 11 rows
    ours, beside = report["controllers"], report["beside"]["controllers"]
    assert f"{1e3 * ours['vdc-ekf']['rms'][0]:.3f}" in page.cells  # the paper reading
    assert f"{1e3 * beside['vdc-ekf']['rms'][0]:.3f}" in page.cells  # the one from rest
    assert beside["ct-pd"]["diverged"]  # at 0.57 s from rest, said in its column
    assert page.cells.count(f"diverged {beside['ct-pd']['diverged_at']:.3g} s") == 11
    for part in (report, report["beside"]):  # each reading's deviations from the print
        deviation = part["deviation_percent"]["vdc-ekf"]["rms"][0]
        assert f"{deviation:+.1f}" in page.cells
    assert len(page.images) == 4  # Fig. 3-6
    (replay,) = page.frames
    copies = [copy["name"] for copy in robots_object(replay)["object"]["children"]]
    assert copies == ["run0_actual", "run0_desired", "run1_actual", "run1_desired"]
    assert "about the centre of mass (robots/paper_2dof.urdf)" in page.cells  # the choices
