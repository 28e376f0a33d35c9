"""``vdcpin tune``: one controller tuned with Optuna on the same budget as any other.

Each trial draws a point of the controller's search space (:mod:`~vdcpin.studies.space`;
Optuna's TPE sampler, seeded), runs it on the training motion and scores it
(:mod:`~vdcpin.studies.objective`); the first trial of a new study is the start itself (every
factor 1), so the tuned gains are never worse on the training run than the start. Trials are
Dask tasks (:mod:`~vdcpin.studies.cluster`), as many in flight as there are workers, Optuna
asked and told as they finish (``study.ask`` / ``study.tell``); without a client they run
in this process.

The study lives in an Optuna storage: SQLite under the output directory by default (one file,
nothing to start), or any RDB URL several machines share. Started again with the same storage
and name, it runs only the trials still missing from the budget; trials an interrupted run
left running are marked failed, and a run interrupted (Ctrl-C) tells the trials it had in flight
failed before it stops, and writes the best gains so far and ``trials.csv``. A trial whose run
raised (past its wall-time limit too: :class:`~vdcpin.studies.objective.Objective`) is a failed
trial with its error, the first line of it, in its ``error`` attribute. The best gains are
written as a file that ``vdcpin compare`` takes (``--gains`` for VDC, ``--baseline-gains`` for
a baseline), and scored on the held-out motion. Beside them: ``tune.json`` (the start and the
best), ``trials.csv`` (every trial, Optuna's table) and ``history.png`` (Optuna's optimisation
history).
"""

from __future__ import annotations

import contextlib
import json
import signal
import sys
import threading
from dataclasses import asdict, dataclass
from pathlib import Path

import optuna
from tqdm.auto import tqdm

