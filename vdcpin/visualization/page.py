"""The replay as one self-contained page: meshcat's viewer, its scene applied in order, a legend
and the time of the frame shown.

meshcat's static export fetches each of its commands from a data URL and applies them as the
fetches end, so a small animation can be applied before the large object it moves exists (and
three.js then moves the wrong object). Here the commands are decoded and applied one after
another, in the order meshcat wrote them.
"""

from __future__ import annotations

import html
import json
import re

from ..exceptions import VdcpinError

COMMAND = re.compile(
    r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]*)"\)\s*'
    r"\.then\(res => res\.arrayBuffer\(\)\)\s*"
    r"\.then\(buffer => viewer\.handle_command_bytearray\(new Uint8Array\(buffer\)\)\);"
)
"""One command of meshcat's static export; group 1 is the command, msgpack in base64."""

STYLE = """
#vdcpin-hud { position: fixed; left: 0.8em; top: 0.8em; padding: 0.5em 0.8em;
  background: rgba(255, 255, 255, 0.85); border-radius: 0.4em; color: #222;
  font: 14px system-ui, sans-serif; pointer-events: none; }
#vdcpin-time { font-size: 20px; font-weight: bold; font-variant-numeric: tabular-nums; }
#vdcpin-hud ul { list-style: none; margin: 0.4em 0 0; padding: 0; }
#vdcpin-hud li { margin: 0.15em 0; }
#vdcpin-hud .swatch { display: inline-block; width: 1.6em; height: 0.8em; margin-right: 0.4em;
  vertical-align: middle; border-radius: 0.2em; }
#vdcpin-hud .line { height: 0.2em; }
"""

TICK = """
(function tick() {
  const actions = viewer.animator.actions, shown = document.getElementById("vdcpin-time");
  if (actions.length > 0 && shown !== null) {  // the legend comes after this script
    shown.textContent = "t = " + (START + actions[0].time).toFixed(2) + " s";
  }
  requestAnimationFrame(tick);
})();
"""
"""Shows the time of the animation's frame, s, as each frame is drawn."""


def _css(rgba: tuple[float, ...]) -> str:
    red, green, blue = (round(255 * c) for c in rgba[:3])
    return f"rgba({red}, {green}, {blue}, {max(rgba[3], 0.45):.2f})"  # a ghost stays visible


def legend(entries: list[tuple[str, tuple[float, ...], bool]]) -> str:
    """The legend's items: text, colour (RGBA in [0, 1]) and whether it is a line."""
    items = "".join(
        f"<li><span class='swatch{' line' if line else ''}' style='background: {_css(rgba)}'>"
        f"</span>{html.escape(text)}</li>"
        for text, rgba, line in entries
    )
    return f"<ul>{items}</ul>"


def replay_page(static_html: str, *, title: str, legend_html: str, start: float) -> str:
    """meshcat's static export with its commands applied in order, and the legend and time.

    Args:
        static_html: What ``meshcat.Visualizer.static_html`` returned.
        title: The page's title.
        legend_html: The legend, from :func:`legend` (and any other HTML to show with it).
        start: Run time of the animation's first frame, s.

    Raises:
        VdcpinError: The export holds no command in the form meshcat 0.3 writes them.
    """
    commands = COMMAND.findall(static_html)
    if not commands:
        raise VdcpinError("meshcat's static export holds no command this version can read")
    loader = (
        f"for (const command of {json.dumps(commands)}) "
        "viewer.handle_command_bytearray(Uint8Array.from(atob(command), c => c.charCodeAt(0)));"
        f"const START = {start!r};{TICK}"
    )
    first = [True]

    def replace(_: re.Match) -> str:  # the loader where the first command was, nothing after
        was_first, first[0] = first[0], False
        return loader if was_first else ""

    page = COMMAND.sub(replace, static_html)
    hud = (
        f"<style>{STYLE}</style><div id='vdcpin-hud'><div id='vdcpin-time'>t = {start:.2f} s"
        f"</div>{legend_html}</div>"
    )
    page = page.replace("<title>MeshCat</title>", f"<title>{html.escape(title)}</title>", 1)
    return page.replace("</body>", f"{hud}</body>", 1)
