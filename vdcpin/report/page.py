"""The parts every report page is made of: tables, embedded figures, the framed 3-D replay, the
JSON it came from, and the page itself (one self-contained HTML file, no server needed)."""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Sequence
from pathlib import Path

from ..result import strict_json

STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; padding: 0 1em; max-width: 80em;
  color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
td.best { font-weight: bold; background: #e6f4e6; }
td.diverged { color: #a00; }
td.paper { background: #eef2fa; }
figure { margin: 1.5em 0; } img { max-width: 100%; }
iframe.replay { width: 100%; aspect-ratio: 16 / 9; box-sizing: border-box; }
p.not-shown { color: #a00; }
"""
"""The pages' stylesheet (the replay's frame keeps the 16:9 its camera framing assumes)."""


def number(value: object) -> str:
    """A cell's text: 4 significant digits, ``–`` for none, ``never`` for infinity."""
    if value is None:
        return "–"
    if isinstance(value, float):
        return "never" if math.isinf(value) else f"{value:.4g}"
    if isinstance(value, list | tuple):
        return " / ".join(number(x) for x in value)
    return html.escape(str(value))


def table(headers: Sequence[str], rows: Sequence[Sequence[str]], classes=None) -> str:
    """An HTML table of already formatted cells (``classes[r][c]``: a cell's CSS class)."""
    head = "".join(f"<th>{html.escape(header)}</th>" for header in headers)
    body = []
    for r, row in enumerate(rows):
        cells = "".join(
            f"<td class='{classes[r][c] if classes else ''}'>{cell}</td>"
            for c, cell in enumerate(row)
        )
        body.append(f"<tr>{cells}</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def settings(values: dict) -> str:
    """A two-column table of settings."""
    return table(
        ["setting", "value"], [[html.escape(key), number(v)] for key, v in values.items()]
    )


def figures(paths: Sequence[Path]) -> str:
    """Each PNG embedded (base64), captioned with its file name."""
    parts = []
    for path in paths:
        data = base64.b64encode(path.read_bytes()).decode()
        parts.append(
            f"<figure><img alt='{html.escape(path.stem)}' src='data:image/png;base64,{data}'>"
            f"<figcaption>{html.escape(path.name)}</figcaption></figure>"
        )
    return "".join(parts)


class NotShown(str):
    """A part of a report that could not be built: a page that says why (written as is where
    the part would be a file of its own), and :attr:`text`, the why."""

    text: str

    def __new__(cls, text: str) -> NotShown:
        """The page saying ``text`` (one line: ``"<what> not shown: <reason>"``)."""
        escaped = html.escape(text)
        page = super().__new__(
            cls,
            "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>{escaped}</title></head><body>{not_shown_html(text)}</body></html>",
        )
        page.text = text
        return page


def not_shown_html(text: str) -> str:
    """``text``, why a part of the page is missing, as a paragraph in red."""
    return f"<p class='not-shown'>{html.escape(text)}</p>"


def replay(page: str | None) -> list[tuple[str, str]]:
    """The section of the 3-D replay's own page, framed in this one (``srcdoc``: no second
    file); why it is missing if it is :class:`NotShown`; none without a page."""
    if page is None:
        return []
    if isinstance(page, NotShown):
        return [("3-D replay", not_shown_html(page.text))]
    return [
        (
            "3-D replay",
            "<p>Drag to turn, scroll to zoom; Open Controls, Animations to pause and scrub.</p>"
            f"<iframe class='replay' title='3-D replay' srcdoc=\"{html.escape(page)}\"></iframe>",
        )
    ]


def write_page(path: Path, title: str, sections: Sequence[tuple[str, str]], data: dict) -> Path:
    """Write the page: a heading, then each ``(heading, HTML)`` section, then ``data`` (the
    JSON the page shows) in ``<script type='application/json' id='data'>``.

    Returns:
        ``path``.
    """
    body = f"<h1>{html.escape(title)}</h1>" + "".join(
        (f"<h2>{html.escape(heading)}</h2>" if heading else "") + content
        for heading, content in sections
    )
    # a script's text is not HTML: entities stay as written, so <, > and & go as JSON escapes
    text = strict_json(data).translate({ord(c): f"\\u{ord(c):04x}" for c in "<>&"})
    body += f"<script type='application/json' id='data'>{text}</script>"
    page = (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>{STYLE}</style></head>"
        f"<body>{body}</body></html>"
    )
    path.write_text(page, encoding="utf-8")
    return path
