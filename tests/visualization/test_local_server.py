"""Tests of the meshcat server: its sockets listen on 127.0.0.1 only, and it serves the viewer."""

from __future__ import annotations

import fcntl
import os
import socket
import struct
import sys
import urllib.request
from pathlib import Path
from urllib.parse import urlsplit

import pytest

from vdcpin.exceptions import ViewerError
from vdcpin.visualization.local_server import (
    LOOPBACK,
    launch_local_server,
    local_visualizer,
    start_local_server,
    stop_local_server,
)

SIOCGIFADDR = 0x8915
"""Linux ioctl reading an interface's IPv4 address."""


@pytest.fixture(scope="module")
def vis():
    with local_visualizer() as visualizer:
        yield visualizer


def web_port(vis) -> int:
    return urlsplit(vis.url()).port


def listening_sockets(pid: int) -> list[tuple[str, str, int]]:
    """``(table, local address, port)`` of every TCP socket of ``pid`` in state LISTEN.

    From ``/proc/<pid>/fd`` (socket inodes) and ``/proc/net/tcp``, ``/proc/net/tcp6``.
    """
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except FileNotFoundError:  # closed since it was listed (the server is running)
            continue
        if target.startswith("socket:["):
            inodes.add(target[len("socket:[") : -1])
    found = []
    for table in ("tcp", "tcp6"):
        for line in Path(f"/proc/net/{table}").read_text().splitlines()[1:]:
            fields = line.split()
            address, port = fields[1].split(":")
            if fields[3] == "0A" and fields[9] in inodes:  # 0A: LISTEN
                found.append((table, address, int(port, 16)))
    return found


def ipv4_of(hex_address: str) -> str:
    """Dotted IPv4 address of a /proc/net/tcp address (little-endian hex)."""
    return socket.inet_ntoa(struct.pack("<I", int(hex_address, 16)))


def non_loopback_ipv4_addresses() -> list[str]:
    """IPv4 addresses of this machine's interfaces other than 127.0.0.0/8."""
    addresses = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        for _, name in socket.if_nameindex():
            request = struct.pack("256s", name.encode()[:15])
            try:
                reply = fcntl.ioctl(probe.fileno(), SIOCGIFADDR, request)
            except OSError:  # no IPv4 address on this interface
                continue
            address = socket.inet_ntoa(reply[20:24])
            if not address.startswith("127."):
                addresses.append(address)
    return addresses


def test_every_listening_socket_of_the_server_is_bound_to_127_0_0_1(vis):
    sockets = listening_sockets(vis.window.server_proc.pid)
    assert [table for table, _, _ in sockets] == ["tcp"] * len(sockets)  # no IPv6 socket
    assert {ipv4_of(address) for _, address, _ in sockets} == {LOOPBACK}
    ports = {port for _, _, port in sockets}
    assert web_port(vis) in ports
    assert urlsplit(vis.window.zmq_url).port in ports


def test_web_port_refuses_connections_on_the_other_addresses(vis):
    addresses = non_loopback_ipv4_addresses()
    if not addresses:
        pytest.skip("this machine has no IPv4 address besides the loopback")
    for address in addresses:
        with pytest.raises(ConnectionRefusedError):
            socket.create_connection((address, web_port(vis)), timeout=2.0).close()


def test_viewer_page_is_served_on_127_0_0_1(vis):
    url = vis.url()
    assert urlsplit(url).hostname == LOOPBACK
    with urllib.request.urlopen(url, timeout=5.0) as page:
        assert page.status == 200
        assert b"MeshCat.Viewer" in page.read()
    with urllib.request.urlopen(url + "main.min.js", timeout=5.0) as script:
        assert script.status == 200


def test_stopping_ends_the_server_process():
    with local_visualizer() as visualizer:
        process = visualizer.window.server_proc
        assert process.poll() is None
    assert process.poll() is not None
    stop_local_server(visualizer)  # a second stop is harmless


def test_a_server_that_cannot_start_is_a_viewer_error(monkeypatch, tmp_path):
    python = tmp_path / "python"
    python.write_text("#!/bin/sh\necho 'no meshcat here' >&2\nexit 3\n")
    python.chmod(0o755)
    monkeypatch.setattr(sys, "executable", str(python))
    with pytest.raises(ViewerError, match="exited with status 3: no meshcat here"):
        start_local_server()


def test_a_server_launched_ahead_is_the_one_connected_to_and_stopped():
    """launch_local_server returns at once (the server starts while a report's runs go);
    local_visualizer then connects to that process, not a new one, and stops it."""
    launch = launch_local_server()
    assert launch.process.poll() is None  # started, not waited for
    with local_visualizer(launch) as visualizer:
        assert visualizer.window.server_proc is launch.process
        assert urllib.request.urlopen(visualizer.url(), timeout=10).status == 200
    assert launch.process.poll() is not None
