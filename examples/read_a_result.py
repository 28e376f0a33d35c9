#!/usr/bin/env python3
"""A run saved, read back and plotted: every logged signal is an array, time first."""

import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # a file, no display
import matplotlib.pyplot as plt  # noqa: E402

import vdcpin  # noqa: E402
from vdcpin.trajectories import paper_trajectory  # noqa: E402

robot = vdcpin.load_robot("paper_2dof")
result = vdcpin.simulate(
    robot, vdcpin.VDCController(robot, dt=1e-3), paper_trajectory(), duration=2.0
)
out = Path(tempfile.mkdtemp())
path = result.save(out / "run.npz")

run = vdcpin.Result.load(path)
print(f"signals: {sorted(run.signals)}")
figure, axes = plt.subplots(2, 1, sharex=True)
axes[0].plot(run["t"], run["e"] * 1e3)
axes[0].set_ylabel("link error [1e-3 rad]")
axes[1].plot(run["t"], run["u"])
axes[1].set_ylabel("motor torque [N·m]")
axes[1].set_xlabel("t [s]")
figure.savefig(out / "run.png")
print(f"wrote {out / 'run.png'}")
