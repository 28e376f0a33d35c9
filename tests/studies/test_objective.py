"""The tuning objective on known cases."""

from __future__ import annotations

import numpy as np
import pytest
from builders import with_elasticity

import vdcpin
from vdcpin.result import Result
from vdcpin.studies import objective as module
from vdcpin.studies.objective import (
    Objective,
    Robustness,
    held_out_motion,
    lost_reference,
    score_run,
    training_motion,
)
from vdcpin.studies.perturbation import Perturbation
from vdcpin.studies.space import search_space
from vdcpin.studies.tasks import RobotSpec, score_gains


@pytest.fixture(scope="module")
def robot():
    return vdcpin.load_robot("paper_2dof")


def test_a_better_tracking_run_scores_lower(robot):
    objective = Objective(duration=2.0)
    motion = training_motion(robot, 2.0)
    space = search_space(robot, "torque-pd")
    good = score_run(robot, "torque-pd", None, motion, objective)
    soft = score_run(robot, "torque-pd", space.gains({"K_p": 0.1, "K_v": 0.1}), motion, objective)
    assert good.rms_after < soft.rms_after and good.value < soft.value
    j = good.rms_after + 1e-9 * good.energy  # no limit: nothing saturates
    assert good.saturated == 0.0 and good.value == pytest.approx(j / (1 + j), rel=1e-12)
    assert good.failed_at is None and good.failure is None


def test_a_diverged_run_gets_the_penalty_and_any_run_that_stays_beats_it(robot):
    soft = with_elasticity(
        vdcpin.load_robot("paper_2dof", gravity=[0.0, -9.81, 0.0]), stiffness=10.0
    )
    objective = Objective(duration=0.5)
    diverged = score_run(soft, "ct", None, training_motion(soft, 0.5), objective)
    assert diverged.diverged_at == 0.0 and diverged.value == pytest.approx(2.0)
    assert diverged.rms_after is None and diverged.failed_at == 0.0
    assert diverged.failure.startswith("diverged: ")
    stayed = score_run(robot, "pd-gravity", None, training_motion(robot, 0.5), objective)
    assert stayed.value < 1.0 < diverged.value


def test_riding_the_torque_limit_is_penalised_by_its_share_of_ticks(robot):
    limited = with_elasticity(robot, torque_limit=[80.0, 24.0])  # 34 % of the ticks saturated
    objective = Objective(duration=1.0)
    score = score_run(limited, "ct-pd-stable", None, training_motion(limited, 1.0), objective)
    assert 0.0 < score.saturated < 1.0
    j = score.rms_after + 1e-9 * score.energy + 0.1 * score.saturated
    assert score.value == pytest.approx(j / (1 + j), rel=1e-12)


def test_the_held_out_motion_is_another_excitation_inside_the_limits(robot):
    trajectory, start = held_out_motion(robot, 3.0)
    training, _ = training_motion(vdcpin.load_robot("ur5"), 3.0)
    assert trajectory.frequency[0, 0] == pytest.approx(0.27)
    assert trajectory.amplitude.shape == (2, 4)
    assert training.frequency[0, 0] == pytest.approx(0.2)
    np.testing.assert_array_equal(start, trajectory.start)


def test_the_plant_is_the_perturbed_robot_and_the_controller_keeps_the_nominal(robot, monkeypatch):
    seen = {}
    real = module.simulate

    def spy(truth, controller, *args, **kwargs):
        seen["plant"], seen["controller"] = truth, controller
        return real(truth, controller, *args, **kwargs)

    monkeypatch.setattr(module, "simulate", spy)
    heavy = with_elasticity(robot, stiffness=2.0 * robot.stiffness)
    score_run(
        robot, "vdc", None, training_motion(robot, 0.1), Objective(duration=0.1), plant=heavy
    )
    assert seen["plant"] is heavy and seen["controller"].robot is robot


@pytest.mark.parametrize(("asked", "expected"), [(None, 60.0 + 10.0 * 0.5), (7.5, 7.5)])
def test_each_scored_run_gets_the_documented_wall_time_limit(robot, monkeypatch, asked, expected):
    """60 s + 10 s per simulated second by default (docs/studies.md), else the one asked:
    what simulate receives, spied on."""
    received = []

    def spy(*args, **kwargs):
        received.append(kwargs["wall_time_limit"])
        return real(*args, **kwargs)

    real = module.simulate
    monkeypatch.setattr(module, "simulate", spy)
    objective = Objective(duration=0.5, wall_time_limit=asked)
    score_run(robot, "pd-gravity", None, training_motion(robot, 0.5), objective)
    assert received == [expected]


def test_a_run_that_loses_the_reference_fails_and_a_late_failure_beats_an_early_one(robot):
    """pd-gravity on the paper's motion, 1 s: its error peaks between 0.03 and 0.05 rad (it
    passes 0.02 rad at 6 ms, 0.03 rad at 16 ms, measured). With the criterion at 0.05 rad it
    stays; at 0.03 it fails later than at 0.02; J = 1 + (1 - t_f / T) for a failure, below 1
    for any run that stays."""
    motion = training_motion(robot, 1.0)
    score = {
        bound: score_run(
            robot, "pd-gravity", None, motion, Objective(duration=1.0, lost_error=bound)
        )
        for bound in (0.05, 0.03, 0.02)
    }
    stayed, late, early = score[0.05], score[0.03], score[0.02]
    assert stayed.failed_at is None and stayed.value < 1.0
    assert 0.0 < early.failed_at < late.failed_at
    assert stayed.value < 1.0 < late.value < early.value
    for failed in (late, early):
        assert failed.value == pytest.approx(2.0 - failed.failed_at / 1.0, rel=1e-12)
        assert failed.diverged_at is None and failed.rms_after == stayed.rms_after
        assert failed.failure.startswith("lost the reference: |e| = ")


