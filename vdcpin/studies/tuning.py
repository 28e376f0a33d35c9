"""``vdcpin tune``: one controller tuned with Optuna on the same budget per search dimension.

Each trial draws a point of the controller's search space (:mod:`~vdcpin.studies.space`: its
gains and, on an observer, the EKF's Q and R; Optuna's TPE sampler, seeded), runs it on the
training motion on each of the robust objective's perturbed plants with sensor noise and
scores it by the mean of J over them (:mod:`~vdcpin.studies.objective`: the plants, the same
for every controller, from :class:`~vdcpin.studies.objective.Robustness`; the trial's 90th
percentile, failure count and per-plant scores are its ``p90``, ``failures`` and ``scores``
user attributes); the first trial of a new study is the start itself (every factor 1), so the
tuned gains are never worse on the training plants than the start. Trials are Dask tasks
(:mod:`~vdcpin.studies.cluster`), as many in flight as there are workers, Optuna asked and
told as they finish (``study.ask`` / ``study.tell``); without a client they run in this
process.

**The budget** is given per search dimension: ``K`` trials per factor
(:data:`TRIALS_PER_DIMENSION` by default, :func:`budget`), so that VDC's ten factors on the
EKF get as many trials per dimension as ct's two; a flat count may be given instead.
``tune.json`` records the dimensions and the trials per dimension.

**Convergence**: ``convergence.png`` shows the best J so far against the trial number, and
:func:`convergence` judges it: the tuning has *levelled off* when the best J improved by less
than :data:`LEVEL_TOLERANCE` (1 %) relative over the last :data:`LEVEL_WINDOW` (a quarter) of
the trials, and those trials are at least as many as the search dimensions; else it is *still
improving* (or has too few trials to judge) and wants more trials (resume it with a larger
budget); the verdict is in ``tune.json`` and the printed summary.

The study lives in an Optuna storage: SQLite under the output directory by default (one file,
nothing to start), or any RDB URL several machines share. Started again with the same storage
and name, it runs only the trials still missing from the budget, and several processes on one
storage share the budget. Each process beats Optuna's heartbeat for its trials in flight
(:data:`HEARTBEAT_INTERVAL`); a trial whose heartbeat stopped for :data:`GRACE_PERIOD` (its
process was killed) is failed by the next process that asks a trial, and run again with the
same factors (Optuna's :class:`~optuna.storages.RetryHeartbeatStaleTrialCallback`, once); a
trial told by its own process is never touched by another. Trial ``n`` draws its factors from
the seed ``(seed, n)``, so a resumed study draws what one uninterrupted run would have, and
processes side by side never draw the same point. A run interrupted (Ctrl-C) tells the trials
it had in flight failed before it stops, and writes the best gains so far and ``trials.csv``.

The objective (every :class:`~vdcpin.studies.objective.Objective` and
:class:`~vdcpin.studies.objective.Robustness` field: the plants' number, seeds and ranges, the
motion, the controller, the robot: its spec, URDF and elasticity, the search space and its
start, and the vdcpin version: :func:`study_objective`) is recorded in the study's
``objective`` user attribute when it is made; a study resumed with another is refused, the
differences named. The code that ran (:func:`~vdcpin.studies.provenance.provenance`) is in its
``provenance`` attribute and ``tune.json``; each trial records the vdcpin version, commit and
process (``host:pid``) that ran it, columns of ``trials.csv``.

A trial whose run raised (past its wall-time limit too:
:class:`~vdcpin.studies.objective.Objective`) is a failed trial with its error, the first line
of it, in its ``error`` attribute. The best gains are written as a file that ``vdcpin compare``
takes (``--gains`` for VDC, ``--baseline-gains`` for a baseline), the best observer's Q and R
beside them as ``ROBOT.observer.yaml`` (:func:`~vdcpin.observers.noise_file.read_observer` reads it
back), and both are scored on the held-out plants and motion. Beside them: ``tune.json`` (the
start and the best), ``trials.csv`` (every trial, Optuna's table), ``history.png`` (Optuna's
optimisation history) and ``convergence.png``.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import signal
import socket
import sys
import threading
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import optuna
from tqdm.auto import tqdm

from ..exceptions import ConfigError, VdcpinError
from ..failures import error_text
from ..observers.noise_file import observer_template
from ..plots import plot_tuning_convergence, plot_tuning_history
from .objective import Objective, PlantsScore, Robustness
from .provenance import provenance
from .space import SearchSpace, search_space
from .tasks import RobotSpec, try_score_gains


@dataclass
class TuneReport:
    """What a tuning left.

    Attributes:
        controller: The controller tuned.
        trials: Trials finished in the study.
        start: The starting gains' score on the training and held-out motions.
        best: The best gains' score on both, and their factors.
        gains_file: Where the best gains were written.
        observer_file: Where the best observer's Q and R were written (``None``: full state).
        convergence: :func:`convergence`'s verdict.
    """

    controller: str
    trials: int
    start: dict
    best: dict
    gains_file: Path
    observer_file: Path | None
    convergence: dict

    def summary(self) -> str:
        """Three lines: the start and the best on both motions and plants (mean J, its 90th
        percentile and the failures), and whether the tuning levelled off."""
        rows = [("start", self.start), ("tuned", self.best)]
        return "\n".join(
            [
                f"{label:>6}: "
                + ", ".join(
                    f"{m} J = {entry[m]:.4g} (p90 {entry[f'{m} p90']:.4g}, "
                    f"{entry[f'{m} failures']} failed)"
                    for m in ("training", "held-out")
                )
                for label, entry in rows
            ]
            + [self.convergence["verdict"]]
        )


#: The default budget: trials per search dimension (factor).
TRIALS_PER_DIMENSION = 10

#: The convergence check: the share of the last trials it looks at...
LEVEL_WINDOW = 0.25
#: ... and the relative improvement of the best J over them below which it has levelled off.
LEVEL_TOLERANCE = 0.01


def budget(space: SearchSpace, per_dimension: int = TRIALS_PER_DIMENSION) -> int:
    """The trials of a budget of ``per_dimension`` trials per factor of ``space``.

    Raises:
        ConfigError: ``per_dimension`` below 1 (key ``trials_per_gain``).
    """
    if not int(per_dimension) >= 1:
        raise ConfigError(f"must be at least 1, got {per_dimension}", key="trials_per_gain")
    return int(per_dimension) * len(space.factors)


def convergence(values: list[float], dimensions: int = 1) -> dict:
    """Whether a tuning has levelled off (module docstring): the best J so far improved by
    less than :data:`LEVEL_TOLERANCE` relative over the last :data:`LEVEL_WINDOW` of the
    trials (at least one), against the best before them, and those last trials are at least
    as many as the search dimensions (fewer are too few to judge).

    Args:
        values: Each finished trial's J in the order of the trials, NaN for a failed one.
        dimensions: The factors of the search space.

    Returns:
        ``levelled_off``, the relative ``improvement`` (``None`` with no best before the
        window), the ``window`` (trials) and the ``verdict``, one line.
    """
    finished = np.asarray(values, dtype=float)
    best = np.fmin.accumulate(np.where(np.isnan(finished), np.inf, finished))
    window = max(1, math.ceil(LEVEL_WINDOW * len(best)))
    before = best[-window - 1] if len(best) > window else np.inf
    improvement = None
    if np.isfinite(before):
        improvement = float((before - best[-1]) / before) if before > 0.0 else 0.0
    flat = improvement is not None and improvement < LEVEL_TOLERANCE
    shown = "no best before them" if improvement is None else f"{100 * improvement:.3g} %"
    seen = f"the best J improved by {shown} over the last {window} of {len(best)} trials"
    if window < dimensions:
        verdict = (
            f"too few trials to judge: {seen}, fewer than the {dimensions} search dimensions: "
            "give it more trials"
        )
    elif flat:
        verdict = f"levelled off: {seen}"
    else:
        verdict = (
            f"still improving: {seen} (levelled off: under {100 * LEVEL_TOLERANCE:g} %): "
            "give it more trials"
        )
    return {
        "levelled_off": flat and window >= dimensions,
        "improvement": improvement,
        "window": window,
        "verdict": verdict,
    }


#: The states of trials that count against the budget.
_FINISHED = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.FAIL)

#: How often a process records the heartbeat of its trials in flight, s.
HEARTBEAT_INTERVAL = 10

#: How long a trial's heartbeat may be silent before another process fails it as stale, s:
#: six beats, for a process slowed by a loaded machine.
GRACE_PERIOD = 60


def open_storage(
    url: str, heartbeat_interval: int = HEARTBEAT_INTERVAL, grace_period: int = GRACE_PERIOD
) -> optuna.storages.RDBStorage:
    """The Optuna storage at ``url`` (an SQLAlchemy URL), opened, with Optuna's heartbeat.

    Args:
        url: The database.
        heartbeat_interval: How often a trial in flight beats, s.
        grace_period: How long a silent trial is left running before it is failed and run
            again, s.

    Raises:
        ConfigError: ``url`` is not a database URL, its driver is not installed, or the
            database cannot be opened (key ``storage``).
    """
    import sqlalchemy.exc

    try:
        with _heartbeat_warnings():
            return optuna.storages.RDBStorage(
                url,
                heartbeat_interval=heartbeat_interval,
                grace_period=grace_period,
                heartbeat_stale_trial_callback=optuna.storages.RetryHeartbeatStaleTrialCallback(
                    max_retry=1
                ),
            )
    except (ImportError, sqlalchemy.exc.SQLAlchemyError, ValueError) as error:
        raise ConfigError(
            f"cannot open the Optuna storage {url!r} ({error_text(error)}); it takes a database "
            "URL with its driver installed, such as sqlite:///study.db or "
            "postgresql://user@host/db (with psycopg2)",
            key="storage",
        ) from error


@contextlib.contextmanager
def _heartbeat_warnings():
    """Optuna's heartbeat without its warnings: experimental (since 2.9), and "supposed to be
    used with Study.optimize" (this module beats it itself: :class:`_Heartbeat`)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        warnings.filterwarnings("ignore", "Heartbeat of storage", UserWarning)
        yield


