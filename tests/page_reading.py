"""Reading a report page back: its table cells, images, frames and embedded JSON."""

from __future__ import annotations

from html.parser import HTMLParser
from pathlib import Path


class Page(HTMLParser):
    """The page's table cells, images and embedded JSON."""

    def __init__(self) -> None:
        super().__init__()
        self.cells, self.images, self.best, self.json = [], [], 0, ""
        self.frames: list[str] = []  # each iframe's srcdoc
        self.classes: list[str] = []  # each cell's CSS class
        self._in_cell = self._in_json = False

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag in ("td", "th"):
            self._in_cell = True
            self.cells.append("")
            self.best += attrs.get("class") == "best"
            self.classes.append(attrs.get("class") or "")
        elif tag == "img":
            self.images.append(attrs["src"])
        elif tag == "iframe":
            self.frames.append(attrs["srcdoc"])
        elif tag == "script" and attrs.get("id") == "data":
            self._in_json = True

    def handle_endtag(self, tag):
        self._in_cell = self._in_cell and tag not in ("td", "th")
        self._in_json = self._in_json and tag != "script"

    def handle_data(self, data):
        if self._in_cell:
            self.cells[-1] += data
        if self._in_json:
            self.json += data


def read_page(path: Path) -> Page:
    """The page at ``path``, parsed."""
    page = Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page
