"""How much the runs of a command may log: a run whose log cannot fit is refused before it starts,
in one line, rather than failing to allocate it (or filling the disk) part way."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

from vdcpin.exceptions import ConfigError

from .help import counted

MEMORY_LIMIT = 4e9
"""Bytes of logs a command holds in memory, at most (its runs together)."""

BYTES_PER_JOINT_TICK = 210
"""Bytes a run logs per joint and logged tick, at most: measured, VDC with the EKF logs 201 on
ur5 and 209 on kinova (6 joints), 204 on paper_2dof (2); the baselines about 70."""


def check_log_size(
    nv: int,
    runs: int,
    duration: float,
    control_dt: float,
    *,
    log_every: int = 1,
    stream: Path | None = None,
    streamable: bool = True,
) -> None:
    """Refuse runs whose logs would exceed :data:`MEMORY_LIMIT`, or when streamed to ``stream``
    the free space of its disk.

    Args:
        nv: Joints of the robot.
        runs: Runs of the command (one per controller).
        duration: Simulated time of each run, s.
        control_dt: Control period, s (a tick).
        log_every: Ticks per logged tick.
        stream: The directory the logs are streamed to; ``None``: held in memory.
        streamable: Whether the command has ``--stream`` and ``--log-every``, to suggest them.

    Raises:
        ConfigError: The logs would not fit (``key`` ``duration``), saying how to make them fit.
    """
    ticks = math.ceil(duration / control_dt / log_every)
    need = runs * ticks * nv * BYTES_PER_JOINT_TICK
    if stream is None:
        if need > MEMORY_LIMIT:
            raise ConfigError(
                f"{duration:g} s of {counted(runs, 'run')} would log {need / 1e9:.3g} GB in "
                f"memory, more than {MEMORY_LIMIT / 1e9:g} GB; pass a shorter --duration"
                + (", --stream or a larger --log-every" if streamable else ""),
                key="duration",
            )
        return
    disk = next(folder for folder in (stream, *stream.parents) if folder.exists())
    free = shutil.disk_usage(disk).free
    if need > free:
        raise ConfigError(
            f"{duration:g} s of {counted(runs, 'run')} would stream {need / 1e9:.3g} GB, and "
            f"{disk} has {free / 1e9:.3g} GB free; pass a shorter --duration or a larger "
            "--log-every",
            key="duration",
        )