def default_storage(out: Path) -> str:
    """The storage of a study written under ``out``: one SQLite file."""
    return f"sqlite:///{(out / 'study.db').resolve()}"


def study_objective(
    spec: RobotSpec,
    controller: str,
    space: SearchSpace,
    objective: Objective,
    robustness: Robustness,
) -> dict:
    """What a study's trials are scored on, as recorded in its ``objective`` user attribute
    (JSON-ready): a study resumed with another is refused. The robot is its spec, the SHA-256
    of its URDF and its elasticity; the start, the SHA-256 of its gains as a file; the
    plants, their number, seeds and ranges."""
    robot = spec.load()
    start = space.gains_file(robot, space.gains({})).encode()
    return json.loads(
        json.dumps(
            {
                "controller": controller,
                "robot": robot.name,
                "spec": asdict(spec),
                "urdf_sha256": hashlib.sha256(robot.urdf_path.read_bytes()).hexdigest(),
                "elasticity": {
                    key: np.asarray(value).tolist()
                    for key, value in asdict(robot.elasticity).items()
                },
                "motion": "training",
                "space": space.describe(),
                "start_sha256": hashlib.sha256(start).hexdigest(),
                **asdict(objective),
                **asdict(robustness),
                "vdcpin": provenance(libraries=())["vdcpin"],
            }
        )
    )


