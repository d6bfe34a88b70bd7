"""Plot helpers for simulation results (matplotlib, no display needed).

Figures are made with :class:`matplotlib.figure.Figure` and the Agg canvas,
never through ``pyplot``'s global state, so plotting works on a headless
machine and does not change the backend of the caller's session.

Axis labels carry units: from the ``units`` mapping (name -> unit) when given,
otherwise the kind of quantity guessed from the name's prefix, following the
state and output names of :mod:`bondgraph.equations`:

=========  =====================
prefix     quantity
=========  =====================
``p_``     momentum
``q_``     displacement
``e_``     effort
``f_``     flow
``v_``     velocity
``H``      energy
=========  =====================

Names with the same unit share one axes; each group gets its own.

The figures returned are :class:`NotebookFigure` objects: in Jupyter a figure
left as a cell's value shows as an image, whether or not ``%matplotlib inline``
was run, and only once (it is not registered with ``pyplot``, so the inline
backend does not show it a second time).

Examples
--------
>>> from bondgraph.plotting import axis_label
>>> axis_label("p_mass"), axis_label("q_spring", {"q_spring": "m"})
('p_mass (momentum)', 'q_spring [m]')
"""

from __future__ import annotations

import io
import os

from matplotlib.figure import Figure

from .exceptions import ParameterError

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Sequence
    from .simulate import SimulationResult

__all__ = ["axis_label", "quantity", "plot", "plot_states", "plot_energy", "save_figure",
           "NotebookFigure"]


class NotebookFigure(Figure):
    """A matplotlib :class:`~matplotlib.figure.Figure` that Jupyter shows as a PNG.

    IPython asks an object for ``_repr_png_`` when no formatter is registered
    for its type; once ``%matplotlib inline`` has registered one for figures,
    that formatter is used instead. Either way the figure shows once.
    """

    def _repr_png_(self):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        if not isinstance(self.canvas, FigureCanvasAgg):
            FigureCanvasAgg(self)
        buf = io.BytesIO()
        self.savefig(buf, format="png", dpi=100, bbox_inches="tight")
        return buf.getvalue()

_PREFIXES = (("p_", "momentum"), ("q_", "displacement"), ("e_", "effort"),
             ("f_", "flow"), ("v_", "velocity"))


def quantity(name: str) -> str:
    """The kind of quantity a name stands for (``"momentum"`` for ``p_...``), or ''.

    Parameters
    ----------
    name : str
        A state or output name.
    """
    if name == "H":
        return "energy"
    for prefix, what in _PREFIXES:
        if name.startswith(prefix):
            return what
    return ""


def axis_label(name: str, units: dict | None = None) -> str:
    """``"name [unit]"`` when ``units`` has the name, else ``"name (quantity)"``.

    Parameters
    ----------
    name : str
    units : dict, optional
        Name -> unit.
    """
    units = units or {}
    if name in units and units[name]:
        return f"{name} [{units[name]}]"
    what = quantity(name)
    return f"{name} ({what})" if what else name


def _unit_key(name, units):
    if units and name in units:
        return ("unit", units[name])
    return ("quantity", quantity(name) or name)


def plot(result: SimulationResult, names: str | Sequence[str], units: dict | None = None,
         title: str | None = None, time_unit: str = "s", path: str | os.PathLike | None = None,
         figsize: tuple[float, float] | None = None) -> NotebookFigure:
    """Plot named states or outputs of a SimulationResult against time.

    Parameters
    ----------
    result : SimulationResult
    names : str or sequence of str
        States, outputs or ``"H"``.
    units : dict, optional
        Name -> unit, shown in the axis labels.
    title : str, optional
    time_unit : str
        Unit of the time axis.
    path : str, optional
        Also save the figure there (atomically; format from the extension).
    figsize : (float, float), optional
        Figure size [inch]; default 7 wide, 2.1 per axes.

    Returns
    -------
    NotebookFigure
        A matplotlib Figure (shown as an image when it is a notebook cell's value).
    """
    if isinstance(names, str):
        names = [names]
    names = list(names)
    if not names:
        raise ParameterError("plot: no names given; expected states or outputs to plot")
    values = result.evaluate(names)
    groups = {}
    for n in names:
        groups.setdefault(_unit_key(n, units), []).append(n)
    rows = len(groups)
    fig = NotebookFigure(figsize=figsize or (7.0, 1.2 + 2.1 * rows))
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    for ax, (key, members) in zip(axes, groups.items()):
        for n in members:
            ax.plot(result.t, values[n], label=n, lw=1.4)
        if len(members) == 1:
            ax.set_ylabel(axis_label(members[0], units))
        else:
            unit = key[1]
            ax.set_ylabel(f"[{unit}]" if key[0] == "unit" else unit)
            ax.legend(loc="best", fontsize="small")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel(f"t [{time_unit}]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_states(result: SimulationResult, units: dict | None = None, title: str | None = None,
                path: str | os.PathLike | None = None) -> NotebookFigure:
    """Plot every state of ``result`` (see :func:`plot`).

    Parameters
    ----------
    result, units, title, path
        As for :func:`plot`.
    """
    return plot(result, list(result.state_names), units, title, path=path)


def plot_energy(result: SimulationResult, unit: str | None = None, title: str | None = None,
                path: str | os.PathLike | None = None) -> NotebookFigure:
    """Plot the stored energy ``H`` (see :func:`plot`).

    Parameters
    ----------
    result, title, path
        As for :func:`plot`.
    unit : str, optional
        The energy's unit (e.g. ``"J"``).
    """
    return plot(result, ["H"], {"H": unit} if unit else None, title, path=path)


def save_figure(fig: Figure, path: str | os.PathLike, dpi: int = 150) -> str | os.PathLike:
    """Save a matplotlib figure atomically; the format comes from the extension.
    Returns the path.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or path-like
        ``.png``, ``.pdf``, ``.svg`` or ``.jpg``.
    dpi : int
        Resolution [dots per inch].
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from .results import atomic_write
    ext = os.path.splitext(os.fspath(path))[1].lower().lstrip(".")
    if ext not in ("png", "pdf", "svg", "jpg", "jpeg"):
        raise ParameterError(f"cannot save a figure as '{path}'; expected a .png, .pdf, "
                             f".svg or .jpg file")
    if fig.canvas is None or not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format=ext, dpi=dpi)
    return path
