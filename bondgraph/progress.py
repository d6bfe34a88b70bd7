"""Progress bars for long simulations and batches of runs (tqdm, optional).

``progress=None`` (the default everywhere) shows a bar only when tqdm is
installed *and* standard error is a terminal, and only once the work has
taken more than :data:`DELAY` seconds; in a pipe, a log file or a test run it
is silent. ``progress=True`` asks for a bar in any case and raises
:class:`~bondgraph.exceptions.MissingDependencyError` if tqdm is missing;
``progress=False`` never shows one.

Builds report their stages without tqdm: inside :func:`build_stages`, each
:func:`stage` the build passes (the graph, the derivation, code generation,
compilation) prints one plain line on standard error with the time so far,
and the build's end (``stage(None)``, or the end of the block) one line with
the time of each stage; a warm start from the model cache passes none and
prints nothing.

:func:`simulate` wraps the numeric model so the bar follows the integrator's
time; :mod:`bondgraph.simulate` itself is unchanged (a model object with
``rhs`` and ``parameter_vector`` is passed through as it is).

Examples
--------
>>> list(track(range(3), progress=False))
[0, 1, 2]
"""

from __future__ import annotations


from .build_stages import _is_terminal, build_stages, stage
from .exceptions import MissingDependencyError, ParameterError

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Iterable, Iterator
    from .simulate import SimulationResult

__all__ = ["simulate", "track", "bar", "DELAY", "require_tqdm", "build_stages", "stage",
           "INSTALL_HINT"]

#: How to install what a progress bar needs.
INSTALL_HINT = "pip install -e \".[progress]\" (or 'pip install tqdm')"

#: Seconds of work before a bar appears.
DELAY = 1.5


def _tqdm(progress):
    if progress is False:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        if progress:
            raise MissingDependencyError(
                f"a progress bar (progress=True, --progress) needs tqdm, which is not "
                f"installed; install the 'progress' extra: {INSTALL_HINT}") from None
        return None
    if progress is None and not _is_terminal():
        return None
    return tqdm


def require_tqdm(progress: bool | None) -> None:
    """Refuse ``progress=True`` without tqdm before any work starts (a study
    would otherwise create its folder first).

    Parameters
    ----------
    progress : bool or None

    Raises
    ------
    MissingDependencyError
        ``progress`` is True and tqdm cannot be imported.
    """
    if progress:
        _tqdm(True)


class _Silent:
    """Stands for a bar that is not shown."""
    n = 0

    def update(self, n=1):
        pass

    def set_postfix_str(self, s="", refresh=True):
        pass

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def bar(total: float | None = None, desc: str | None = None, progress: bool | None = None,
        unit: str = "it", initial: float = 0) -> object:
    """A progress bar (a tqdm object, or a silent stand-in; see the module docstring).
    Use as a context manager; call ``update(n)`` and ``set_postfix_str(text)``.

    Parameters
    ----------
    total : float, optional
        The count (or simulated time [s]) at completion.
    desc : str, optional
        The bar's label.
    progress : bool or None
        True: a bar (tqdm required); False: none; None: a bar on a terminal.
    unit : str
        What is counted.
    initial : float
        Work done before (a resumed study), not counted in the rate.
    """
    tqdm = _tqdm(progress)
    if tqdm is None:
        return _Silent()
    return tqdm(total=total, desc=desc, unit=unit, delay=0 if progress else DELAY,
                leave=False, dynamic_ncols=True, initial=initial)


def track(iterable: Iterable, desc: str | None = None, total: int | None = None,
          progress: bool | None = None) -> Iterator:
    """Iterate over ``iterable`` (a batch of runs) with a progress bar.

    Parameters
    ----------
    iterable : iterable
    desc : str, optional
        The bar's label.
    total : int, optional
        Its length (default ``len(iterable)`` when it has one).
    progress : bool or None
        As for :func:`bar`.
    """
    if total is None and hasattr(iterable, "__len__"):
        total = len(iterable)
    with bar(total, desc, progress, unit="run") as b:
        for item in iterable:
            yield item
            b.update(1)


class _TrackedModel:
    """A numeric model whose ``rhs`` moves a bar to the time it is called at."""

    def __init__(self, model, t0, t1, b):
        self._model = model
        self._t0, self._span = t0, t1 - t0
        self._bar = b
        self._shown = 0
        rhs = model.rhs

        def tracked(t, x, u, p):
            # Integer steps of 1/1000 of the span, so updates stay cheap.
            step = int(1000 * (t - self._t0) / self._span)
            if step > self._shown:
                self._bar.update(min(step, 1000) - self._shown)
                self._shown = min(step, 1000)
            return rhs(t, x, u, p)
        self.rhs = tracked

    def __getattr__(self, name):
        return getattr(self._model, name)


def simulate(model: object, t_span: tuple[float, float], *args,
             progress: bool | None = None, backend: str = "numpy",
             **kwargs) -> SimulationResult:
    """:func:`bondgraph.simulate.simulate` with a progress bar over simulated time.

    Parameters
    ----------
    model, t_span, *args, backend, **kwargs
        As for :func:`bondgraph.simulate.simulate`.
    progress : bool or None
        As for :func:`bar` (see the module docstring).
    """
    from .simulate import simulate as _simulate
    if _tqdm(progress) is None:
        return _simulate(model, t_span, *args, backend=backend, **kwargs)
    try:
        t0, t1 = (float(v) for v in t_span)
    except (TypeError, ValueError):
        return _simulate(model, t_span, *args, backend=backend, **kwargs)  # its error
    num = _numeric(model, backend)
    name = getattr(getattr(num, "signature", None), "name", "simulation")
    with bar(1000, f"simulating {name}", progress, unit="‰") as b:
        wrapped = _TrackedModel(num, t0, t1, b) if t1 > t0 else num
        return _simulate(wrapped, t_span, *args, backend=backend, **kwargs)


def _numeric(model, backend):
    from .numeric.backends import numeric_model
    from .simulate import _as_numeric
    try:
        return _as_numeric(model, backend, numeric_model)
    except ParameterError:
        return model            # simulate() says what is wrong with it
