"""A sweep's rows cannot mix: one spec per output directory, keys that cover the robot's place
and the contents of every file a run reads, and the provenance in each row."""

from __future__ import annotations

import hashlib
import json
from importlib.metadata import version

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

import vdcpin
from vdcpin.robot_sources import bundled_robots_dir
from vdcpin.studies import sweep as module
from vdcpin.studies import tasks
from vdcpin.studies.provenance import provenance
from vdcpin.studies.sweep import SweepSpec, sweep
from vdcpin.studies.tasks import MOTIONS

SPEC = {
    "robots": ["paper_2dof"],
    "controllers": ["pd-gravity"],
    "cases": 2,
    "seed": 3,
    "duration": 0.1,
    "perturbation": {"mass": 0.2},
}


def test_an_output_directory_refuses_another_spec_naming_what_differs(tmp_path):
    out = tmp_path / "out"
    sweep(SweepSpec.parse(SPEC), out, progress=False)
    other = SweepSpec.parse({**SPEC, "seed": 4, "duration": 0.2}, file="other.yaml")
    with pytest.raises(vdcpin.ConfigError, match=r"other.yaml.*'out'.*differs in duration, seed"):
        sweep(other, out, progress=False)
    again = sweep(SweepSpec.parse({**SPEC, "wall_time_limit": 50.0}), out, progress=False)
    assert len(again) == 2  # the wall-time limit decides no figure: the same spec


def test_the_same_robot_twice_in_a_spec_is_two_robots():
    spec = SweepSpec.parse({**SPEC, "robots": ["paper_2dof", "paper_2dof"]})
    assert spec.key(0, 0, 0) != spec.key(1, 0, 0)


def test_a_gains_file_whose_contents_change_is_run_again_and_the_stale_rows_left_out(tmp_path):
    """Re-tuned gains (the same file, other contents) give new rows; the table holds only
    the rows of the contents read now."""
    gains = tmp_path / "pd.yaml"
    shipped = yaml.safe_load((bundled_robots_dir() / "paper_2dof.baselines.yaml").read_text())
    shipped["pd-gravity"] = shipped.pop("ct-pd")  # the paper's CT+PD gains for pd-gravity
    gains.write_text(yaml.safe_dump(shipped))
    spec = SweepSpec.parse({**SPEC, "controllers": [{"name": "pd-gravity", "gains": str(gains)}]})
    out = tmp_path / "out"
    first = sweep(spec, out, progress=False)
    shipped["pd-gravity"]["K_p"] = [2.0 * x for x in shipped["pd-gravity"]["K_p"]]
    gains.write_text(yaml.safe_dump(shipped))
    second = sweep(spec, out, progress=False)
    assert len(second) == 2 and set(first["key"]).isdisjoint(second["key"])
    assert (first["rms_after"].to_numpy() != second["rms_after"].to_numpy()).all()
    assert len(list((out / "rows").glob("*.parquet"))) == 4  # the stale rows kept on disk


