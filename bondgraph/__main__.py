import atexit
import os
import sys

try:
    from .cli import main
except KeyboardInterrupt:               # Ctrl-C while importing (see _interrupt)
    sys.stderr.write("bondgraph: interrupted\n")
    os._exit(130)

status = main()
if status == 130:
    # A Ctrl-C that lands in code compiled from a string (dataclasses and
    # namedtuple build their methods with exec) makes CPython remember an
    # "unhandled" KeyboardInterrupt although main() caught it, and `python -m`
    # would then end by SIGINT (status -2) instead of 130.
    atexit._run_exitfuncs()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(130)
sys.exit(status)
