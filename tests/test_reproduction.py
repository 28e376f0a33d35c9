"""The paper's case end to end, at reduced length."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from vdcpin import load_robot
from vdcpin import reproduction as reproduction_module
from vdcpin.apps.cli import main
from vdcpin.reproduction import (
    OPEN_CHOICES,
    PAPER_TABLE_4,
    Reproduction,
    ReproductionSettings,
    choice_effects,
    format_choice_effects,
    reproduce,
    write_outputs,
)
from vdcpin.vdc.parameters import nominal_parameters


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


def test_vdc_ekf_tracks_settles_and_peaks_as_the_paper_after_the_transient(short_run):
    """1.5 s, measured: RMS 5.02 / 3.12e-3 rad, enters the band at 0.136 / 0.115 s, stays from
    0.72 / 0.115 s; the peaks from 0.75 s on 46.64 / 14.51 N·m, the paper's 46.33 / 14.39 to
    0.7 % / 0.8 %."""
    entry = short_run[2]["controllers"]["vdc-ekf"]
    assert entry["diverged"] is False
    np.testing.assert_array_less(entry["rms"], [7.5e-3, 4.7e-3])
    assert entry["rms_norm"] < 9e-3
    np.testing.assert_array_less(entry["settling_time"], [0.2, 0.2])
    np.testing.assert_array_less(entry["settling_time_stay"], [1.0, 0.2])
    np.testing.assert_array_less(entry["settling_time"], np.add(entry["settling_time_stay"], 1e-9))
    paper = PAPER_TABLE_4["vdc-ekf"]["max_torque"]
    np.testing.assert_allclose(entry["max_torque_after"], paper, rtol=0.015)


def test_ct_pd_runs_or_is_reported_diverged_with_its_time(short_run):
    report = short_run[2]
    entry = report["controllers"]["ct-pd"]
    assert entry["diverged"] is True  # measured: at 0.5705 s, the linearisation at 18.9 1/s
    assert entry["diverged_at"] == pytest.approx(0.57, abs=0.01)
    assert report["explanation"]["ct-pd"]["largest_real_part"] == pytest.approx(18.9, abs=0.1)


def test_ct_pd_stable_tracks(short_run):
    """Measured over 1.5 s: RMS 10.3 / 9.8e-3 rad, in the band from 0.82 / 0.94 s."""
    entry = short_run[2]["controllers"]["ct-pd-stable"]
    assert entry["diverged"] is False
    np.testing.assert_array_less(entry["rms"], [0.015, 0.015])
    np.testing.assert_array_less(entry["settling_time"], [1.0, 1.1])
    assert finite_list(entry["max_torque_after"], 2)


def test_the_open_choices_reach_the_controller_and_the_observer():
    """theta(0) and rho as set (rho = 0: the estimates stay at 60 % exactly), the observer's
    motor side and the derivatives' model as chosen."""
    settings = ReproductionSettings(
        duration=0.05,
        after=0.02,
        controllers=("vdc-ekf",),
        initial_estimates=0.6,
        adaptation_rate=0.0,
        motor_side="measured",
        derivative_model="estimate",
    )
    reproduction = reproduce(settings)
    theta = reproduction.results["vdc-ekf"]["theta_hat"]
    nominal = nominal_parameters(load_robot("paper_2dof").model)
    np.testing.assert_array_equal(theta, np.broadcast_to(0.6 * nominal, theta.shape))
    assert reproduction.report["settings"]["motor_side"] == "measured"
    moving = reproduce(replace(settings, adaptation_rate=None)).results["vdc-ekf"]["theta_hat"]
    assert np.abs(moving[-1] - 0.6 * nominal).max() > 1e-3


def test_each_open_choice_is_one_row_of_its_effects(monkeypatch):
    """choice_effects runs the defaults and each choice flipped alone; the table names them."""
    seen = []

    def fake_reproduce(settings):
        seen.append(settings)
        entry = {
            "diverged": False,
            "rms": [1e-3, 2e-3],
            "settling_time": [0.1, 0.2],
            "settling_time_stay": [0.3, None],
            "max_torque": [10.0, 5.0],
            "max_torque_after": [4.0, 3.0],
        }
        return Reproduction(settings, None, {}, {"controllers": {"vdc-ekf": entry}})

    monkeypatch.setattr(reproduction_module, "reproduce", fake_reproduce)
    effects = choice_effects(ReproductionSettings(duration=2.0))
    assert list(effects) == ["as chosen", *(label for label, _ in OPEN_CHOICES)]
    assert seen[0] == ReproductionSettings(duration=2.0, controllers=("vdc-ekf",))
    for settings, (_, changes) in zip(seen[1:], OPEN_CHOICES, strict=True):
        assert {k: getattr(settings, k) for k in changes} == changes
        assert settings.duration == 2.0
        assert replace(settings, **{k: getattr(seen[0], k) for k in changes}) == seen[0]
    table = format_choice_effects(effects)
    assert "0.30 / never" in table and len(table.splitlines()) == len(effects) + 1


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


def test_table4_json_is_strict_json_with_a_setting_at_infinity(tmp_path):
    """A cut-off at infinity (the API takes it; the model-based derivatives use no filter) is
    written null in table4.json, never as Python's bare Infinity, which JSON has not."""

    def refuse(constant):
        raise AssertionError(f"table4.json holds {constant}")

    settings = ReproductionSettings(duration=0.2, controllers=("vdc-ekf",), cutoff_hz=math.inf)
    json_path = tmp_path / "table4.json"
    write_outputs(reproduce(settings), tmp_path, json_path)
    report = json.loads(json_path.read_text(), parse_constant=refuse)
    assert report["settings"]["cutoff_hz"] is None
