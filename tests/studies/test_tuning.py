"""vdcpin tune: a tiny tune improves on bad starting gains; a study resumes where it stopped;
a trial's value is the mean J over its plants; the budget is per dimension; the convergence
check."""

from __future__ import annotations

import json
import re

import numpy as np
import optuna
import pandas as pd
import pytest
from page_reading import read_page

import vdcpin
from vdcpin.apps.cli import main
from vdcpin.baselines import TorqueFeedbackPD, baselines_template, read_baseline_gains
from vdcpin.observers.noise_file import read_observer
from vdcpin.studies.objective import (
    TUNING_PERTURBATION,
    Objective,
    Robustness,
    score_run,
    training_motion,
)
from vdcpin.studies.perturbation import Perturbation, draw_case, perturbed_robot
from vdcpin.studies.space import search_space
from vdcpin.studies.tasks import RobotSpec
from vdcpin.studies.tuning import convergence, tune

SHORT = Objective(duration=1.0)
#: One plant: for the tests of what is not robustness.
ONE = Robustness(plants=1)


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
    mild = Robustness(plants=2, perturbation=Perturbation(mass=0.1, stiffness=0.1))
    out = tmp_path / "out"
    report = tune(spec, "torque-pd", 8, out=out, objective=SHORT, space=space, robustness=mild)
    assert report.trials == 8
    assert report.start["training failures"] == 2 and report.best["training failures"] == 0
    assert report.best["training"] < 0.045 * report.start["training"]  # 0.030 measured
    assert report.best["held-out"] < 0.5 * report.start["held-out"]  # 0.33: not fitted to one
    written = read_baseline_gains(robot, TorqueFeedbackPD, report.gains_file)
    np.testing.assert_allclose(written.K_p, space.gains(report.best["factors"]).K_p, rtol=1e-15)
    saved = json.loads((tmp_path / "out" / "tune.json").read_text())
    assert saved["space"] == space.describe() and saved["robot"] == "paper_2dof"


def test_a_resumed_study_draws_what_one_run_would_and_repeats_no_trial(tmp_path):
    """A new sampler with the same seed at each start drew trials 3-4 equal to 1-2."""
    spec, quick = RobotSpec("paper_2dof"), Objective(duration=0.2)
    tune(spec, "fl", 3, out=tmp_path / "resumed", objective=quick, robustness=ONE)
    report = tune(spec, "fl", 5, out=tmp_path / "resumed", objective=quick, robustness=ONE)
    tune(spec, "fl", 5, out=tmp_path / "once", objective=quick, robustness=ONE)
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
    tune(spec, "fl", 1, out=out, objective=SHORT, robustness=ONE)
    space = search_space(spec.load(), "fl", low=0.5, high=2.0)
    with pytest.raises(vdcpin.ConfigError, match="key 'study_name'.*was made for"):
        tune(
            spec,
            "fl",
            2,
            out=out,
            objective=SHORT,
            space=space,
            study_name="paper_2dof-fl",
            robustness=ONE,
        )


def test_a_study_resumed_with_another_objective_is_refused(tmp_path):
    spec, out = RobotSpec("paper_2dof"), tmp_path / "out"
    tune(spec, "fl", 1, out=out, objective=Objective(duration=0.2), robustness=ONE)
    with pytest.raises(vdcpin.ConfigError) as refused:
        tune(
            spec,
            "fl",
            2,
            out=out,
            objective=Objective(duration=0.3, phi_noise=1e-4),
            robustness=ONE,
        )
    message = str(refused.value)
    assert message.startswith("key 'study_name': study 'paper_2dof-fl' in sqlite:///")
    assert "another objective: duration 0.2 (here: 0.3); phi_noise 0.0 (here: 0.0001); " in message
    assert "\n" not in message


