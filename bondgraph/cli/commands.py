"""``bondgraph check``, ``equations``, ``draw`` and ``fmu``."""

from __future__ import annotations

import json
import os
import sys

from ..exceptions import BondGraphError
from ..resolve import UsageError, cached_output, derived_equations, parse_settings, resolve_model

def _cmd_check(args):
    from ..exceptions import CausalityConflictError, ValidationError
    options = parse_settings(args.set)
    graph = None

    def report():
        # networkx (through causality) only when the report is not cached.
        from ..causality import assign_causality
        from ..names import output_name_problems
        nonlocal graph
        graph = resolve_model(args.model, options)
        cz = assign_causality(graph)
        # The outputs' names as run checks them (against the states; the
        # ports' efforts and flows need the equations).
        problems = output_name_problems(getattr(cz.graph, "outputs", {}), set(cz.states))
        if problems:
            raise ValidationError(problems, header=f"names in '{graph.name}' clash")
        return cz.report()
    try:
        text = cached_output(args.model, "check", options, report)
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
        from ..export.c import to_c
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
    text = cached_output(args.model, f"equations-{args.format}", options,
                          lambda: _FORMATS[args.format](derived_equations(args.model,
                                                                           options)))
    header = None
    if isinstance(text, tuple):           # C: (source, header)
        text, header = text
    if args.output:
        from ..results import atomic_write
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
        raise UsageError(f"-o {args.output!r}: expected a .svg, .png or .pdf file name")
    import shutil

    from ..drawing import render, scene
    options = parse_settings(args.set)
    what = (f"draw-expand={args.expand}-causality={not args.no_causality}-"
            f"layout={args.layout}-dot={shutil.which('dot') is not None}")
    sc = cached_output(args.model, what, options,
                        lambda: scene(resolve_model(args.model, options), expand=args.expand,
                                      causality=not args.no_causality, layout=args.layout))
    render(sc, args.output)
    print(f"wrote {args.output}")
    return 0


def _cmd_fmu(args):
    from ..export.fmu import export_fmu
    if not args.output.endswith(".fmu"):
        raise UsageError(f"-o {args.output!r}: expected a file name ending in .fmu")
    from ..equations import derive_equations
    from ..metadata import describe, for_spec, from_graph
    graph = resolve_model(args.model, parse_settings(args.set))
    # The units and descriptions the model's module declares, then what its
    # elements say (no units: a graph does not know its domain).
    eqs = derive_equations(graph)
    names = [*eqs.state_names, *eqs.input_names, *eqs.parameter_names,
             *graph.flatten().outputs, "H"]
    known = describe(names, for_spec(args.model), from_graph(graph))
    info = export_fmu(eqs, args.output, kind=args.kind, fmi_version=args.fmi,
                      units={n: m.unit for n, m in known.items() if m.unit},
                      descriptions={n: m.description for n, m in known.items()})
    print(f"wrote {info.path} (FMI {info.fmi_version}, {_KIND_TEXT[args.kind]}, "
          f"{len(info.variables)} variables, built in {info.build_time:.2f} s)")
    return 0


_KIND_TEXT = {"me": "Model Exchange", "cs": "Co-Simulation",
              "both": "Model Exchange and Co-Simulation"}


