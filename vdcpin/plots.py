"""Figures of runs: one figure per topic, one curve per controller, units on the axes."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display is needed, none may exist
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .result import Result  # noqa: E402

#: Per-joint signals: name -> (axis label, title).
JOINT_TOPICS = {
    "e": ("link error $q_d - q$ [rad]", "Link tracking error"),
    "u": ("motor torque $u$ [N·m]", "Motor torque"),
    "e_hat": ("estimation error $\\hat q - q$ [rad]", "Link position estimation error"),
}


def plot_joint_signal(
    results: Mapping[str, Result],
    signal: str,
    joint: int,
    path: str | Path,
    *,
    joint_name: str | None = None,
    ylabel: str | None = None,
    title: str | None = None,
    range_from: float = 0.0,
    formats: tuple[str, ...] = ("png",),
) -> list[Path]:
    """Plot one joint's ``signal`` against time for every run that logged it.

    The vertical range leaves out diverged runs, and the samples before ``range_from`` (the
    title then says they may be off the scale).

    Args:
        results: Controller name to its run.
        signal: Logged signal with one column per joint (``e``, ``u``, ``e_hat``, ...).
        joint: Column index.
        path: Output file without extension.
        joint_name: Name shown in the title.
        ylabel: Axis label with its unit; from :data:`JOINT_TOPICS` by default.
        title: Figure title; from :data:`JOINT_TOPICS` by default.
        range_from: Time from which the samples set the vertical range, s.
        formats: File formats (``png``, ``svg``, ...).

    Returns:
        The files written.
    """
    default_label, default_title = JOINT_TOPICS.get(signal, (signal, signal))
    figure, axes = plt.subplots(figsize=(7.0, 3.6), layout="constrained")
    for name, result in results.items():
        if signal in result.signals:
            label = f"{name} (diverged)" if result.diverged else name
            axes.plot(result["t"], result[signal][:, joint], label=label, linewidth=1.0)
    kept = [
        r[signal][r["t"] >= range_from, joint]
        for r in results.values()
        if signal in r.signals and not r.diverged
    ]
    if kept and (range_from > 0.0 or len(kept) < len(results)):  # a diverged run flattens all
        values = np.concatenate(kept)
        low, high = values.min(), values.max()
        margin = 0.1 * (high - low) or 1.0
        axes.set_ylim(low - margin, high + margin)
    axes.set_xlabel("time [s]")
    axes.set_ylabel(ylabel or default_label)
    clipped = f" (t < {range_from:g} s may be off scale)" if range_from > 0.0 else ""
    axes.set_title(f"{title or default_title}, {joint_name or f'joint {joint + 1}'}{clipped}")
    axes.grid(True, alpha=0.3)
    axes.legend()
    return _save(figure, path, formats)


def plot_run_signal(
    results: Mapping[str, Result],
    signal: str,
    path: str | Path,
    *,
    ylabel: str,
    title: str,
    reduce=np.sum,
    formats: tuple[str, ...] = ("png",),
) -> list[Path]:
    """Plot a per-run quantity (a reduction over a signal's columns) against time.

    Args:
        results: Controller name to its run.
        signal: Logged signal (``p_link``, ``theta_hat``, ...).
        path: Output file without extension.
        ylabel: Axis label with its unit.
        title: Figure title.
        reduce: Map from a tick's values to the plotted numbers (all columns flattened).
        formats: File formats.
    """
    figure, axes = plt.subplots(figsize=(7.0, 3.6), layout="constrained")
    for name, result in results.items():
        if signal in result.signals:
            values = result[signal].reshape(len(result["t"]), -1)
            axes.plot(result["t"], reduce(values, axis=1), label=name, linewidth=1.0)
    axes.set_xlabel("time [s]")
    axes.set_ylabel(ylabel)
    axes.set_title(title)
    axes.grid(True, alpha=0.3)
    axes.legend()
    return _save(figure, path, formats)


def _save(figure, path: str | Path, formats: tuple[str, ...]) -> list[Path]:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    written = []
    for extension in formats:
        target = path.with_suffix(f".{extension}")
        figure.savefig(target, dpi=120)
        written.append(target)
    plt.close(figure)
    return written
