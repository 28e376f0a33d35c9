"""vdcpin sweep: its spec's checks, the perturbed plants, resuming, and a real Dask cluster."""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
from page_reading import read_page

import vdcpin
from vdcpin.apps.cli import main
from vdcpin.studies import sweep as module
from vdcpin.studies.cluster import dask_client
from vdcpin.studies.perturbation import Perturbation, draw_case, perturbed_robot
from vdcpin.studies.sweep import SweepSpec, read_table, sweep

SPEC = {
    "robots": ["paper_2dof"],
    "controllers": ["vdc-ekf", "torque-pd+ekf"],
    "cases": 3,
    "seed": 7,
    "duration": 0.3,
    "perturbation": {
        "mass": 0.3,
        "inertia": 0.3,
        "payload": [0.0, 2.0],
        "stiffness": 0.3,
        "motor_inertia": 0.2,
        "motor_friction": [0.5, 2.0],
        "phi_noise": 1e-5,
    },
}


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"case": 3}, "key 'case': unknown key"),
        ({"cases": -1}, "key 'cases': must be a whole number >= 1"),
        ({"cases": 2.5}, "key 'cases'"),
        ({"controllers": ["vdc", "lqr"]}, "key 'controllers': unknown controller 'lqr'"),
        ({"controllers": ["vdc", "vdc"]}, "key 'controllers': a controller is listed twice"),
        ({"robots": []}, "key 'robots': must be a non-empty list"),
        ({"perturbation": {"mass": 1.5}}, r"key 'perturbation.mass': must be in \[0, 1\)"),
        ({"perturbation": {"payload": [2.0, 1.0]}}, "key 'perturbation.payload': needs 0"),
        ({"perturbation": {"motor_friction": [0.0, 2.0]}}, "perturbation.motor_friction"),
        ({"perturbation": {"stifness": 0.3}}, "key 'stifness': unknown key"),
        ({"duration": 0}, "key 'duration': must be positive"),
        ({"cases": 10**9}, "key 'cases': 1 robots x 2 controllers x 1000000000 cases is more"),
        ({"wall_time_limit": 0}, "key 'wall_time_limit': must be a positive number"),
        ({"motion": "circle"}, "key 'motion': must be one of training, held-out, got 'circle'"),
    ],
)
def test_a_bad_spec_is_one_error_naming_the_file_and_key(tmp_path, change, message):
    path = tmp_path / "spec.yaml"
    import yaml

    path.write_text(yaml.safe_dump({**SPEC, **change}))
    with pytest.raises(vdcpin.ConfigError, match=message) as info:
        SweepSpec.load(path)
    assert str(info.value).startswith(str(path))


def test_a_case_perturbs_the_plant_as_drawn():
    robot = vdcpin.load_robot("paper_2dof")
    perturbation = SweepSpec.parse(SPEC).perturbation
    case = draw_case(perturbation, 2, np.random.default_rng(0))
    plant = perturbed_robot(robot, case)
    masses = [robot.model.inertias[j].mass for j in (1, 2)]
    assert plant.model.inertias[1].mass == pytest.approx(masses[0] * case.mass[0])
    assert plant.model.inertias[2].mass == pytest.approx(masses[1] * (case.mass[1] + case.payload))
    np.testing.assert_allclose(plant.stiffness, robot.stiffness * case.stiffness)
    np.testing.assert_allclose(plant.motor_friction, robot.motor_friction * case.motor_friction)
    assert np.all(np.abs(case.mass - 1) <= 0.3) and 0 <= case.payload <= 2
    assert np.all((case.motor_friction >= 0.5) & (case.motor_friction <= 2.0))
    assert robot.model.inertias[1].mass == masses[0]  # the nominal robot is untouched
    nothing = draw_case(Perturbation(), 2, np.random.default_rng(0))
    assert nothing.error_size(robot) == 0.0


def test_an_interrupted_sweep_started_again_runs_only_what_is_missing(tmp_path, monkeypatch):
    spec = SweepSpec.parse(SPEC)
    real, written = module._write_row, []

    def interrupted(row, rows):
        if len(written) == 4:
            raise KeyboardInterrupt
        written.append(row["key"])
        real(row, rows)

    monkeypatch.setattr(module, "_write_row", interrupted)
    with pytest.raises(KeyboardInterrupt):
        sweep(spec, tmp_path)
    assert len(read_table(tmp_path)) == 4
    monkeypatch.setattr(module, "_write_row", real)
    ran = []
    monkeypatch.setattr(module, "run_case", lambda *a: ran.append(a[1:]) or real_run(*a))
    table = sweep(spec, tmp_path)
    assert len(ran) == 2 and len(table) == 6
    assert sorted(table["key"]) == sorted({spec.key(*run) for run in spec.runs()})
    assert table.equals(pd.read_parquet(tmp_path / "results.parquet"))


