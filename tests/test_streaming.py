"""Long runs streamed to disk: the same result as in memory, and memory that stays flat."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
import tracemalloc
from dataclasses import fields

import numpy as np
import pytest
from builders import paper_vdc_ekf_run, with_elasticity

import vdcpin
from vdcpin.baselines import PDGravity
from vdcpin.result import Result
from vdcpin.simulation import simulate
from vdcpin.trajectories import Sinusoid, paper_trajectory
from vdcpin.vdc.controller import VDCController


def paper_run(**options) -> Result:
    return paper_vdc_ekf_run(0.25, **options)


def test_a_streamed_run_is_the_run_in_memory_block_by_block(tmp_path):
    """Blocks of 64 ticks (250 ticks: the last block short): every signal, the info, and the
    files reopened later, equal the run kept in memory."""
    memory = paper_run(power_flows=True)
    streamed = paper_run(power_flows=True, stream=tmp_path / "run", block=64)
    assert set(streamed.signals) == set(memory.signals)
    for name, value in memory.signals.items():
        np.testing.assert_array_equal(streamed[name], value, err_msg=name)
        assert isinstance(streamed[name], np.memmap), name
    reopened = Result.load_stream(tmp_path / "run")
    np.testing.assert_array_equal(reopened["e"], memory["e"])
    assert reopened.info["plant_steps"] == memory.info["plant_steps"]
    with pytest.raises(vdcpin.ConfigError, match="key 'block'"):
        paper_run(stream=tmp_path / "other", block=0)


def test_a_streamed_run_that_diverges_keeps_its_ticks_on_disk(tmp_path):
    robot = vdcpin.load_robot("paper_2dof")
    push = lambda t: np.array([5e5, 0.0])  # noqa: E731
    with pytest.raises(vdcpin.SimulationDiverged) as info:
        simulate(
            robot, VDCController(robot, dt=1e-3), paper_trajectory(), duration=1.0,
            disturbance=push, stream=tmp_path / "run", block=3,
        )  # fmt: skip
    kept = Result.load_stream(tmp_path / "run")
    assert kept.diverged and len(kept["t"]) == len(info.value.signals["t"]) > 3
    soft = with_elasticity(vdcpin.load_robot("paper_2dof", gravity=[0, -9.81, 0]), stiffness=10.0)
    with pytest.raises(vdcpin.SimulationDiverged) as info:  # before the first tick
        simulate(soft, PDGravity(soft, dt=1e-3), paper_trajectory(), duration=0.1,
                 stream=tmp_path / "empty")  # fmt: skip
    assert len(Result.load_stream(tmp_path / "empty")["t"]) == 0


class Idle:
    """A controller block that commands no torque, every 10 ms."""

    dt = 1e-2

    def reset(self) -> None:
        """Nothing to forget."""

    def update(self, t, reference, state) -> np.ndarray:
        return np.zeros(2)


def peak_bytes(duration: float, directory) -> int:
    """Peak of the memory Python and NumPy allocate during a streamed run (after the first
    ones: the compiled kernels and the models are loaded once)."""
    robot = vdcpin.load_robot("paper_2dof")
    controller = Idle()
    tracemalloc.start()
    simulate(robot, controller, paper_trajectory(), duration=duration, stream=directory, block=500)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def test_a_streamed_run_ten_times_longer_needs_no_more_memory(tmp_path):
    """60 s and 600 s at 100 Hz (6,000 and 60,000 ticks) in blocks of 500: the peaks are
    within 10 % (measured 271.2 and 271.2 kB; the 600 s run in memory peaks at 17.8 MB)."""
    peak_bytes(1.0, tmp_path / "warm")
    short, long = peak_bytes(60.0, tmp_path / "short"), peak_bytes(600.0, tmp_path / "long")
    assert long < 1.1 * short, (short, long)
    assert len(Result.load_stream(tmp_path / "long")["t"]) == 60_000


@pytest.mark.parametrize("stream", [False, True])
def test_a_log_of_every_kth_tick_keeps_those_ticks_and_the_metrics_of_every_one(stream, tmp_path):
    """Every 7th tick kept (blocks of 50: 50 is no multiple of 7); the metrics computed as
    the run went equal those of the whole log, and are what compute_metrics gives for it."""
    from vdcpin.metrics import compute_metrics

    full = paper_run()
    where = {"stream": tmp_path / "run"} if stream else {}
    kept = paper_run(log_every=7, block=50, after=0.1, **where)
    assert len(kept["t"]) == 36  # ticks 0, 7, ..., 245 of 250
    for name, value in full.signals.items():
        np.testing.assert_array_equal(kept[name], value[::7], err_msg=name)
    expected, got = compute_metrics(full, after=0.1), compute_metrics(kept, after=0.1)
    for item in fields(got):
        np.testing.assert_allclose(
            getattr(got, item.name), getattr(expected, item.name), rtol=1e-12, err_msg=item.name
        )
    with pytest.raises(vdcpin.ConfigError, match="logged every 7th tick.*after 0.1 s"):
        compute_metrics(kept, after=0.2)
    with pytest.raises(vdcpin.ConfigError, match="key 'log_every'"):
        paper_run(log_every=0)


class StopsAt:
    """A PD-gravity controller interrupted (as by Ctrl-C) at its tick ``tick``."""

    def __init__(self, robot, tick: int) -> None:
        self.inner, self.tick, self.dt = PDGravity(robot, dt=1e-3), tick, 1e-3
        self.seen = 0

    def reset(self) -> None:
        self.inner.reset()
        self.seen = 0

    def update(self, t, reference, state) -> np.ndarray:
        self.seen += 1
        if self.seen > self.tick:
            raise KeyboardInterrupt
        return self.inner.update(t, reference, state)


def test_a_stream_reused_after_an_interrupted_run_holds_the_new_run_only(tmp_path):
    """A run interrupted at tick 150 (blocks of 64), then another run with other settings
    into the same directory: the directory holds the second run, row for row as in memory
    (it used to read the first run's leftover rows)."""
    robot = vdcpin.load_robot("paper_2dof")
    with pytest.raises(KeyboardInterrupt):
        simulate(robot, StopsAt(robot, 150), paper_trajectory(), duration=1.0,
                 stream=tmp_path / "run", block=64)  # fmt: skip
    other = Sinusoid(offset=0.0, amplitude=[0.1, 0.2], frequency=[2.0, 3.0], phase=[0.0, 0.0])
    fresh = lambda **stream: simulate(  # noqa: E731
        robot, PDGravity(robot, dt=1e-3), other, duration=0.1, **stream
    )
    streamed = fresh(stream=tmp_path / "run", block=64)
    memory = fresh()
    reopened = Result.load_stream(tmp_path / "run")
    for name, value in memory.signals.items():
        np.testing.assert_array_equal(streamed[name], value, err_msg=name)
        np.testing.assert_array_equal(reopened[name], value, err_msg=name)
    assert reopened.info["complete"] and reopened.info["duration"] == 0.1
    foreign = tmp_path / "mine"  # no stream's info.json: its files are kept, the run refused
    foreign.mkdir()
    np.save(foreign / "data.npy", np.ones(3))
    with pytest.raises(vdcpin.ConfigError, match=r"mine: holds data.npy, which is no part"):
        fresh(stream=foreign)
    np.testing.assert_array_equal(np.load(foreign / "data.npy"), np.ones(3))


STREAMING = """
import sys
import vdcpin
from vdcpin.baselines import PDGravity
from vdcpin.simulation import simulate
from vdcpin.trajectories import paper_trajectory

robot = vdcpin.load_robot("paper_2dof")
simulate(robot, PDGravity(robot, dt=1e-3), paper_trajectory(), duration=1e4,
         stream=sys.argv[1], block=200)
"""


@pytest.mark.parametrize("how", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "kill"])
def test_a_streamed_run_interrupted_is_readable_up_to_its_last_block(how, tmp_path):
    """A real process streaming a long run, interrupted once it has written a few blocks:
    the directory opens with Result.load_stream, marked incomplete, every signal as long as
    the others and equal to a run in memory of that many ticks (a Ctrl-C also writes the
    rows of the block under way; a kill loses them). It used to hold only raw files."""
    run = tmp_path / "run"
    process = subprocess.Popen([sys.executable, "-c", STREAMING, str(run)], stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if any(run.glob("*")):  # the run has started writing: let it write a few blocks
            time.sleep(1.0)
            break
        time.sleep(0.1)
    process.send_signal(how)
    process.communicate(timeout=60)
    kept = Result.load_stream(run)
    ticks = len(kept["t"])
    assert ticks >= 200 and not kept.info["complete"]
    if how == signal.SIGKILL:
        assert ticks % 200 == 0
    assert {len(value) for value in kept.signals.values()} == {ticks}
    robot = vdcpin.load_robot("paper_2dof")
    memory = simulate(robot, PDGravity(robot, dt=1e-3), paper_trajectory(), duration=ticks * 1e-3)
    for name, value in memory.signals.items():
        np.testing.assert_array_equal(kept[name], value, err_msg=name)