def _differences(recorded: dict, wanted: dict) -> list[str]:
    """``key: recorded (here: wanted)`` for each entry that differs."""
    return [
        f"{key} {recorded.get(key)!r} (here: {wanted.get(key)!r})"
        for key in dict.fromkeys([*recorded, *wanted])
        if recorded.get(key) != wanted.get(key)
    ]


def _factors(space: SearchSpace, trial) -> dict[str, float]:
    return {f.name: trial.suggest_float(f.name, f.low, f.high, log=True) for f in space.factors}


def tune(
    spec: RobotSpec,
    controller: str,
    trials: int,
    *,
    out: Path,
    storage: str | optuna.storages.RDBStorage | None = None,
    study_name: str | None = None,
    objective: Objective | None = None,
    robustness: Robustness | None = None,
    space: SearchSpace | None = None,
    client=None,
    seed: int = 0,
    progress: bool | None = None,
) -> TuneReport:
    """Tune ``controller`` on the robot of ``spec`` for a budget of ``trials``.

    Args:
        spec: The robot.
        controller: A controller name.
        trials: The budget: trials the study holds when this ends (at least 1; per
            dimension: :func:`budget`).
        out: Output directory (the SQLite study by default, the gains file, the report).
        storage: An Optuna storage URL or an opened storage (:func:`open_storage`, with its
            heartbeat); by default :func:`default_storage`.
        study_name: The study's name; by default ``<robot>-<controller>``.
        objective: How runs are scored; :class:`Objective` by default.
        robustness: The plants each trial runs on; :class:`Robustness` by default.
        space: The search space; by default :func:`search_space` from the found gains.
        client: A ``distributed.Client``; ``None``: in this process.
        seed: The sampler's seed: trial ``n`` draws from ``(seed, n)``.
        progress: Show a progress bar (tqdm); by default when stderr is a terminal.

    Raises:
        ConfigError: A bad budget or storage, or a study of that name made for another
            objective (:func:`study_objective`).
        KeyboardInterrupt: Interrupted: the trials in flight told failed, the best gains so
            far and ``trials.csv`` written.
    """
    if not int(trials) >= 1:
        raise ConfigError(f"must be at least 1, got {trials}", key="trials")
    objective = objective or Objective()
    robustness = robustness or Robustness()
    robot = spec.load()
    space = space or search_space(robot, controller)
    out.mkdir(parents=True, exist_ok=True)
    if not isinstance(storage, optuna.storages.RDBStorage):
        storage = open_storage(storage or default_storage(out))
    name = study_name or f"{robot.name}-{controller}"
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        study_name=name,
        storage=storage,
        direction="minimize",
        sampler=_sampler(seed, 0),
        load_if_exists=True,
    )
    described = study_objective(spec, controller, space, objective, robustness)
    recorded = study.user_attrs.get("objective")
    if recorded is None:  # a new study
        study.set_user_attr("objective", described)
        study.set_user_attr("provenance", provenance())
    elif differences := _differences(recorded, described):
        raise ConfigError(
            f"study {name!r} in {storage.url} was made for another objective: "
            f"{'; '.join(differences)}; resume it with the same settings, or start another "
            "(--study-name or --out)",
            key="study_name",
        )
    if not study.trials:  # the start; a process beside this one may have enqueued it
        study.enqueue_trial({f.name: 1.0 for f in space.factors}, skip_if_exists=True)
    finished = len(study.get_trials(deepcopy=False, states=_FINISHED))
    task = (spec, controller, objective, robustness)
    bar = _Progress(
        tqdm(
            total=int(trials),
            initial=finished,
            desc=name,
            unit="trial",
            disable=not _show(progress),
        )
    )
    try:
        _run_trials(study, storage, space, task, int(trials), seed, client, bar)
    except KeyboardInterrupt:
        _write_best(study, space, robot, out)  # what was finished, readable
        raise
    finally:
        bar.close()
    best_gains, path, observer_path = _write_best(study, space, robot, out)
    if best_gains is None:
        last = study.trials[-1].user_attrs.get("error", "")
        raise VdcpinError(
            f"no trial of study {name!r} completed (the last: {last}); "
            f"{out / 'trials.csv'} has every trial"
        )
    finished = study.get_trials(deepcopy=False, states=_FINISHED)
    values = [t.value if t.state == optuna.trial.TrialState.COMPLETE else np.nan for t in finished]
    best_observer = space.observer(study.best_params)
    report = TuneReport(
        controller,
        len(finished),
        _both(task, space.gains({}), space.observer({}), client),
        {
            **_both(task, best_gains, best_observer, client),
            "factors": study.best_params,
            "observer": best_observer,
        },
        path,
        observer_path,
        convergence(values, len(space.factors)),
    )
    (out / "tune.json").write_text(
        json.dumps(
            {
                **asdict(report),
                "gains_file": str(path),
                "observer_file": None if observer_path is None else str(observer_path),
                "budget": int(trials),
                "dimensions": len(space.factors),
                "trials_per_dimension": len(finished) / len(space.factors),
                **described,
                "provenance": provenance(),
            },
            indent=2,
        )
    )
    plot_tuning_history(study, out / "history")
    plot_tuning_convergence(values, report.convergence["window"], out / "convergence", title=name)
    return report


