"""Interactive figures in the report pages (plotly): zoom and pan, the values under the pointer,
and a controller shown or hidden from the legend on every panel at once.

Each curve keeps at most :data:`MAX_POINTS` samples (every k-th tick, as float32): the PNG and
SVG figures beside them keep every tick. A figure has at most :data:`vdcpin.plots.MAX_PANELS`
panels, the first joints, as the PNG figures. The runs that diverged are drawn but left out of
each panel's vertical range (their last values would flatten every other curve). plotly's
script (4.8 MB) is written into the page once,
so that the page still opens without a server or a network.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import plotly.graph_objects as go
import plotly.offline
from plotly.subplots import make_subplots

from ..failures import not_shown
from ..plots import MAX_PANELS, value_range
from ..result import Result
from .page import not_shown_html

MAX_POINTS = 1500
"""Largest number of samples of one curve."""

SIGNALS = (
    ("e", "link error e = q_d − q", "e [10⁻³ rad]", 1e3),
    ("u", "motor torque u", "u [N·m]", 1.0),
)
"""Signal, title, axis label (with its unit) and the scale to that unit, of each figure."""


def _samples(result: Result, signal: str, joint: int) -> tuple[np.ndarray, np.ndarray]:
    """Time (s) and one joint's ``signal``, every k-th tick, at most :data:`MAX_POINTS`."""
    t = np.asarray(result["t"], dtype=float)
    values = np.asarray(result[signal], dtype=float)[:, joint]
    step = max(1, -(-len(t) // MAX_POINTS))
    return t[::step].astype(np.float32), values[::step].astype(np.float32)


def joint_figure(
    results: Mapping[str, Result], signal: str, title: str, ylabel: str, scale: float = 1.0
) -> go.Figure:
    """One panel per joint (at most :data:`~vdcpin.plots.MAX_PANELS`, the first), one curve
    per controller (a legend group: toggled on every panel); a panel's vertical range leaves
    out the runs that diverged.

    Args:
        results: Controller name to its run; runs without ``signal`` are left out.
        signal: A logged signal of shape (N, nv).
        title: The figure's title.
        ylabel: The panels' axis label, with its unit.
        scale: Factor from the signal's unit to the label's.
    """
    shown = {name: result for name, result in results.items() if signal in result.signals}
    joints = next(iter(shown.values()))[signal].shape[1] if shown else 0
    panels = min(joints, MAX_PANELS)
    figure = make_subplots(rows=max(panels, 1), cols=1, shared_xaxes=True, vertical_spacing=0.02)
    ranged: list[list[np.ndarray]] = [[] for _ in range(panels)]  # the runs that stayed
    for number, (name, result) in enumerate(shown.items()):
        label = f"{name} (diverged)" if result.diverged else name
        for joint in range(panels):
            t, values = _samples(result, signal, joint)
            values = values * np.float32(scale)
            if not result.diverged:
                ranged[joint].append(values)
            figure.add_trace(
                go.Scatter(
                    x=t,
                    y=values,
                    name=label,
                    legendgroup=name,
                    showlegend=joint == 0,
                    line={"width": 1.2, "color": _COLORS[number % len(_COLORS)]},
                    hovertemplate=f"{name}, joint {joint + 1}: %{{y:.4g}} at t = %{{x:.3f}} s"
                    "<extra></extra>",
                ),
                row=joint + 1,
                col=1,
            )
    for joint in range(panels):
        y_range = value_range(ranged[joint]) if len(ranged[joint]) < len(shown) else None
        figure.update_yaxes(title_text=f"joint {joint + 1}", range=y_range, row=joint + 1, col=1)
    figure.update_xaxes(title_text="t [s]", row=max(panels, 1), col=1)
    more = f" (the first {panels} of {joints} joints)" if panels < joints else ""
    figure.update_layout(
        title=f"{title}: {ylabel}{more}",
        height=160 * max(panels, 1) + 120,
        margin={"l": 60, "r": 20, "t": 60, "b": 40},
        template="plotly_white",
    )
    return figure


def _figure_html(results: Mapping[str, Result], entry: tuple[str, str, str, float]) -> str:
    """:func:`joint_figure` of one entry of :data:`SIGNALS` as HTML, or why it is missing."""
    try:
        figure = joint_figure(results, *entry)
        return figure.to_html(full_html=False, include_plotlyjs=False)
    except Exception as error:  # any: the page is written without this figure
        return not_shown_html(not_shown(f"interactive figure of {entry[0]}", error))


_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f")
"""matplotlib's first colours, as in the PNG figures."""


def interactive(
    results: Mapping[str, Result] | None,
    signals: Sequence[tuple[str, str, str, float]] = SIGNALS,
) -> list[tuple[str, str]]:
    """The page's section of interactive figures, one per entry of ``signals`` that a run
    logged, plotly's script first; none without runs."""
    if not results:
        return []
    divs = [
        _figure_html(results, entry)
        for entry in signals
        if any(entry[0] in result.signals for result in results.values())
    ]
    script = f"<script>{plotly.offline.get_plotlyjs()}</script>"
    text = (
        "<p>Drag to zoom, double-click to zoom out; click a controller in the legend to hide "
        "it on every panel.</p>"
    )
    return [("Interactive figures", text + script + "".join(divs))]
