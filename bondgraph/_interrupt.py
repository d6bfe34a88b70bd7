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

__all__ = ["is_cli_process", "install", "raising", "MESSAGE"]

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


def raising():
    """SIGINT raises KeyboardInterrupt (while ``main`` runs); returns the handler
    to put back afterwards."""
    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGINT, signal.default_int_handler)
