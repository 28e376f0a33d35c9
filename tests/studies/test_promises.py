"""The promises a sweep's figures rest on, checked on what its runs receive (spied on) and
against hand-computed runs: the controllers know the nominal robot, the plant is the case as
drawn and the same for every controller, and failures and saturation are counted as the
objective says."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

import vdcpin
from vdcpin import simulation
from vdcpin.robot_sources import bundled_robots_dir
from vdcpin.studies import objective
from vdcpin.studies.sweep import SweepSpec, summarise, sweep

SPEC = {
    "robots": ["paper_2dof"],
    "controllers": ["vdc-ekf", "torque-pd+ekf"],
    "cases": 2,
    "seed": 5,
    "duration": 0.2,
    "perturbation": {
        "mass": 0.3,
        "inertia": 0.3,
        "payload": [0.5, 2.0],
        "stiffness": 0.3,
        "motor_inertia": 0.3,
        "motor_friction": [0.5, 2.0],
        "phi_noise": 1e-5,
        "dphi_noise": 2e-4,
    },
}


@pytest.fixture(scope="module")
def spied(tmp_path_factory):
    """The sweep of :data:`SPEC` (2 controllers x 2 cases): its rows and what each run's
    controller setup, plant and sensors were, both in the order of the runs (the spec's
    controllers, then the cases)."""
    seen = {"setups": [], "plants": [], "sensors": []}
    make_controller, plant, simulate = (
        objective.make_controller,
        simulation.FlexibleJointPlant,
        objective.simulate,
    )

    def setup_spy(*args, **kwargs):
        seen["setups"].append(make_controller(*args, **kwargs))
        return seen["setups"][-1]

    def plant_spy(*args, **kwargs):
        seen["plants"].append(plant(*args, **kwargs))
        return seen["plants"][-1]

    def simulate_spy(*args, **kwargs):
        seen["sensors"].append(kwargs["noise"])
        return simulate(*args, **kwargs)

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(objective, "make_controller", setup_spy)
        patch.setattr(simulation, "FlexibleJointPlant", plant_spy)
        patch.setattr(objective, "simulate", simulate_spy)
        spec = SweepSpec.parse(SPEC)
        table = sweep(spec, tmp_path_factory.mktemp("out"), progress=False)
    assert table["error"].isna().all() and len(table) == 4
    assert all(len(v) == 4 for v in seen.values())
    return table.set_index("key").loc[[spec.key(*run) for run in spec.runs()]], seen


def links(model) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """Each link's mass, centre of mass and rotational inertia about it."""
    return [
        (model.inertias[j].mass, model.inertias[j].lever.copy(), model.inertias[j].inertia.copy())
        for j in range(1, model.njoints)
    ]


