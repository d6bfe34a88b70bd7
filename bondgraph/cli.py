"""The ``bondgraph`` command line.

::

    bondgraph run CASE [--out DIR] [--set name=value ...]
    bondgraph check MODEL
    bondgraph equations MODEL [--format latex|python|c|json] [-o FILE]
    bondgraph draw MODEL -o FILE.svg|png|pdf [--expand]
    bondgraph sweep MODEL --grid NAME=START:STOP:COUNT ... --out DIR   (bondgraph.sweep.command)
    bondgraph fmu MODEL -o FILE.fmu [--kind me|cs|both] [--fmi 2.0|3.0]

``CASE`` is a registered case study (``case1``, ``case2``, ``case3``, ``drilling``), a
``module:function`` factory or a model file; ``MODEL`` is a model file
(``*.json``, see :mod:`bondgraph.export.json_model`), a registered case (its
``build()``) or a ``module:function`` factory returning a BondGraph.

Exit status: 0 on success; 2 for bad arguments (one line on standard error,
with a "did you mean" for a misspelt command, option, choice or parameter
name); 1 when the library reports an error (its message, with a "did you
mean" for a misspelt case name; the traceback with ``--debug``) and when
``check`` finds a causal conflict.

A registered case's graph and state equations are kept in the model cache
(:func:`bondgraph.numeric.cache.cached_model`) under its name, its build
options and its ``source_hash()``, so only the first ``check``, ``equations``
or ``draw`` of a case builds it.
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import inspect
import json
import math
import os
import re
import sys
import traceback

from . import _interrupt
from .exceptions import BondGraphError, ModelFileError

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Iterable
    from .graph import BondGraph

__all__ = ["main", "resolve_model", "parse_settings", "did_you_mean"]


class _UsageError(Exception):
    """A bad command line (exit status 2)."""


def did_you_mean(name: str, candidates: Iterable[str]) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``candidates`` to ``name``, or ''.

    Parameters
    ----------
    name : str
        What was given.
    candidates : iterable of str
        What would have been accepted.

    Returns
    -------
    str
    """
    close = difflib.get_close_matches(str(name), [str(c) for c in candidates], n=1,
                                      cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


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


# -- models ------------------------------------------------------------------------------
def _is_file_spec(spec):
    return spec.endswith(".json") or os.sep in spec or (os.altsep or "/") in spec \
        or os.path.isfile(spec)


def resolve_model(spec: str, options: dict | None = None) -> BondGraph:
    """The BondGraph named by ``spec``.

    Parameters
    ----------
    spec : str
        A model file (``*.json``), a registered case (``"case1"``; its
        ``build(**options)``, from the model cache after the first call) or a
        ``module:function`` factory (called with ``options``).
    options : dict, optional
        Build options (not for a model file).

    Returns
    -------
    BondGraph
    """
    options = options or {}
    if _is_file_spec(spec) and ":" not in spec.replace(":\\", ""):
        from .export.json_model import load
        if options:
            raise _UsageError(f"--set {sorted(options)} given, but a model file takes no "
                              f"build options")
        return load(spec)
    if ":" in spec:
        factory = _factory(spec)
        return _check_graph(_call(factory, options, spec), spec)
    module = _case_module(spec)

    def build():
        graph = _check_graph(_call(module.build, options, spec), spec)
        graph.flatten()                   # stored with the graph, so a load needs none
        return graph
    return _cached_case(module, spec, "graph", options, build)


def _cached_case(module, spec, what, options, build):
    """``build()``, kept in the model cache when the case module offers a
    ``source_hash()`` of the sources its models are made by (else just built).

    The key also holds a digest of the library's own sources, so what is
    kept (a graph, equations, a report, a laid-out drawing) is rebuilt after
    any edit of the code that made it.
    """
    source_hash = getattr(module, "source_hash", None)
    if not callable(source_hash):
        return build()
    from .numeric.cache import cached_model
    key = ("bondgraph.cli", what, spec, dict(options), source_hash(), _library_digest())
    return cached_model(key, build)


def _cached_output(spec, what, options, build):
    """``build()``; for a registered case, through :func:`_cached_case`."""
    if ":" in spec or _is_file_spec(spec):
        return build()
    return _cached_case(_case_module(spec), spec, what, options, build)


_LIBRARY_DIGEST = []


def _library_digest():
    """SHA-256 of the ``bondgraph`` package's Python sources (by path and content)."""
    if not _LIBRARY_DIGEST:
        import hashlib
        from pathlib import Path
        root = Path(__file__).resolve().parent
        h = hashlib.sha256()
        for f in sorted(root.rglob("*.py")):
            h.update(str(f.relative_to(root)).encode() + b"\0" + f.read_bytes() + b"\0")
        _LIBRARY_DIGEST.append(h.hexdigest()[:16])
    return _LIBRARY_DIGEST[0]


def _derived_equations(spec, options):
    """The state equations of ``spec``: from the cache for a registered case."""
    from .equations import derive_equations
    return _cached_output(spec, "equations", options,
                          lambda: derive_equations(resolve_model(spec, options)))


def _case_module(name):
    try:
        from models import CASES, get_case
    except ImportError:
        raise ModelFileError(f"model {name!r}: the case-study package 'models' is not "
                             f"importable; give a model file or a module:function") from None
    if name not in CASES:
        raise ModelFileError(
            f"model {name!r} is not a file, a registered case ({', '.join(sorted(CASES))}) "
            f"or a module:function factory{did_you_mean(name, CASES)}")
    try:
        return get_case(name)
    except ModuleNotFoundError as exc:
        raise ModelFileError(f"case {name!r} is registered but its module cannot be "
                             f"imported: {exc}") from None


def _factory(spec):
    module_name, _, func_name = spec.partition(":")
    if not module_name or not func_name:
        raise _UsageError(f"{spec!r}: expected module:function, e.g. models.demo:msd")
    if os.getcwd() not in sys.path and "" not in sys.path:
        sys.path.insert(0, os.getcwd())
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        raise ModelFileError(f"{spec!r}: cannot import module {module_name!r}: {exc}") \
            from None
    try:
        factory = getattr(module, func_name)
    except AttributeError:
        raise ModelFileError(f"{spec!r}: module {module_name!r} has no {func_name!r}") \
            from None
    if not callable(factory):
        raise ModelFileError(f"{spec!r}: {func_name!r} is not callable")
    return factory


def _known_options(fn):
    """The option names ``fn`` takes: its named parameters and, when it takes
    ``**options``, the keys of its module's ``DEFAULTS`` (the convention of the
    case-study factories)."""
    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):
        return set()
    names = {p.name for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
    if any(p.kind == p.VAR_KEYWORD for p in params):
        for owner in (fn, getattr(sys.modules.get(fn.__module__), "build", None)):
            defaults = getattr(sys.modules.get(getattr(owner, "__module__", "")),
                               "DEFAULTS", None)
            if isinstance(defaults, dict):
                names |= set(defaults)
    return names


def _call(fn, options, spec, known=None):
    """``fn(**options)``; an option it rejects is a usage error, with a
    suggestion for a misspelt name (among ``known``, default the options ``fn``
    takes)."""
    try:
        return fn(**options)
    except (TypeError, BondGraphError) as exc:
        named = [o for o in options if repr(o) in str(exc) or f"'{o}'" in str(exc)]
        if not options or not (named or (isinstance(exc, TypeError)
                                         and "argument" in str(exc))):
            raise
        known = _known_options(fn) if known is None else known
        text = str(exc)
        # A model that names itself and suggests the spelling already says it all.
        hints = "" if "did you mean" in text else \
            "".join(did_you_mean(o, known) for o in named if o not in known)
        prefix = "" if text.startswith(f"{spec}:") else f"{spec}: "
        raise _UsageError(f"{prefix}{text}{hints}") from None


def _check_graph(obj, spec):
    from .graph import BondGraph
    if not isinstance(obj, BondGraph):
        raise ModelFileError(f"{spec!r} returned {type(obj).__name__}; expected a BondGraph")
    return obj


def parse_settings(items: Iterable[str] | None) -> dict:
    """``["t_end=0.5", "mode=fast"]`` -> ``{"t_end": 0.5, "mode": "fast"}``.

    Parameters
    ----------
    items : iterable of str, optional
        ``name=value`` settings; values are int, float, true/false, none, or
        else strings.

    Returns
    -------
    dict
    """
    out = {}
    for item in items or ():
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name.isidentifier():
            raise _UsageError(f"--set {item!r}: expected name=value with an identifier name")
        out[name] = _value(text.strip())
    return out


def _value(text):
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    if low in ("none", "null"):
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


# -- commands ------------------------------------------------------------------------------
def _cmd_run(args):
    settings = parse_settings(args.set)
    spec = args.case
    if ":" in spec or _is_file_spec(spec):
        return _run_graph(spec, settings, args.out)
    module = _case_module(spec)
    if not hasattr(module, "run"):
        raise ModelFileError(f"case {spec!r} has no run(out_dir, ...) function")
    out = args.out or os.path.join("out", spec)
    t_end = settings.pop("t_end", None)
    kwargs = dict(settings)
    if t_end is not None:
        kwargs["t_end"] = _t_end(t_end)
    known = _known_options(module.run) | _known_options(getattr(module, "build", None) or
                                                         module.run) | {"t_end"}
    summary = _call(lambda **kw: module.run(out, **kw), kwargs, spec, known - {"out_dir"})
    formatter = getattr(module, "format_summary", None)
    if callable(formatter) and isinstance(summary, dict):
        print(formatter(summary))
    else:
        _print_summary(summary)
    print(f"results in {out}")
    return 0


def _print_summary(summary):
    if isinstance(summary, dict):
        width = max((len(str(k)) for k in summary), default=0)
        for k, v in summary.items():
            print(f"{str(k):<{width}} : {v}")
    elif summary is not None:
        print(summary)


def _run_graph(spec, settings, out_dir):
    """Simulate a factory's (or file's) BondGraph with its defaults; write
    ``states.csv`` and ``states.png``; print a summary."""
    import numpy as np

    from . import progress
    from .equations import derive_equations
    from .plotting import plot
    from .results import to_csv
    import warnings
    t_end = _t_end(settings.pop("t_end", 10.0))
    points = settings.pop("points", 501)
    if isinstance(points, bool) or not isinstance(points, int) \
            or not 2 <= points <= MAX_POINTS:
        raise _UsageError(f"--set points={points!r}: expected a whole number from 2 to "
                          f"{MAX_POINTS}")
    method = settings.pop("method", "RK45")
    if method not in METHODS:
        raise _UsageError(f"--set method={method!r}: expected one of {', '.join(METHODS)}")
    graph = resolve_model(spec)
    eqs = derive_equations(graph)
    params, x0, inputs = {}, {}, {}
    for name, value in settings.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise _UsageError(f"--set {name}={value!r}: expected a finite number")
        if name in eqs.parameter_names:
            params[name] = value
        elif name in eqs.state_names:
            x0[name] = value
        elif name in eqs.input_names:
            inputs[name] = value
        else:
            known = ["t_end", "points", "method", *eqs.parameter_names, *eqs.state_names,
                     *eqs.input_names]
            raise _UsageError(
                f"--set {name}: not t_end, points, method, a parameter "
                f"{list(eqs.parameter_names)}, a state {list(eqs.state_names)} or an input "
                f"{list(eqs.input_names)}{did_you_mean(name, known)}")
    zero_inputs = [n for n in eqs.input_names if n not in inputs]
    inputs.update({n: 0.0 for n in zero_inputs})
    with warnings.catch_warnings():
        # Overflow warnings of a failing run: the SimulationError names the state.
        warnings.simplefilter("ignore", RuntimeWarning)
        result = progress.simulate(eqs, (0.0, t_end), x0=x0 or None, inputs=inputs,
                                   params=params, method=method,
                                   t_eval=np.linspace(0.0, t_end, points))
        names = list(result.state_names) + ["H"]
        final = result.evaluate(names)
    _check_finite(final, result.t, graph.name)
    out = out_dir or os.path.join("out", graph.name)
    os.makedirs(out, exist_ok=True)
    csv_path = to_csv(result, os.path.join(out, "states.csv"), energy=True)
    png_path = os.path.join(out, "states.png")
    plot(result, names, title=f"{graph.name}", path=png_path)
    print(f"model {graph.name}: {len(eqs.states)} states, simulated 0 .. {t_end:g} s "
          f"({result.nfev} rhs evaluations, {method})")
    if zero_inputs:
        print(f"inputs set to 0: {', '.join(zero_inputs)}")
    for n in names:
        print(f"  {n} at t = {t_end:g}: {final[n][-1]:.6g}")
    print(f"wrote {csv_path}")
    print(f"wrote {png_path}")
    return 0


#: Largest number of output points ``run`` accepts (rows of states.csv).
MAX_POINTS = 1_000_000
#: Integration methods ``run`` accepts (those of scipy's solve_ivp).
METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")


def _t_end(value):
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or value <= 0:
        raise _UsageError(f"--set t_end={value!r}: expected a finite number of seconds > 0")
    return float(value)


def _check_finite(columns, t, name):
    """SimulationError naming the first column (and time) that is not finite:
    nothing is written then."""
    import numpy as np

    from .exceptions import SimulationError
    for col, values in columns.items():
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            j = int(bad[0])
            raise SimulationError(f"'{name}': {col} is {values[j]} at t = {t[j]:g}; nothing "
                                  f"was written (the model left its finite range)",
                                  t=float(t[j]), state=col)


def _cmd_check(args):
    from .causality import assign_causality
    from .exceptions import CausalityConflictError, ValidationError
    options = parse_settings(args.set)
    graph = None

    def report():
        nonlocal graph
        graph = resolve_model(args.model, options)
        return assign_causality(graph).report()
    try:
        text = _cached_output(args.model, "check", options, report)
    except CausalityConflictError as exc:
        print(f"causality of '{graph.name}':")
        print(f"  conflicts ({len(exc.conflicts)}):")
        for line in str(exc).splitlines()[1:]:
            print(f"  {line.strip()}" if line.strip().startswith("-") else f"  {line}")
        print("causal conflict: no causality can be assigned", file=sys.stderr)
        return 1
    except ValidationError as exc:
        print(str(exc))
        print("the graph is invalid", file=sys.stderr)
        return 1
    print(text)
    return 0


def _equations_json(eqs):
    def s(expr):
        return str(expr)
    doc = {"name": eqs.name,
           "states": list(eqs.state_names),
           "inputs": list(eqs.input_names),
           "parameters": {p.name: eqs.defaults.get(p) for p in eqs.parameters},
           "rhs": [s(f) for f in eqs.rhs],
           "explicit": eqs.is_explicit,
           "energy": s(eqs.energy)}
    if eqs.velocities:
        doc["velocities"] = [v.name for v in eqs.velocities]
        doc["mass_matrix"] = [[s(eqs.mass_matrix[i, j]) for j in range(eqs.mass_matrix.cols)]
                              for i in range(eqs.mass_matrix.rows)]
        doc["momenta"] = [s(b) for b in eqs.momenta]
    if eqs.algebraic:
        doc["algebraic"] = [z.name for z in eqs.algebraic]
        doc["residuals"] = [s(g) for g in eqs.residuals]
    return json.dumps(doc, indent=2, sort_keys=False) + "\n"


def _to_c(eqs):
    try:
        from .export.c import to_c
    except ModuleNotFoundError as exc:
        if exc.name in ("bondgraph.export.c",):
            raise BondGraphError("the C exporter (bondgraph.export.c) is not available in "
                                 "this installation; use --format python") from None
        raise
    return to_c(eqs)


_FORMATS = {
    "latex": lambda eqs: __import__("bondgraph.export.latex", fromlist=["to_latex"])
    .to_latex(eqs) + "\n",
    "python": lambda eqs: __import__("bondgraph.export.python", fromlist=["to_python"])
    .to_python(eqs),
    "c": _to_c,
    "json": _equations_json,
}


def _cmd_equations(args):
    options = parse_settings(args.set)
    text = _cached_output(args.model, f"equations-{args.format}", options,
                          lambda: _FORMATS[args.format](_derived_equations(args.model,
                                                                           options)))
    header = None
    if isinstance(text, tuple):           # C: (source, header)
        text, header = text
    if args.output:
        from .results import atomic_write
        files = [(args.output, text)]
        if header is not None:
            files.append((os.path.splitext(args.output)[0] + ".h", header))
        for path, content in files:
            with atomic_write(path, "w") as fh:
                fh.write(content)
            print(f"wrote {path}")
    else:
        sys.stdout.write(text)
    return 0


def _cmd_draw(args):
    ext = os.path.splitext(args.output)[1].lower()
    if ext not in (".svg", ".png", ".pdf"):
        raise _UsageError(f"-o {args.output!r}: expected a .svg, .png or .pdf file name")
    import shutil

    from .export.draw import render, scene
    options = parse_settings(args.set)
    what = (f"draw-expand={args.expand}-causality={not args.no_causality}-"
            f"layout={args.layout}-dot={shutil.which('dot') is not None}")
    sc = _cached_output(args.model, what, options,
                        lambda: scene(resolve_model(args.model, options), expand=args.expand,
                                      causality=not args.no_causality, layout=args.layout))
    render(sc, args.output)
    print(f"wrote {args.output}")
    return 0


def _cmd_fmu(args):
    from .export.fmu import export_fmu
    if not args.output.endswith(".fmu"):
        raise _UsageError(f"-o {args.output!r}: expected a file name ending in .fmu")
    graph = resolve_model(args.model, parse_settings(args.set))
    info = export_fmu(graph, args.output, kind=args.kind, fmi_version=args.fmi)
    print(f"wrote {info.path} (FMI {info.fmi_version}, {_KIND_TEXT[args.kind]}, "
          f"{len(info.variables)} variables, built in {info.build_time:.2f} s)")
    return 0


_KIND_TEXT = {"me": "Model Exchange", "cs": "Co-Simulation",
              "both": "Model Exchange and Co-Simulation"}


# -- parser -----------------------------------------------------------------------------------
def _parser():
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show the traceback of a library error")
    from . import __version__
    p = _Parser(prog="bondgraph", parents=[common],
                description="Bond-graph models: run case studies, check causality, print "
                            "state equations, draw graphs.",
                epilog="MODEL is a model file (*.json), a registered case (case1, case2, "
                       "case3, drilling) or a module:function factory returning a "
                       "BondGraph.")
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
    r.add_argument("--out", metavar="DIR", help="output directory (default out/<name>)")
    r.add_argument("--set", action="append", metavar="NAME=VALUE", help=set_help)
    r.set_defaults(func=_cmd_run)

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

    from .sweep.command import add_parser as add_sweep_parser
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
    return p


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
    try:
        parser = _parser()
        args = parser.parse_args(argv)
        debug = getattr(args, "debug", False)
        prog = f"bondgraph {args.command}"
        try:
            return args.func(args)
        except _UsageError as exc:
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


if __name__ == "__main__":
    sys.exit(main())
