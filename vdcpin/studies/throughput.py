"""What the Dask path of a sweep costs and gives: ``vdcpin bench sweep``.

Two figures, each a ratio of runs timed in the same process on the same machine:

- **Per-task overhead**: a sweep of ``runs`` runs of ``duration`` s on one local worker
  against the same sweep in this process (scheduling, serialisation, the round trip and the
  row written are the difference), as a share of one run.
- **Scaling**: the same sweep of ``runs`` runs on two local workers against one, as a
  throughput ratio (the machine's cores bound it: 2.0 at best on two).

The workers are started and warmed (one run each, so that the compiled kernels are loaded)
before the clock starts: a cluster's start-up is paid once per study, not per task. Each sweep
is timed ``repeats`` times and the fastest counts (this machine's noise is several percent).
"""

from __future__ import annotations

import shutil
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from .cluster import dask_client
from .sweep import SweepSpec, run_case, sweep


@dataclass(frozen=True)
class SweepThroughput:
    """The figures of :func:`bench_sweep`.

    Attributes:
        robot: Robot of the runs.
        controller: Controller of the runs.
        duration: Simulated time of a run, s.
        runs: Runs per sweep.
        in_process_s: Wall time of the sweep in this process, s.
        one_worker_s: On one local worker, s.
        two_workers_s: On two, s.
        overhead_share: ``(one_worker_s - in_process_s) / in_process_s``, per task over a run.
        speedup: ``one_worker_s / two_workers_s``.
    """

    robot: str
    controller: str
    duration: float
    runs: int
    in_process_s: float
    one_worker_s: float
    two_workers_s: float
    overhead_share: float
    speedup: float

    def to_dict(self) -> dict:
        """Every figure, for JSON."""
        return asdict(self)

    def text(self) -> str:
        """Three lines for the terminal."""
        return (
            f"sweep of {self.runs} runs, {self.robot} {self.controller}, {self.duration:g} s each:"
            f" in process {self.in_process_s:.2f} s, 1 worker {self.one_worker_s:.2f} s,"
            f" 2 workers {self.two_workers_s:.2f} s\n"
            f"per-task overhead of the Dask path: {100 * self.overhead_share:.1f} % of a run\n"
            f"throughput of 2 workers over 1: {self.speedup:.2f}x"
        )


def bench_sweep(
    robot: str = "ur5",
    controller: str = "vdc-ekf",
    *,
    runs: int = 40,
    duration: float = 1.0,
    repeats: int = 3,
) -> SweepThroughput:
    """Time the same sweep in this process, on one local worker and on two (fastest of
    ``repeats`` each)."""
    spec = SweepSpec.parse(
        {"robots": [robot], "controllers": [controller], "cases": runs, "duration": duration}
    )
    run_case(spec, 0, 0, 0)  # this process warm
    times = {}
    scratch = Path(tempfile.mkdtemp(prefix="vdcpin-bench-"))

    def fastest(client=None) -> float:
        best = float("inf")
        for _ in range(repeats):
            shutil.rmtree(scratch / "rows", ignore_errors=True)  # every run done again
            started = time.perf_counter()
            sweep(spec, scratch, client=client, progress=False)
            best = min(best, time.perf_counter() - started)
        return best

    try:
        times[0] = fastest()
        for workers in (1, 2):
            with dask_client(workers=workers) as client:
                warm = [client.submit(run_case, spec, 0, 0, 0, pure=False) for _ in range(2)]
                client.gather(warm)  # the kernels loaded (a task each, on two workers)
                times[workers] = fastest(client)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return SweepThroughput(
        robot,
        controller,
        duration,
        runs,
        times[0],
        times[1],
        times[2],
        (times[1] - times[0]) / times[0],
        times[1] / times[2],
    )
