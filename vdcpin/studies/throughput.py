"""What the Dask path of a sweep costs and gives: ``vdcpin bench sweep``.

The same sweep of ``runs`` runs of ``duration`` s is run in this process, on a local cluster of
one worker and on one of two. What each costs is the **CPU time of every process** it involves
(user + system, read with psutil, which Dask's distributed requires): this process (the client,
the row writing, the in-process sweep, and a ``LocalCluster``'s scheduler and nannies, which
are objects in it), each worker process and anything else the cluster started. Wall time on a
2-core machine shared with other work would hide the client's and the scheduler's share on the
idle core beside a single worker, and charge another program's load to the sweep; CPU time
does neither. Two figures, each with its target, judged on CPU:

- **Per-task overhead**: ``(C1 - C0) / C0``, with ``C0`` the CPU of the in-process sweep and
  ``C1`` that of all processes of the one-worker sweep: what scheduling, serialisation, the round
  trip, the idle event loops and the row written add, as a share of a run (target at most 5 %).
- **Scaling of two workers over one**, CPU-normalised: ``2 C1 / C2``, with ``C2`` the CPU of all
  processes of the two-worker sweep. Each sweep is given as many cores as it has workers; a
  sweep that costs ``C`` core-seconds in all takes at least ``C / k`` s on ``k`` cores, so this is
  the throughput ratio if the cores were the sweep's alone and never idle: 2.0 when a second
  worker adds no cost (target at least 1.7). It does not see a worker waiting for its next task;
  the wall-clock ratio, kept beside it, does (and sees the machine's other load too). It can
  exceed 2: the event loops' idle cost (measured: 1.25 % of a core for a one-worker cluster)
  is per second, and the two-worker sweep is over sooner.

The workers are started and warmed (one run each, so that the compiled kernels are loaded)
before anything is measured: a cluster's start-up is paid once per study, not per task. The
three sweeps are run in turn, ``repeats`` times (a cluster started anew each time); the least
CPU and, separately, the least wall time of each count.
"""

from __future__ import annotations

import functools
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from pathlib import Path

import psutil

from .cluster import dask_client
from .sweep import SweepSpec, run_case, sweep

#: The targets of the two figures: per-task overhead at most 5 % of a run, two workers at least
#: 1.7 times one (CPU-normalised).
OVERHEAD_TARGET = 0.05
SPEEDUP_TARGET = 1.7


def cluster_processes(client) -> dict[str, tuple[int, ...]]:
    """The PIDs of every process a local ``client`` uses, by role, each PID in one role only.

    Roles, in the order a PID is claimed: ``client`` (this process), ``scheduler``,
    ``workers``, ``nannies``, ``others`` (any other process started under this one: a
    multiprocessing helper). A ``LocalCluster``'s scheduler and nannies are objects in this
    process, so their roles are empty and their CPU is the client's. All must be on this
    machine, where their CPU can be read.
    """
    me = os.getpid()
    roles = {
        "client": [me],
        "scheduler": [client.run_on_scheduler(os.getpid)],
        "workers": sorted(client.run(os.getpid).values()),
        "nannies": sorted(client.run(os.getpid, nanny=True).values()),
        "others": sorted(child.pid for child in psutil.Process().children(recursive=True)),
    }
    claimed: set[int] = set()
    processes = {}
    for role, pids in roles.items():
        processes[role] = tuple(pid for pid in dict.fromkeys(pids) if pid not in claimed)
        claimed.update(pids)
    return processes


def cpu_seconds(pids: tuple[int, ...]) -> float:
    """User + system CPU time so far of the processes ``pids``, s (their children excluded)."""
    total = 0.0
    for pid in pids:
        times = psutil.Process(pid).cpu_times()
        total += times.user + times.system
    return total


def measure(
    run: Callable[[], object], processes: Mapping[str, tuple[int, ...]]
) -> tuple[float, dict[str, float]]:
    """Wall time of ``run()``, s, and the CPU time each role of ``processes`` spent in it, s."""
    before = {role: cpu_seconds(pids) for role, pids in processes.items()}
    started = time.perf_counter()
    run()
    wall = time.perf_counter() - started
    return wall, {role: cpu_seconds(pids) - before[role] for role, pids in processes.items()}


