"""The paper's case end to end, at reduced length."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from vdcpin import load_robot
from vdcpin import reproduction as reproduction_module
from vdcpin.apps.cli import main
from vdcpin.reproduction import (
    OPEN_CHOICES,
    PAPER_TABLE_4,
    PLANES,
    Reproduction,
    ReproductionSettings,
    choice_effects,
    explanations,
    format_choice_effects,
    reproduce,
    write_outputs,
)
from vdcpin.starts import trajectory_state
from vdcpin.trajectories import paper_trajectory
from vdcpin.vdc.controller import VDCController
from vdcpin.vdc.parameters import nominal_parameters


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    code = main(
        [
            *("reproduce", "--start", "rest", "--duration", "1.5", "--beside", "none"),
            *("--controllers", "vdc-ekf,ct-pd,ct-pd-stable"),
            *("--out", str(out), "--json", str(out / "t.json")),
        ]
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
        beside=None,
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
            "rms_after": [1e-5, 2e-5],
        }
        return Reproduction(settings, None, {}, {"controllers": {"vdc-ekf": entry}})

    monkeypatch.setattr(reproduction_module, "reproduce", fake_reproduce)
    effects = choice_effects(ReproductionSettings(duration=2.0))
    assert list(effects) == ["as chosen", *(label for label, _ in OPEN_CHOICES)]
    assert seen[0] == ReproductionSettings(duration=2.0, controllers=("vdc-ekf",), beside=None)
    for settings, (_, changes) in zip(seen[1:], OPEN_CHOICES, strict=True):
        assert {k: getattr(settings, k) for k in changes} == changes
        assert settings.duration == changes.get("duration", 2.0)
        assert replace(settings, **{k: getattr(seen[0], k) for k in changes}) == seen[0]
    table = format_choice_effects(effects)
    assert "0.30 / never" in table and len(table.splitlines()) == len(effects) + 1


def test_vertical_plane_is_a_setting():
    settings = ReproductionSettings(
        duration=0.2, after=0.1, plane="vertical", controllers=("vdc",), beside=None
    )
    reproduction = reproduce(settings)
    result = reproduction.results["vdc"]
    assert reproduction.report["settings"]["plane"] == "vertical"
    assert not result.diverged
    assert np.all(np.isfinite(result["u"]))


def test_default_plant_step_loses_no_accuracy():
    """The plant's own steps (the default) against fixed steps of 1e-4 s on both readings
    (VDC+EKF, 1 s): RMS within 7.2e-8 / 1.7e-8 relative, the peaks after 0.5 s within 3.7e-6
    / 1.6e-7 (measured)."""
    runs = [
        reproduce(
            ReproductionSettings(
                duration=1.0,
                beside_duration=1.0,
                after=0.5,
                plant_dt=dt,
                controllers=("vdc-ekf",),
                beside_controllers=("vdc-ekf",),
            )
        ).report
        for dt in (ReproductionSettings().plant_dt, 1e-4)
    ]
    assert ReproductionSettings().plant_dt is None
    for part, rms, peak in (
        (lambda r: r, 1.1e-7, 5.5e-6),
        (lambda r: r["beside"], 2.6e-8, 2.5e-7),
    ):
        coarse, fine = (part(report)["controllers"]["vdc-ekf"] for report in runs)
        np.testing.assert_allclose(coarse["rms"], fine["rms"], rtol=rms)
        np.testing.assert_allclose(coarse["max_torque_after"], fine["max_torque_after"], rtol=peak)


def test_table4_json_is_strict_json_with_a_setting_at_infinity(tmp_path):
    """A cut-off at infinity (the API takes it; the model-based derivatives use no filter) is
    written null in table4.json, never as Python's bare Infinity, which JSON has not."""

    def refuse(constant):
        raise AssertionError(f"table4.json holds {constant}")

    settings = ReproductionSettings(
        duration=0.2, controllers=("vdc-ekf",), cutoff_hz=math.inf, beside=None
    )
    json_path = tmp_path / "table4.json"
    write_outputs(reproduce(settings), tmp_path, json_path)
    report = json.loads(json_path.read_text(), parse_constant=refuse)
    assert report["settings"]["cutoff_hz"] is None


#: Table 4 as printed (VDC+EKF), written out here rather than taken from the module.
PRINTED = {
    "rms": [0.649e-3, 0.619e-3],
    "rms_norm": 0.900e-3,
    "settling_time": [0.36, 0.37],
    "max_torque": [46.33, 14.39],
}
#: The paper reading's deviations from the print, per cent, measured (docs/paper.md).
MEASURED_DEVIATION = {
    "rms": [0.024, 7.44],
    "rms_norm": 3.26,
    "settling_time": [5.83, 14.86],
    "max_torque": [3.17, 4.18],
}


