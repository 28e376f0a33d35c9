"""The paper's case end to end, at reduced length."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from vdcpin.apps.cli import main
from vdcpin.reproduction import PAPER_TABLE_4, ReproductionSettings, reproduce


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    code = main(
        ["reproduce", "--duration", "1.5", "--out", str(out), "--json", str(out / "t.json")]
    )
    return code, out, json.loads((out / "t.json").read_text())


def finite_list(value, size):
    return isinstance(value, list) and len(value) == size and all(math.isfinite(x) for x in value)


def test_the_command_writes_the_json_figures_and_runs(short_run):
    code, out, report = short_run
    assert code == 0
    for stem in (
        "fig3_error_link1",
        "fig4_error_link2",
        "fig5_torque_joint1",
        "fig6_torque_joint2",
    ):
        assert (out / f"{stem}.png").stat().st_size > 10_000
    for name in ("vdc-ekf", "ct-pd", "ct-pd-stable"):
        assert (out / f"run_{name}.npz").is_file()
    assert set(report) >= {"controllers", "settings"}
    assert report["settings"]["plane"] == "horizontal"
    assert report["paper"] == json.loads(json.dumps(PAPER_TABLE_4))


def test_vdc_ekf_is_bounded_and_settles(short_run):
    entry = short_run[2]["controllers"]["vdc-ekf"]
    assert entry["diverged"] is False
    assert finite_list(entry["rms"], 2) and max(entry["rms"]) < 0.01
    assert math.isfinite(entry["rms_norm"])
    assert finite_list(entry["settling_time"], 2) and max(entry["settling_time"]) < 1.5
    assert finite_list(entry["max_torque"], 2) and finite_list(entry["max_torque_after"], 2)


def test_ct_pd_runs_or_is_reported_diverged_with_its_time(short_run):
    report = short_run[2]
    entry = report["controllers"]["ct-pd"]
    assert isinstance(entry["diverged"], bool)
    if entry["diverged"]:
        assert 0.0 < entry["diverged_at"] < 1.5
        assert report["explanation"]["ct-pd"]["largest_real_part"] > 0.0
    else:
        assert finite_list(entry["rms"], 2)


def test_ct_pd_stable_does_not_diverge(short_run):
    entry = short_run[2]["controllers"]["ct-pd-stable"]
    assert entry["diverged"] is False
    assert finite_list(entry["rms"], 2)


def test_vertical_plane_is_a_setting():
    settings = ReproductionSettings(
        duration=0.2, after=0.1, plane="vertical", controllers=("vdc",)
    )
    reproduction = reproduce(settings)
    result = reproduction.results["vdc"]
    assert reproduction.report["settings"]["plane"] == "vertical"
    assert not result.diverged
    assert np.all(np.isfinite(result["u"]))


def test_default_plant_step_loses_no_accuracy():
    """The default 5e-4 s plant step against 1e-4 s on the paper's case (VDC+EKF, 1 s)."""
    runs = [
        reproduce(
            ReproductionSettings(duration=1.0, after=0.5, plant_dt=dt, controllers=("vdc-ekf",))
        )
        for dt in (ReproductionSettings().plant_dt, 1e-4)
    ]
    assert ReproductionSettings().plant_dt == 5e-4
    coarse, fine = (run.report["controllers"]["vdc-ekf"] for run in runs)
    np.testing.assert_allclose(coarse["rms"], fine["rms"], rtol=1e-6)
    np.testing.assert_allclose(coarse["max_torque_after"], fine["max_torque_after"], rtol=1e-4)
