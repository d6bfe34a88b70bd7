"""Ctrl-C in the command line: one line and exit status 130, wherever it lands.

``bondgraph`` spends its first half second importing NumPy and SymPy, before
:func:`bondgraph.cli.main` (which turns KeyboardInterrupt into that line) runs.
When this process is the command line (``python -m bondgraph ...`` or the
``bondgraph`` script), the package installs :func:`_exit_now` as the SIGINT
handler before its first import; ``main`` lets Ctrl-C raise KeyboardInterrupt
while it runs (so that atomic writes clean up) and hands back to the handler
when it returns. A library user's process is never touched.
"""

import os
import signal
import sys
import threading

__all__ = ["is_cli_process", "install", "raising", "taken", "restore", "MESSAGE"]

MESSAGE = "bondgraph: interrupted\n"


def is_cli_process():
    """Whether this interpreter was started as the ``bondgraph`` command."""
    argv = list(getattr(sys, "orig_argv", None) or ())
    if "-m" in argv:
        i = argv.index("-m")
        return i + 1 < len(argv) and argv[i + 1] in ("bondgraph", "bondgraph.cli")
    script = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else ""
    return script in ("bondgraph", "bondgraph.exe")


def _exit_now(signum, frame):
    try:
        os.write(2, MESSAGE.encode())
    finally:
        os._exit(130)


def install():
    """Install :func:`_exit_now` for SIGINT if this is the command line."""
    if is_cli_process() and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, _exit_now)


#: Re-delivery interval [s] of an interrupt that the command line has not taken.
REDELIVER = 0.25

_pending = [False]


def _interrupted_by_it(exc):
    """Whether ``exc`` is a KeyboardInterrupt, or was raised while one was handled."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__context__
    return False


def _deliver(signum, frame):
    _pending[0] = True
    _rearm()
    raise KeyboardInterrupt


def _again(signum, frame):
    # A library may swallow the KeyboardInterrupt (an `except BaseException`,
    # or CPython 3.11 wrapping one raised in __set_name__ into a RuntimeError,
    # which matplotlib's import then catches and warns about): raise it again
    # until main() has taken it, but not while it is still on its way there
    # (its own clean-up, atomic writes among it, must not be interrupted).
    if not _pending[0]:
        return
    _rearm()
    if not _interrupted_by_it(sys.exc_info()[1]):
        raise KeyboardInterrupt


def _rearm():
    if hasattr(signal, "setitimer"):
        signal.setitimer(signal.ITIMER_REAL, REDELIVER)


def raising():
    """SIGINT raises KeyboardInterrupt (while ``main`` runs), again every
    :data:`REDELIVER` seconds until :func:`taken` (where SIGALRM exists);
    returns the handlers to put back afterwards (for :func:`restore`)."""
    if threading.current_thread() is not threading.main_thread():
        return None
    _pending[0] = False
    alarm = signal.signal(signal.SIGALRM, _again) if hasattr(signal, "SIGALRM") else None
    return signal.signal(signal.SIGINT, _deliver), alarm


def taken():
    """The interrupt reached main(): stop delivering it."""
    _pending[0] = False
    if hasattr(signal, "setitimer"):
        signal.setitimer(signal.ITIMER_REAL, 0)


def restore(previous):
    """Put back the handlers :func:`raising` returned."""
    if previous is None:
        return
    taken()
    sigint, alarm = previous
    signal.signal(signal.SIGINT, sigint)
    if alarm is not None:
        signal.signal(signal.SIGALRM, alarm)