def test_the_reference_is_lost_at_the_first_tick_beyond_the_criterion():
    result = Result(
        {
            "t": np.array([0.0, 0.1, 0.2, 0.3]),
            "e": np.array([[0.0, 0.0], [0.05, -0.1], [0.0, -0.2], [0.3, 0.0]]),
        }
    )
    at, reason = lost_reference(result, 0.1, ["shoulder", "elbow"])
    assert at == 0.2  # -0.1 at 0.1 s is on the criterion, not beyond it
    assert reason == (
        "lost the reference: |e| = 0.2 rad on joint 'elbow' at t = 0.2 s (the criterion: 0.1 rad)"
    )
    assert lost_reference(result, 0.3, ["shoulder", "elbow"]) is None


def spy_runs(monkeypatch) -> list[dict]:
    """Each run's controller: the robot it was built for, its setup, the plant simulated and
    the sensors."""
    runs, make, simulate = [], module.make_controller, module.simulate

    def made(name, robot, **options):
        runs.append({"knows": robot, "setup": make(name, robot, **options)})
        return runs[-1]["setup"]

    def simulated(truth, controller, *args, **options):
        runs[-1] |= {"plant": truth, "noise": options["noise"]}
        return simulate(truth, controller, *args, **options)

    monkeypatch.setattr(module, "make_controller", made)
    monkeypatch.setattr(module, "simulate", simulated)
    return runs


def drawn(run: dict) -> tuple:
    """What identifies a run's plant: its link masses, springs, motor friction, noise seed."""
    plant = run["plant"]
    masses = tuple(inertia.mass for inertia in plant.model.inertias[1:])
    return masses, tuple(plant.stiffness), tuple(plant.motor_friction), run["noise"].seed


def test_every_controller_runs_on_the_same_perturbed_plants_knowing_the_nominal(monkeypatch):
    """Plants drawn per controller, or a controller built on its plant, would pass unseen."""
    spec, robustness = RobotSpec("paper_2dof"), Robustness(plants=2)
    nominal, objective = spec.load(), Objective(duration=0.05, phi_noise=1e-4)
    runs = spy_runs(monkeypatch)
    for controller in ("fl", "vdc-ekf"):
        for motion in ("training", "held-out"):
            score_gains(spec, controller, None, objective, motion, robustness)
    fl, vdc = runs[:4], runs[4:]
    assert [drawn(run) for run in fl] == [drawn(run) for run in vdc]
    training, held_out = {drawn(run) for run in fl[:2]}, {drawn(run) for run in fl[2:]}
    assert len(training) == len(held_out) == 2 and not training & held_out
    for run in runs:
        assert run["knows"] is nominal and run["plant"] is not nominal
        assert run["noise"].phi_noise == 1e-4  # the objective's noise reaches the sensors
        assert drawn(run)[:3] != drawn({**run, "plant": nominal})[:3]
    for run in vdc:
        assert run["setup"].observer.model.robot is nominal


@pytest.mark.parametrize("controller", ["vdc-ekf", "fl+ekf"])
def test_the_observer_factors_set_the_ekf_that_runs(monkeypatch, controller):
    """Q_d = Q dt, R_d = R / dt (vdcpin/observers/ekf.py): Q = 4 x 10, R = 0.1 x 0.5 at 1 ms."""
    spec = RobotSpec("paper_2dof")
    space = search_space(spec.load(), controller)
    runs = spy_runs(monkeypatch)
    observer = space.observer({"ekf_Q": 10.0, "ekf_R": 0.5})
    score_gains(
        spec, controller, None, Objective(duration=0.01), "training", Robustness(1), observer
    )
    ekf = runs[0]["setup"].observer
    np.testing.assert_allclose(ekf.Q_d, 0.04 * np.eye(len(ekf.Q_d)), rtol=1e-12)
    np.testing.assert_allclose(ekf.R_d, 50.0 * np.eye(len(ekf.R_d)), rtol=1e-12)


@pytest.mark.parametrize(
    ("changed", "key"),
    [
        ({"plants": 0}, "plants"),
        ({"held_out_seed": 0}, "held_out_seed"),
    ],
)
def test_bad_robustness_is_one_clear_error(changed, key):
    with pytest.raises(vdcpin.ConfigError, match=f"key '{key}'"):
        Robustness(**changed)


def test_the_encoders_of_robust_tuning_are_the_objectives():
    """A perturbation's encoders are set aside (the runs read the objective's), so the study
    records what its runs use."""
    robustness = Robustness(perturbation=Perturbation(mass=0.1, phi_noise=1e-4))
    p = robustness.perturbation
    assert (p.mass, p.phi_noise, p.dphi_noise, p.phi_resolution) == (0.1, 0.0, 0.0, 0.0)
