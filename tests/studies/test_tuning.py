"""vdcpin tune: a tiny tune improves on bad starting gains; a study resumes where it stopped."""

from __future__ import annotations

import json

import numpy as np
import optuna
import pandas as pd
import pytest
from page_reading import read_page

import vdcpin
from vdcpin.apps.cli import main
from vdcpin.baselines import TorqueFeedbackPD, baselines_template, read_baseline_gains
from vdcpin.studies.objective import Objective
from vdcpin.studies.space import search_space
from vdcpin.studies.tasks import RobotSpec
from vdcpin.studies.tuning import tune

SHORT = Objective(duration=1.0)


def bad_start(tmp_path, robot):
    """torque-pd with a tenth of its position and velocity gains, as a baselines file."""
    gains = TorqueFeedbackPD.default_gains(robot)
    bad = type(gains)(0.1 * gains.K_p, 0.1 * gains.K_v, gains.B_ratio, gains.D_tau)
    path = tmp_path / "bad.baselines.yaml"
    path.write_text(baselines_template(robot, {"torque-pd": bad}))
    return path


def test_a_tiny_tune_improves_on_deliberately_bad_starting_gains(tmp_path):
    spec = RobotSpec("paper_2dof")
    robot = spec.load()
    space = search_space(robot, "torque-pd", start=bad_start(tmp_path, robot))
    report = tune(spec, "torque-pd", 8, out=tmp_path / "out", objective=SHORT, space=space)
    assert report.trials == 8
    assert report.best["training"] < 0.6 * report.start["training"]  # 0.53 measured
    assert report.best["held-out"] < report.start["held-out"]  # not fitted to one curve
    written = read_baseline_gains(robot, TorqueFeedbackPD, report.gains_file)
    np.testing.assert_allclose(written.K_p, space.gains(report.best["factors"]).K_p, rtol=1e-15)
    saved = json.loads((tmp_path / "out" / "tune.json").read_text())
    assert saved["space"] == space.describe() and saved["robot"] == "paper_2dof"


def test_a_resumed_study_draws_what_one_run_would_and_repeats_no_trial(tmp_path):
    """A new sampler with the same seed at each start drew trials 3-4 equal to 1-2."""
    spec, quick = RobotSpec("paper_2dof"), Objective(duration=0.2)
    tune(spec, "fl", 3, out=tmp_path / "resumed", objective=quick)
    report = tune(spec, "fl", 5, out=tmp_path / "resumed", objective=quick)
    tune(spec, "fl", 5, out=tmp_path / "once", objective=quick)
    resumed, once = (
        optuna.load_study(study_name="paper_2dof-fl", storage=f"sqlite:///{tmp_path / d}/study.db")
        for d in ("resumed", "once")
    )
    drawn = [t.params["poles"] for t in resumed.trials]
    assert report.trials == len(drawn) == 5 and drawn[0] == 1.0  # the start comes first
    assert len(set(drawn)) == 5  # no trial repeated
    assert drawn == [t.params["poles"] for t in once.trials]


def test_a_study_made_for_another_space_is_refused(tmp_path):
    spec, out = RobotSpec("paper_2dof"), tmp_path / "out"
    tune(spec, "fl", 1, out=out, objective=SHORT)
    space = search_space(spec.load(), "fl", low=0.5, high=2.0)
    with pytest.raises(vdcpin.ConfigError, match="key 'study_name'.*was made for"):
        tune(spec, "fl", 2, out=out, objective=SHORT, space=space, study_name="paper_2dof-fl")


def test_a_study_resumed_with_another_objective_is_refused(tmp_path):
    spec, out = RobotSpec("paper_2dof"), tmp_path / "out"
    tune(spec, "fl", 1, out=out, objective=Objective(duration=0.2))
    with pytest.raises(vdcpin.ConfigError) as refused:
        tune(spec, "fl", 2, out=out, objective=Objective(duration=0.3, phi_noise=1e-4))
    message = str(refused.value)
    assert message.startswith("key 'study_name': study 'paper_2dof-fl' in sqlite:///")
    assert "another objective: duration 0.2 (here: 0.3); phi_noise 0.0 (here: 0.0001); " in message
    assert "\n" not in message