def _write_best(study, space: SearchSpace, robot, out: Path) -> tuple[object, Path, Path | None]:
    """Write ``trials.csv`` and the best gains and observer so far (if a trial completed);
    return the gains, their file and the observer's (``None``: full state)."""
    study.trials_dataframe().to_csv(out / "trials.csv", index=False)
    path = out / (f"{robot.name}.gains.yaml" if space.is_vdc else f"{robot.name}.baselines.yaml")
    observer = space.observer({})
    observer_path = None if observer is None else out / f"{robot.name}.observer.yaml"
    if not study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)):
        return None, path, observer_path
    gains = space.gains(study.best_params)
    path.write_text(space.gains_file(robot, gains))
    if observer_path is not None:
        observer = space.observer(study.best_params)
        observer_path.write_text(observer_template(robot, space.controller, observer))
    return gains, path, observer_path


@contextlib.contextmanager
def _interrupt_held():
    """Hold a Ctrl-C (SIGINT) that arrives in the block until its end, then raise it: the
    block is not cut half-way. Outside the main thread (where no signal arrives) a no-op."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received = []
    previous = signal.signal(signal.SIGINT, lambda *_: received.append(True))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if received:
        raise KeyboardInterrupt


def _run_trials(study, storage, space, task, budget, seed, client, bar):
    """Ask, run and tell trials until the study holds ``budget`` (:func:`_wanted`), each
    scored by :func:`~vdcpin.studies.tasks.try_score_gains` on ``task`` (the spec,
    controller, objective and robustness) with its point's gains and observer: as many
    in flight as the client has workers, each beating its heartbeat. A trial whose run raises
    is told failed (its error kept), and the study goes on; interrupted, the trials in flight
    are told failed (error ``interrupted``)."""
    in_flight = {}  # the trials asked and not told, by their run's number
    worker = f"{socket.gethostname()}:{os.getpid()}"
    code = provenance(libraries=())

    def ask(number: int) -> tuple:
        with _interrupt_held(), _heartbeat_warnings():  # a trial made in the storage is
            trial = in_flight[number] = study.ask()  # known as in flight before it is drawn
            heartbeat.beat(trial)
        study.sampler = _sampler(seed, trial.number)
        point = _factors(space, trial)
        for key, value in (("vdcpin", code["vdcpin"]), ("commit", code["commit"])):
            trial.set_user_attr(key, value)
        trial.set_user_attr("worker", worker)
        spec, controller, objective, robustness = task
        gains, observer = space.gains(point), space.observer(point)
        return spec, controller, gains, objective, "training", robustness, observer

    def tell(number: int, result: PlantsScore | str) -> None:
        _tell(study, in_flight[number], result, bar)
        heartbeat.stop(in_flight.pop(number))  # after the tell: an interrupted tell is told
        # again, failed

    heartbeat = _Heartbeat(storage)
    try:
        with heartbeat:
            if client is None:
                number = 0
                while _wanted(study, budget):
                    tell(number, try_score_gains(*ask(number)))
                    number += 1
                return
            from distributed import as_completed

            slots = max(1, len(client.scheduler_info()["workers"]))
            running = as_completed()
            numbers = {}  # each future's run

            def submit(number: int) -> None:
                future = client.submit(try_score_gains, *ask(number), pure=False)
                numbers[future.key] = number
                running.add(future)

            asked = 0
            while asked < slots and _wanted(study, budget):
                submit(asked)
                asked += 1
            for future in running:
                try:
                    result = future.result()
                except Exception as error:  # noqa: BLE001 - a lost worker: a failed trial
                    result = error_text(error)
                tell(numbers.pop(future.key), result)
                if _wanted(study, budget):
                    submit(asked)
                    asked += 1
    except KeyboardInterrupt:
        for trial in in_flight.values():
            with contextlib.suppress(optuna.exceptions.UpdateFinishedTrialError):
                trial.set_user_attr("error", "interrupted")
            study.tell(trial, state=optuna.trial.TrialState.FAIL, skip_if_finished=True)
        raise


def _wanted(study, budget: int) -> bool:
    """Whether another trial is to be asked: the stale trials failed (and queued again) first,
    then while the study holds fewer than ``budget`` trials, or a trial waits. A failed trial
    queued again counts once; the trials other processes have in flight count."""
    retry = optuna.storages.RetryHeartbeatStaleTrialCallback
    with _heartbeat_warnings():
        optuna.storages.fail_stale_trials(study)
        trials = study.get_trials(deepcopy=False)
        retried = {number for trial in trials for number in retry.retry_history(trial)}
    waiting = any(t.state == optuna.trial.TrialState.WAITING for t in trials)
    return waiting or len(trials) - len(retried) < budget


def _sampler(seed: int, number: int) -> optuna.samplers.TPESampler:
    """The sampler of trial ``number``: TPE, seeded from ``(seed, number)``."""
    return optuna.samplers.TPESampler(
        seed=int(np.random.SeedSequence([seed, number]).generate_state(1)[0])
    )


class _Heartbeat:
    """A thread that records Optuna's heartbeat of this process's trials in flight, every
    heartbeat interval of the storage (none without one)."""

    def __init__(self, storage: optuna.storages.RDBStorage) -> None:
        self.storage, self.interval = storage, storage.get_heartbeat_interval()
        self.trials, self.done = set(), threading.Event()
        self.lock = threading.Lock()

    def beat(self, trial) -> None:
        """Record ``trial``'s first heartbeat now, and the next ones in the thread."""
        if self.interval is None:
            return
        trial_id = trial._trial_id  # the heartbeat's key, which Trial does not expose
        with self.lock:
            self.trials.add(trial_id)
        self.storage.record_heartbeat(trial_id)

    def stop(self, trial) -> None:
        """No more heartbeats for ``trial`` (told)."""
        with self.lock:
            self.trials.discard(trial._trial_id)

    def _run(self) -> None:
        import sqlalchemy.exc

        while not self.done.wait(self.interval):
            with self.lock:
                ids = list(self.trials)
            for trial_id in ids:
                # a database busy for a moment: the next beat, well within the grace period
                with contextlib.suppress(sqlalchemy.exc.OperationalError):
                    self.storage.record_heartbeat(trial_id)

    def __enter__(self) -> _Heartbeat:
        if self.interval is not None:
            self.thread = threading.Thread(target=self._run, name="heartbeat", daemon=True)
            self.thread.start()
        return self

    def __exit__(self, *_) -> None:
        if self.interval is not None:
            self.done.set()
            self.thread.join()