def test_the_command_prints_its_space_and_writes_a_file_compare_takes(tmp_path, capsys):
    out = tmp_path / "tune"
    argv = ["tune", "--robot", "paper_2dof", "--controller", "fl", "--trials", "2"]
    argv += ["--plants", "1", "--duration", "0.5", "--workers", "0", "--out", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "poles        x [0.1, 10] (log-uniform)" in printed
    assert "tuned: training J" in printed
    trials = pd.read_csv(out / "trials.csv")
    assert list(trials["number"]) == [0, 1] and trials["params_poles"][0] == 1.0  # the start
    page = read_page(out / "report.html")
    assert len(page.images) == 2 and (out / "convergence.png").stat().st_size > 10_000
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
        tune(spec, "fl", 2, out=out, objective=limited, robustness=ONE)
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
    tune(spec, "torque-pd", 1, out=out, objective=SHORT, robustness=ONE)
    space = search_space(robot, "torque-pd", start=bad_start(tmp_path, robot))
    with pytest.raises(vdcpin.ConfigError, match="another objective: start_sha256 '[0-9a-f]{64}'"):
        tune(spec, "torque-pd", 2, out=out, objective=SHORT, space=space, robustness=ONE)
    folder = tmp_path / "robot"
    folder.mkdir()
    for name in ("paper_2dof.urdf", "paper_2dof.elastic.yaml"):
        (folder / name).write_bytes((robot.urdf_path.parent / name).read_bytes())
    copy = RobotSpec(str(folder / "paper_2dof.urdf"))
    tune(copy, "torque-pd", 1, out=tmp_path / "copy", objective=SHORT, robustness=ONE)
    urdf = folder / "paper_2dof.urdf"
    urdf.write_text(urdf.read_text() + "<!-- edited -->\n")
    with pytest.raises(vdcpin.ConfigError, match="another objective: urdf_sha256 '[0-9a-f]{64}'"):
        tune(copy, "torque-pd", 2, out=tmp_path / "copy", objective=SHORT, robustness=ONE)


def test_a_trials_value_is_the_mean_j_over_its_plants_scored_independently(tmp_path):
    """The plants drawn here as the docstring says: plant i from the seed (0, i), then its
    noise seed from the same generator; a median (equal to the mean for two plants), the
    nominal plant or another noise would differ."""
    spec, controller = RobotSpec("paper_2dof"), "torque-pd+ekf"
    robot, objective = spec.load(), Objective(duration=0.3, phi_noise=1e-4, dphi_noise=1e-2)
    tune(spec, controller, 1, out=tmp_path, objective=objective, robustness=Robustness(3))
    scores = []
    for i in range(3):
        rng = np.random.default_rng([0, i])
        plant = perturbed_robot(robot, draw_case(TUNING_PERTURBATION, robot.nv, rng))
        motion = training_motion(robot, 0.3)
        seed = int(rng.integers(2**31))
        scores.append(
            score_run(robot, controller, None, motion, objective, plant=plant, seed=seed)
        )
    values = [score.value for score in scores]
    assert len(set(values)) == 3
    study = optuna.load_study(
        study_name=f"paper_2dof-{controller}", storage=f"sqlite:///{tmp_path}/study.db"
    )
    (trial,) = study.trials
    assert trial.value == np.mean(values)
    assert trial.user_attrs["p90"] == np.percentile(values, 90)
    assert trial.user_attrs["failures"] == sum(s.failed_at is not None for s in scores)
    assert [s["value"] for s in trial.user_attrs["scores"]] == values


def test_a_study_resumed_with_other_plants_is_refused(tmp_path):
    spec, quick = RobotSpec("paper_2dof"), Objective(duration=0.1)
    tune(spec, "fl", 1, out=tmp_path, objective=quick, robustness=ONE)
    for other, difference in [
        (Robustness(plants=2), "plants 1 (here: 2)"),
        (Robustness(plants=1, plants_seed=5), "plants_seed 0 (here: 5)"),
        (Robustness(plants=1, perturbation=Perturbation(mass=0.1)), "perturbation {'mass': 0.3"),
    ]:
        refused = re.escape(f"another objective: {difference}")
        with pytest.raises(vdcpin.ConfigError, match=refused):
            tune(spec, "fl", 2, out=tmp_path, objective=quick, robustness=other)


def test_the_budget_is_per_factor_and_the_tuned_observer_is_written_for_reuse(tmp_path, capsys):
    """fl+ekf: its poles and the EKF's Q and R, three factors, two trials each."""
    out = tmp_path / "tune"
    argv = ["tune", "--robot", "paper_2dof", "--controller", "fl+ekf", "--trials-per-gain", "2"]
    argv += ["--plants", "1", "--duration", "0.2", "--workers", "0", "--out", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "fl+ekf: 6 trials (2 per factor), each on 1 perturbed plants" in printed
    saved = json.loads((out / "tune.json").read_text())
    assert saved["trials"] == saved["budget"] == 6 and saved["dimensions"] == 3
    assert saved["trials_per_dimension"] == 2.0
    assert saved["convergence"]["verdict"] in printed
    factors = saved["best"]["factors"]
    assert read_observer(out / "paper_2dof.observer.yaml") == pytest.approx(
        {"Q": 4.0 * factors["ekf_Q"], "R": 0.1 * factors["ekf_R"]}, rel=1e-12
    )
    assert saved["observer_file"] == str(out / "paper_2dof.observer.yaml")


@pytest.mark.parametrize(
    ("values", "levelled", "improvement"),
    [
        ([1.5, 0.5, 0.4, 0.399, 0.3985, 0.398, 0.3979, 0.3978], True, 0.0002 / 0.398),
        ([1.5, 0.5, 0.4, 0.39, 0.38, 0.37, 0.36, 0.35], False, 0.02 / 0.37),
        ([1.0, 1.0, 1.0, 0.991], True, 0.009),  # the last quarter: one trial
        ([100.0, 100.0, 100.0, 99.0], False, 0.01),  # 1 % exactly: not under it
        ([0.5, 0.4, 0.4, float("nan")], True, 0.0),  # a failed trial improves nothing
        ([float("nan")] * 3 + [0.5], False, None),  # no best before the last quarter
    ],
)
def test_the_convergence_check_on_hand_made_histories(values, levelled, improvement):
    verdict = convergence(values)
    assert verdict["levelled_off"] is levelled
    assert verdict["improvement"] == (None if improvement is None else pytest.approx(improvement))
    assert verdict["verdict"].startswith("levelled off" if levelled else "still improving")
    assert verdict["window"] == len(values) // 4


def test_a_last_quarter_with_fewer_trials_than_dimensions_is_too_few_to_judge():
    flat = [1.0, 0.5, 0.4] + [0.4] * 5  # the last quarter: two trials, no improvement
    assert convergence(flat, dimensions=2)["levelled_off"]
    verdict = convergence(flat, dimensions=3)
    assert not verdict["levelled_off"] and verdict["improvement"] == 0.0
    assert verdict["verdict"].startswith("too few trials to judge: the best J improved by 0 %")
