"""``vdcpin tune --robot R --controller C``: tune one controller (and its observer) with Optuna.

The budget is per search dimension: ``--trials-per-gain K`` (default
:data:`~vdcpin.studies.tuning.TRIALS_PER_DIMENSION`, 10) gives K trials per factor of the
search space (its gains, and the EKF's Q and R on an observer), so every controller gets the
same effort per dimension; ``--trials N`` a flat budget instead. Each trial is scored on
``--plants`` perturbed plants (default 4) with the objective's sensor noise
(:mod:`vdcpin.studies.objective`).
"""

from __future__ import annotations

import argparse
import json
from contextlib import nullcontext
from pathlib import Path

import pandas as pd

from vdcpin.comparison import controller_names
from vdcpin.report import write_tuning_report
from vdcpin.studies.cluster import dask_client
from vdcpin.studies.objective import Objective, Robustness
from vdcpin.studies.space import search_space
from vdcpin.studies.tasks import RobotSpec
from vdcpin.studies.tuning import (
    TRIALS_PER_DIMENSION,
    budget,
    default_storage,
    open_storage,
    tune,
)

from .help import DefaultsShown


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``tune`` sub-command."""
    defaults, robust = Objective(), Robustness()
    parser = commands.add_parser(
        "tune",
        formatter_class=DefaultsShown,
        help="tune a controller's gains (and its observer's Q, R) with Optuna, on perturbed "
        "plants (the same budget per search dimension for every one)",
        description="Each trial runs the controller (knowing the nominal robot) on --plants "
        "perturbed plants (the sweeps' ranges, drawn from --plants-seed: the same for every "
        "controller) with the objective's sensor noise; its value is the mean J over them, its "
        "90th percentile and failed runs recorded beside it. The tuned gains (and, on an "
        "observer, the EKF's Q and R, ROBOT.observer.yaml) are scored on as many other plants "
        "(--held-out-seed) on the held-out motion. convergence.png shows the best J against "
        "the trials; the tuning has levelled off when the best J improved by less than 1 % "
        "over the last quarter of the trials and those are at least as many as the factors, "
        "else it wants more trials.",
    )
    parser.add_argument("--robot", required=True, help="robot name or path to a .urdf")
    parser.add_argument("--elastic", help="elasticity sidecar (default: found, or defaults)")
    parser.add_argument("--tip", help="end link of the chain, for branching trees")
    parser.add_argument("--controller", required=True, help=controller_names())
    trials = parser.add_mutually_exclusive_group()
    trials.add_argument(
        "--trials-per-gain",
        type=int,
        default=TRIALS_PER_DIMENSION,
        help="the budget per search dimension: trials = this times the number of factors "
        f"(gains, and the EKF's Q and R on an observer) (default {TRIALS_PER_DIMENSION})",
    )
    trials.add_argument("--trials", type=int, help="a flat budget instead, in trials")
    parser.add_argument(
        "--plants",
        type=int,
        default=robust.plants,
        help="perturbed plants each trial is scored on (mean J over them; default "
        f"{robust.plants}); the held-out score uses as many others",
    )
    parser.add_argument(
        "--plants-seed",
        type=int,
        default=robust.plants_seed,
        help=f"seed of the training plants (default {robust.plants_seed})",
    )
    parser.add_argument(
        "--held-out-seed",
        type=int,
        default=robust.held_out_seed,
        help=f"seed of the held-out plants (default {robust.held_out_seed})",
    )
    parser.add_argument(
        "--start", help="gains file to start from (default: the files found, or the defaults)"
    )
    parser.add_argument("--low", type=float, default=0.1, help="smallest factor (default 0.1)")
    parser.add_argument("--high", type=float, default=10.0, help="largest factor (default 10)")
    parser.add_argument(
        "--duration", type=float, default=defaults.duration, help="simulated time of each run, s"
    )
    parser.add_argument(
        "--energy-weight",
        type=float,
        default=defaults.energy_weight,
        help="weight of the control energy in the score, rad/(N·m)² (default 1e-9)",
    )
    parser.add_argument(
        "--wall-time-limit",
        type=float,
        help="wall time a run may take, s (default: 60 s + 10 s per simulated second); a run "
        "past it is a failed trial",
    )
    parser.add_argument(
        "--seed",
        type=int,
        default=0,
        help="the sampler's seed: trial n draws from (seed, n) (default 0)",
    )
    parser.add_argument("--storage", help="Optuna storage URL (default: sqlite:///OUT/study.db)")
    parser.add_argument("--study-name", help="study name (default: ROBOT-CONTROLLER)")
    parser.add_argument(
        "--workers", type=int, help="local Dask workers (default: one per core; 0: in process)"
    )
    parser.add_argument("--scheduler", help="address of a running Dask scheduler, tcp://host:port")
    parser.add_argument("--out", help="output directory (default out/tune/ROBOT-CONTROLLER)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the search space, tune, print the start's and the best's scores."""
    spec = RobotSpec(args.robot, args.elastic, args.tip)
    robot = spec.load()
    space = search_space(robot, args.controller, start=args.start, low=args.low, high=args.high)
    robustness = Robustness(args.plants, args.plants_seed, args.held_out_seed)
    trials = args.trials if args.trials is not None else budget(space, args.trials_per_gain)
    print(
        f"{robot.name}, {args.controller}: {trials} trials ({trials / len(space.factors):.3g} "
        f"per factor), each on {robustness.plants} perturbed plants, over"
    )
    for entry in space.describe():
        print(f"  {entry['gain']:<12} x [{entry['low']:g}, {entry['high']:g}] (log-uniform)")
    objective = Objective(
        duration=args.duration,
        energy_weight=args.energy_weight,
        wall_time_limit=args.wall_time_limit,
    )
    out = Path(args.out or f"out/tune/{robot.name}-{args.controller}")
    out.mkdir(parents=True, exist_ok=True)
    storage = open_storage(args.storage or default_storage(out))  # before a cluster starts
    in_process = args.workers == 0 and args.scheduler is None
    try:
        with nullcontext() if in_process else dask_client(args.scheduler, args.workers) as client:
            report = tune(
                spec,
                args.controller,
                trials,
                out=out,
                storage=storage,
                study_name=args.study_name,
                objective=objective,
                robustness=robustness,
                space=space,
                client=client,
                seed=args.seed,
            )
    except KeyboardInterrupt:
        if (out / "trials.csv").exists():  # else interrupted before the first trial
            print(f"wrote {out / 'trials.csv'} and the best gains so far in {out}")
        raise
    print(report.summary())
    print(f"wrote {report.gains_file}")
    if report.observer_file is not None:
        print(f"wrote {report.observer_file}")
    figures = [out / "history.png", out / "convergence.png"]
    for name in ("tune.json", "trials.csv"):
        print(f"wrote {out / name}")
    for figure in figures:
        print(f"wrote {figure}")
    page = write_tuning_report(
        json.loads((out / "tune.json").read_text()),
        pd.read_csv(out / "trials.csv"),
        figures,
        out / "report.html",
    )
    print(f"wrote {page}")
    return 0
