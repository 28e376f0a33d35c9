"""Figures of runs: one figure per topic, one curve per controller, units on the axes."""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display is needed, none may exist
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .failures import not_shown  # noqa: E402
from .result import Result  # noqa: E402

MAX_PANELS = 12
"""Largest number of panels of one figure: the first joints (or links), the others only in
the report's per-joint table (a 200-link chain drawn whole took over 6 min)."""


@dataclass(frozen=True)
class Topic:
    """A logged signal shown as one figure, one panel per column.

    Attributes:
        signal: Name of the logged signal.
        title: Figure title.
        ylabel: Axis label with its unit.
        index: Index into each tick's value before the panels are taken (``theta_hat`` is
            ``(n, 10)``: ``(slice(None), 0)`` gives the masses), or ``None``.
    """

    signal: str
    title: str
    ylabel: str
    index: tuple | None = None

    def series(self, result: Result) -> np.ndarray:
        """The panels' data of a run, shape ``(ticks, panels)``."""
        values = result[self.signal]
        if self.index is not None:
            values = values[(slice(None), *self.index)]
        return values.reshape(len(result["t"]), int(np.prod(values.shape[1:])))


TOPICS = {
    "e": Topic("e", "Link tracking error", "$q_d - q$ [rad]"),
    "u": Topic("u", "Motor torque", "$u$ [N·m]"),
    "e_hat": Topic("e_hat", "Link position estimation error", "$\\hat q - q$ [rad]"),
    "theta_hat": Topic("theta_hat", "Estimated link mass", "$\\hat m$ [kg]", (slice(None), 0)),
    "p_link": Topic("p_link", "Net virtual power flow of each link", "$p$ [W]"),
}


def value_range(curves: Sequence[np.ndarray]) -> tuple[float, float] | None:
    """A vertical range that holds the finite values of ``curves``, with a 10 % margin (1 if
    they are all equal); ``None`` without any finite value."""
    values = np.concatenate([np.ravel(curve) for curve in curves] or [[]])
    values = values[np.isfinite(values)]
    if len(values) == 0:
        return None
    low, high = float(values.min()), float(values.max())
    margin = 0.1 * (high - low) or 1.0
    return low - margin, high + margin


def _draw(
    axes,
    results: Mapping[str, Result],
    topic: Topic,
    column: int,
    range_from: float,
    until: float = math.inf,
):
    kept = []
    for name, result in results.items():
        if topic.signal not in result.signals:
            continue
        t = result["t"]
        shown = t <= until
        values = topic.series(result)[shown, column]
        label = f"{name} (diverged)" if result.diverged else name
        axes.plot(t[shown], values, label=label, linewidth=1.0)
        if not result.diverged:
            kept.append(values[t[shown] >= range_from])
    drawn = sum(topic.signal in r.signals for r in results.values())
    if kept and (range_from > 0.0 or len(kept) < drawn):  # a diverged run flattens all others
        limits = value_range(kept)
        if limits is not None:
            axes.set_ylim(*limits)
    axes.set_ylabel(topic.ylabel)
    axes.grid(True, alpha=0.3)


def _save(figure, path: str | Path, formats: Sequence[str]) -> list[Path]:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    written = []
    for extension in formats:
        target = path.with_suffix(f".{extension}")
        figure.savefig(target, dpi=120)
        written.append(target)
    plt.close(figure)
    return written


def _off_scale(range_from: float) -> str:
    return f" (t < {range_from:g} s may be off scale)" if range_from > 0.0 else ""


def plot_joint_signal(
    results: Mapping[str, Result],
    signal: str,
    joint: int,
    path: str | Path,
    *,
    range_from: float = 0.0,
    until: float = math.inf,
    formats: Sequence[str] = ("png",),
) -> list[Path]:
    """One joint's ``signal`` of :data:`TOPICS` against time up to ``until``, one curve per
    run.

    The vertical range leaves out diverged runs and the samples before ``range_from`` (the
    title then says they may be off the scale).

    Args:
        results: Controller name to its run.
        signal: A key of :data:`TOPICS`.
        joint: Column index.
        path: Output file without extension.
        range_from: Time from which the samples set the vertical range, s.
        until: The last time shown, s (the title says so when a run goes on); the whole run
            by default.
        formats: File formats (``png``, ``svg``, ...).

    Returns:
        The files written.
    """
    topic = TOPICS[signal]
    figure, axes = plt.subplots(figsize=(7.0, 3.6), layout="constrained")
    _draw(axes, results, topic, joint, range_from, until)
    longer = any(len(r["t"]) and r["t"][-1] > until for r in results.values())
    axes.set_xlabel(f"time [s] (the first {until:g} s)" if longer else "time [s]")
    axes.set_title(f"{topic.title}, joint {joint + 1}{_off_scale(range_from)}")
    axes.legend()
    return _save(figure, path, formats)


def plot_topic(
    results: Mapping[str, Result],
    signal: str,
    path: str | Path,
    *,
    panel_names: Sequence[str],
    range_from: float = 0.0,
    formats: Sequence[str] = ("png", "svg"),
) -> list[Path]:
    """A topic of :data:`TOPICS` as one figure: a panel per joint (or link), a curve per run.

    Args:
        results: Controller name to its run (runs without the signal are left out).
        signal: A key of :data:`TOPICS`.
        path: Output file without extension.
        panel_names: Title of each panel (joint or link names).
        range_from: Time from which the samples set the vertical range, s.
        formats: File formats.

    Returns:
        The files written, none if no run logged the signal.
    """
    topic = TOPICS[signal]
    if not any(signal in r.signals for r in results.values()):
        return []
    before = set(plt.get_fignums())
    try:
        figure = _topic_figure(results, topic, panel_names, range_from)
    except Exception as error:  # any: the figure is left out, the report still written
        for number in set(plt.get_fignums()) - before:  # its own half-drawn figure only
            plt.close(number)
        figure = _message_figure(not_shown(f"figure '{Path(path).name}'", error))
    return _save(figure, path, formats)


