"""``report.html`` of ``vdcpin sweep``: per robot and controller, how many runs failed and how
well they tracked, with intervals and paired comparisons, the runs that raised, and the figures
of each robot (or why a robot has none)."""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np
import pandas as pd

from ..studies.objective import WALL_TIME_BASE, WALL_TIME_PER_SECOND
from .page import figures, number, settings, table, write_page


def summary_table(summary: pd.DataFrame, reference: str | None = None) -> str:
    """One row per robot and controller (:func:`vdcpin.studies.sweep.summarise`): failures
    with their interval, the median and 95th percentile of the RMS with theirs, and the paired
    comparison against ``reference``; the lowest median of each robot marked."""
    rows, classes = [], []
    lowest = summary.groupby(level="robot")["median"].transform("min")
    for (robot, controller), entry in summary.iterrows():
        rows.append(
            [
                html.escape(str(robot)),
                html.escape(str(controller)),
                number(int(entry["runs"])),
                f"{int(entry['failed'])} ({_share(entry['failure_rate'])}; "
                f"{_share(entry['failure_low'])}-{_share(entry['failure_high'])})",
                f"{int(entry['diverged'])} / {int(entry['lost'])} / {int(entry['raised'])}",
                _rms(entry["median"]),
                f"{_rms(entry['median_low'])} - {_rms(entry['median_high'])}",
                _rms(entry["p95"]),
                f"{_rms(entry['p95_low'])} - {_rms(entry['p95_high'])}",
                _paired(entry),
            ]
        )
        best = np.isfinite(entry["median"]) and entry["median"] == lowest[(robot, controller)]
        classes.append(["", "", "", "", "", "best" if best else "", "", "", "", ""])
    against = f"vs {reference}: wins / losses (sign-test p)" if reference else "paired"
    headers = [
        "robot", "controller", "runs", "failed (rate; 95 % interval)",
        "diverged / lost / raised", "median RMS [rad]", "95 % interval", "p95 RMS [rad]",
        "95 % interval", against,
    ]  # fmt: skip
    return (
        table(headers, rows, classes)
        + "<p>Over every run, a failed one (diverged, lost the reference, or raised) counted "
        "as the worst ('failed'); RMS: after-transient RMS |e|; intervals: Clopper-Pearson for "
        "the failure rate, percentile bootstrap for the median and the 95th percentile; paired: "
        "run by run on the same plants; bold: the lowest median of each robot.</p>"
    )


def _share(value: float) -> str:
    return f"{100 * value:.0f} %"


def _rms(value: float) -> str:
    if np.isnan(value):
        return "–"
    return "failed" if np.isinf(value) else number(float(value))


def _paired(entry: pd.Series) -> str:
    if np.isnan(entry["wins"]):
        return "–"
    p = "–" if np.isnan(entry["sign_p"]) else f"{entry['sign_p']:.2g}"
    return f"{int(entry['wins'])} / {int(entry['losses'])} ({p})"


def errors_table(table_: pd.DataFrame) -> str:
    """The errors of the runs that raised, one row per error, the most frequent first, with
    how many runs raised it and the first of them (none: a line saying so)."""
    raised = table_[table_["error"].fillna("") != ""]
    if raised.empty:
        return "<p>No run raised an error.</p>"
    counts = raised.groupby("error")["key"].agg(["size", "min"])
    counts = counts.sort_values("size", ascending=False, kind="stable")
    rows = [
        [html.escape(str(error)), number(int(entry["size"])), html.escape(str(entry["min"]))]
        for error, entry in counts.iterrows()
    ]
    return table(["error", "runs", "first run"], rows)


def spec_settings(spec: dict) -> dict:
    """The spec (``dataclasses.asdict`` of a :class:`~vdcpin.studies.sweep.SweepSpec`) as one
    setting per line."""
    shown = {
        "robots": ", ".join(robot["source"] for robot in spec["robots"]),
        "controllers": ", ".join(
            c["name"] + (f" ({c['gains']})" if c["gains"] else "") for c in spec["controllers"]
        ),
        "cases per robot and controller": spec["cases"],
        "seed": spec["seed"],
        "duration [s]": spec["duration"],
        "motion": spec["motion"],
        "wall-time limit per run [s]": spec["wall_time_limit"]
        or f"{WALL_TIME_BASE:g} + {WALL_TIME_PER_SECOND:g} per simulated second",
    }
    shown.update((f"perturbation: {k}", v) for k, v in spec["perturbation"].items())
    return shown


def write_sweep_report(
    spec: dict,
    results: pd.DataFrame,
    summary: pd.DataFrame,
    pngs: list[Path],
    path: Path,
    skipped: list[str] = (),
    reference: str | None = None,
) -> Path:
    """Write the page.

    Args:
        spec: What was swept: ``dataclasses.asdict`` of the sweep's spec.
        results: Every run's row (``results.parquet``).
        summary: :func:`vdcpin.studies.sweep.summarise` of ``results``.
        pngs: Each robot's figures.
        path: The HTML file to write.
        skipped: Why a robot has no figures, one line each.
        reference: The controller of the paired comparisons of ``summary``, if any.
    """
    missing = "".join(f"<p>No figures of {html.escape(reason)}.</p>" for reason in skipped)
    sections = [
        ("Sweep", settings(spec_settings(spec))),
        ("Summary", summary_table(summary, reference)),
        ("Runs that raised", errors_table(results)),
        ("Figures", figures(pngs) + missing),
    ]
    data = {"spec": spec, "summary": summary.reset_index().to_dict(orient="records")}
    return write_page(path, f"vdcpin sweep: {len(results)} runs", sections, data)
