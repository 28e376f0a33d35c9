"""``report.html`` of ``vdcpin compare``: the metrics table with the best of each column marked,
the 3-D replay, every figure, every metric of ``metrics.json`` per controller, the settings.
"""

from __future__ import annotations

import html
from collections.abc import Mapping
from pathlib import Path

from ..comparison import COLUMNS, table_figures
from ..result import Result
from .interactive import interactive
from .page import figures, number, replay, settings, table, write_page


def metrics_table(report: dict) -> str:
    """One row per controller, the columns of ``vdcpin compare``'s table, the best marked."""
    values, best = table_figures(report)
    rows, classes = [], []
    for name, row in values.items():
        if row is None:
            at = report["controllers"][name]["diverged_at"]
            rows.append([html.escape(name), f"diverged at {at:.3g} s"] + [""] * (len(COLUMNS) - 1))
            classes.append(["", "diverged"] + [""] * (len(COLUMNS) - 1))
            continue
        rows.append([html.escape(name)] + [number(None if v is None else float(v)) for v in row])
        marks = [
            "best" if v is not None and v == b else "" for v, b in zip(row, best, strict=True)
        ]
        classes.append(["", *marks])
    headers = ["controller"] + [header for header, _ in COLUMNS]
    return (
        table(headers, rows, classes)
        + "<p>Bold: the best of the column; 'after' is from the after-transient time on.</p>"
    )


def every_metric(report: dict) -> str:
    """One row per metric of ``metrics.json``, one column per controller."""
    entries = report["controllers"]
    keys = sorted({key for entry in entries.values() for key in entry})
    rows = [
        [html.escape(key)] + [number(entry.get(key)) for entry in entries.values()] for key in keys
    ]
    return table(["metric (per joint: joint 1 / joint 2 / ...)", *entries], rows)


def write_comparison_report(
    report: dict,
    pngs: list[Path],
    path: Path,
    *,
    title: str,
    replay_page: str | None = None,
    results: Mapping[str, Result] | None = None,
) -> Path:
    """Write the page.

    Args:
        report: The JSON report of the runs (``metrics.json``'s document).
        pngs: PNG files to embed, in order.
        path: The HTML file to write.
        title: The page's title.
        replay_page: The 3-D replay's page
            (:func:`vdcpin.visualization.playback.replay_html`), shown in a frame; none
            without it.
        results: The runs, for the interactive figures (:mod:`.interactive`); none without.
    """
    sections = [
        ("Metrics", metrics_table(report)),
        *replay(replay_page),
        *interactive(results),
        ("Figures", figures(pngs)),
        ("Every metric", every_metric(report)),
        ("Settings", settings(report["settings"])),
    ]
    return write_page(path, title, sections, report)