@dataclass(frozen=True)
class SweepThroughput:
    """The figures of :func:`bench_sweep`.

    Attributes:
        robot: Robot of the runs.
        controller: Controller of the runs.
        duration: Simulated time of a run, s.
        runs: Runs per sweep.
        repeats: Times each sweep was run.
        in_process_cpu_s: CPU time of the sweep in this process, s (least of the repeats).
        one_worker_cpu_s: CPU time of every process of the sweep on one local worker, s.
        two_workers_cpu_s: On two, s.
        one_worker_cpu_by_role: ``one_worker_cpu_s`` by role of :func:`cluster_processes`, s.
        two_workers_cpu_by_role: ``two_workers_cpu_s`` by role, s.
        in_process_wall_s: Wall time of the sweep in this process, s (least of the repeats).
        one_worker_wall_s: On one local worker, s.
        two_workers_wall_s: On two, s.
    """

    robot: str
    controller: str
    duration: float
    runs: int
    repeats: int
    in_process_cpu_s: float
    one_worker_cpu_s: float
    two_workers_cpu_s: float
    one_worker_cpu_by_role: dict[str, float]
    two_workers_cpu_by_role: dict[str, float]
    in_process_wall_s: float
    one_worker_wall_s: float
    two_workers_wall_s: float

    @property
    def overhead_share(self) -> float:
        """Per-task overhead of the Dask path on CPU, ``(C1 - C0) / C0``, a share of a run."""
        return (self.one_worker_cpu_s - self.in_process_cpu_s) / self.in_process_cpu_s

    @property
    def speedup(self) -> float:
        """Two workers over one, CPU-normalised: ``2 C1 / C2``."""
        return 2 * self.one_worker_cpu_s / self.two_workers_cpu_s

    @property
    def wall_overhead_share(self) -> float:
        """The overhead on wall clock, ``(W1 - W0) / W0``."""
        return (self.one_worker_wall_s - self.in_process_wall_s) / self.in_process_wall_s

    @property
    def wall_speedup(self) -> float:
        """Two workers over one on wall clock, ``W1 / W2``."""
        return self.one_worker_wall_s / self.two_workers_wall_s

    def to_dict(self) -> dict:
        """Every figure, the derived ones and whether each target is met, for JSON."""
        return {
            **asdict(self),
            "overhead_share": self.overhead_share,
            "overhead_target": OVERHEAD_TARGET,
            "overhead_met": self.overhead_share <= OVERHEAD_TARGET,
            "speedup": self.speedup,
            "speedup_target": SPEEDUP_TARGET,
            "speedup_met": self.speedup >= SPEEDUP_TARGET,
            "wall_overhead_share": self.wall_overhead_share,
            "wall_speedup": self.wall_speedup,
        }

    def text(self) -> str:
        """Five lines for the terminal."""

        def roles(cpu: dict[str, float]) -> str:
            return ", ".join(f"{role} {seconds:.2f}" for role, seconds in cpu.items() if seconds)

        def met(ok: bool) -> str:
            return "met" if ok else "NOT met"

        return (
            f"sweep of {self.runs} runs, {self.robot} {self.controller}, {self.duration:g} s"
            f" each, least of {self.repeats}:\n"
            f"CPU of every process: in process {self.in_process_cpu_s:.2f} s,"
            f" 1 worker {self.one_worker_cpu_s:.2f} s ({roles(self.one_worker_cpu_by_role)}),"
            f" 2 workers {self.two_workers_cpu_s:.2f} s"
            f" ({roles(self.two_workers_cpu_by_role)})\n"
            f"wall clock: in process {self.in_process_wall_s:.2f} s,"
            f" 1 worker {self.one_worker_wall_s:.2f} s,"
            f" 2 workers {self.two_workers_wall_s:.2f} s\n"
            f"per-task overhead of the Dask path (CPU): {100 * self.overhead_share:.1f} % of a"
            f" run, target <= {100 * OVERHEAD_TARGET:g} %:"
            f" {met(self.overhead_share <= OVERHEAD_TARGET)}"
            f" (wall clock {100 * self.wall_overhead_share:.1f} %)\n"
            f"throughput of 2 workers over 1 (CPU-normalised, 2 C1 / C2): {self.speedup:.2f}x,"
            f" target >= {SPEEDUP_TARGET:g}x: {met(self.speedup >= SPEEDUP_TARGET)}"
            f" (wall clock {self.wall_speedup:.2f}x)"
        )


def bench_sweep(
    robot: str = "ur5",
    controller: str = "vdc-ekf",
    *,
    runs: int = 40,
    duration: float = 3.0,
    repeats: int = 3,
) -> SweepThroughput:
    """Measure the same sweep in this process, on one local worker and on two (least CPU and
    least wall time of ``repeats`` each)."""
    spec = SweepSpec.parse(
        {"robots": [robot], "controllers": [controller], "cases": runs, "duration": duration}
    )
    run_case(spec, 0, 0, 0)  # this process warm
    scratch = Path(tempfile.mkdtemp(prefix="vdcpin-bench-"))
    measured: dict[int, list[tuple[float, dict[str, float]]]] = {0: [], 1: [], 2: []}

    def timed(workers: int, processes: Mapping[str, tuple[int, ...]], client=None) -> None:
        shutil.rmtree(scratch / "rows", ignore_errors=True)  # every run done again
        run = functools.partial(sweep, spec, scratch, client=client, progress=False)
        measured[workers].append(measure(run, processes))

    try:
        # the three sweeps in turn, each repeat: the machine's load drifts over minutes
        for _ in range(repeats):
            timed(0, {"client": (os.getpid(),)})
            for workers in (1, 2):
                with dask_client(workers=workers) as client:
                    warm = [client.submit(run_case, spec, 0, 0, 0, pure=False) for _ in range(2)]
                    client.gather(warm)  # the kernels loaded (a task each, on two workers)
                    timed(workers, cluster_processes(client), client)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    wall = {workers: min(seconds for seconds, _ in runs) for workers, runs in measured.items()}
    cpu = {
        workers: min((by_role for _, by_role in runs), key=lambda by: sum(by.values()))
        for workers, runs in measured.items()
    }
    return SweepThroughput(
        robot,
        controller,
        duration,
        runs,
        repeats,
        sum(cpu[0].values()),
        sum(cpu[1].values()),
        sum(cpu[2].values()),
        cpu[1],
        cpu[2],
        wall[0],
        wall[1],
        wall[2],
    )