from ..exceptions import ConfigError, VdcpinError
from ..failures import error_text
from ..plots import plot_tuning_history
from .objective import Objective, Score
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
    """

    controller: str
    trials: int
    start: dict
    best: dict
    gains_file: Path

    def summary(self) -> str:
        """Two lines: the start and the best, on both motions."""
        rows = [("start", self.start), ("tuned", self.best)]
        return "\n".join(
            f"{label:>6}: training J = {entry['training']:.4g} rad, "
            f"held-out J = {entry['held-out']:.4g} rad"
            for label, entry in rows
        )


#: The states of trials that count against the budget.
_FINISHED = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.FAIL)


def open_storage(url: str) -> optuna.storages.RDBStorage:
    """The Optuna storage at ``url`` (an SQLAlchemy URL), opened.

    Raises:
        ConfigError: ``url`` is not a database URL, its driver is not installed, or the
            database cannot be opened (key ``storage``).
    """
    import sqlalchemy.exc

    try:
        return optuna.storages.RDBStorage(url)
    except (ImportError, sqlalchemy.exc.SQLAlchemyError, ValueError) as error:
        raise ConfigError(
            f"cannot open the Optuna storage {url!r} ({error_text(error)}); it takes a database "
            "URL with its driver installed, such as sqlite:///study.db or "
            "postgresql://user@host/db (with psycopg2)",
            key="storage",
        ) from error


def default_storage(out: Path) -> str:
    """The storage of a study written under ``out``: one SQLite file."""
    return f"sqlite:///{(out / 'study.db').resolve()}"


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
    space: SearchSpace | None = None,
    client=None,
    seed: int = 0,
    progress: bool | None = None,
) -> TuneReport:
    """Tune ``controller`` on the robot of ``spec`` for a budget of ``trials``.

    Args:
        spec: The robot.
        controller: A controller name.
        trials: The budget: trials the study holds when this ends (at least 1).
        out: Output directory (the SQLite study by default, the gains file, the report).
        storage: An Optuna storage URL or an opened storage (:func:`open_storage`); by
            default :func:`default_storage`.
        study_name: The study's name; by default ``<robot>-<controller>``.
        objective: How runs are scored; :class:`Objective` by default.
        space: The search space; by default :func:`search_space` from the found gains.
        client: A ``distributed.Client``; ``None``: in this process.
        seed: The sampler's seed.
        progress: Show a progress bar (tqdm); by default when stderr is a terminal.

    Raises:
        ConfigError: A bad budget or storage, or a study of that name made for another space.
        KeyboardInterrupt: Interrupted: the trials in flight told failed, the best gains so
            far and ``trials.csv`` written.
    """
    if not int(trials) >= 1:
        raise ConfigError(f"must be at least 1, got {trials}", key="trials")
    objective = objective or Objective()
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
        sampler=optuna.samplers.TPESampler(seed=seed),
        load_if_exists=True,
    )
    described = {"controller": controller, "robot": robot.name, "space": space.describe()}
    recorded = study.user_attrs.get("study")
    if recorded is not None and recorded != json.loads(json.dumps(described)):
        raise ConfigError(
            f"study {name!r} in {storage.url} was made for {recorded}, not {described}",
            key="study_name",
        )
    study.set_user_attr("study", described)
    study.set_user_attr("objective", asdict(objective))
    for stale in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        study.tell(stale.number, state=optuna.trial.TrialState.FAIL)  # an interrupted run's
    finished = len(study.get_trials(deepcopy=False, states=_FINISHED))
    if not study.trials:
        study.enqueue_trial({f.name: 1.0 for f in space.factors})  # the start
    remaining = int(trials) - finished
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
        _run_trials(study, space, spec, controller, objective, remaining, client, bar)
    except KeyboardInterrupt:
        _write_best(study, space, robot, out)  # what was finished, readable
        raise
    finally:
        bar.close()
    best_gains, path = _write_best(study, space, robot, out)
    if best_gains is None:
        last = study.trials[-1].user_attrs.get("error", "")
        raise VdcpinError(
            f"no trial of study {name!r} completed (the last: {last}); "
            f"{out / 'trials.csv'} has every trial"
        )
    report = TuneReport(
        controller,
        len(study.get_trials(deepcopy=False, states=_FINISHED)),
        _both(spec, controller, space.gains({}), objective, client),
        {**_both(spec, controller, best_gains, objective, client), "factors": study.best_params},
        path,
    )
    (out / "tune.json").write_text(
        json.dumps({**asdict(report), "gains_file": str(path), **described}, indent=2)
    )
    plot_tuning_history(study, out / "history")
    return report


def _write_best(study, space: SearchSpace, robot, out: Path) -> tuple[object, Path]:
    """Write ``trials.csv`` and the best gains so far (if a trial completed); return them
    and their file."""
    study.trials_dataframe().to_csv(out / "trials.csv", index=False)
    path = out / (f"{robot.name}.gains.yaml" if space.is_vdc else f"{robot.name}.baselines.yaml")
    if not study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)):
        return None, path
    gains = space.gains(study.best_params)
    path.write_text(space.gains_file(robot, gains))
    return gains, path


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


def _run_trials(study, space, spec, controller, objective, remaining, client, bar) -> None:
    """Ask, run and tell ``remaining`` trials: as many in flight as the client has workers.
    A trial whose run raises is told failed (its error kept), and the study goes on;
    interrupted, the trials in flight are told failed (error ``interrupted``)."""
    in_flight = {}  # the trials asked and not told, by their run's number

    def ask(number: int) -> tuple:
        with _interrupt_held():  # a trial made in the storage is known as in flight
            trial = in_flight[number] = study.ask()  # before its factors are drawn
        gains = space.gains(_factors(space, trial))
        return spec, controller, gains, objective, "training"

    def tell(number: int, result: Score | str) -> None:
        _tell(study, in_flight[number], result, bar)
        del in_flight[number]  # after the tell: an interrupted tell is told again, failed

    try:
        if client is None:
            for number in range(max(remaining, 0)):
                tell(number, try_score_gains(*ask(number)))
            return
        from distributed import as_completed

        slots = max(1, len(client.scheduler_info()["workers"]))
        running = as_completed()
        numbers = {}  # each future's run

        def submit(number: int) -> None:
            future = client.submit(try_score_gains, *ask(number), pure=False)
            numbers[future.key] = number
            running.add(future)

        asked = min(slots, max(remaining, 0))
        for number in range(asked):
            submit(number)
        for future in running:
            try:
                result = future.result()
            except Exception as error:  # noqa: BLE001 - a lost worker: a failed trial
                result = error_text(error)
            tell(numbers.pop(future.key), result)
            if asked < remaining:
                submit(asked)
                asked += 1
    except KeyboardInterrupt:
        for trial in in_flight.values():
            with contextlib.suppress(optuna.exceptions.UpdateFinishedTrialError):
                trial.set_user_attr("error", "interrupted")
            study.tell(trial, state=optuna.trial.TrialState.FAIL, skip_if_finished=True)
        raise


def _tell(study, trial, result: Score | str, bar) -> None:
    """Tell ``trial``'s score, or that it failed (``result``: its error)."""
    if isinstance(result, str):
        trial.set_user_attr("error", result)
        study.tell(trial, state=optuna.trial.TrialState.FAIL)
        bar.done(diverged=False)
        return
    trial.set_user_attr("score", asdict(result))
    study.tell(trial, result.value)
    bar.done(diverged=result.diverged_at is not None)


def _both(spec, controller, gains, objective, client) -> dict:
    """The score of ``gains`` on the training and the held-out motion."""
    motions = ("training", "held-out")
    if client is None:
        scores = [try_score_gains(spec, controller, gains, objective, m) for m in motions]
    else:
        futures = [
            client.submit(try_score_gains, spec, controller, gains, objective, m, pure=False)
            for m in motions
        ]
        scores = [future.result() for future in futures]
    for motion, score in zip(motions, scores, strict=True):
        if isinstance(score, str):
            raise VdcpinError(f"the {motion} run of {controller} raised: {score}")
    return {m: s.value for m, s in zip(motions, scores, strict=True)} | {
        f"{m} rms_after": s.rms_after for m, s in zip(motions, scores, strict=True)
    }


class _Progress:
    """A tqdm bar that also counts the trials that diverged."""

    def __init__(self, bar) -> None:
        self.bar, self.diverged = bar, 0

    def done(self, *, diverged: bool) -> None:
        self.diverged += diverged
        self.bar.set_postfix(diverged=self.diverged, refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()


def _show(progress: bool | None) -> bool:
    """Progress bars: as asked, else only on a terminal."""
    return progress if progress is not None else sys.stderr.isatty()
