"""``report.html`` of ``vdcpin reproduce``: Table 4 with the paper's figures beside ours, the
choices the paper leaves open as made here, Fig. 3-6 and the 3-D replay."""

from __future__ import annotations

import html
from collections.abc import Mapping
from pathlib import Path

from ..reproduction import deviation_table, explanations, readings, table4
from ..result import Result
from .interactive import interactive
from .page import figures, replay, settings, table, write_page


def table4_html(report: dict) -> str:
    """Table 4 of each reading with the paper's columns shaded, and each one's deviations
    from the print."""
    blocks = []
    for title, part in readings(report):
        headers, rows = table4(report, part)
        paper = ["paper" if header.endswith(" paper") else "" for header in headers]
        blocks.append(f"<h3>{html.escape(title)}</h3>")
        blocks.append(_table("Table 4", headers, rows, [["", *paper] for _ in rows]))
        if part["deviation_percent"]:
            blocks.append(_table("deviation from the print [%]", *deviation_table(part)))
    return "".join(blocks) + (
        "<p>Shaded: the paper's printed figures; RMS in 10⁻³ rad, times in s, torques in "
        "N·m; 'enters': the error first enters the band (the paper's settling time), "
        "'stays': from when it stays inside; deviation: 100 (ours - paper) / paper.</p>"
    )


def _table(
    title: str,
    headers: list[str],
    rows: list[tuple[str, list[str]]],
    classes: list[list[str]] | None = None,
) -> str:
    cells = [[html.escape(label), *map(html.escape, cells)] for label, cells in rows]
    return table([title, *headers], cells, classes)


def explanation(report: dict) -> str:
    """Why a controller diverges, where the reproduction measured it."""
    items = "".join(f"<li>{html.escape(line)}</li>" for line in explanations(report))
    return f"<ul>{items}</ul>" if items else ""


def write_reproduction_report(
    report: dict,
    pngs: list[Path],
    path: Path,
    *,
    replay_page: str | None = None,
    results: Mapping[str, Result] | None = None,
) -> Path:
    """Write the page.

    Args:
        report: The reproduction's JSON report (``table4.json``'s document).
        pngs: Fig. 3-6 as PNG, in order.
        path: The HTML file to write.
        replay_page: The 3-D replay's page, shown in a frame; none without it.
        results: The runs, for the interactive figures (:mod:`.interactive`); none without.
    """
    chosen = dict(report["settings"])
    fixed = chosen.pop("choices_fixed_elsewhere", {})
    sections = [
        ("Table 4: the paper beside ours", table4_html(report) + explanation(report)),
        ("Settings", settings(chosen)),
        ("Choices the paper leaves open, fixed in the robot's files", settings(fixed)),
        *replay(replay_page),
        *interactive(results),
        ("Fig. 3-6", figures(pngs)),
    ]
    title = "vdcpin reproduce: Liu, Li, Wang 2018, the paper's two-link arm"
    return write_page(path, title, sections, report)
