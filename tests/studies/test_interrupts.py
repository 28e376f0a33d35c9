"""Ctrl-C in ``vdcpin sweep`` and ``vdcpin tune``: a real process, interrupted with SIGINT, leaves
what it finished written and readable."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable

import numpy as np
import optuna
import pandas as pd
import pytest
import yaml

from vdcpin.baselines import BASELINE_CLASSES, read_baseline_gains
from vdcpin.robot import load_robot
from vdcpin.studies.space import search_space
from vdcpin.studies.tuning import _interrupt_held


def interrupt(argv: list[str], ready: Callable[[], bool], timeout: float = 240.0):
    """Run ``vdcpin ARGV`` in a process, send it SIGINT once ``ready()``, return it ended."""
    process = subprocess.Popen(
        [sys.executable, "-m", "vdcpin.apps.cli", *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        end = time.monotonic() + timeout
        while not ready():
            assert process.poll() is None, process.communicate()
            assert time.monotonic() < end, "never ready"
            time.sleep(0.2)
        process.send_signal(signal.SIGINT)
        stdout, stderr = process.communicate(timeout=60)
    finally:
        process.kill()
    return process.returncode, stdout, stderr


def test_an_interrupted_sweep_writes_the_table_of_the_rows_done(tmp_path):
    spec = {"robots": ["paper_2dof"], "controllers": ["pd-gravity"], "cases": 500}
    path, out = tmp_path / "spec.yaml", tmp_path / "out"
    path.write_text(yaml.safe_dump({**spec, "duration": 0.2}))
    rows = out / "rows"
    code, stdout, _ = interrupt(
        ["sweep", str(path), "--workers", "0", "--out", str(out)],
        lambda: len(list(rows.glob("*.parquet"))) >= 3,
    )
    assert code != 0
    table = pd.read_parquet(out / "results.parquet")
    done = len(list(rows.glob("*.parquet")))
    assert 3 <= len(table) == done < 500 and table["error"].isna().all()
    assert f"{done} of 500 runs done" in stdout


def test_an_interrupted_tune_leaves_its_study_consistent_and_its_best_gains(tmp_path):
    out = tmp_path / "out"
    storage = f"sqlite:///{out / 'study.db'}"
    state = optuna.trial.TrialState

    def completed() -> int:
        if not (out / "study.db").exists():
            return 0
        try:
            study = optuna.load_study(study_name="paper_2dof-fl", storage=storage)
        except (KeyError, ValueError):  # not made yet
            return 0
        return len(study.get_trials(deepcopy=False, states=(state.COMPLETE,)))

    argv = ["tune", "--robot", "paper_2dof", "--controller", "fl", "--trials", "500"]
    code, stdout, _ = interrupt(
        [*argv, "--duration", "0.3", "--workers", "0", "--out", str(out)],
        lambda: completed() >= 2,
    )
    study = optuna.load_study(study_name="paper_2dof-fl", storage=storage)
    states = [t.state for t in study.trials]
    assert state.RUNNING not in states and len(states) < 500  # the one in flight told failed
    trials = pd.read_csv(out / "trials.csv")
    assert len(trials) == len(states)
    robot = load_robot("paper_2dof")
    written = read_baseline_gains(robot, BASELINE_CLASSES["fl"], out / "paper_2dof.baselines.yaml")
    best = search_space(robot, "fl").gains(study.best_params)  # the best so far
    np.testing.assert_allclose(written.poles, best.poles, rtol=1e-12)
    assert code != 0 and "best gains so far" in stdout


def test_a_ctrl_c_while_a_trial_is_asked_comes_after_the_ask():
    """A SIGINT inside study.ask() left a trial RUNNING that no one knew of; held, it is
    raised once the trial is recorded, and the handler before is back."""
    before = signal.getsignal(signal.SIGINT)
    done = []
    with pytest.raises(KeyboardInterrupt):
        with _interrupt_held():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.01)  # the signal is handled here, between two bytecodes
            done.append("asked")
    assert done == ["asked"]
    assert signal.getsignal(signal.SIGINT) is before


def test_two_sweeps_into_one_out_at_once_and_one_killed_leave_every_row_once(
    tmp_path, monkeypatch
):
    """Two ``vdcpin sweep`` processes on one spec and ``--out`` at the same time, running the
    same rows; one killed (SIGKILL) half-way: the other ends well with every row once, each
    readable, and a sweep started again has nothing left to run. (Before each writer had a
    temporary file of its own, 1 of 4 runs of this test failed: the second process lost the
    file the first had renamed.)"""
    from vdcpin.studies import sweep as module

    spec = {"robots": ["paper_2dof"], "controllers": ["pd-gravity"], "cases": 60, "duration": 0.02}
    path, out = tmp_path / "spec.yaml", tmp_path / "out"
    path.write_text(yaml.safe_dump(spec))
    argv = [sys.executable, "-m", "vdcpin.apps.cli", "sweep", str(path), "--workers", "0"]
    started = [
        subprocess.Popen(
            [*argv, "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
        )
        for _ in range(2)
    ]
    killed, other = started
    try:
        end = time.monotonic() + 240.0
        while len(list((out / "rows").glob("*.parquet"))) < 30:
            assert killed.poll() is None and time.monotonic() < end
            time.sleep(0.05)
        killed.kill()
        _, stderr = other.communicate(timeout=240)
    finally:
        for process in started:
            process.kill()
            process.wait()
    assert other.returncode == 0, stderr.decode()
    table = pd.read_parquet(out / "results.parquet")
    keys = {p.stem for p in (out / "rows").glob("*.parquet")}
    assert len(table) == 60 and set(table["key"]) == keys and table["key"].is_unique
    assert table["error"].isna().all()
    monkeypatch.setattr(module, "run_case", lambda *run: pytest.fail(f"ran {run[1:]} again"))
    again = module.sweep(module.SweepSpec.parse(spec), out, progress=False)
    assert again["key"].tolist() == table["key"].tolist()
