"""The argument parser: one-line errors with a "did you mean", and the commands."""

from __future__ import annotations

import argparse
import re
import sys

from ..resolve import did_you_mean
from .commands import _FORMATS, _cmd_check, _cmd_draw, _cmd_equations, _cmd_fmu
from .run import _cmd_run

class _Parser(argparse.ArgumentParser):
    def error(self, message):
        # One line, and the status argparse uses.
        self.exit(2, f"{self.prog}: error: {message}{self._hint(message)} "
                     f"(see '{self.prog} --help')\n")

    def _hint(self, message):
        """A suggestion for a misspelt option or choice named in ``message``."""
        m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if m:
            return did_you_mean(m.group(1), re.findall(r"'([^']*)'", m.group(2))
                                or [c.strip() for c in m.group(2).split(",")])
        m = re.search(r"unrecognized arguments: (.*)", message)
        if m:
            options = set(self._option_string_actions)
            for action in self._actions:
                for sub in (getattr(action, "choices", None) or {}).values():
                    if isinstance(sub, argparse.ArgumentParser):
                        options |= set(sub._option_string_actions)
            for arg in m.group(1).split():
                if arg.startswith("-"):
                    hint = did_you_mean(arg.split("=")[0], options)
                    if hint:
                        return hint
        return ""


#: The commands of the library itself; a case module may add others (COMMANDS).
BUILTIN = ("run", "check", "equations", "draw", "sweep", "fmu")