def assert_links(model, expected) -> None:
    for (mass, lever, inertia), (m, c, i) in zip(links(model), expected, strict=True):
        assert mass == pytest.approx(m, rel=1e-12)
        np.testing.assert_allclose(lever, c, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(inertia, i, rtol=1e-12, atol=1e-15)


def test_the_controller_its_derivatives_and_its_observer_know_the_nominal_robot(spied):
    """Every parameter a controller, VDC's model-based derivatives and the EKF hold equals the
    nominal robot's, while the plant of the same run has the perturbed ones."""
    _, seen = spied
    nominal = vdcpin.load_robot("paper_2dof")
    springs = nominal.stiffness, nominal.motor_inertia, nominal.motor_friction
    for setup, plant in zip(seen["setups"], seen["plants"], strict=True):
        controller, observer = setup.controller, setup.observer
        if setup.name == "vdc-ekf":
            models = [controller.robot.model, controller.derivatives.model]
            held = controller.joints.k, controller.joints.inertia, controller.joints.friction
        else:
            models = [controller.model]
            held = controller.K, controller.J, controller.f
        models.append(observer.model.model)
        for model in models:
            assert_links(model, links(nominal.model))
        for ours, theirs in zip(
            [*held, observer.model.K, 1.0 / observer.model.J_inv, observer.model.f],
            [*springs, *springs],
            strict=True,
        ):
            np.testing.assert_array_equal(ours, theirs)
        assert not np.isclose(plant.model.inertias[1].mass, nominal.model.inertias[1].mass)
        assert not np.isclose(plant.robot.stiffness, nominal.stiffness).any()


def test_each_perturbation_reaches_the_plant_exactly_as_drawn(spied):
    """The plant each run integrates against the row's drawn factors, by hand: link masses
    m f_m (the last link plus the payload p m_n at its centre of mass), centres of mass kept,
    rotational inertias I_c f_I f_m, springs K f_K, motors J f_J and f c; the sensors get the
    spec's noise."""
    table, seen = spied
    nominal = vdcpin.load_robot("paper_2dof")
    for (_, row), plant, sensors in zip(
        table.iterrows(), seen["plants"], seen["sensors"], strict=True
    ):
        fm, fi = np.asarray(row["mass"]), np.asarray(row["inertia"])
        assert 0.5 <= row["payload"] <= 2.0 and np.all(np.abs(fi - 1.0) <= 0.3)
        expected = [
            (m * fm[k], c, i * fi[k] * fm[k]) for k, (m, c, i) in enumerate(links(nominal.model))
        ]
        last = nominal.model.inertias[-1].mass
        expected[-1] = (expected[-1][0] + row["payload"] * last, *expected[-1][1:])
        assert_links(plant.model, expected)
        for name in ("stiffness", "motor_inertia", "motor_friction"):
            np.testing.assert_allclose(
                getattr(plant.robot, name), getattr(nominal, name) * row[name], rtol=1e-12
            )
        assert sensors.phi_noise == 1e-5 and sensors.dphi_noise == 2e-4


def test_a_case_is_the_same_plant_and_noise_for_every_controller(spied):
    """Runs (vdc-ekf, case 0), (vdc-ekf, case 1), (torque-pd+ekf, case 0), ...: the plants and
    the noise seeds of one case are equal, those of the two cases differ."""
    _, seen = spied

    def plant(i):
        robot = seen["plants"][i].robot
        arrays = [robot.stiffness, robot.motor_inertia, robot.motor_friction]
        return links(robot.model), arrays, seen["sensors"][i].seed

    for case in (0, 1):
        ours, theirs = plant(case), plant(2 + case)
        for (m, c, i), (m2, c2, i2) in zip(ours[0], theirs[0], strict=True):
            assert m == m2 and np.array_equal(c, c2) and np.array_equal(i, i2)
        for a, b in zip(ours[1], theirs[1], strict=True):
            np.testing.assert_array_equal(a, b)
        assert ours[2] == theirs[2]
    first, second = plant(0), plant(1)
    assert first[0][0][0] != second[0][0][0] and first[2] != second[2]


def arm(folder, name: str, stiffness: float, limits: tuple[float, float] | None) -> dict:
    """The paper's arm in the vertical plane with other springs (and torque limits), as a
    spec's robot: a copy of its URDF and a sidecar in ``folder``."""
    side = yaml.safe_load((bundled_robots_dir() / "paper_2dof.elastic.yaml").read_text())
    side["gravity"] = [0.0, -9.81, 0.0]
    for j, joint in enumerate(("joint1", "joint2")):
        side["joints"][joint]["stiffness"] = stiffness
        if limits is not None:
            side["joints"][joint]["torque_limit"] = limits[j]
    urdf, sidecar = folder / f"{name}.urdf", folder / f"{name}.elastic.yaml"
    sidecar.write_text(yaml.safe_dump(side))
    shutil.copy(bundled_robots_dir() / "paper_2dof.urdf", urdf)
    return {"source": str(urdf), "elastic": str(sidecar)}


def test_failures_saturation_and_the_order_of_scores_are_those_of_the_runs(tmp_path, monkeypatch):
    """Two arms in the vertical plane, ct and fl, 0.4 s, no perturbation: with 30 N·m/rad
    springs both diverge at once (the springs cannot hold the start); with 100 N·m/rad and
    limits of 60 and 20 N·m, ct loses the reference (|e| > 0.1 rad, at 0.365 s, its matched
    gains never on a limit) and fl stays, riding a limit 42 % of the time. Each row's
    saturation share, failure and score against its run's u and e by hand; the order of the
    scores; the summary's counts."""
    runs = []  # the runs that end, in the order of the spec (robot, controller)
    simulate = objective.simulate

    def spy(truth, *args, **kwargs):
        result = simulate(truth, *args, **kwargs)
        runs.append((truth.urdf_path.stem, result))
        return result

    monkeypatch.setattr(objective, "simulate", spy)
    robots = [arm(tmp_path, "soft", 30.0, None), arm(tmp_path, "limited", 100.0, (60.0, 20.0))]
    spec = {"robots": robots, "controllers": ["ct", "fl"], "cases": 1, "duration": 0.4}
    spec = SweepSpec.parse({**spec, "motion": "training"})
    table = sweep(spec, tmp_path / "out", progress=False)
    table = table.assign(arm=[Path(robot).stem for robot in table["robot"]])
    row = table.set_index(["arm", "controller"]).to_dict("index")
    assert [stem for stem, _ in runs] == ["limited"] * 2 and table["error"].isna().all()
    (_, ct_run), (_, fl_run) = runs
    ct, fl = row[("limited", "ct")], row[("limited", "fl")]
    for entry, run in ((ct, ct_run), (fl, fl_run)):  # the share of ticks on some limit
        on_limit = np.abs(np.asarray(run["u"])) >= [60.0, 20.0]
        assert entry["saturated"] == np.mean(on_limit.any(axis=1))
        assert not on_limit.all(axis=1).all()
    assert 0.0 < fl["saturated"] < 1.0
    beyond = (np.abs(np.asarray(ct_run["e"])) > 0.1).any(axis=1)  # the documented criterion
    t_f = float(np.asarray(ct_run["t"])[np.argmax(beyond)])
    assert 0.3 < t_f < 0.4 and ct["failed"] and ct["failed_at"] == t_f and not ct["diverged"]
    assert ct["failure"].startswith("lost the reference: |e| = ")
    assert ct["score"] == pytest.approx(1.0 + (1.0 - t_f / 0.4), rel=1e-12)
    assert not fl["failed"]
    j = fl["rms_after"] + 1e-9 * fl["energy"] + 0.1 * fl["saturated"]
    assert fl["score"] == pytest.approx(j / (1.0 + j), rel=1e-12)
    for name in ("ct", "fl"):
        soft = row[("soft", name)]
        assert soft["diverged"] and soft["failed"]
        assert soft["diverged_at"] == soft["failed_at"] == 0.0
        assert soft["score"] == 2.0 and np.isnan(soft["rms_after"])
    # every run that stays beats every failed one, a late failure beats an early one
    assert fl["score"] < 1.0 < ct["score"] < row[("soft", "ct")]["score"]
    summary = summarise(table).rename(index=lambda robot: Path(robot).stem, level=0)
    counts = ["runs", "failed", "diverged", "lost", "raised"]
    assert summary.loc[("soft", "ct"), counts].tolist() == [1, 1, 1, 0, 0]
    assert summary.loc[("soft", "fl"), counts].tolist() == [1, 1, 1, 0, 0]
    assert summary.loc[("limited", "ct"), counts].tolist() == [1, 1, 0, 1, 0]
    assert summary.loc[("limited", "fl"), counts].tolist() == [1, 0, 0, 0, 0]
    failed = [("soft", "ct"), ("soft", "fl"), ("limited", "ct")]
    assert np.isinf(summary.loc[failed, "median"]).all()
    assert summary.loc[("limited", "fl"), "median"] == fl["rms_after"]
