"""``vdcpin sweep SPEC.yaml``: Monte-Carlo robustness over model error, on Dask."""

from __future__ import annotations

import argparse
from contextlib import nullcontext
from dataclasses import asdict
from pathlib import Path

from vdcpin.plots import plot_sweep
from vdcpin.report import write_sweep_report
from vdcpin.studies.cluster import dask_client
from vdcpin.studies.sweep import SweepSpec, summarise, sweep

from .help import DefaultsShown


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
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run what is missing, write the table, a figure per robot and the report, print a
    summary."""
    spec = SweepSpec.load(args.spec)
    out = Path(args.out)
    in_process = args.workers == 0 and args.scheduler is None
    with nullcontext() if in_process else dask_client(args.scheduler, args.workers) as client:
        table = sweep(spec, out, client=client)
    summary = summarise(table)
    print(summary.to_string(float_format=lambda x: f"{x:.3g}"))
    print(f"wrote {out / 'results.parquet'}")
    pngs = []
    for robot in table["robot"].unique():
        pngs += plot_sweep(table, robot, out / Path(robot).stem)
    for path in pngs:
        print(f"wrote {path}")
    report = write_sweep_report(asdict(spec), table, summary, pngs, out / "report.html")
    print(f"wrote {report}")
    return 0
