"""vdcpin compare end to end at reduced length, and its errors."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from builders import with_elasticity

import vdcpin
from vdcpin.apps.cli import main
from vdcpin.comparison import (
    ComparisonSettings,
    compare,
    format_comparison_table,
    write_comparison,
)


def numbers(value):
    """Every number in a JSON value."""
    if isinstance(value, dict):
        return [x for v in value.values() for x in numbers(v)]
    if isinstance(value, list):
        return [x for v in value for x in numbers(v)]
    return [value] if isinstance(value, int | float) and not isinstance(value, bool) else []


@pytest.mark.parametrize(
    ("robot", "controllers"),
    [("paper_2dof", "vdc-ekf,vdc,ct-pd,ct-pd-stable,ct,pd-gravity"), ("ur5", "vdc-ekf,vdc,ct")],
)
def test_compare_writes_table_json_plots_and_runs(tmp_path, capsys, robot, controllers):
    out = tmp_path / "out"
    code = main(
        [
            "compare",
            "--robot",
            robot,
            "--controllers",
            controllers,
            "--duration",
            "1.2",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    printed = capsys.readouterr().out
    names = controllers.split(",")
    for name in names:
        assert name in printed
        assert (out / f"run_{name}.npz").is_file()
    assert "*" in printed  # the best figure of each column is marked
    report = json.loads((out / "metrics.json").read_text())
    assert set(report["controllers"]) == set(names)
    assert all(math.isfinite(x) for x in numbers(report))
    for entry in report["controllers"].values():
        assert isinstance(entry["diverged"], bool)
        if not entry["diverged"]:
            assert len(entry["rms"]) == (2 if robot == "paper_2dof" else 6)
            assert entry["after"] == pytest.approx(0.6)  # by default half a run under 2 s
    for topic in ("e", "u", "e_hat", "theta_hat", "p_link"):
        for extension in ("png", "svg"):
            assert (out / f"{topic}.{extension}").stat().st_size > 5_000
    assert (out / "table.txt").read_text().splitlines()[0].startswith("controller")


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (["--robot", "paper_2dof", "--controllers", "vdc,lqr"], "unknown controller 'lqr'"),
        (["--robot", "/nonexistent/arm.urdf"], "no such URDF file"),
        (["--robot", "panda", "--elastic", "ROBOTS/ur5.elastic.yaml"], "another robot"),
        (["--robot", "paper_2dof", "--duration", "0.001"], "1 control periods of 0.001 s"),
        (["--robot", "paper_2dof", "--controllers", "vdc,ct,vdc"], "more than once: vdc"),
        (["--robot", "paper_2dof", "--torque-limit", "70,x"], "not numbers: '70,x'"),
        (["--robot", "paper_2dof", "--dropout", "1.0"], "key 'dropout': expected fields"),
        (["--robot", "paper_2dof", "--stuck", "a:1"], "key 'stuck': not numbers: 'a:1'"),
        (["--robot", "paper_2dof", "--motor-fault", "0:1:2"], "key 'fraction': must be in"),
        (["--robot", "paper_2dof", "--stuck", "5:0.1"], "StuckEncoder: joint index 5"),
        (["--robot", "paper_2dof", "--torque-limit", "70,-1"], "joint 'joint2': key 'torque_l"),
    ],
)
def test_bad_input_exits_nonzero_with_one_line(tmp_path, capsys, arguments, message):
    from vdcpin.robot_sources import bundled_robots_dir

    arguments = [a.replace("ROBOTS", str(bundled_robots_dir())) for a in arguments]
    code = main(["compare", "--duration", "0.01", *arguments, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_an_output_directory_that_cannot_be_made_is_one_line(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    arguments = ["compare", "--robot", "paper_2dof", "--controllers", "vdc", "--duration", "0.01"]
    assert main([*arguments, "--out", str(blocker / "out")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"vdcpin compare: error: {blocker / 'out'}: ")
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_runs_whose_springs_cannot_hold_the_start_are_reported_diverged_at_zero(tmp_path):
    """Springs of 10 N·m/rad under the paper arm's weight in the vertical plane (a sag of about
    5 rad): every run diverges at t = 0, before its first tick, and is reported as any other
    diverged run; the figures and runs are still written, the 3-D view says why it is empty."""
    robot = vdcpin.load_robot("paper_2dof", gravity=[0.0, -9.81, 0.0])
    soft = with_elasticity(robot, stiffness=10.0)
    comparison = compare(soft, ComparisonSettings(duration=0.2, controllers=("vdc", "ct")))
    for name in ("vdc", "ct"):
        entry = comparison.report["controllers"][name]
        assert entry["diverged"] is True and entry["diverged_at"] == 0.0
        assert "phi - q" in entry["divergence"]
        assert len(comparison.results[name]["t"]) == 0
    written = write_comparison(comparison, tmp_path)
    assert (tmp_path / "run_vdc.npz") in written and (tmp_path / "e.png") in written
    assert "diverged at 0 s" in format_comparison_table(comparison.report)
    from vdcpin.visualization.playback import write_html

    with pytest.raises(vdcpin.ConfigError, match="every run diverged before its first tick"):
        write_html(soft, comparison.results, tmp_path / "view.html")


def test_an_interrupted_comparison_keeps_the_runs_that_finished(tmp_path, monkeypatch):
    """Ctrl-C during the second run: the first run is already on disk, whole."""
    from vdcpin import comparison as module

    real, calls = module.simulate, []

    def interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(module, "simulate", interrupted)
    robot = vdcpin.load_robot("paper_2dof")
    with pytest.raises(KeyboardInterrupt):
        compare(robot, ComparisonSettings(duration=0.1, controllers=("vdc", "ct")), out=tmp_path)
    kept = vdcpin.Result.load(tmp_path / "run_vdc.npz")
    assert len(kept["t"]) == 100 and kept.info["controller"] == "vdc"
    assert not (tmp_path / "run_ct.npz").exists()


def test_a_streamed_comparison_keeps_each_run_on_disk_with_the_same_figures(tmp_path):
    argv = ["compare", "--robot", "paper_2dof", "--controllers", "vdc-ekf,ct", "--duration"]
    argv += ["0.3"]
    assert main([*argv, "--out", str(tmp_path / "memory")]) == 0
    assert main([*argv, "--stream", "--out", str(tmp_path / "disk")]) == 0
    reports = [
        json.loads((tmp_path / where / "metrics.json").read_text())["controllers"]
        for where in ("memory", "disk")
    ]
    assert numbers(reports[1]) == pytest.approx(numbers(reports[0]), rel=1e-12)
    for name in ("vdc-ekf", "ct"):
        kept = vdcpin.Result.load(tmp_path / "memory" / f"run_{name}.npz")
        streamed = vdcpin.Result.load_stream(tmp_path / "disk" / f"run_{name}")
        np.testing.assert_array_equal(streamed["e"], kept["e"])
    assert not list((tmp_path / "disk").glob("*.npz"))


def test_a_streamed_comparison_needs_a_directory():
    with pytest.raises(vdcpin.ConfigError, match="key 'stream'"):
        compare(vdcpin.load_robot("paper_2dof"), ComparisonSettings(stream=True))


def test_torque_limits_given_to_compare_clip_every_controller(tmp_path):
    argv = ["compare", "--robot", "paper_2dof", "--controllers", "vdc-ekf,ct-pd-stable"]
    argv += ["--torque-limit", "70,21.7", "--duration", "0.2", "--out", str(tmp_path)]
    assert main(argv) == 0
    report = json.loads((tmp_path / "metrics.json").read_text())
    for entry in report["controllers"].values():
        assert entry["max_torque"] == pytest.approx([70.0, 21.7], rel=1e-12)
    assert report["settings"]["torque_limit"] == [70.0, 21.7]


def test_faults_given_to_compare_reach_every_run(tmp_path):
    argv = ["compare", "--robot", "paper_2dof", "--controllers", "vdc-ekf", "--duration", "0.2"]
    argv += ["--delay", "3", "--dropout", "0.05:10", "--motor-fault", "1:0.1:0.5"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    report = json.loads((tmp_path / "metrics.json").read_text())["settings"]
    assert report["sensor_faults"] == [
        "Delay(ticks=3)",
        "Dropout(start=0.05, ticks=10, period=None)",
    ]
    assert report["motor_faults"] == ["MotorFault(joint=1, start=0.1, fraction=0.5)"]
    run = vdcpin.Result.load(tmp_path / "run_vdc-ekf.npz")
    np.testing.assert_array_equal(run["u_applied"][100:, 1], 0.5 * run["u"][100:, 1])


def test_a_comparison_that_logs_every_tenth_tick_reports_the_metrics_of_every_tick(tmp_path):
    argv = ["compare", "--robot", "paper_2dof", "--controllers", "vdc-ekf,ct", "--duration"]
    argv += ["0.3"]
    reports = []
    for every in ("1", "10"):
        out = tmp_path / every
        assert main([*argv, "--log-every", every, "--out", str(out)]) == 0
        reports.append(json.loads((out / "metrics.json").read_text())["controllers"])
        assert len(vdcpin.Result.load(out / "run_ct.npz")["t"]) == 300 // int(every)
    assert numbers(reports[1]) == pytest.approx(numbers(reports[0]), rel=1e-12)
    assert json.dumps(reports[1]).count("null") == json.dumps(reports[0]).count("null")


def strict(path):
    """The JSON of ``path``, refusing Python's non-standard Infinity and NaN."""

    def refuse(constant):
        raise AssertionError(f"{path.name} holds {constant}: not JSON")

    return json.loads(path.read_text(), parse_constant=refuse)


