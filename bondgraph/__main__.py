import os
import sys

try:
    from .cli import main
except KeyboardInterrupt:               # Ctrl-C while importing (see _interrupt)
    sys.stderr.write("bondgraph: interrupted\n")
    os._exit(130)

sys.exit(main())
