"""``vdcpin bench sweep``: the CPU of every process, charged to the process that spent it."""

from __future__ import annotations

import json
import os
import time

import pytest

from vdcpin.apps.cli import main
from vdcpin.studies.cluster import dask_client
from vdcpin.studies.sweep import SweepSpec, run_case
from vdcpin.studies.throughput import SweepThroughput, cluster_processes, cpu_seconds, measure

BUSY = 0.5  # s of CPU the task spends


def _spinner():
    """A function that spins until this thread's own CPU clock has advanced ``seconds`` and
    returns that, s: made here, not at module level, so that Dask sends it by value (a worker
    cannot import this module: tests/ is not installed)."""

    def spin(seconds: float) -> float:
        start = time.thread_time()
        while time.thread_time() - start < seconds:
            pass
        return time.thread_time() - start

    return spin


busy = _spinner()


def test_a_busy_task_is_charged_to_the_worker_that_ran_it_and_no_process_twice():
    with dask_client(workers=2) as client:
        processes = cluster_processes(client)
        pids = [pid for role in processes.values() for pid in role]
        assert len(pids) == len(set(pids))  # each process counted once
        assert processes["client"] == (os.getpid(),)
        assert len(processes["workers"]) == 2 and os.getpid() not in processes["workers"]
        address, pid = next(iter(client.run(os.getpid).items()))
        other = next(p for p in processes["workers"] if p != pid)
        client.run(busy, 0.0)  # every worker warmed, before the clock
        before = cpu_seconds((pid,)), cpu_seconds((other,))
        _, by_role = measure(
            lambda: client.submit(busy, BUSY, workers=[address], pure=False).result(), processes
        )
        ran, idle = cpu_seconds((pid,)) - before[0], cpu_seconds((other,)) - before[1]
    # the spin, plus the worker's event loop (2 % of a core measured) over about 0.6 s; the
    # process's CPU is counted in 10 ms clock ticks (0.4999999 s measured once for the spin)
    assert BUSY - 0.01 <= ran <= 1.2 * BUSY
    assert idle < 0.1 * BUSY and by_role["client"] < 0.2 * BUSY  # waited, not spun
    assert by_role["workers"] == pytest.approx(ran + idle, abs=0.03)  # 10 ms clock ticks


def test_the_targets_are_judged_on_cpu_and_printed_with_whether_each_is_met():
    def figures(one: float, two: float) -> SweepThroughput:
        return SweepThroughput("ur5", "vdc-ekf", 3.0, 40, 3, 10.0, one, two, {}, {}, 5, 5.1, 3)

    good = figures(10.4, 12.0)  # overhead 4 %, 2 x 10.4 / 12 = 1.73x
    assert "4.0 % of a run, target <= 5 %: met" in good.text()
    assert "1.73x, target >= 1.7x: met" in good.text()
    assert "(wall clock 2.0 %)" in good.text() and "(wall clock 1.70x)" in good.text()
    bad = figures(11.0, 13.2)  # 10 %, 1.67x
    assert "10.0 % of a run, target <= 5 %: NOT met" in bad.text()
    assert "1.67x, target >= 1.7x: NOT met" in bad.text()
    assert (good.to_dict()["overhead_met"], good.to_dict()["speedup_met"]) == (True, True)
    assert (bad.to_dict()["overhead_met"], bad.to_dict()["speedup_met"]) == (False, False)


def test_the_command_counts_the_runs_cpu_in_the_workers_and_writes_its_figures(tmp_path, capsys):
    runs, duration = 4, 0.3
    spec = SweepSpec.parse(
        {"robots": ["ur5"], "controllers": ["vdc-ekf"], "cases": runs, "duration": duration}
    )
    run_case(spec, 0, 0, 0)  # warm
    started = time.process_time()
    for case in range(runs):
        run_case(spec, 0, 0, case)
    alone = time.process_time() - started  # the runs' own CPU, measured here
    path = tmp_path / "bench.json"
    argv = ["bench", "sweep", "--sweep-runs", str(runs), "--sweep-duration", str(duration)]
    assert main([*argv, "--sweep-repeats", "1", "--json", str(path)]) == 0
    out = capsys.readouterr().out
    sweep = json.loads(path.read_text())["sweep"]
    assert (sweep["runs"], sweep["duration"], sweep["repeats"]) == (runs, duration, 1)
    for workers, count in (("one_worker", 1), ("two_workers", 2)):
        cpu = sweep[f"{workers}_cpu_by_role"]
        assert sweep[f"{workers}_cpu_s"] == pytest.approx(sum(cpu.values()))
        # the runs were done there, and counted: each process's CPU is read in 10 ms clock
        # ticks, so up to one short per worker (0.150 s against 0.161 once, of 0.2 s of runs)
        assert cpu["workers"] >= 0.8 * alone - 0.01 * count
    assert sweep["in_process_cpu_s"] >= 0.8 * alone - 0.01
    assert sweep["overhead_share"] == pytest.approx(
        sweep["one_worker_cpu_s"] / sweep["in_process_cpu_s"] - 1
    )
    assert sweep["speedup"] == pytest.approx(
        2 * sweep["one_worker_cpu_s"] / sweep["two_workers_cpu_s"]
    )
    assert f"{100 * sweep['overhead_share']:.1f} % of a run, target <= 5 %" in out
    assert f"{sweep['speedup']:.2f}x, target >= 1.7x" in out


def test_an_idle_local_cluster_costs_little_cpu():
    with dask_client(workers=1) as client:
        processes = cluster_processes(client)
        client.run(busy, 0.0)  # started and answering
        wall, by_role = measure(lambda: time.sleep(4.0), processes)
    # 1.25-1.5 % of a core measured with LOCAL_CLUSTER_CONFIG, 7 % with Dask's defaults
    assert sum(by_role.values()) <= 0.0225 * wall
