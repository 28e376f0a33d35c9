"""``vdcpin sweep SPEC.yaml``: Monte-Carlo robustness over model error, on Dask."""

from __future__ import annotations

import argparse
from contextlib import nullcontext
from dataclasses import asdict, replace
from pathlib import Path

import pandas as pd

from vdcpin.config_file import positive_time
from vdcpin.exceptions import ConfigError
from vdcpin.failures import error_text
from vdcpin.plots import plot_sweep
from vdcpin.report import write_sweep_report
from vdcpin.studies.cluster import dask_client
from vdcpin.studies.sweep import SweepSpec, read_table, summarise, sweep

from .help import DefaultsShown

#: The columns of the summary printed (every one is in report.html and its JSON).
PRINTED = [
    "runs", "failed", "failure_low", "failure_high", "median", "median_low", "median_high",
    "p95", "wins", "losses", "sign_p",
]  # fmt: skip


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` sub-command."""
    parser = commands.add_parser(
        "sweep",
        formatter_class=DefaultsShown,
        help="robots x controllers x sampled plants (vdcpin/studies/sweep.py)",
    )
    parser.add_argument("spec", help="sweep spec, YAML (see vdcpin/studies/sweep.py)")
    parser.add_argument(
        "--workers", type=int, help="local Dask workers (default: one per core; 0: in process)"
    )
    parser.add_argument("--scheduler", help="address of a running Dask scheduler, tcp://host:port")
    parser.add_argument("--out", default="out/sweep", help="output directory (default out/sweep)")
    parser.add_argument(
        "--wall-time-limit",
        type=float,
        help="wall time a run may take, s (default: the spec's, else 60 s + 10 s per simulated "
        "second); a run past it is a row that raised",
    )
    parser.add_argument(
        "--retry-failed", action="store_true", help="run again the rows that raised"
    )
    parser.add_argument(
        "--reference",
        help="the controller every other one is compared with, run by run on the same plants "
        "(default: the spec's first)",
    )
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run what is missing, write the table, a figure per robot and the report, print a
    summary."""
    spec = SweepSpec.load(args.spec)
    if args.wall_time_limit is not None:
        limit = positive_time(args.wall_time_limit, "--wall-time-limit")
        spec = replace(spec, wall_time_limit=limit)
    spec.check_inputs()  # before a cluster starts
    out = Path(args.out)
    in_process = args.workers == 0 and args.scheduler is None
    try:
        with nullcontext() if in_process else dask_client(args.scheduler, args.workers) as client:
            table = sweep(spec, out, client=client, retry_failed=args.retry_failed)
    except KeyboardInterrupt:
        if (out / "results.parquet").exists():  # else interrupted before the first run
            done = len(read_table(out))
            print(f"wrote {out / 'results.parquet'}: {done} of {len(spec.runs())} runs done")
        raise
    reference = args.reference or spec.controllers[0].name
    if reference not in {c.name for c in spec.controllers}:
        raise ConfigError(
            f"{reference!r} is not a controller of the spec ({args.spec})", key="reference"
        )
    summary = summarise(table, reference)
    print(summary[PRINTED].to_string(float_format=lambda x: f"{x:.3g}"))
    print(
        f"failed: diverged, lost the reference or raised, counted as the worst RMS (inf); "
        f"intervals at 95 %; wins / losses against {reference} on the same plants"
    )
    if summary["raised"].any():
        print(f"{summary['raised'].sum()} runs raised (their errors: report.html); "
              "--retry-failed runs them again")  # fmt: skip
    print(f"wrote {out / 'results.parquet'}")
    pngs, skipped = [], []
    for robot in table["robot"].unique():
        drawn, reason = robot_figures(table, robot, out / Path(robot).stem)
        pngs += drawn
        if reason is not None:
            skipped.append(reason)
            print(f"no figures of {reason}")
    for path in pngs:
        print(f"wrote {path}")
    report = write_sweep_report(
        asdict(spec),
        table,
        summary,
        pngs,
        out / "report.html",
        skipped=skipped,
        reference=reference,
    )
    print(f"wrote {report}")
    return 0


def robot_figures(table: pd.DataFrame, robot: str, path: Path) -> tuple[list[Path], str | None]:
    """The figures of ``robot``'s rows, or none and why (no run of it stayed, or the figure
    failed: the report is written without it)."""
    rows = table[table["robot"] == robot]
    if not rows["failed"].eq(False).any():
        failed, raised = int(rows["failed"].eq(True).sum()), int(rows["error"].notna().sum())
        return [], f"{robot}: no run stayed ({failed} failed, {raised} raised)"
    try:
        return plot_sweep(table, robot, path), None
    except Exception as error:  # noqa: BLE001 - a figure that fails leaves the rest of the page
        return [], f"{robot}: the figure failed ({error_text(error)})"