def _parser(argv=None):
    """The command line's parser; with ``argv``, also the arguments and
    commands the registered case modules add for it (:func:`_extend`)."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show the traceback of a library error")
    from ..version import __version__
    p = _Parser(prog="bondgraph", parents=[common],
                description="Bond-graph models: run case studies, check causality, print "
                            "state equations, draw graphs.",
                epilog="MODEL is a model file (*.json), a registered case (case1, case2, "
                       "case3, drilling) or a module:function factory returning a "
                       "BondGraph. A registered case may add commands of its own "
                       "(drilling: 'bondgraph estimate FILE.csv', the bit speed from "
                       "surface data; 'bondgraph estimate --help').")
    p.add_argument("--version", action="version",
                   version=f"bondgraph {__version__} (Python {sys.version.split()[0]})",
                   help="print the version and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    model_help = "a model file (*.json), a registered case name or module:function"
    set_help = "a build option (or, for run, a setting) name=value; may repeat"

    r = sub.add_parser("run", parents=[common], help="run a case study; write figures, tables",
                       description="Run a registered case study (its run()), or simulate a "
                                   "module:function factory's / a model file's graph with "
                                   "its defaults (--set t_end=.., points=.., method=.., "
                                   "parameter, state or input values) and write states.csv "
                                   "and states.png.")
    r.add_argument("case", metavar="CASE", help="case1, case2, case3, drilling, "
                                                "module:function or a model file")
    r.add_argument("--out", metavar="DIR", help="output directory (default out/<name>; "
                                                "out/case1-paper for --set "
                                                "cross_section=paper)")
    r.add_argument("--set", action="append", metavar="NAME=VALUE", help=set_help)
    r.add_argument("--progress", action="store_true", default=None,
                   help="report a cold build's stages (graph, derivation, code generation, "
                        "compilation) on standard error even off a terminal")
    r.set_defaults(func=_cmd_run, case_arguments=())
    r.epilog = ("A registered case may take arguments of its own (the drilling case: "
                "--well FILE); 'bondgraph run CASE --help' lists them.")

    c = sub.add_parser("check", parents=[common], help="print the causality report",
                       description="Assign causality and print the report: states, storage "
                                   "in derivative causality, algebraic loops, conflicts. "
                                   "Exits with status 1 on a causal conflict.")
    c.add_argument("model", metavar="MODEL", help=model_help)
    c.add_argument("--set", action="append", metavar="NAME=VALUE", help=set_help)
    c.set_defaults(func=_cmd_check)

    e = sub.add_parser("equations", parents=[common], help="print the state equations",
                       description="Derive the state equations and print them as LaTeX, "
                                   "Python, C or JSON (states, inputs, parameters, rhs).")
    e.add_argument("model", metavar="MODEL", help=model_help)
    e.add_argument("--format", "-f", choices=sorted(_FORMATS), default="latex",
                   help="output format (default latex)")
    e.add_argument("-o", "--output", metavar="FILE",
                   help="write to FILE instead of stdout (for c, also FILE's .h header)")
    e.add_argument("--set", action="append", metavar="NAME=VALUE", help=set_help)
    e.set_defaults(func=_cmd_equations)

    d = sub.add_parser("draw", parents=[common], help="draw the causal bond graph",
                       description="Draw the bond graph with causal strokes and power "
                                   "half-arrows into an SVG, PNG or PDF file.")
    d.add_argument("model", metavar="MODEL", help=model_help)
    d.add_argument("-o", "--output", metavar="FILE", required=True,
                   help="FILE.svg, FILE.png or FILE.pdf")
    d.add_argument("--expand", action="store_true",
                   help="draw sub-models flattened instead of as boxes")
    d.add_argument("--no-causality", action="store_true", help="omit the causal strokes")
    d.add_argument("--layout", choices=["auto", "layered", "dot", "kamada_kawai", "spring"],
                   default="auto", help="layout: layered (built in, left to right), dot "
                                        "(Graphviz), kamada_kawai or spring; default auto: "
                                        "dot if Graphviz is installed, else layered")
    d.add_argument("--set", action="append", metavar="NAME=VALUE", help=set_help)
    d.set_defaults(func=_cmd_draw)

    from .sweep import add_parser as add_sweep_parser
    add_sweep_parser(sub, [common])
    f = sub.add_parser("fmu", parents=[common], help="export an FMI 2.0 or 3.0 FMU",
                       description="Export the model as an FMI 2.0 or 3.0 FMU for this "
                                   "platform, "
                                   "built with the system C compiler: Model Exchange, "
                                   "Co-Simulation (stepping with the library's compiled "
                                   "RK45) or both. Parameters are tunable, with their "
                                   "defaults as start values; outputs are the graph's "
                                   "declared outputs and the stored energy H.")
    f.add_argument("model", metavar="MODEL", help=model_help)
    f.add_argument("-o", "--output", metavar="FILE", required=True, help="FILE.fmu")
    f.add_argument("--kind", choices=["me", "cs", "both"], default="both",
                   help="FMU interface(s) (default both)")
    f.add_argument("--fmi", choices=["2.0", "3.0"], default="2.0",
                   help="FMI version (default 2.0)")
    f.add_argument("--set", action="append", metavar="NAME=VALUE", help=set_help)
    f.set_defaults(func=_cmd_fmu)
    if argv is not None:
        _extend(sub, common, r, list(argv))
    return p


def _extend(sub, common, run_parser, argv):
    """Add what the registered case modules offer for ``argv``: the run
    arguments of the case ``bondgraph run`` names (its ``RUN_ARGUMENTS``),
    or, when the command is none of the library's, the commands of every
    case module (their ``COMMANDS``; only then are the case modules imported)."""
    from ..cases import case_commands, case_module, feature, registered
    from ..exceptions import ModelFileError
    command = next((a for a in argv if not a.startswith("-")), None)
    if command == "run":
        case = _run_case(argv[argv.index("run") + 1:])
        if case is None or case not in registered():
            return
        try:
            module = case_module(case)
        except ModelFileError:
            return                     # `run` reports it
        dests = []
        for flag, spec in (feature(module, "RUN_ARGUMENTS") or {}).items():
            dests.append(run_parser.add_argument(flag, **spec).dest)
        run_parser.set_defaults(case_arguments=tuple(dests))
    elif command not in BUILTIN and "--version" not in argv:
        for name, (_, add) in case_commands().items():
            if name not in BUILTIN:
                add(sub, [common])


def _run_case(args):
    """The CASE of ``bondgraph run``'s arguments ``args`` (the first that is
    neither an option nor the value of --out or --set)."""
    it = iter(args)
    for a in it:
        if a in ("--out", "--set"):
            next(it, None)
        elif not a.startswith("-"):
            return a
    return None