def test_no_limit_is_written_null_never_infinity(tmp_path):
    """--torque-limit inf (no limit: paper_2dof's drives have none) on a streamed run:
    metrics.json and the stream's info.json are strict JSON, the limit null (it used to be
    a bare Infinity, which JSON has not)."""
    argv = ["compare", "--robot", "paper_2dof", "--controllers", "pd-gravity", "--stream"]
    argv += ["--torque-limit", "inf", "--duration", "0.05", "--out", str(tmp_path)]
    assert main(argv) == 0
    assert strict(tmp_path / "metrics.json")["settings"]["torque_limit"] == [None]
    assert strict(tmp_path / "run_pd-gravity" / "info.json")["torque_limit"] == [None, None]


def test_a_short_run_on_the_default_excitation_demands_no_more_than_a_long_one():
    """kinova, 0.1 s against 3 s of compare's default excitation: the fade-in is set in
    seconds, so the short run's peak speed and inverse-dynamics torque stay below the long
    one's (a fade-in of a quarter of the run demanded 182 rad/s and 192 N·m at 0.1 s, 13.6
    N·m at 3 s)."""
    import pinocchio as pin

    from vdcpin.comparison import desired_motion
    from vdcpin.trajectories import sample_references

    robot = vdcpin.load_robot("kinova")
    data = robot.model.createData()

    def peaks(duration):
        _, trajectory, _ = desired_motion(robot, "excitation", duration)
        r = sample_references(trajectory, np.linspace(0.0, duration, 1001))
        torque = [
            pin.rnea(robot.model, data, pin.integrate(robot.model, pin.neutral(robot.model), q),
                     dq, ddq)
            for q, dq, ddq in zip(r.q, r.dq, r.ddq, strict=True)
        ]  # fmt: skip
        return np.abs(r.dq).max(), np.abs(torque).max()

    (short_speed, short_torque), (long_speed, long_torque) = peaks(0.1), peaks(3.0)
    assert short_speed < long_speed and short_torque < long_torque, (
        short_speed, short_torque, long_speed, long_torque,
    )  # fmt: skip