@pytest.fixture(scope="module")
def default_reproduction():
    """``vdcpin reproduce`` with its defaults: the paper reading, 50 s, and the start from rest
    beside it (about 5 s)."""
    return reproduce()


def deviations_from_print(entry):
    return {
        key: 100 * (np.asarray(entry[key]) - np.asarray(printed)) / np.asarray(printed)
        for key, printed in PRINTED.items()
    }


def assert_within_measured(entry):
    for key, deviation in deviations_from_print(entry).items():
        bound = 1.5 * np.abs(MEASURED_DEVIATION[key])
        np.testing.assert_array_less(np.abs(deviation), bound, err_msg=key)


def test_the_paper_reading_gives_table_4_within_its_measured_deviations(default_reproduction):
    """The arm at q = 0 moving at dq_d(0), the EKF told it is on the trajectory, T = 50 s:
    every printed figure within 1.5 times its measured deviation (0.02 to 15 %)."""
    report = default_reproduction.report
    assert report["reading"] == {"start": "paper", "duration": 50.0}
    entry = report["controllers"]["vdc-ekf"]
    assert_within_measured(entry)
    for key, deviation in deviations_from_print(entry).items():  # as the report says
        np.testing.assert_allclose(report["deviation_percent"]["vdc-ekf"][key], deviation)
    assert report["controllers"]["ct-pd"]["diverged_at"] == pytest.approx(0.7375, abs=1e-3)


def test_without_the_paper_reading_table_4_is_out_of_reach():
    """The EKF from its first measurement (it sees the true error at t = 0): the bounds above
    fail, the first tick asking 434 N·m of joint 1."""
    settings = ReproductionSettings(observer_start="measurement", beside=None)
    entry = reproduce(replace(settings, controllers=("vdc-ekf",))).report["controllers"]
    with pytest.raises(AssertionError):  # RMS off by 36 / 41 %, the peak by 836 %
        assert_within_measured(entry["vdc-ekf"])
    assert entry["vdc-ekf"]["max_torque"][0] > 400.0


def test_the_reading_from_rest_is_run_beside_as_before(default_reproduction):
    """The at-rest reading of earlier versions (3 s): VDC+EKF's figures unchanged (RMS
    3.548 / 2.207e-3 rad, 4.9 kN·m at the first tick)."""
    beside = default_reproduction.report["beside"]
    assert (beside["start"], beside["duration"]) == ("rest", 3.0)
    assert list(beside["controllers"]) == list(ReproductionSettings().beside_controllers)
    entry = beside["controllers"]["vdc-ekf"]
    np.testing.assert_allclose(entry["rms"], [3.548e-3, 2.207e-3], rtol=2e-4)
    assert entry["max_torque"][0] == pytest.approx(4907, abs=1)
    assert set(default_reproduction.beside) == set(beside["controllers"])


def test_the_explanations_hold_the_run_length_bound_and_the_first_tick_gain(
    default_reproduction,
):
    """T >= e(0)^2 / (2 lambda RMS^2) by hand (11.64 / 12.80 s); the first tick's torque is
    linear in the error it sees: an arm shifted by 1 mrad asks the slope times it."""
    explanation = default_reproduction.report["explanation"]
    e0 = 0.088 / (2 * np.pi)
    np.testing.assert_allclose(
        explanation["run_length"]["shortest"],
        [e0**2 / (2 * 20 * 0.649e-3**2), e0**2 / (2 * 20 * 0.619e-3**2)],
        rtol=1e-12,
    )
    slope = explanation["vdc"]["slopes"][0][0]
    assert slope == pytest.approx(2.82e4, rel=1e-3)
    robot = load_robot("paper_2dof", gravity=PLANES["horizontal"])
    reference = paper_trajectory()(0.0)
    on = trajectory_state(robot, reference)
    shift = np.array([1e-3, 0.0])
    torques = [
        VDCController(robot, dt=1e-3).update(0.0, reference, state).copy()
        for state in (on, replace(on, q=on.q - shift, phi=on.phi - shift))
    ]
    assert torques[1][0] - torques[0][0] == pytest.approx(slope * 1e-3, rel=1e-4)


def test_the_docs_show_the_tables_and_explanations_the_command_prints(default_reproduction):
    """docs/paper.md quotes ``vdcpin reproduce``'s Table 4 and its explanations verbatim."""
    text = (Path(__file__).parents[1] / "docs" / "paper.md").read_text()
    assert default_reproduction.table() in text
    for line in explanations(default_reproduction.report):
        assert line in text