def _tell(study, trial, result: PlantsScore | str, bar) -> None:
    """Tell ``trial``'s score (the mean J over its plants, the rest in its user attributes),
    or that it failed (``result``: its error). A trial another process already failed as
    stale (its heartbeat late) is left to its retry."""
    try:
        if isinstance(result, str):
            trial.set_user_attr("error", result)
            study.tell(trial, state=optuna.trial.TrialState.FAIL)
        else:
            trial.set_user_attr("p90", result.p90)
            trial.set_user_attr("failures", result.failures)
            trial.set_user_attr("scores", [asdict(score) for score in result.scores])
            study.tell(trial, result.value)
    except optuna.exceptions.UpdateFinishedTrialError:
        return
    bar.done(failures=0 if isinstance(result, str) else result.failures)


def _both(task: tuple, gains, observer: dict | None, client) -> dict:
    """The score of ``gains`` and ``observer`` on the training plants and motion and on the
    held-out ones: the mean J, its 90th percentile and the failures of each."""
    spec, controller, objective, robustness = task
    motions = ("training", "held-out")
    runs = [(spec, controller, gains, objective, m, robustness, observer) for m in motions]
    if client is None:
        scores = [try_score_gains(*run) for run in runs]
    else:
        futures = [client.submit(try_score_gains, *run, pure=False) for run in runs]
        scores = [future.result() for future in futures]
    both = {}
    for motion, score in zip(motions, scores, strict=True):
        if isinstance(score, str):
            raise VdcpinError(f"the {motion} runs of {controller} raised: {score}")
        both |= {motion: score.value, f"{motion} p90": score.p90}
        both[f"{motion} failures"] = score.failures
    return both


class _Progress:
    """A tqdm bar that also counts the runs that failed."""

    def __init__(self, bar) -> None:
        self.bar, self.failed = bar, 0

    def done(self, *, failures: int) -> None:
        self.failed += failures
        self.bar.set_postfix(failed_runs=self.failed, refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()


def _show(progress: bool | None) -> bool:
    """Progress bars: as asked, else only on a terminal."""
    return progress if progress is not None else sys.stderr.isatty()