def test_each_row_names_the_spec_and_the_files_it_read_with_their_hashes(tmp_path):
    spec = SweepSpec.parse(SPEC)
    table = sweep(spec, tmp_path / "out", progress=False)
    expected = hashlib.sha256(
        json.dumps(
            json.loads((tmp_path / "out" / "spec.json").read_text()), sort_keys=True
        ).encode()
    ).hexdigest()
    robot = vdcpin.load_robot("paper_2dof")
    for _, row in table.iterrows():
        assert row["spec_sha256"] == expected
        inputs = json.loads(row["inputs"])
        files = {
            "urdf": robot.urdf_path,
            "sidecar": bundled_robots_dir() / "paper_2dof.elastic.yaml",
            "gains": bundled_robots_dir() / "paper_2dof.baselines.yaml",  # the one found
        }
        assert set(inputs) == set(files)
        for role, path in files.items():
            assert inputs[role]["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
        assert (
            row["vdcpin_version"] == version("vdcpin") and row["commit"] == provenance()["commit"]
        )
    made = pq.read_schema(tmp_path / "out" / "results.parquet").metadata
    assert made[b"vdcpin.spec_sha256"].decode() == expected
    assert json.loads(made[b"vdcpin.provenance"]) == provenance()
    assert json.loads(made[b"vdcpin.spec"]) == json.loads(
        (tmp_path / "out" / "spec.json").read_text()
    )


@pytest.mark.parametrize("motion", ["held-out", "training"])
def test_a_sweep_scores_on_the_motion_its_spec_names_the_held_out_one_by_default(
    motion, monkeypatch
):
    """Tuned gains are judged on a motion they were not tuned on unless the spec says
    otherwise."""
    seen = []
    monkeypatch.setattr(module, "score_run", lambda *args, **kw: seen.append(args[3]) or 1 / 0)
    spec = {**SPEC, "cases": 1}
    if motion == "training":
        spec["motion"] = "training"
    assert SweepSpec.parse(spec).motion == motion
    row = module.run_case(SweepSpec.parse(spec), 0, 0, 0)
    assert row["error"] == "ZeroDivisionError: division by zero"
    robot = vdcpin.load_robot("paper_2dof")
    expected = MOTIONS[motion](robot, SPEC["duration"])[0](0.7).q
    np.testing.assert_array_equal(seen[0][0](0.7).q, expected)
    other = MOTIONS[{"held-out": "training", "training": "held-out"}[motion]]
    assert not np.array_equal(seen[0][0](0.7).q, other(robot, SPEC["duration"])[0](0.7).q)


def copied_arm(folder) -> dict:
    """The paper's arm from a copy of its URDF and sidecar in ``folder``, as a spec's robot."""
    urdf, sidecar = folder / "arm.urdf", folder / "arm.elastic.yaml"
    urdf.write_text((bundled_robots_dir() / "paper_2dof.urdf").read_text())
    sidecar.write_text((bundled_robots_dir() / "paper_2dof.elastic.yaml").read_text())
    return {"source": str(urdf), "elastic": str(sidecar)}


#: An edit of each file a run reads that changes its figures: a heavier second link, softer
#: springs.
EDITS = {
    "urdf": ("arm.urdf", '<mass value="4"/>', '<mass value="6"/>'),
    "sidecar": ("arm.elastic.yaml", "stiffness: 10000.0", "stiffness: 2000.0"),
}


@pytest.mark.parametrize("role", EDITS)
def test_a_robot_file_whose_contents_change_gets_new_rows_and_the_stale_ones_left_out(
    tmp_path, role
):
    """The URDF or the sidecar edited between two sweeps into one ``--out``: the rows of the
    contents read before are not in the table, and the rows of the edited contents hash
    them."""
    robot = copied_arm(tmp_path)
    spec = SweepSpec.parse({**SPEC, "robots": [robot]})
    out = tmp_path / "out"
    first = sweep(spec, out, progress=False)
    name, old, new = EDITS[role]
    path = tmp_path / name
    path.write_text(path.read_text().replace(old, new))
    second = sweep(spec, out, progress=False)
    assert len(second) == 2 and set(first["key"]).isdisjoint(second["key"])
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    assert all(json.loads(i)[role]["sha256"] == digest for i in second["inputs"])
    assert len(list((out / "rows").glob("*.parquet"))) == 4


@pytest.mark.parametrize("role", EDITS)
def test_the_new_rows_of_an_edited_robot_file_run_the_edited_robot(tmp_path, role):
    """The same process sweeps, the file is edited, it sweeps again: the new rows' figures
    are those of a fresh process on the edited files."""
    robot = copied_arm(tmp_path)
    spec = SweepSpec.parse({**SPEC, "robots": [robot]})
    sweep(spec, tmp_path / "before", progress=False)
    name, old, new = EDITS[role]
    path = tmp_path / name
    path.write_text(path.read_text().replace(old, new))
    second = sweep(spec, tmp_path / "out", progress=False)
    tasks._LOADED.clear()  # what a fresh process knows
    fresh = sweep(spec, tmp_path / "fresh", progress=False)
    np.testing.assert_array_equal(second["rms_after"], fresh["rms_after"])


def test_of_two_sweeps_claiming_one_directory_at_once_the_second_is_refused(tmp_path, monkeypatch):
    """Another spec's sweep writes ``spec.json`` while this one is writing its own (both found
    none): this one is refused, theirs is kept."""
    ours, theirs = SweepSpec.parse(SPEC), SweepSpec.parse({**SPEC, "seed": 4})
    link = module.os.link

    def meanwhile(staged, path):
        monkeypatch.setattr(module.os, "link", link)
        module._claim(tmp_path, theirs)
        link(staged, path)

    monkeypatch.setattr(module.os, "link", meanwhile)
    with pytest.raises(vdcpin.ConfigError, match="holds the rows of another spec .* seed"):
        module._claim(tmp_path, ours)
    assert json.loads((tmp_path / "spec.json").read_text())["seed"] == 4
    assert [p.name for p in tmp_path.iterdir()] == ["spec.json"]


def test_each_row_holds_the_settings_of_its_run_and_its_per_joint_errors(tmp_path, monkeypatch):
    """Run length, motion, control period, after-window, the robot's place, the noise seed (the
    one the run's sensors got) and the per-joint RMS whose norm is the row's."""
    seeds = []
    score_run = module.score_run
    monkeypatch.setattr(
        module, "score_run", lambda *a, **k: seeds.append(k["seed"]) or score_run(*a, **k)
    )
    spec = {**SPEC, "robots": ["ur5", "paper_2dof"], "cases": 1}
    table = sweep(SweepSpec.parse(spec), tmp_path / "out", progress=False)
    assert dict(zip(table["robot"], table["robot_index"], strict=True)) == {
        "ur5": 0,
        "paper_2dof": 1,
    }
    assert (table["motion"] == "held-out").all() and (table["duration"] == 0.1).all()
    assert (table["control_dt"] == 1e-3).all() and (table["after"] == 0.05).all()
    assert sorted(table["noise_seed"]) == sorted(seeds) and len(set(seeds)) == 2
    for _, row in table.iterrows():
        assert np.linalg.norm(row["rms_joints"]) == pytest.approx(row["rms_after"], rel=1e-12)
        assert len(row["rms_joints"]) == {"ur5": 6, "paper_2dof": 2}[row["robot"]]


def test_a_controllers_observer_file_reaches_its_ekf_and_is_a_row_input(tmp_path, monkeypatch):
    """The spec's observer file is what the run's EKF gets (its hash in the row's inputs); a
    full-state controller with one is refused, naming the key."""
    path = tmp_path / "paper_2dof.observer.yaml"
    path.write_text("Q: 40.0\nR: 0.5\n")
    seen = []
    score_run = module.score_run
    monkeypatch.setattr(
        module,
        "score_run",
        lambda *a, **k: seen.append(k["observer_options"]) or score_run(*a, **k),
    )
    observer = str(tmp_path / "{robot}.observer.yaml")
    controllers = [{"name": "pd-gravity+ekf", "observer": observer}]
    table = sweep(SweepSpec.parse({**SPEC, "controllers": controllers}), tmp_path / "out")
    assert seen == [{"Q": 40.0, "R": 0.5}] * 2
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    assert all(json.loads(i)["observer"]["sha256"] == digest for i in table["inputs"])
    with pytest.raises(vdcpin.ConfigError, match="key 'controllers.observer'.*full state"):
        SweepSpec.parse({**SPEC, "controllers": [{"name": "pd-gravity", "observer": observer}]})