real_run = module.run_case


def test_a_run_past_its_wall_time_limit_is_a_row_that_raised_with_its_reason(tmp_path):
    # 0.1 ms: past at the check after 64 ticks (of more than 2 µs each)
    spec = SweepSpec.parse({**SPEC, "cases": 1, "wall_time_limit": 1e-4})
    table = sweep(spec, tmp_path)
    assert len(table) == 2 and table["diverged"].isna().all() and table["score"].isna().all()
    assert (
        table["error"]
        .str.startswith("RunTimeLimitExceeded: run stopped after its wall-time limit of 0.0001 s")
        .all()
    )


def test_a_spec_naming_a_missing_gains_file_is_refused_before_any_run(tmp_path):
    missing = str(tmp_path / "tuned" / "{robot}.yaml")
    controllers = ["vdc", {"name": "fl", "gains": missing}]
    spec = SweepSpec.parse({**SPEC, "controllers": controllers}, "spec.yaml")
    with pytest.raises(vdcpin.ConfigError) as info:
        sweep(spec, tmp_path / "out")
    message = str(info.value)
    assert message.startswith("spec.yaml: key 'controllers[1].gains': ")
    assert str(tmp_path / "tuned" / "paper_2dof.yaml") in message
    assert not (tmp_path / "out").exists()


def test_a_row_keeps_the_first_line_of_its_error_at_most_300_characters(tmp_path, monkeypatch):
    def leaky(*_):  # an error quoting a whole file, as a bad gains file's once did
        raise vdcpin.ConfigError("bad value " + "x" * 1000 + "\nroot:x:0:0:root:/root:/bin/sh")

    monkeypatch.setattr(module, "perturbed_robot", leaky)
    table = sweep(SweepSpec.parse({**SPEC, "cases": 1}), tmp_path)
    errors = table["error"].tolist()
    assert all(e.startswith("ConfigError: bad value xxx") and len(e) == 300 for e in errors)
    assert not any("root:" in e for e in errors)
    assert b"root:" not in (tmp_path / "results.parquet").read_bytes()


def test_a_gains_file_may_name_its_robot(tmp_path):
    """``{robot}`` in a controller's gains path: each robot's own file (here a torque-pd with
    a tenth of its gains, which tracks visibly worse than the defaults on the same case)."""
    from vdcpin.baselines import TorqueFeedbackPD, baselines_template

    robot = vdcpin.load_robot("paper_2dof")
    gains = TorqueFeedbackPD.default_gains(robot)
    soft = type(gains)(0.1 * gains.K_p, 0.1 * gains.K_v, gains.B_ratio, gains.D_tau)
    (tmp_path / "paper_2dof.yaml").write_text(baselines_template(robot, {"torque-pd": soft}))
    template = str(tmp_path / "{robot}.yaml")
    controllers = ["torque-pd", {"name": "torque-pd+ekf", "gains": template}]
    spec = SweepSpec.parse({**SPEC, "cases": 1, "controllers": controllers, "motion": "training"})
    table = sweep(spec, tmp_path / "out").set_index("controller")
    assert table["error"].isna().all()
    assert table.loc["torque-pd+ekf", "rms_after"] > 2 * table.loc["torque-pd", "rms_after"]


#: ``dask scheduler``, of this interpreter (its ``dask`` script may be another environment's)
DASK_SCHEDULER = [sys.executable, "-m", "distributed.cli.dask_scheduler"]


