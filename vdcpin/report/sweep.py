"""``report.html`` of ``vdcpin sweep``: per robot and controller, how many runs diverged and how
well the others tracked, how many raised (no metrics), the runs that raised, and the figures of
each robot (or why a robot has none)."""

from __future__ import annotations

import html
from pathlib import Path

import pandas as pd

from ..studies.objective import WALL_TIME_BASE, WALL_TIME_PER_SECOND
from .page import figures, number, settings, table, write_page


def summary_table(summary: pd.DataFrame) -> str:
    """One row per robot and controller, the lowest median of each robot marked (a robot none
    of whose runs stayed has no median)."""
    rows, classes = [], []
    lowest = summary.groupby(level="robot")["median"].transform("min")
    for (robot, controller), entry in summary.iterrows():
        rows.append(
            [
                html.escape(str(robot)),
                html.escape(str(controller)),
                number(int(entry["runs"])),
                number(int(entry["diverged"])),
                number(int(entry["raised"])),
                number(float(entry["median"])),
                number(float(entry["p95"])),
            ]
        )
        best = entry["median"] == lowest[(robot, controller)]
        classes.append(["", "", "", "", "", "best" if best else "", ""])
    headers = [
        "robot", "controller", "runs", "diverged", "raised", "median RMS [rad]", "p95 RMS [rad]"
    ]  # fmt: skip
    return (
        table(headers, rows, classes)
        + "<p>RMS: after-transient RMS |e| of the runs that stayed; bold: the lowest median "
        "of each robot.</p>"
    )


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
) -> Path:
    """Write the page.

    Args:
        spec: What was swept: ``dataclasses.asdict`` of the sweep's spec.
        results: Every run's row (``results.parquet``).
        summary: :func:`vdcpin.studies.sweep.summarise` of ``results``.
        pngs: Each robot's figures.
        path: The HTML file to write.
        skipped: Why a robot has no figures, one line each.
    """
    missing = "".join(f"<p>No figures of {html.escape(reason)}.</p>" for reason in skipped)
    sections = [
        ("Sweep", settings(spec_settings(spec))),
        ("Summary", summary_table(summary)),
        ("Runs that raised", errors_table(results)),
        ("Figures", figures(pngs) + missing),
    ]
    data = {"spec": spec, "summary": summary.reset_index().to_dict(orient="records")}
    return write_page(path, f"vdcpin sweep: {len(results)} runs", sections, data)
