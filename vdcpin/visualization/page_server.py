"""One HTML page served on 127.0.0.1, from a thread of this process.

The served replay is the self-contained page of :func:`.playback.replay_html`: its scene is in
the page, so a browser shows the robot as soon as it has loaded the page. meshcat's own served
viewer sends the scene over a websocket after the page loads, and a browser that draws at load
(a headless screenshot) showed the small objects, no robot meshes, the camera not yet framed.
"""

from __future__ import annotations

import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from .local_server import LOOPBACK


def serve_page(page: str) -> str:
    """Serve ``page`` (HTML) at ``/`` on 127.0.0.1, on a free port, until this process ends.

    Returns:
        The page's URL.
    """
    body = page.encode("utf-8")

    class Handler(BaseHTTPRequestHandler):
        def do_GET(self) -> None:  # noqa: N802 (http.server's name)
            if self.path not in ("/", "/index.html"):
                self.send_error(404)
                return
            self.send_response(200)
            self.send_header("Content-Type", "text/html; charset=utf-8")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, format: str, *args) -> None:  # noqa: A002
            """Quiet: the terminal shows the URL, not every request."""

    server = ThreadingHTTPServer((LOOPBACK, 0), Handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    host, port = server.server_address[:2]
    return f"http://{host}:{port}/"
