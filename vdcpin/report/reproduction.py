"""``report.html`` of ``vdcpin reproduce``: Table 4 with the paper's figures beside ours, the
choices the paper leaves open as made here, Fig. 3-6 and the 3-D replay."""

from __future__ import annotations

import html
from collections.abc import Mapping
from pathlib import Path

from ..reproduction import explanations, table4
from ..result import Result
from .interactive import interactive
from .page import figures, replay, settings, table, write_page


def table4_html(report: dict) -> str:
    """Table 4 with the paper's columns shaded."""
    headers, rows = table4(report)
    paper = ["paper" if header.endswith(" paper") else "" for header in headers]
    return (
        table(
            ["Table 4", *headers],
            [[html.escape(label), *map(html.escape, cells)] for label, cells in rows],
            [["", *paper] for _ in rows],
        )
        + "<p>Shaded: the paper's printed figures; RMS in 10⁻³ rad, times in s, torques in "
        "N·m; 'enters': the error first enters the band (the paper's settling time), "
        "'stays': from when it stays inside.</p>"
    )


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
