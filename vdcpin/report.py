"""One page per comparison: ``report.html``, self-contained, to open, read and send.

The page holds the settings and the robot, the metrics table with the best of each column
marked, every metric of ``metrics.json`` per controller, and every figure (the PNGs embedded,
so that the page opens without a server or its folder).
"""

from __future__ import annotations

import base64
import html
import json
import math
from pathlib import Path

from .comparison import COLUMNS, table_figures

STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 80em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
td.best { font-weight: bold; background: #e6f4e6; }
td.diverged { color: #a00; }
figure { margin: 1.5em 0; } img { max-width: 100%; }
iframe.replay { width: 100%; aspect-ratio: 16 / 9; box-sizing: border-box; border: 1px solid #ccc; }
"""


def _number(value: object) -> str:
    if value is None:
        return "—"
    if isinstance(value, float):
        return "never" if math.isinf(value) else f"{value:.4g}"
    if isinstance(value, list):
        return " / ".join(_number(x) for x in value)
    return html.escape(str(value))


def _settings(report: dict) -> str:
    rows = "".join(
        f"<tr><td>{html.escape(key)}</td><td>{_number(value)}</td></tr>"
        for key, value in report["settings"].items()
    )
    return f"<table><tr><th>setting</th><th>value</th></tr>{rows}</table>"


def _metrics(report: dict) -> str:
    figures, best = table_figures(report)
    head = "".join(f"<th>{html.escape(header)}</th>" for header, _ in COLUMNS)
    rows = []
    for name, values in figures.items():
        if values is None:
            at = report["controllers"][name]["diverged_at"]
            rows.append(
                f"<tr><td>{html.escape(name)}</td><td class='diverged' colspan='{len(COLUMNS)}'>"
                f"diverged at {at:.3g} s</td></tr>"
            )
            continue
        cells = "".join(
            f"<td class='{'best' if v == b else ''}'>{_number(float(v))}</td>"
            for v, b in zip(values, best, strict=True)
        )
        rows.append(f"<tr><td>{html.escape(name)}</td>{cells}</tr>")
    return (
        f"<table><tr><th>controller</th>{head}</tr>{''.join(rows)}</table>"
        "<p>Bold: the best of the column; 'after' is from the after-transient time on.</p>"
    )


def _every_metric(report: dict) -> str:
    entries = report["controllers"]
    keys = sorted({key for entry in entries.values() for key in entry})
    head = "".join(f"<th>{html.escape(name)}</th>" for name in entries)
    rows = "".join(
        f"<tr><td>{html.escape(key)}</td>"
        + "".join(f"<td>{_number(entry.get(key))}</td>" for entry in entries.values())
        + "</tr>"
        for key in keys
    )
    return (
        f"<table><tr><th>metric (per joint: joint 1 / joint 2 / ...)</th>{head}</tr>{rows}</table>"
    )


def _figure(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return (
        f"<figure><img alt='{html.escape(path.stem)}' src='data:image/png;base64,{data}'>"
        f"<figcaption>{html.escape(path.name)}</figcaption></figure>"
    )


def _replay(page: str | None) -> str:
    """The 3-D replay's own page, framed in this one (``srcdoc``: no second file)."""
    if page is None:
        return ""
    return (
        "<h2>3-D replay</h2><p>Drag to turn, scroll to zoom; Open Controls, Animations to "
        "pause and scrub.</p>"
        f"<iframe class='replay' title='3-D replay' srcdoc=\"{html.escape(page)}\"></iframe>"
    )


def write_report(
    report: dict,
    figures: list[Path],
    path: Path,
    *,
    title: str,
    replay: str | None = None,
) -> Path:
    """Write the page.

    Args:
        report: The JSON report of the runs (``metrics.json``'s document).
        figures: PNG files to embed, in order.
        path: The HTML file to write.
        title: The page's title.
        replay: The 3-D replay's page
            (:func:`vdcpin.visualization.playback.replay_html`), shown in a frame; none
            without it.
    """
    body = (
        f"<h1>{html.escape(title)}</h1>"
        f"<h2>Settings</h2>{_settings(report)}"
        f"<h2>Metrics</h2>{_metrics(report)}"
        f"<h2>Every metric</h2>{_every_metric(report)}"
        f"{_replay(replay)}"
        f"<h2>Figures</h2>{''.join(_figure(figure) for figure in figures)}"
        f"<script type='application/json' id='metrics'>"
        f"{html.escape(json.dumps(report), quote=False)}</script>"
    )
    page = (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>{STYLE}</style></head>"
        f"<body>{body}</body></html>"
    )
    path.write_text(page, encoding="utf-8")
    return path