def test_a_run_that_starts_on_the_reference_reports_no_settling_time(tmp_path):
    """The default excitation starts on the reference: no settling to measure, so null with
    its reason in metrics.json and '–' in the table, with the reason under it (it used to
    be 0 for every controller); the paper's trajectory starts off it and keeps its figure."""
    argv = ["compare", "--robot", "paper_2dof", "--controllers", "ct,pd-gravity"]
    argv += ["--duration", "0.2", "--out", str(tmp_path / "on")]
    assert main([*argv, "--trajectory", "excitation"]) == 0
    entries = strict(tmp_path / "on" / "metrics.json")["controllers"]
    for entry in entries.values():
        assert entry["settling_time"] is None
        assert "starts on the reference" in entry["settling_time_reason"]
    table = (tmp_path / "on" / "table.txt").read_text().splitlines()
    column = table[0].index("settling [s]") + len("settling [s]")
    assert [row[column - 3 : column + 1].strip() for row in table[1:3]] == ["–", "–"]
    assert table[-1].startswith("– settling of ct, pd-gravity: the run starts on the reference")
    argv[-1] = str(tmp_path / "off")
    assert main([*argv, "--trajectory", "paper"]) == 0
    entries = strict(tmp_path / "off" / "metrics.json")["controllers"]
    for entry in entries.values():
        assert len(entry["settling_time"]) == 2 and "settling_time_reason" not in entry


def test_an_observer_file_sets_the_ekf_of_every_controller_on_it(tmp_path, monkeypatch):
    """The tuned Q and R reach each EKF (discretised: Q dt, R / dt), the full-state runs
    have none; a comparison without an EKF, or a bad file, is one error naming it."""
    from vdcpin import comparison

    path = tmp_path / "paper_2dof.observer.yaml"
    path.write_text("Q: 40.0\nR: 0.5\n")
    built = []
    make = comparison.make_controller
    monkeypatch.setattr(
        comparison, "make_controller", lambda *a, **k: built.append(make(*a, **k)) or built[-1]
    )
    robot = vdcpin.load_robot("paper_2dof")
    names = ("vdc-ekf", "fl+ekf", "vdc")
    compare(robot, ComparisonSettings(controllers=names, duration=0.01, observer=str(path)))
    ekfs = {setup.name: setup.observer for setup in built[len(names) :]}  # the runs' own
    assert ekfs["vdc"] is None
    for name in ("vdc-ekf", "fl+ekf"):
        np.testing.assert_allclose(ekfs[name].Q_d, 40.0 * 1e-3 * np.eye(len(ekfs[name].Q_d)))
        np.testing.assert_allclose(ekfs[name].R_d, 0.5 / 1e-3 * np.eye(4))
    with pytest.raises(vdcpin.ConfigError, match="key 'observer'.*none of the controllers"):
        compare(robot, ComparisonSettings(controllers=("vdc",), observer=str(path)))
    path.write_text("Q: 40.0\nR: -1\n")
    with pytest.raises(vdcpin.ConfigError, match=r"observer\.yaml.*key 'R'.*positive"):
        compare(robot, ComparisonSettings(controllers=("vdc-ekf",), observer=str(path)))