def test_the_command_prints_its_space_and_writes_a_file_compare_takes(tmp_path, capsys):
    out = tmp_path / "tune"
    argv = ["tune", "--robot", "paper_2dof", "--controller", "fl", "--trials", "2"]
    assert main([*argv, "--duration", "0.5", "--workers", "0", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "poles        x [0.1, 10] (log-uniform)" in printed
    assert "tuned: training J" in printed
    trials = pd.read_csv(out / "trials.csv")
    assert list(trials["number"]) == [0, 1] and trials["params_poles"][0] == 1.0  # the start
    page = read_page(out / "report.html")
    assert len(page.images) == 1 and (out / "history.png").stat().st_size > 10_000
    gains = out / "paper_2dof.baselines.yaml"
    argv = ["compare", "--robot", "paper_2dof", "--controllers", "fl", "--duration", "0.2"]
    assert main([*argv, "--baseline-gains", str(gains), "--out", str(tmp_path / "c")]) == 0
    assert main(["tune", "--robot", "paper_2dof", "--controller", "fl", "--trials", "0"]) == 2


@pytest.mark.parametrize(
    ("option", "value", "reason"),
    [
        ("--storage", "bogus://x", "Can't load plugin: sqlalchemy.dialects:bogus"),
        ("--storage", "study.db", "Could not parse SQLAlchemy URL"),
        ("--storage", "postgresql://user@localhost/db", "ImportError: Failed to import DB"),
        ("--scheduler", "tls://", "must be a Dask scheduler's address"),
    ],
)
def test_a_bad_storage_or_scheduler_is_one_line_before_any_trial(
    tmp_path, capsys, option, value, reason
):
    out = tmp_path / "out"
    argv = ["tune", "--robot", "paper_2dof", "--controller", "fl", "--out", str(out)]
    assert main([*argv, option, value]) == 2
    error = capsys.readouterr().err
    key = option.removeprefix("--")
    assert error.startswith(f"vdcpin tune: error: key '{key}': ") and error.count("\n") == 1
    assert reason in error
    assert not (out / "trials.csv").exists()


def test_a_trial_past_its_wall_time_limit_fails_with_its_reason(tmp_path):
    spec, out = RobotSpec("paper_2dof"), tmp_path / "out"
    # 0.1 ms: past at the check after 64 ticks (of more than 2 µs each)
    limited = Objective(duration=0.5, wall_time_limit=1e-4)
    with pytest.raises(vdcpin.VdcpinError, match="no trial of study 'paper_2dof-fl' completed"):
        tune(spec, "fl", 2, out=out, objective=limited)
    study = optuna.load_study(study_name="paper_2dof-fl", storage=f"sqlite:///{out / 'study.db'}")
    assert [t.state for t in study.trials] == [optuna.trial.TrialState.FAIL] * 2
    for trial in study.trials:
        assert trial.user_attrs["error"].startswith(
            "RunTimeLimitExceeded: run stopped after its wall-time limit of 0.0001 s"
        )


def test_a_study_resumed_from_another_start_or_robot_file_is_refused(tmp_path):
    """The space's ranges alone were compared: another --start or an edited URDF mixed."""
    spec, out = RobotSpec("paper_2dof"), tmp_path / "out"
    robot = spec.load()
    tune(spec, "torque-pd", 1, out=out, objective=SHORT)
    space = search_space(robot, "torque-pd", start=bad_start(tmp_path, robot))
    with pytest.raises(vdcpin.ConfigError, match="another objective: start_sha256 '[0-9a-f]{64}'"):
        tune(spec, "torque-pd", 2, out=out, objective=SHORT, space=space)
    folder = tmp_path / "robot"
    folder.mkdir()
    for name in ("paper_2dof.urdf", "paper_2dof.elastic.yaml"):
        (folder / name).write_bytes((robot.urdf_path.parent / name).read_bytes())
    copy = RobotSpec(str(folder / "paper_2dof.urdf"))
    tune(copy, "torque-pd", 1, out=tmp_path / "copy", objective=SHORT)
    urdf = folder / "paper_2dof.urdf"
    urdf.write_text(urdf.read_text() + "<!-- edited -->\n")
    with pytest.raises(vdcpin.ConfigError, match="another objective: urdf_sha256 '[0-9a-f]{64}'"):
        tune(copy, "torque-pd", 2, out=tmp_path / "copy", objective=SHORT)
