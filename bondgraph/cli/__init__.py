"""The ``bondgraph`` command line.

::

    bondgraph run CASE [--out DIR] [--set name=value ...] [the case's own arguments]
    bondgraph check MODEL
    bondgraph equations MODEL [--format latex|python|c|json] [-o FILE]
    bondgraph draw MODEL -o FILE.svg|png|pdf [--expand]
    bondgraph sweep MODEL --grid NAME=START:STOP:COUNT ... --out DIR   (bondgraph.cli.sweep)
    bondgraph fmu MODEL -o FILE.fmu [--kind me|cs|both] [--fmi 2.0|3.0]
    bondgraph COMMAND ...     a command a registered case adds (its COMMANDS:
                              drilling's ``estimate``, :mod:`bondgraph.cases`)

``CASE`` is a registered case study (``case1``, ``case2``, ``case3``, ``drilling``), a
``module:function`` factory or a model file; ``MODEL`` is a model file
(``*.json``, see :mod:`bondgraph.modelfile`), a registered case (its
``build()``) or a ``module:function`` factory returning a BondGraph.

A case module may add arguments to ``run`` (``RUN_ARGUMENTS``: the drilling
case's ``--well FILE``) and commands of its own (``COMMANDS``: the drilling
case's ``bondgraph torque-drag WELL``); the library finds them through the
case registry (:mod:`bondgraph.cases`) and imports a case module only when
the command line names it, or names a command the library does not have.

Exit status: 0 on success; 2 for bad arguments (one line on standard error,
with a "did you mean" for a misspelt command, option, choice or parameter
name); 1 when the library reports an error (its message, with a "did you
mean" for a misspelt case name; the traceback with ``--debug``) and when
``check`` finds a causal conflict.

A registered case's graph and state equations are kept in the model cache
(:func:`bondgraph.cache.store.cached_model`) under its name, its build
options and its ``source_hash()``, so only the first ``check``, ``equations``
or ``draw`` of a case builds it.
"""

from __future__ import annotations

import sys
import traceback

from .. import _interrupt
from ..exceptions import BondGraphError, UsageError
from ..resolve import did_you_mean, parse_settings, resolve_model
from .parser import _parser
from .run import MAX_POINTS, METHODS

__all__ = ["main", "resolve_model", "parse_settings", "did_you_mean", "MAX_POINTS", "METHODS"]


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (130 on Ctrl-C, with one
    line on standard error, wherever it lands: see :mod:`bondgraph._interrupt`).

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success, 1 on a library error or causal conflict, 2 on bad
        arguments, 130 when interrupted.
    """
    previous = _interrupt.raising()
    prog = "bondgraph"
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        parser = _parser(argv)
        args = parser.parse_args(argv)
        debug = getattr(args, "debug", False)
        prog = f"bondgraph {args.command}"
        try:
            return args.func(args)
        except UsageError as exc:
            print(f"{prog}: error: {exc}", file=sys.stderr)
            return 2
        except (BondGraphError, OSError) as exc:
            if debug:
                traceback.print_exc()
            print(f"{prog}: error: {exc}", file=sys.stderr)
            return 1
    except KeyboardInterrupt:
        _interrupt.taken()
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    finally:
        _interrupt.restore(previous)

