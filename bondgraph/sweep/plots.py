"""Figures of a parameter study (matplotlib's object API; no display needed).

* :func:`plot_map`: a metric over two swept names of a grid, as a coloured
  map, with the contour ``metric = level`` drawn as a boundary (e.g. the
  onset of stick-slip over rotary speed × weight on bit) and failed points
  marked ×;
* :func:`plot_histogram`: the distribution of a metric over sampled points,
  with the fraction above ``level`` (e.g. the probability of stick-slip);
* :func:`plot_curve`: a metric along one swept name.

All return the :class:`matplotlib.figure.Figure` and save it atomically when
given ``path`` (:func:`bondgraph.plotting.save_figure`). Axes and titles use
the study's labels (the ``labels`` of
:class:`~bondgraph.sweep.dataset.SweepResult`: what the model declares, with
units), and ``labels=`` over them.
"""

import numpy as np

from ..exceptions import ParameterError
from ..plotting import save_figure

__all__ = ["plot_map", "plot_histogram", "plot_curve", "exceedance"]


def _metric(result, metric):
    if metric not in result.metrics:
        raise ParameterError(f"no metric {metric!r}; the study has {list(result.metrics)}")
    return np.asarray(result.metrics[metric], dtype=float)


def _labels(result, labels):
    """The study's labels, and the caller's over them."""
    return {**(getattr(result, "labels", None) or {}), **(labels or {})}


def _words(name, labels):
    """A label without its unit, for a title."""
    text = labels.get(name, name)
    if text.endswith("]") and " [" in text:
        return text[:text.rindex(" [")]
    return text


def _grid_axes(result, names, count):
    d = result.design
    grid_dims = [n for n in d.dims if n in d.coords]
    if names is None:
        names = grid_dims[:count]
    names = list(names)
    if len(names) != count or any(n not in d.coords for n in names):
        raise ParameterError(f"expected {count} swept grid name(s) among {grid_dims}; got "
                             f"{names}")
    return names


def _reduce_other_dims(values, dims, keep):
    """Average over the dimensions not in ``keep`` (e.g. the samples of a
    grid × samples study), ignoring failed points."""
    axes = tuple(i for i, d in enumerate(dims) if d not in keep)
    if axes:
        with np.errstate(invalid="ignore"):
            values = np.nanmean(values, axis=axes)
    order = [d for d in dims if d in keep]
    return np.moveaxis(values, [order.index(k) for k in keep], range(len(keep)))


def plot_map(result, metric, x=None, y=None, level=None, path=None, title=None,
             labels=None, cmap="viridis"):
    """A metric over two swept grid names, with the boundary ``metric = level``.

    Parameters
    ----------
    result : SweepResult
    metric : str
    x, y : str, optional
        The swept names on the horizontal and vertical axes (default the
        grid's first two dimensions).
    level : float, optional
        Draw the contour at this value (and say which side exceeds it).
    labels : dict, optional
        Name -> axis label (with units).
    """
    from matplotlib.figure import Figure
    if x is None or y is None:
        x, y = _grid_axes(result, None if x is None and y is None else [x, y], 2)
    else:
        _grid_axes(result, [x, y], 2)
    d = result.design
    values = _reduce_other_dims(_metric(result, metric), list(d.dims), [x, y])
    xs, ys = np.asarray(d.coords[x]), np.asarray(d.coords[y])
    labels = _labels(result, labels)
    fig = Figure(figsize=(7.0, 5.2))
    ax = fig.subplots()
    mesh = ax.pcolormesh(xs, ys, values.T, shading="nearest", cmap=cmap)
    fig.colorbar(mesh, ax=ax, label=labels.get(metric, metric))
    if level is not None and np.isfinite(values).sum() >= 4:
        finite = values[np.isfinite(values)]
        if finite.min() < level < finite.max():
            cs = ax.contour(xs, ys, values.T, levels=[level], colors="white",
                            linewidths=2.0, linestyles="solid")
            ax.clabel(cs, fmt={level: f"{level:g}"}, fontsize=8)
    failed = ~np.asarray(result.ok)
    if failed.any():
        mask = _reduce_other_dims(failed.astype(float), list(d.dims), [x, y]) > 0
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        ax.plot(gx[mask], gy[mask], "x", color="red", ms=6, label="failed")
        ax.legend(loc="upper right", fontsize="small")
    ax.set_xlabel(labels.get(x, x))
    ax.set_ylabel(labels.get(y, y))
    ax.set_title(title or f"{_words(metric, labels)} over {_words(x, labels)} × "
                          f"{_words(y, labels)}", fontsize="medium")
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path)
    return fig


def exceedance(result, metric, level):
    """``(fraction, lo, hi)``: the fraction of finished points with
    ``metric > level`` and its 95 % Wilson score interval."""
    v = _metric(result, metric)[np.asarray(result.ok)]
    n = v.size
    if n == 0:
        return float("nan"), float("nan"), float("nan")
    k = int(np.sum(v > level))
    p, z = k / n, 1.959963984540054
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return p, max(0.0, centre - half), min(1.0, centre + half)


def plot_histogram(result, metric, level=None, bins=None, path=None, title=None,
                   labels=None):
    """The distribution of a metric over the finished points; with ``level``,
    the fraction above it (and its 95 % interval) in the legend."""
    from matplotlib.figure import Figure
    v = _metric(result, metric)[np.asarray(result.ok)]
    # Infinite values (a bit that never turned: severity inf) are counted, not
    # binned; they still count as above any level.
    finite = v[np.isfinite(v)]
    labels = _labels(result, labels)
    fig = Figure(figsize=(7.0, 4.2))
    ax = fig.subplots()
    if finite.size:
        ax.hist(finite, bins=bins or max(10, min(60, int(np.sqrt(finite.size)) + 1)),
                color="tab:blue", alpha=0.8)
    if level is not None:
        p, lo, hi = exceedance(result, metric, level)
        ax.axvline(level, color="tab:red", lw=2,
                   label=f"P(> {level:g}) = {p:.3f} [{lo:.3f}, {hi:.3f}]")
        ax.legend(loc="best", fontsize="small")
    ax.set_xlabel(labels.get(metric, metric))
    ax.set_ylabel("points")
    n_failed = result.n_failed
    ax.set_title(title or f"{_words(metric, labels)}: {v.size} points" +
                 (f" ({n_failed} failed)" if n_failed else "") +
                 (f", {v.size - finite.size} infinite" if finite.size < v.size else ""))
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_curve(result, metric, x=None, level=None, path=None, title=None, labels=None):
    """A metric along one swept grid name (other dimensions averaged)."""
    from matplotlib.figure import Figure
    (x,) = _grid_axes(result, None if x is None else [x], 1)
    d = result.design
    values = _reduce_other_dims(_metric(result, metric), list(d.dims), [x])
    labels = _labels(result, labels)
    fig = Figure(figsize=(7.0, 4.2))
    ax = fig.subplots()
    ax.plot(d.coords[x], values, "o-")
    if level is not None:
        ax.axhline(level, color="tab:red", lw=1.5, ls="--", label=f"level {level:g}")
        ax.legend(loc="best", fontsize="small")
    ax.set_xlabel(labels.get(x, x))
    ax.set_ylabel(labels.get(metric, metric))
    ax.grid(True, alpha=0.3)
    ax.set_title(title or f"{_words(metric, labels)} over {_words(x, labels)}",
                 fontsize="medium")
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path)
    return fig
