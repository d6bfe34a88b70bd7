"""The stages of a cold build (graph, derivation, code generation,
compilation), reported one line each on standard error while they run, and
the time of each when the build is done: what a user waiting tens of
seconds for a big model's first build sees. Needs no tqdm.

The builds (:mod:`bondgraph.cache.build`, :mod:`bondgraph.numeric.compiled`)
mark their stages with :func:`stage`; a command opens the report with
:func:`build_stages`. Here, on the ground floor, so that the numeric
backend can mark its stages without importing what simulates.
"""

from __future__ import annotations

import contextlib
import contextvars
import sys
import time
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Iterator

__all__ = ["build_stages", "stage"]


def _is_terminal():
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


_STAGES = contextvars.ContextVar("bondgraph_build_stages", default=None)


class _StageReport:
    """The lines :func:`build_stages` writes."""

    def __init__(self, label, stream):
        self.label, self.stream = label, stream
        self.start = self.first = time.perf_counter()
        self.current = None
        self.done = []

    def _write(self, text):
        try:
            self.stream.write(f"{self.label}: {text}\n")
            self.stream.flush()
        except (OSError, ValueError):
            pass

    def _close(self, now):
        if self.current is not None:
            name, since = self.current
            self.done.append((name, now - since))
            self.current = None

    def begin(self, name):
        now = time.perf_counter()
        self._close(now)
        if not self.done:
            self.first = now
        self.current = (name, now)
        self._write(f"{name} ... ({now - self.start:.1f} s so far)")

    def finish(self):
        now = time.perf_counter()
        self._close(now)
        if self.done:
            parts = ", ".join(f"{name} {seconds:.1f} s" for name, seconds in self.done)
            self._write(f"built in {now - self.first:.1f} s ({parts})")
        self.done = []


@contextlib.contextmanager
def build_stages(label: str, progress: bool | None = None,
                 stream: object = None) -> Iterator[object]:
    """Report the stages of the builds inside the ``with`` block (see the
    module docstring): with ``progress=True``, or None and standard error a
    terminal. Needs no tqdm.

    Parameters
    ----------
    label : str
        What is built (``"case1 (paper section)"``), the start of every line.
    progress : bool or None
        True: report; False: never; None: when standard error is a terminal.
    stream : file, optional
        Where the lines go (default ``sys.stderr``).

    Examples
    --------
    >>> import io
    >>> out = io.StringIO()
    >>> with build_stages("demo", progress=True, stream=out):
    ...     stage("graph")
    >>> out.getvalue().splitlines()[0]
    'demo: graph ... (0.0 s so far)'
    """
    show = _is_terminal() if progress is None else bool(progress)
    if not show:
        yield None
        return
    report = _StageReport(label, stream if stream is not None else sys.stderr)
    token = _STAGES.set(report)
    try:
        yield report
    finally:
        _STAGES.reset(token)
        report.finish()


def stage(name: str | None) -> None:
    """Mark the start of a build stage (it ends where the next one starts), or
    with None the end of the build (then the line with each stage's time);
    nothing unless inside :func:`build_stages`.

    Parameters
    ----------
    name : str or None
        ``"graph"``, ``"derivation"``, ``"code generation"``, ``"compilation"``;
        None: the build is complete.
    """
    report = _STAGES.get()
    if report is None:
        return
    if name is None:
        report.finish()
    else:
        report.begin(name)
