"""Figures of torque and drag: the broomstick (drag) chart and the profiles of
axial force, torque and side force against measured depth.

Figures are :class:`bondgraph.plotting.NotebookFigure` objects on the Agg canvas
(no ``pyplot`` state); with ``path`` they are written atomically by
:func:`bondgraph.plotting.save_figure` (complete or not at all).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from bondgraph.exceptions import ParameterError

from .buckling import BucklingReport
from .torque_drag import DragChart, TorqueDragResult

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_drag_chart", "plot_profiles"]

_COLORS = {"trip_in": "tab:blue", "trip_out": "tab:red", "rotate_off_bottom": "tab:green",
           "rotate_on_bottom": "tab:purple", "slide": "tab:orange"}
_LABELS = {"trip_in": "trip in (slack-off)", "trip_out": "trip out (pick-up)",
           "rotate_off_bottom": "rotating off bottom", "rotate_on_bottom": "drilling",
           "slide": "sliding"}


def _figure(size):
    from bondgraph.plotting import NotebookFigure
    return NotebookFigure(figsize=size, layout="constrained")


def _save(fig, path):
    if path is not None:
        from bondgraph.plotting import save_figure
        save_figure(fig, path, dpi=110)
    return fig


def plot_drag_chart(chart: DragChart, path: str | os.PathLike | None = None, *,
                    title: str = "Drag chart") -> Figure:
    """Hook load against bit depth, one line per friction factor and operation.

    Parameters
    ----------
    chart : DragChart
        From :func:`~bondgraph_components.wells.torque_drag.drag_chart`.
    path : str, path-like or None
        Where to write the figure (``.png``, ``.pdf``, ``.svg``); None: not written.
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if not isinstance(chart, DragChart):
        raise ParameterError(f"plot_drag_chart: chart={chart!r}; expected a DragChart")
    fig = _figure((7.0, 7.5))
    ax = fig.subplots()
    styles = ["-", "--", "-.", ":"]
    ax.plot(chart.free_weight / 1e3, chart.depths, color="0.5", lw=0.8,
            label="free-hanging weight")
    for op in chart.operations:
        lines = chart.hook_load[op]
        # Rotating off bottom does not depend on the friction factor: one line.
        rows = [0] if op == "rotate_off_bottom" else range(len(chart.friction_factors))
        for i in rows:
            mu = chart.friction_factors[i]
            label = _LABELS[op] + ("" if op == "rotate_off_bottom" else f", μ = {mu:.2f}")
            ax.plot(lines[i] / 1e3, chart.depths, styles[i % len(styles)],
                    color=_COLORS[op], label=label)
    ax.invert_yaxis()
    ax.set_xlabel("hook load [kN]")
    ax.set_ylabel("bit depth, MD [m]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    return _save(fig, path)


def plot_profiles(results: TorqueDragResult | Sequence[TorqueDragResult],
                  path: str | os.PathLike | None = None, *,
                  buckling: BucklingReport | None = None,
                  title: str = "Torque and drag") -> Figure:
    """Axial force, torque and side force against MD for one or more operations.

    Parameters
    ----------
    results : TorqueDragResult or sequence of them
        One line per result in each panel.
    path : str, path-like or None
        Where to write the figure; None: not written.
    buckling : BucklingReport or None
        Its critical loads are drawn (negated, as compressive forces) on the axial-force
        panel and its flagged ranges shaded.
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if isinstance(results, TorqueDragResult):
        results = [results]
    results = list(results)
    if not results or not all(isinstance(r, TorqueDragResult) for r in results):
        raise ParameterError(f"plot_profiles: results={results!r}; expected one or more "
                             f"TorqueDragResult")
    fig = _figure((11.0, 6.5))
    a1, a2, a3 = fig.subplots(1, 3, sharey=True)
    for r in results:
        c = _COLORS.get(r.operation)
        a1.plot(r.axial_force / 1e3, r.md, color=c, label=_LABELS.get(r.operation))
        a2.plot(r.torque / 1e3, r.md, color=c)
        a3.plot(r.side_force, r.md_mid, color=c, lw=0.8)
    if buckling is not None:
        a1.plot(-buckling.sinusoidal / 1e3, buckling.md_mid, "k--", lw=0.7,
                label="sinusoidal limit")
        a1.plot(-buckling.helical / 1e3, buckling.md_mid, "k:", lw=0.7, label="helical limit")
        for iv in buckling.intervals:
            a1.axhspan(iv.top_md, iv.bottom_md, color="tab:red" if iv.state == "helical"
                       else "tab:orange", alpha=0.2, lw=0)
        finite = np.concatenate([r.axial_force for r in results]) / 1e3
        a1.set_xlim(min(finite.min(), 0) * 1.2 - 1, finite.max() * 1.05 + 1)
    a1.axvline(0, color="0.5", lw=0.6)
    a1.invert_yaxis()
    a1.set_xlabel("axial force (tension +) [kN]")
    a2.set_xlabel("torque [kN·m]")
    a3.set_xlabel("side force [N/m]")
    a1.set_ylabel("MD [m]")
    for ax in (a1, a2, a3):
        ax.grid(alpha=0.3)
    a1.legend(fontsize=7)
    fig.suptitle(title)
    return _save(fig, path)
