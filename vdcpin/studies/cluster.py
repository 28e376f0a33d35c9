"""Where a study's runs go: Dask distributed, on this machine or on an existing cluster.

With no address, a ``LocalCluster`` of one single-threaded worker process per core (or
``workers``; their profiler off, their periodic work less often), started and stopped with the
study; with ``tcp://host:port``, the scheduler of a cluster started with the ordinary
``dask scheduler`` and ``dask worker`` commands (each worker with vdcpin installed). Runs are
tasks (``client.submit``); results come back as they finish.

Dask's scheduler has no authentication and its workers and client unpickle what they are sent:
use a cluster on a trusted network only.
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from urllib.parse import urlsplit

import dask
from distributed import WorkerPlugin

from ..exceptions import ConfigError

#: The GIL switch interval of a study's workers, s. A run holds the GIL (Python and compiled
#: kernels); at Python's default 5 ms the worker's event-loop thread takes it back that often,
#: which cost a 1 s ur5 run 8-10 % (measured); at 50 ms the worker still answers heartbeats.
SWITCH_INTERVAL = 0.05

#: Dask settings of a study's local cluster. The workers' statistical profiler samples every
#: thread every 10 ms, GIL and all: off. The event loops' periodic work (the 20 ms tick that
#: watches for a blocked loop, the 0.5 s system monitor for a dashboard, the nanny's 0.1 s
#: memory check) cost an idle cluster of one worker 7 % of a core (measured: 4.5 % in this
#: process, 2.5 % in the worker); at 1 s, 5 s and 1 s it costs 1.25 %.
LOCAL_CLUSTER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}


class LongerGILTurns(WorkerPlugin):
    """Sets :data:`SWITCH_INTERVAL` on every worker, those that join later included."""

    name = "vdcpin-switch-interval"

    def setup(self, worker) -> None:
        sys.setswitchinterval(SWITCH_INTERVAL)


def scheduler_address(address: str) -> str:
    """``address`` if it is a scheduler's ``tcp://host:port``.

    Raises:
        ConfigError: Any other address (key ``scheduler``): another scheme (``tls://`` needs
            certificates a study does not set up), no host, no port.
    """
    parts = urlsplit(address)
    try:
        port = parts.port
    except ValueError:  # not a number, or out of range
        port = None
    if parts.scheme != "tcp" or not parts.hostname or port is None or parts.path:
        raise ConfigError(
            f"must be a Dask scheduler's address, tcp://host:port, got {address!r}",
            key="scheduler",
        )
    return address


@contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None) -> Iterator:
    """A ``distributed.Client``: to ``scheduler`` if given, else to a new ``LocalCluster``.

    Args:
        scheduler: Address of a running scheduler (``tcp://host:port``).
        workers: Worker processes of the local cluster; by default one per core.

    Raises:
        ConfigError: ``workers`` below 1, or a scheduler address that is not ``tcp://host:port``
            or cannot be reached (key ``scheduler``).
    """
    from distributed import Client, LocalCluster

    if workers is not None and workers < 1:
        raise ConfigError(f"must be at least 1, got {workers}", key="workers")
    if scheduler is not None:
        try:
            client = Client(scheduler_address(scheduler), timeout="10s")
        except (OSError, TimeoutError) as error:
            raise ConfigError(
                f"cannot reach the Dask scheduler at {scheduler}: {error}", key="scheduler"
            ) from error
        client.register_plugin(LongerGILTurns())
        try:
            yield client
        finally:
            client.close()
        return
    with dask.config.set(LOCAL_CLUSTER_CONFIG):
        cluster = LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,  # the runs are CPU-bound: one process per core
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
    client = Client(cluster)
    client.register_plugin(LongerGILTurns())
    try:
        yield client
    finally:
        client.close()
        cluster.close()
