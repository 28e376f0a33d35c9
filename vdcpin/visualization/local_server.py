"""meshcat's server with its web port bound to 127.0.0.1 only.

``meshcat.servers.zmqserver`` binds its ZeroMQ socket to 127.0.0.1 but calls tornado's
``Application.listen(port)`` without an address, which listens on every interface. Run as
``python -m vdcpin.visualization.local_server``, this module makes ``listen`` default to
127.0.0.1 and then runs meshcat's ``main()``. Started by
:func:`start_local_server`, it also stops when the Python process that started it ends, even
killed.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import io
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import IO

import meshcat
import tornado.ioloop
import tornado.web
from meshcat.servers import zmqserver

from ..exceptions import ViewerError

LOOPBACK = "127.0.0.1"

PARENT_ENV = "VDCPIN_MESHCAT_PARENT"
"""Environment variable holding the pid of the process whose end stops the server."""

PARENT_CHECK_MS = 500
"""Interval between two checks that the parent is alive, ms."""


def _loopback_listen(listen: Callable) -> Callable:
    """``Application.listen`` with ``address`` defaulting to :data:`LOOPBACK`."""

    @functools.wraps(listen)
    def listen_on_loopback(self, port: int, address: str = LOOPBACK, **kwargs):
        return listen(self, port, address=address, **kwargs)

    return listen_on_loopback


def _stop_when_orphaned(parent: int) -> None:
    """Stop the event loop once this process's parent is no longer ``parent``."""

    def check() -> None:
        if os.getppid() != parent:
            tornado.ioloop.IOLoop.current().stop()

    tornado.ioloop.PeriodicCallback(check, PARENT_CHECK_MS).start()


def main() -> None:
    """Run meshcat's ZeroMQ/web server, its web port on 127.0.0.1 only."""
    tornado.web.Application.listen = _loopback_listen(tornado.web.Application.listen)
    if PARENT_ENV in os.environ:
        _stop_when_orphaned(int(os.environ[PARENT_ENV]))
    zmqserver.main()


def _stop(process: subprocess.Popen) -> None:
    """Kill the server ``process`` and reap it (no-op if it has ended)."""
    if process.poll() is None:
        process.kill()
    process.wait()


@dataclass(frozen=True)
class ServerLaunch:
    """A meshcat server process started by :func:`launch_local_server`, not yet connected.

    Attributes:
        process: The server process.
        stderr: Its standard error, kept for the message if it fails.
    """

    process: subprocess.Popen
    stderr: IO[bytes]


def launch_local_server() -> ServerLaunch:
    """Start this module as a subprocess, without waiting for it: a caller with work to do
    meanwhile (the runs of a report) hides the second or so the server takes to start. It is
    killed at interpreter exit, or by :func:`stop_local_server` once connected."""
    stderr = tempfile.TemporaryFile()
    process = subprocess.Popen(
        [sys.executable, "-u", "-m", __name__],
        stdout=subprocess.PIPE,
        stderr=stderr,
        start_new_session=True,
        env={**os.environ, PARENT_ENV: str(os.getpid())},
    )
    atexit.register(_stop, process)
    return ServerLaunch(process, stderr)


def start_local_server(launch: ServerLaunch | None = None) -> meshcat.Visualizer:
    """Connect a meshcat visualizer to the server ``launch`` started, or to one started now.

    Like ``meshcat.servers.zmqserver.start_zmq_server_as_subprocess``: reads the server's
    ``zmq_url=`` and ``web_url=`` lines and kills the server at interpreter exit (or earlier,
    with :func:`stop_local_server`).

    Returns:
        The visualizer; ``vis.url()`` is the page on 127.0.0.1, ``vis.window.server_proc`` the
        server process.
    """
    launch = launch or launch_local_server()
    process, stderr = launch.process, launch.stderr
    with stderr:
        urls = {}
        while len(urls) < 2:
            line = process.stdout.readline().decode("utf-8").strip()
            if not line:
                _stop(process)
                stderr.seek(0)
                message = stderr.read().decode("utf-8", "replace").strip().splitlines()
                raise ViewerError(
                    f"the meshcat server exited with status {process.returncode}"
                    + (f": {message[-1]}" if message else "")
                )
            key, _, value = line.partition("=")
            if key in ("zmq_url", "web_url"):
                urls[key] = value
    with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL on connection
        vis = meshcat.Visualizer(zmq_url=urls["zmq_url"])
    vis.window.server_proc = process
    return vis


def stop_local_server(vis: meshcat.Visualizer) -> None:
    """Stop the server started by :func:`start_local_server` for ``vis``."""
    vis.window.zmq_socket.close(linger=0)
    _stop(vis.window.server_proc)


@contextlib.contextmanager
def local_visualizer(launch: ServerLaunch | None = None) -> Iterator[meshcat.Visualizer]:
    """:func:`start_local_server` (on the server ``launch`` started, if given), stopped when
    the block ends."""
    vis = start_local_server(launch)
    try:
        yield vis
    finally:
        stop_local_server(vis)


if __name__ == "__main__":
    main()
