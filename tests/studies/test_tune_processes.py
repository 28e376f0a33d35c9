"""``vdcpin tune`` processes on one storage: side by side they share the budget; a killed one's
trial is failed by Optuna's heartbeat and run again; a study records the code that ran it."""

from __future__ import annotations

import collections
import json
import signal
import subprocess
import sys
import time

import optuna
import pandas as pd

from vdcpin.studies import provenance as provenance_module
from vdcpin.studies.objective import Objective, Robustness
from vdcpin.studies.tasks import RobotSpec
from vdcpin.studies.tuning import _Heartbeat, open_storage, tune

STATE = optuna.trial.TrialState
#: One plant per trial: these tests are about processes, not robustness.
ONE = Robustness(plants=1)
ARGV = ["tune", "--robot", "paper_2dof", "--controller", "fl", "--workers", "0", "--plants", "1"]


def start(out, trials: int, duration: float) -> subprocess.Popen:
    """``vdcpin tune`` in a process, on ``out``'s study."""
    argv = [*ARGV, "--trials", str(trials), "--duration", str(duration), "--out", str(out)]
    return subprocess.Popen(
        [sys.executable, "-m", "vdcpin.apps.cli", *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def study_of(out) -> optuna.Study:
    return optuna.load_study(study_name="paper_2dof-fl", storage=f"sqlite:///{out / 'study.db'}")


def test_two_processes_on_one_storage_share_the_budget_and_both_finish(tmp_path):
    """The second process marked the first's running trial failed; the first then crashed
    (UpdateFinishedTrialError)."""
    out = tmp_path / "out"
    tune(
        RobotSpec("paper_2dof"),
        "fl",
        1,
        out=out,
        objective=Objective(duration=1.0),
        robustness=ONE,
    )  # made
    processes = [start(out, 16, 1.0) for _ in range(2)]
    for process in processes:
        _, stderr = process.communicate(timeout=120)
        assert process.returncode == 0, stderr
    trials = study_of(out).trials
    assert {t.state for t in trials} == {STATE.COMPLETE}
    assert 16 <= len(trials) <= 17  # one more if both asked the last at once
    drawn = [t.params["poles"] for t in trials]
    assert len(set(drawn)) == len(drawn)  # no point twice
    workers = collections.Counter(t.user_attrs["worker"] for t in trials[1:])
    assert len(workers) == 2 and sum(workers.values()) == len(trials) - 1  # both ran some


def test_a_killed_process_trial_is_failed_once_silent_and_run_again(tmp_path):
    """Every trial found RUNNING was failed as stale, a live process's too, and none was run
    again."""
    out, objective = tmp_path / "out", Objective(duration=3.0)
    tune(
        RobotSpec("paper_2dof"), "fl", 1, out=out, objective=objective, robustness=ONE
    )  # made, not in a race
    process = start(out, 500, 3.0)
    try:
        end = time.monotonic() + 120
        while not (running := _running(out)):
            assert process.poll() is None and time.monotonic() < end, process.communicate()
            time.sleep(0.05)
        process.send_signal(signal.SIGKILL)  # within its run of about 1 s
        process.wait(timeout=30)
    finally:
        process.kill()
    # the trial it was running, alone (an earlier one may have ended fast: a drawn pole whose
    # run diverges at once)
    running_now = study_of(out).get_trials(states=(STATE.RUNNING,))
    assert [t.number for t in running_now] == [running[0].number]
    time.sleep(2.5)  # silent for longer than the grace period (SQLite: whole seconds)
    storage = open_storage(f"sqlite:///{out / 'study.db'}", heartbeat_interval=1, grace_period=1)
    asked = len(study_of(out).trials) + 1
    tune(
        RobotSpec("paper_2dof"),
        "fl",
        asked,
        out=out,
        storage=storage,
        objective=objective,
        robustness=ONE,
    )
    trials = study_of(out).trials
    killed = trials[running[0].number]
    assert killed.state == STATE.FAIL
    (retried,) = (t for t in trials if t.system_attrs.get("failed_trial") == killed.number)
    assert retried.state == STATE.COMPLETE and retried.params == killed.params
    assert {t.state for t in trials} <= {STATE.COMPLETE, STATE.FAIL}
    assert len(trials) == asked + 1  # the killed one counts once


def _running(out) -> list:
    """The trials after the start running in ``out``'s study, their factors drawn."""
    trials = study_of(out).get_trials(deepcopy=False, states=(STATE.RUNNING,))
    return [t for t in trials if t.number > 0 and "worker" in t.user_attrs]


def test_the_study_trials_and_tune_json_record_the_code_that_ran(tmp_path):
    out = tmp_path / "out"
    tune(
        RobotSpec("paper_2dof"),
        "fl",
        2,
        out=out,
        objective=Objective(duration=0.2),
        robustness=ONE,
    )
    study, code = study_of(out), provenance_module.provenance()
    head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True)
    assert code["commit"].startswith(head.stdout.strip()) and len(head.stdout.strip()) == 40
    assert code["libraries"]["optuna"] == optuna.__version__
    assert study.user_attrs["provenance"] == code
    assert study.user_attrs["objective"]["duration"] == 0.2
    saved = json.loads((out / "tune.json").read_text())
    assert saved["provenance"] == code and saved["duration"] == 0.2
    trials = pd.read_csv(out / "trials.csv")
    assert (trials["user_attrs_commit"] == code["commit"]).all()
    assert (trials["user_attrs_vdcpin"] == code["vdcpin"]).all()


def test_provenance_without_git_has_no_commit(monkeypatch):
    provenance_module._commit.cache_clear()
    monkeypatch.setenv("PATH", "")
    try:
        code = provenance_module.provenance()
    finally:
        provenance_module._commit.cache_clear()
    assert code["commit"] is None and code["vdcpin"] is not None


def test_a_trial_in_flight_beats_past_the_grace_period(tmp_path):
    """Without the beats of a thread, a trial that runs longer than the grace period is
    failed by any other process that asks a trial."""
    url = f"sqlite:///{tmp_path / 'study.db'}"
    study = optuna.create_study(storage=open_storage(url, heartbeat_interval=1), study_name="s")
    trial = study.ask()
    with _Heartbeat(open_storage(url, heartbeat_interval=1)) as heartbeat:
        heartbeat.beat(trial)
        time.sleep(4.5)  # past twice the grace period, in whole seconds (SQLite)
        other = optuna.load_study(study_name="s", storage=open_storage(url, 1, grace_period=2))
        optuna.storages.fail_stale_trials(other)
    assert [t.state for t in other.trials] == [STATE.RUNNING]