@pytest.fixture
def dask_cluster(tmp_path):
    """A real scheduler and two workers on 127.0.0.1, started as the dask commands do."""
    scheduler_file = tmp_path / "scheduler.json"
    common = ["--no-dashboard"]
    scheduler = subprocess.Popen(
        [*DASK_SCHEDULER, "--host", "127.0.0.1",
         "--port", "0", "--scheduler-file", str(scheduler_file), *common],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    workers = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "distributed.cli.dask_worker",
                "--scheduler-file",
                str(scheduler_file),
                "--nthreads",
                "1",
                "--host",
                "127.0.0.1",
                *common,
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )  # fmt: skip
        for _ in range(2)
    ]
    try:
        from distributed import Client

        for _ in range(300):
            if scheduler_file.exists():
                break
            time.sleep(0.1)
        with Client(scheduler_file=str(scheduler_file), timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
            address = client.scheduler.address
        yield address
    finally:
        for process in (*workers, scheduler):
            process.terminate()
        for process in (*workers, scheduler):
            process.wait(timeout=30)


def test_a_sweep_on_a_real_cluster_equals_the_same_sweep_in_process(tmp_path, dask_cluster):
    spec = SweepSpec.parse({**SPEC, "robots": ["paper_2dof", "ur5"]})
    here = sweep(spec, tmp_path / "here")
    with dask_client(dask_cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        there = sweep(spec, tmp_path / "there", client=client)
    columns = [c for c in here.columns if c != "wall_time"]
    pd.testing.assert_frame_equal(here[columns], there[columns], check_exact=True)
    assert here["diverged"].eq(False).all() and len(here) == 12


def test_the_command_prints_the_summary_and_writes_the_table_and_figures(tmp_path, capsys):
    import yaml

    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump({**SPEC, "cases": 2}))
    assert main(["sweep", str(path), "--workers", "0", "--out", str(tmp_path / "out")]) == 0
    printed = capsys.readouterr().out
    assert "torque-pd+ekf" in printed and "p95" in printed
    assert (tmp_path / "out" / "paper_2dof.png").stat().st_size > 10_000
    table = pd.read_parquet(tmp_path / "out" / "results.parquet")
    assert len(table) == 4 and table["failed"].eq(False).all() and table["failure"].isna().all()
    assert "wins / losses against vdc-ekf on the same plants" in printed  # the spec's first
    page = read_page(tmp_path / "out" / "report.html")
    assert len(page.images) == 1 and "torque-pd+ekf" in page.cells


@pytest.mark.parametrize("address", ["bogus", "http://", "tls://", ""])
def test_a_bad_scheduler_address_is_one_line_before_any_run(tmp_path, capsys, address):
    import yaml

    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(SPEC))
    argv = ["sweep", str(path), "--scheduler", address, "--out", str(tmp_path / "out")]
    assert main(argv) == 2
    error = capsys.readouterr().err
    assert error == (
        "vdcpin sweep: error: key 'scheduler': must be a Dask scheduler's address, "
        f"tcp://host:port, got {address!r}\n"
    )
    assert not (tmp_path / "out").exists()


def test_a_sweep_whose_every_run_raised_counts_them_and_still_writes_its_report(tmp_path, capsys):
    """Every run past a 0.1 ms limit: raised, not diverged; no figure, the page says why; then
    ``--retry-failed`` runs them again (without the limit: they stay)."""
    import yaml

    path, out = tmp_path / "spec.yaml", tmp_path / "out"
    path.write_text(yaml.safe_dump({**SPEC, "cases": 2}))
    argv = ["sweep", str(path), "--workers", "0", "--out", str(out)]
    assert main([*argv, "--wall-time-limit", "1e-4"]) == 0
    assert "4 runs raised (their errors: report.html); --retry-failed" in capsys.readouterr().out
    page = read_page(out / "report.html")
    header = page.cells.index("p95 RMS [rad]")
    row = page.cells.index("vdc-ekf", header)
    assert page.cells[row - 1 : row + 5] == [
        "paper_2dof", "vdc-ekf", "2", "2 (100 %; 16 %-100 %)", "0 / 0 / 2", "failed"
    ]  # fmt: skip
    reason = "No figures of paper_2dof: no run stayed (0 failed, 4 raised)."
    assert reason in (out / "report.html").read_text()
    assert not page.images and not (out / "paper_2dof.png").exists()
    assert main(argv) == 0  # resumed: the rows that raised are kept
    assert pd.read_parquet(out / "results.parquet")["error"].notna().all()
    assert main([*argv, "--retry-failed"]) == 0
    table = pd.read_parquet(out / "results.parquet")
    assert len(table) == 4 and table["error"].isna().all() and table["diverged"].eq(False).all()
    assert len(read_page(out / "report.html").images) == 1


def test_two_writers_of_one_row_at_once_leave_it_whole(tmp_path, monkeypatch):
    """Another process writes the same row while this one is writing it (both ran its case):
    each writes a file of its own, and the row is whole, the one renamed last. (With one
    temporary file for both, the first to rename it took the other's, which then failed.)"""
    row = {"key": "paper_2dof-vdc-00000-0123456789ab", "robot": "paper_2dof", "case": 0}
    rows = tmp_path / "rows"
    rows.mkdir()
    real, theirs = module.pq.write_table, []

    def meanwhile(table, where):
        real(table, where)
        if not theirs:  # ours is written, not yet renamed: theirs, whole
            theirs.append(where)
            module._write_row({**row, "controller": "theirs"}, rows)

    monkeypatch.setattr(module.pq, "write_table", meanwhile)
    module._write_row({**row, "controller": "ours"}, rows)
    monkeypatch.undo()
    assert [p.name for p in rows.iterdir()] == [f"{row['key']}.parquet"]
    assert read_table(tmp_path)["controller"].tolist() == ["ours"]