def _topic_figure(
    results: Mapping[str, Result], topic: Topic, panel_names: Sequence[str], range_from: float
):
    """The figure of :func:`plot_topic`, at most :data:`MAX_PANELS` panels."""
    rows = min(len(panel_names), MAX_PANELS)
    figure, panels = plt.subplots(
        rows, 1, figsize=(7.0, 1.2 + 1.8 * rows), sharex=True, layout="constrained"
    )
    panels = np.atleast_1d(panels)
    for column, (axes, name) in enumerate(zip(panels, panel_names[:rows], strict=True)):
        _draw(axes, results, topic, column, range_from)
        axes.set_title(name, fontsize="medium")
        axes.ticklabel_format(axis="y", useOffset=False)  # "1e-5 + 8.393" reads badly
    panels[-1].set_xlabel("time [s]")
    panels[0].legend(fontsize="small")
    left_out = len(panel_names) - rows
    more = f"\nthe first {rows} of {len(panel_names)}; every one in the tables" if left_out else ""
    figure.suptitle(topic.title + _off_scale(range_from) + more)
    return figure


def _message_figure(text: str):
    """A small figure that says ``text``: what stands for a figure that could not be drawn."""
    figure = plt.figure(figsize=(7.0, 1.0))
    figure.text(0.5, 0.5, text, ha="center", va="center", wrap=True, color="#a00")
    return figure


def plot_sweep(table, robot: str, path: str | Path, formats: Sequence[str] = ("png",)):
    """A sweep's figures for one robot (rows of ``table``, a pandas DataFrame of
    :mod:`vdcpin.studies.sweep`): the after-transient RMS of each controller (box plot, runs
    that did not fail), the share of runs that failed (diverged, lost the reference or raised),
    and the RMS against the size of the parameter error."""
    rows = table[table["robot"] == robot]
    names = sorted(rows["controller"].unique())
    figure, (box, bars, scatter) = plt.subplots(1, 3, figsize=(15, 4.5))
    ran = rows["failed"].eq(False)  # neither failed nor raised
    stayed = [rows[(rows["controller"] == n) & ran] for n in names]
    box.boxplot([s["rms_after"].to_numpy(dtype=float) for s in stayed], tick_labels=names)
    box.set_yscale("log")
    box.set_ylabel("RMS |e| after the transient [rad]")
    box.set_title(f"{robot}: tracking of the runs that did not fail")
    shares = [float((~ran[rows["controller"] == n]).mean()) for n in names]
    bars.bar(names, shares)
    bars.set_ylim(0.0, 1.0)
    bars.set_ylabel("share of runs failed (diverged, lost, raised)")
    bars.set_title(f"{len(rows) // max(len(names), 1)} cases per controller")
    for name, s in zip(names, stayed, strict=True):
        scatter.scatter(s["error_size"], s["rms_after"], s=10, label=name)
    scatter.set_yscale("log")
    scatter.set_xlabel("size of the parameter error (RMS of relative deviations)")
    scatter.set_ylabel("RMS |e| after the transient [rad]")
    scatter.legend(fontsize=8)
    for axes in (box, bars):
        axes.tick_params(axis="x", labelrotation=30)
    figure.tight_layout()
    return _save(figure, path, formats)


def plot_tuning_history(study, path: str | Path, formats: Sequence[str] = ("png",)):
    """Optuna's optimisation history of ``study`` (an ``optuna.Study``): each trial's J and the
    best so far, J on a log axis (below 1: the run stayed; 1 to 2: it failed)."""
    import optuna
    from optuna.visualization.matplotlib import plot_optimization_history

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        axes = plot_optimization_history(study)
    axes.set_yscale("log")
    axes.set_ylabel("J (< 1: stayed, 1-2: failed)")
    axes.set_title(f"{study.study_name}: {len(study.trials)} trials")
    return _save(axes.figure, path, formats)


def plot_tuning_convergence(
    values: Sequence[float],
    window: int,
    path: str | Path,
    *,
    title: str,
    formats: Sequence[str] = ("png",),
):
    """The best J so far against the trial number (J on a log axis), the last ``window``
    trials shaded: the convergence check of :func:`vdcpin.studies.tuning.convergence` looks
    there.

    Args:
        values: Each finished trial's J in order, NaN for a failed trial.
        window: Trials at the end the check looks at.
        path: File name, without the suffix.
        title: The figure's title (the study's name).
        formats: File formats.
    """
    finished = np.asarray(values, dtype=float)
    best = np.fmin.accumulate(np.where(np.isnan(finished), np.inf, finished))
    figure, axes = plt.subplots(figsize=(6.4, 4.0))
    trials = np.arange(len(best))
    axes.step(trials, best, where="post", label="best J so far")
    axes.plot(trials, finished, ".", color="0.6", label="trial's J")
    end = len(best) - 0.5
    axes.axvspan(end - window, end, color="C1", alpha=0.15, label="the trials checked")
    axes.set_yscale("log")
    axes.set_xlabel("trial")
    axes.set_ylabel("J (< 1: stayed, 1-2: failed)")
    axes.set_title(f"{title}: {len(best)} trials")
    axes.legend()
    return _save(figure, path, formats)
