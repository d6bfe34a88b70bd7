"""Model files: a bond graph saved as versioned JSON, and loaded back safely.

A model file holds the elements (their constitutive laws as expressions and
the defaults of their parameters), the sub-model hierarchy, the bonds, the
exposed ports and the declared outputs::

    {
      "format": "bondgraph-model",
      "version": 1,
      "name": "msd",
      "inputs": ["F"],
      "elements": [
        {"name": "F", "type": "Se", "value": "F"},
        {"name": "v", "type": "One"},
        {"name": "mass", "type": "I", "m": "I_mass", "defaults": {"I_mass": 2.0}},
        {"name": "spring", "type": "C", "energy": "k*q_spring**4/4",
         "law": "k*q_spring**3", "defaults": {"k": 100.0}},
        {"name": "damper", "type": "R", "law": "b*f_damper", "defaults": {"b": 0.1}}
      ],
      "submodels": [{"instance": "arm", "model": {"name": "link", "elements": ...}}],
      "bonds": [["F.p", "v"], ["v", "mass.p"], ["v", "arm.shaft"]],
      "exposed": {},
      "outputs": [{"name": "x", "expression": "q_spring"}]
    }

Bond ends are ``"element.port"``, a junction's name alone (each bond makes
the junction a new port, in file order), or ``"instance.port"`` for a
sub-model's exposed port. Every name in an expression is a parameter, a state
(``q_spring``, ``p_field.theta``), time ``t``, or an input listed in
``"inputs"``; a nonlinear resistor's law is written in its flow ``f_<name>``
(and its inverse in its effort ``e_<name>``). An input declared with its
derivative (``Input("V", derivative="dV")``) is listed in the optional
``"input_derivatives": {"V": "dV"}``.

Saving is deterministic (sorted keys, file order = graph order), so loading a
file and saving it again gives the same bytes. Loading never executes code:
expressions go through :mod:`bondgraph.export.expr_parser`, and every problem
raises :class:`~bondgraph.exceptions.ModelFileError` naming the entry (element
and field) at fault.

Examples
--------
>>> from bondgraph import BondGraph, Se, One, I
>>> bg = BondGraph("push")
>>> bg.add(Se("F", 1.0), One("v"), I("m", 2.0))
(Se('F'), One('v'), I('m'))
>>> _ = bg.connect("F", "v"); _ = bg.connect("v", "m")
>>> dumps(loads(dumps(bg))) == dumps(bg)
True
"""

from __future__ import annotations

import json
import math
import os
import stat

import sympy

from ..elements import (GY, MGY, MTF, TF, C, CField, I, ICField, IField, MSe, MSf,
                        MultiportTF, One, R, Se, Sf, Zero)
from ..elements.signals import (PID, Block, Constant, Derivative, EffortSensor,
                                ExpressionBlock, FirstOrder, FlowSensor, Gain, Integrator,
                                Lookup, Saturation, SecondOrder, Signal, Sum,
                                TransferFunction, signal_inputs_of)
from ..elements.base import Port
from ..exceptions import BondGraphError, ModelFileError
from ..graph import BondGraph
from ..symbols import Input
from ..names import meaning, normalisation_problem
from .expr_parser import Budget, parse_expression, to_text

__all__ = ["FORMAT", "VERSION", "save", "load", "dumps", "loads", "to_dict", "from_dict"]

FORMAT = "bondgraph-model"
VERSION = 1
#: Largest model file read, in bytes.
MAX_FILE_SIZE = 50_000_000

_GRAPH_KEYS = {"name", "elements", "submodels", "bonds", "links", "exposed", "outputs",
               "inputs", "input_derivatives"}
_TOP_KEYS = _GRAPH_KEYS | {"format", "version"}


# -- element types ----------------------------------------------------------------
# Each entry: the class, the fields it writes, and how to build it from fields.

def _source_fields(el, text):
    return {"value": text(el.value, "value")}


def _storage_fields(el, text):
    pname = el._param_name
    if el.parameter is not None:
        return {pname: text(el.parameter, pname)}
    return {"energy": text(el.energy, "energy"), "law": text(el.output, "law")}


def _resistor_fields(el, text):
    if el.r is not None:
        return {"r": text(el.r, "r")}
    flow, effort = sympy.Symbol(f"f_{el.name}"), sympy.Symbol(f"e_{el.name}")
    law = el.effort_law
    if flow in law.free_symbols:
        raise ModelFileError(f"element '{el.name}' (R): its law uses a symbol named "
                             f"'{flow}', which model files reserve for the resistor's flow")
    out = {"law": text(law.xreplace({el._flow: flow}), "law")}
    if el.flow_law is not None:
        if effort in el.flow_law.free_symbols:
            raise ModelFileError(f"element '{el.name}' (R): its inverse law uses a symbol "
                                 f"named '{effort}', which model files reserve for the "
                                 f"resistor's effort")
        out["inverse"] = text(el.flow_law.xreplace({el._effort: effort}), "inverse")
    return out


def _twoport_fields(el, text):
    return {"modulus": text(el.modulus, "modulus")}


def _multiport_fields(el, text):
    return {"matrix": _matrix_text(el.matrix, text, "matrix"),
            "a_ports": list(el.a_ports), "b_ports": list(el.b_ports)}


def _field_fields(el, text):
    return {"coords": list(el.coord_names), "energy": text(el.energy, "energy")}


def _icfield_fields(el, text):
    out = {"coords": list(el.coord_names)}
    if el.form == "hamiltonian":
        out["hamiltonian"] = text(el.hamiltonian, "hamiltonian")
    else:
        out["mass_matrix"] = _matrix_text(el.mass_matrix, text, "mass_matrix")
        out["potential"] = text(el.potential, "potential")
        if el.kinetic_gradient is not None:
            out["kinetic_gradient"] = [text(g, f"kinetic_gradient[{i}]")
                                       for i, g in enumerate(el.kinetic_gradient)]
    return out


def _matrix_text(M, text, what):
    return [[text(M[i, j], f"{what}[{i}][{j}]") for j in range(M.shape[1])]
            for i in range(M.shape[0])]


def _build_source(cls):
    def build(name, f):
        return cls(name, f.expr("value"))
    return build


def _build_storage(cls):
    def build(name, f):
        pname = "c" if cls is C else "m"
        if f.has(pname):
            f.exclusive(pname, ("energy", "law"))
            return cls(name, **{pname: f.expr(pname)})
        if f.has("energy"):
            el = cls(name, energy=_constant(f.expr("energy")))
            if f.has("law"):
                # The saved law is the element's own (it may be written differently
                # from d(energy)/d(state), e.g. when the energy was integrated from it).
                el.output = f.expr("law")
            return el
        if f.has("law"):
            return cls(name, law=_constant(f.expr("law")))
        raise f.error(f"needs '{pname}' (linear) or 'energy' and/or 'law' (nonlinear)")
    return build


def _build_resistor(name, f):
    if f.has("r"):
        f.exclusive("r", ("law", "inverse"))
        return R(name, f.expr("r"))
    if not f.has("law"):
        raise f.error("needs 'r' (linear) or 'law' (effort as an expression of the flow "
                      f"f_{name})")
    flow, effort = sympy.Symbol(f"f_{name}"), sympy.Symbol(f"e_{name}")
    law = f.expr("law")
    inverse = f.expr("inverse") if f.has("inverse") else None
    return R(name, law=lambda x: law.xreplace({flow: x}),
             inverse=None if inverse is None else (lambda y: inverse.xreplace({effort: y})))


def _build_twoport(cls):
    def build(name, f):
        return cls(name, f.expr("modulus"))
    return build


def _build_multiport(name, f):
    return MultiportTF(name, f.matrix("matrix"), f.names("a_ports"), f.names("b_ports"))


def _build_field(cls):
    def build(name, f):
        return cls(name, f.names("coords"), energy=f.expr("energy"))
    return build


def _build_icfield(name, f):
    coords = f.names("coords")
    if f.has("hamiltonian"):
        f.exclusive("hamiltonian", ("mass_matrix", "potential", "kinetic_gradient"))
        return ICField(name, coords, hamiltonian=f.expr("hamiltonian"))
    if not f.has("mass_matrix"):
        raise f.error("needs 'hamiltonian' or 'mass_matrix' (with 'potential')")
    return ICField(name, coords, mass_matrix=f.matrix("mass_matrix"),
                   potential=f.expr("potential") if f.has("potential") else None,
                   kinetic_gradient=f.expr_list("kinetic_gradient")
                   if f.has("kinetic_gradient") else None)



# -- signal blocks and sensors -------------------------------------------------------
def _block_fields(*attrs):
    """Writer of a block whose constructor arguments are stored as attributes
    (``(field, attribute)`` pairs; each an expression: a parameter symbol, whose
    default is written with the element's defaults, or an expression)."""
    def write(el, text):
        return {f: text(getattr(el, a), f) for f, a in attrs}
    return write


def _build_block(cls, *fields, optional=()):
    def build(name, f):
        kw = {k: f.expr(k) for k in fields}
        kw.update({k: f.expr(k) for k in optional if f.has(k)})
        return cls(name, **kw)
    return build


def _sum_fields(el, text):
    return {"signs": "".join("+" if s > 0 else "-" for s in el.signs)}


def _build_sum(name, f):
    signs = f.entry.get("signs")
    if not isinstance(signs, str):
        raise f.error(f"expected a string of '+' and '-'; got {_json_type(signs)}", "signs")
    return Sum(name, signs)


def _tf_fields(el, text):
    return {"numerator": [text(c, f"numerator[{i}]") for i, c in enumerate(el.num)],
            "denominator": [text(c, f"denominator[{i}]") for i, c in enumerate(el.den)]}


def _build_tf(name, f):
    return TransferFunction(name, f.expr_list("numerator"), f.expr_list("denominator"))


def _second_order_fields(el, text):
    return {"omega": text(el.omega, "omega"), "zeta": text(el.zeta, "zeta"),
            "filter": el.filter, "K": text(el.K, "K")}


def _build_second_order(name, f):
    kind = f.entry.get("filter")
    if not isinstance(kind, str):
        raise f.error(f"expected 'lowpass', 'bandpass' or 'highpass'; got {_json_type(kind)}",
                      "filter")
    return SecondOrder(name, f.expr("omega"), zeta=f.expr("zeta"), filter=kind,
                       K=f.expr("K"))


def _lookup_fields(el, text):
    return {"x": list(el.table[0]), "y": list(el.table[1])}


def _build_lookup(name, f):
    x, y = f.entry.get("x"), f.entry.get("y")
    for key, v in (("x", x), ("y", y)):
        if not isinstance(v, list) or not all(
                isinstance(a, (int, float)) and not isinstance(a, bool) for a in v):
            raise f.error("expected a list of numbers", key)
    return Lookup(name, x, y)


def _pid_fields(el, text):
    out = {"K_p": text(el.Kp, "K_p"), "K_i": text(el.Ki, "K_i")}
    if el.derivative:
        out.update(K_d=text(el.Kd, "K_d"), T_f=text(el.Tf, "T_f"))
    if el.limited:
        for key, v in (("lo", el.lo), ("hi", el.hi)):
            if v.is_finite is not False:
                out[key] = text(v, key)
        out["T_t"] = text(el.Tt, "T_t")
    return out


def _expression_fields(el, text):
    states = {s: text(r, f"states.{s}") for (s, _x), (_sx, r) in zip(el.x.items(), el._rates)}
    out = {"inputs": list(el.inputs),
           "outputs": {o: text(e, f"outputs.{o}") for o, e in el._outs.items()},
           "feedthrough": {o: list(v) for o, v in el.feedthrough().items()}}
    if states:
        out["states"] = states
    return out


def _build_expression(name, f):
    inputs = f.names("inputs")
    outs, states = f.entry.get("outputs"), f.entry.get("states", {})
    for key, v in (("outputs", outs), ("states", states)):
        if not isinstance(v, dict):
            raise f.error(f"expected an object {{name: expression}}; got {_json_type(v)}",
                          key)
    feed = f.entry.get("feedthrough")
    if feed is not None and not (isinstance(feed, dict) and all(
            isinstance(v, list) and all(isinstance(i, str) for i in v)
            for v in feed.values())):
        raise f.error("expected an object {output: [inputs]}", "feedthrough")
    sub = f.sub("outputs")
    return ExpressionBlock(name, inputs, {o: sub.expr(o) for o in outs},
                           states={k: f.sub("states").expr(k) for k in states},
                           feedthrough=feed)


def _constant(expr):
    return lambda _state: expr


#: type name in the file -> (class, writer, builder, fields allowed)
ELEMENT_TYPES = {
    "Se": (Se, _source_fields, _build_source(Se), {"value"}),
    "Sf": (Sf, _source_fields, _build_source(Sf), {"value"}),
    "MSe": (MSe, _source_fields, _build_source(MSe), {"value"}),
    "MSf": (MSf, _source_fields, _build_source(MSf), {"value"}),
    "R": (R, _resistor_fields, _build_resistor, {"r", "law", "inverse"}),
    "C": (C, _storage_fields, _build_storage(C), {"c", "energy", "law"}),
    "I": (I, _storage_fields, _build_storage(I), {"m", "energy", "law"}),
    "TF": (TF, _twoport_fields, _build_twoport(TF), {"modulus"}),
    "GY": (GY, _twoport_fields, _build_twoport(GY), {"modulus"}),
    "MTF": (MTF, _twoport_fields, _build_twoport(MTF), {"modulus"}),
    "MGY": (MGY, _twoport_fields, _build_twoport(MGY), {"modulus"}),
    "MultiportTF": (MultiportTF, _multiport_fields, _build_multiport,
                    {"matrix", "a_ports", "b_ports"}),
    "Zero": (Zero, lambda el, text: {}, lambda name, f: Zero(name), set()),
    "One": (One, lambda el, text: {}, lambda name, f: One(name), set()),
    "CField": (CField, _field_fields, _build_field(CField), {"coords", "energy"}),
    "IField": (IField, _field_fields, _build_field(IField), {"coords", "energy"}),
    "ICField": (ICField, _icfield_fields, _build_icfield,
                {"coords", "hamiltonian", "mass_matrix", "potential", "kinetic_gradient"}),
    "Constant": (Constant, _block_fields(("value", "value")),
                 _build_block(Constant, "value"), {"value"}),
    "Gain": (Gain, _block_fields(("K", "K")), _build_block(Gain, "K"), {"K"}),
    "Sum": (Sum, _sum_fields, _build_sum, {"signs"}),
    "Integrator": (Integrator, _block_fields(("K", "K")), _build_block(Integrator, "K"),
                   {"K"}),
    "TransferFunction": (TransferFunction, _tf_fields, _build_tf,
                         {"numerator", "denominator"}),
    "FirstOrder": (FirstOrder, _block_fields(("T", "T"), ("K", "K")),
                   _build_block(FirstOrder, "T", "K"), {"T", "K"}),
    "SecondOrder": (SecondOrder, _second_order_fields, _build_second_order,
                    {"omega", "zeta", "filter", "K"}),
    "Derivative": (Derivative, _block_fields(("T", "T"), ("K", "K")),
                   _build_block(Derivative, "T", "K"), {"T", "K"}),
    "Saturation": (Saturation, _block_fields(("lo", "lo"), ("hi", "hi")),
                   _build_block(Saturation, "lo", "hi"), {"lo", "hi"}),
    "Lookup": (Lookup, _lookup_fields, _build_lookup, {"x", "y"}),
    "PID": (PID, _pid_fields,
            _build_block(PID, "K_p", optional=("K_i", "K_d", "T_f", "lo", "hi", "T_t")),
            {"K_p", "K_i", "K_d", "T_f", "lo", "hi", "T_t"}),
    "ExpressionBlock": (ExpressionBlock, _expression_fields, _build_expression,
                        {"inputs", "outputs", "states", "feedthrough"}),
    "EffortSensor": (EffortSensor, lambda el, text: {}, lambda name, f: EffortSensor(name),
                     set()),
    "FlowSensor": (FlowSensor, lambda el, text: {}, lambda name, f: FlowSensor(name), set()),
}
_TYPE_OF_CLASS = {cls: name for name, (cls, *_rest) in ELEMENT_TYPES.items()}
# Methods that define an element's behaviour: a subclass that overrides none of
# them is saved as its core type.
_BEHAVIOUR = ("laws", "causal_rule", "state_symbols", "expressions", "symbol_renames",
              "dissipation", "signal_laws", "feedthrough", "sensed", "__init__")


def _type_name(el):
    cls = type(el)
    if cls in _TYPE_OF_CLASS:
        return _TYPE_OF_CLASS[cls]
    for base in cls.__mro__[1:]:
        if base in _TYPE_OF_CLASS:
            same = all(getattr(cls, m, None) is getattr(base, m, None) for m in _BEHAVIOUR
                       if m != "__init__")
            if same:
                return _TYPE_OF_CLASS[base]
            break
    raise ModelFileError(
        f"element '{el.name}' is a {cls.__name__}, which cannot be saved to a model file: "
        f"it defines its own behaviour; model files hold the core element types "
        f"{sorted(ELEMENT_TYPES)}")


# -- saving -------------------------------------------------------------------------
def to_dict(graph: BondGraph) -> dict:
    """The model-file content of ``graph`` as a JSON-ready dict.

    Parameters
    ----------
    graph : BondGraph

    Raises
    ------
    ModelFileError
        If an element cannot be saved (a custom element type, a law outside
        the expression subset); the message names the element and the field.
    """
    if not isinstance(graph, BondGraph):
        raise ModelFileError(f"cannot save {graph!r}; expected a BondGraph")
    doc = {"format": FORMAT, "version": VERSION}
    doc.update(_graph_dict(graph, graph.name, ()))
    return doc


def _graph_dict(graph, path, stack):
    if graph in stack:
        raise ModelFileError(f"sub-model '{path}' contains itself")
    stack = stack + (graph,)
    elements = [_element_dict(el, path) for el in graph.elements.values()]
    input_names, symbol_names, declared = set(), set(), {}

    def collect(expr):
        for s in expr.free_symbols:
            (input_names if isinstance(s, Input) else symbol_names).add(s.name)
            if isinstance(s, Input) and declared.setdefault(s.name, s.declared_derivative) \
                    != s.declared_derivative:
                raise ModelFileError(f"in '{path}': the input '{s.name}' is declared with "
                                     f"two different derivatives")
    for el in graph.elements.values():
        for expr in _all_expressions(el):
            collect(expr)
    outputs = []
    for name, expr in graph.outputs.items():
        collect(sympy.sympify(expr))
        outputs.append({"name": name,
                        "expression": to_text(expr, f"in '{path}': output '{name}'")})
    clash = sorted(input_names & symbol_names)
    if clash:
        raise ModelFileError(f"in '{path}': {clash} name both an input and a parameter or "
                             f"state; a model file cannot tell them apart")
    bonds = []
    for k, b in enumerate(graph.bonds):
        bonds.append([_end_text(b.tail, path, k, b), _end_text(b.head, path, k, b)])
    links = [[_link_text(lk.source, path, lk), _link_text(lk.target, path, lk)]
             for lk in graph.links]
    submodels = [{"instance": inst, "model": _graph_dict(sub, f"{path}.{inst}", stack)}
                 for inst, sub in graph.submodels.items()]
    out = {"name": graph.name, "elements": elements, "submodels": submodels,
           "bonds": bonds, "exposed": dict(graph.exposed), "outputs": outputs,
           "inputs": sorted(input_names)}
    if links:
        out["links"] = links
    derivatives = {n: d for n, d in sorted(declared.items()) if d}
    if derivatives:
        out["input_derivatives"] = derivatives
    return out


def _all_expressions(el):
    exprs = list(el.expressions())
    if isinstance(el, R):
        exprs = [e.xreplace({el._flow: sympy.S.Zero, el._effort: sympy.S.Zero})
                 for e in exprs]
    return [sympy.sympify(e) for e in exprs]


def _element_dict(el, path):
    kind = _type_name(el)
    where = f"in '{path}': element '{el.name}' ({kind})"

    def text(expr, field):
        return to_text(expr, f"{where}, field '{field}'")
    entry = {"name": el.name, "type": kind}
    entry.update(ELEMENT_TYPES[kind][1](el, text))
    if not isinstance(el, Block):
        # Signal inputs of a modulated element: names its expressions read as
        # signals (MSe("motor", Signal("torque"))), not as parameters.
        signals = signal_inputs_of(el)
        if signals:
            entry["signals"] = list(signals)
    if el.defaults:
        defaults = {}
        for sym, value in el.defaults.items():
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise ModelFileError(f"{where}: the default of '{sym}' is {value!r}; "
                                     f"expected a number") from None
            if value != value or value in (float("inf"), float("-inf")):
                raise ModelFileError(f"{where}: the default of '{sym}' is {value}; "
                                     f"expected a finite number")
            defaults[sym.name] = value
        entry["defaults"] = defaults
    return entry


def _end_text(end, path, k, bond):
    if isinstance(end, Port):
        if end.element.grows_ports:
            return end.element.name
        return f"{end.element.name}.{end.name}"
    if hasattr(end, "instance"):
        return str(end)
    raise ModelFileError(f"in '{path}': bond {k} ({bond}) has an unresolved end "
                         f"'{end}': {getattr(end, 'problem', 'unknown port')}")


def _link_text(end, path, link):
    if hasattr(end, "element") and hasattr(end, "port"):
        return f"{end.element.name}.{end.port}"
    if hasattr(end, "instance"):
        return str(end)
    raise ModelFileError(f"in '{path}': signal link {link} has an unresolved end '{end}': "
                         f"{getattr(end, 'problem', 'unknown signal port')}")


def dumps(graph: BondGraph) -> str:
    """The model file text of ``graph`` (deterministic: sorted keys, two-space indent).

    Parameters
    ----------
    graph : BondGraph
    """
    return _dump_doc(to_dict(graph))


def _dump_doc(doc):
    return json.dumps(doc, sort_keys=True, indent=2, allow_nan=False, ensure_ascii=False) + "\n"


def save(graph: BondGraph, path: str | os.PathLike) -> str | os.PathLike:
    """Write ``graph`` to the model file ``path`` atomically (a temporary file in
    the same directory, then :func:`os.replace`); returns the path.

    Parameters
    ----------
    graph : BondGraph
    path : str or path-like
        The model file (``*.json``).
    """
    from ..results import atomic_write
    text = dumps(graph)
    with atomic_write(path, "w", encoding="utf-8") as fh:
        fh.write(text)
    return path


# -- loading ------------------------------------------------------------------------
def load(path: str | os.PathLike) -> BondGraph:
    """Read a model file; returns the BondGraph.

    Parameters
    ----------
    path : str or path-like
        A file written by :func:`save`.

    Raises
    ------
    ModelFileError
        If the file is missing, unreadable, not JSON, of another format or
        version, or has an invalid entry (named in the message).
    """
    path = os.fspath(path)
    try:
        text = _read_regular(path).decode("utf-8")
    except FileNotFoundError:
        raise ModelFileError(f"model file '{path}' does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"model file '{path}' cannot be read: {exc}") from None
    return loads(text, source=path)


def _read_regular(path):
    """The bytes of a regular file of at most MAX_FILE_SIZE bytes. The file is
    opened without blocking (a FIFO would wait for a writer) and checked on its
    descriptor, and at most MAX_FILE_SIZE + 1 bytes are read (a device such as
    /dev/zero never ends)."""
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise ModelFileError(f"model file '{path}' is not a regular file (a "
                                 f"{_file_kind(st.st_mode)}); only regular files are read")
        if st.st_size > MAX_FILE_SIZE:
            raise ModelFileError(f"model file '{path}' is {st.st_size} bytes; at most "
                                 f"{MAX_FILE_SIZE} are read")
        chunks, total = [], 0
        while total <= MAX_FILE_SIZE:
            block = os.read(fd, min(1 << 20, MAX_FILE_SIZE + 1 - total))
            if not block:
                break
            chunks.append(block)
            total += len(block)
        if total > MAX_FILE_SIZE:
            raise ModelFileError(f"model file '{path}' is more than {MAX_FILE_SIZE} bytes; "
                                 f"at most that many are read")
        return b"".join(chunks)
    finally:
        os.close(fd)


def _file_kind(mode):
    for test, kind in ((stat.S_ISDIR, "directory"), (stat.S_ISFIFO, "FIFO"),
                       (stat.S_ISCHR, "character device"), (stat.S_ISBLK, "block device"),
                       (stat.S_ISSOCK, "socket")):
        if test(mode):
            return kind
    return "special file"


def loads(text: str, source: str = "<string>") -> BondGraph:
    """Parse model file text; see :func:`load`.

    Parameters
    ----------
    text : str
        The JSON text.
    source : str
        Where it came from, for error messages.
    """
    try:
        doc = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise ModelFileError(f"model file '{source}' is not valid JSON (truncated?): "
                             f"{exc.msg} at line {exc.lineno}, column {exc.colno}") from None
    except (ValueError, RecursionError) as exc:
        raise ModelFileError(f"model file '{source}': {exc}") from None
    return from_dict(doc, source=source)


def _reject_constant(name):
    raise ValueError(f"the number {name} is not allowed; expected finite numbers")


def from_dict(doc: dict, source: str = "<dict>") -> BondGraph:
    """Build a BondGraph from model-file content (a dict); see :func:`load`.

    Parameters
    ----------
    doc : dict
        As made by :func:`to_dict`.
    source : str
        Where it came from, for error messages.
    """
    where = f"model file '{source}'"
    if not isinstance(doc, dict):
        raise ModelFileError(f"{where}: expected a JSON object at the top level; got "
                             f"{_json_type(doc)}")
    fmt = doc.get("format")
    if fmt != FORMAT:
        raise ModelFileError(f"{where}: 'format' is {fmt!r}; expected {FORMAT!r}")
    version = doc.get("version")
    if version != VERSION or isinstance(version, bool):
        raise ModelFileError(f"{where}: 'version' is {version!r}; this library reads "
                             f"version {VERSION}")
    _check_keys(doc, _TOP_KEYS, {"name", "elements"}, where)
    try:
        return _graph_from(doc, where, depth=0, budget=Budget())
    except RecursionError:
        raise ModelFileError(f"{where}: sub-models are nested too deeply") from None


def _graph_from(doc, where, depth, budget):
    if depth > 50:
        raise ModelFileError(f"{where}: sub-models are nested more than 50 deep")
    name = doc["name"]
    if not isinstance(name, str) or not name.isidentifier():
        raise ModelFileError(f"{where}: 'name' is {name!r}; expected an identifier")
    here = f"{where}, model '{name}'"
    inputs = _string_list(doc.get("inputs", []), f"{here}: 'inputs'")
    for n in inputs:
        _check_symbol(n, f"{here}: 'inputs'", "an input")
    derivatives = doc.get("input_derivatives", {})
    if not isinstance(derivatives, dict) or not all(
            k in inputs and isinstance(v, str) and v and v != k
            for k, v in derivatives.items()):
        raise ModelFileError(f"{here}: 'input_derivatives' is {derivatives!r:.80}; expected "
                             f"an object mapping names in 'inputs' to input names")
    inputs = {n: derivatives.get(n) for n in inputs}
    try:
        bg = BondGraph(name)
    except BondGraphError as exc:
        raise ModelFileError(f"{here}: {exc}") from None
    for i, entry in enumerate(_list(doc["elements"], f"{here}: 'elements'")):
        bg.add(_element_from(entry, i, inputs, here, budget))
    for i, sub in enumerate(_list(doc.get("submodels", []), f"{here}: 'submodels'")):
        sw = f"{here}: submodels[{i}]"
        if not isinstance(sub, dict):
            raise ModelFileError(f"{sw}: expected an object with 'instance' and 'model'; "
                                 f"got {_json_type(sub)}")
        _check_keys(sub, {"instance", "model"}, {"instance", "model"}, sw)
        if not isinstance(sub["model"], dict):
            raise ModelFileError(f"{sw}: 'model' must be an object; got "
                                 f"{_json_type(sub['model'])}")
        _check_keys(sub["model"], _GRAPH_KEYS, {"name", "elements"}, f"{sw}.model")
        child = _graph_from(sub["model"], f"{sw}.model", depth + 1, budget)
        try:
            bg.add(child, name=sub["instance"])
        except BondGraphError as exc:
            raise ModelFileError(f"{sw}: {exc}") from None
    for k, pair in enumerate(_list(doc.get("bonds", []), f"{here}: 'bonds'")):
        bw = f"{here}: bonds[{k}]"
        if not (isinstance(pair, list) and len(pair) == 2
                and all(isinstance(p, str) for p in pair)):
            raise ModelFileError(f"{bw}: expected [tail, head] as two strings; got "
                                 f"{json.dumps(pair)[:80]}")
        bond = bg.connect(*pair)
        for end in (bond.tail, bond.head):
            if hasattr(end, "problem"):
                raise ModelFileError(f"{bw} ({pair[0]} → {pair[1]}): {end.problem}")
    for k, pair in enumerate(_list(doc.get("links", []), f"{here}: 'links'")):
        lw = f"{here}: links[{k}]"
        if not (isinstance(pair, list) and len(pair) == 2
                and all(isinstance(p, str) for p in pair)):
            raise ModelFileError(f"{lw}: expected [source, target] as two strings "
                                 f"('element.output', 'element.input'); got "
                                 f"{json.dumps(pair)[:80]}")
        link = bg.link(*pair)
        for end in (link.source, link.target):
            if hasattr(end, "problem"):
                raise ModelFileError(f"{lw} ({pair[0]} → {pair[1]}): {end.problem}")
    exposed = doc.get("exposed", {})
    if not isinstance(exposed, dict):
        raise ModelFileError(f"{here}: 'exposed' must be an object {{name: port}}; got "
                             f"{_json_type(exposed)}")
    for pname, spec in exposed.items():
        if not isinstance(spec, str):
            raise ModelFileError(f"{here}: exposed port '{pname}' must name a port as a "
                                 f"string; got {_json_type(spec)}")
        try:
            bg.expose(pname, spec)
        except BondGraphError as exc:
            raise ModelFileError(f"{here}: exposed port {pname!r}: {exc}") from None
    for i, out in enumerate(_list(doc.get("outputs", []), f"{here}: 'outputs'")):
        ow = f"{here}: outputs[{i}]"
        if not isinstance(out, dict):
            raise ModelFileError(f"{ow}: expected {{'name': ..., 'expression': ...}}; got "
                                 f"{_json_type(out)}")
        _check_keys(out, {"name", "expression"}, {"name", "expression"}, ow)
        ow = f"{here}: output {out['name']!r}"
        expr = parse_expression(out["expression"], inputs, ow, budget)
        try:
            bg.output(out["name"], expr)
        except BondGraphError as exc:
            raise ModelFileError(f"{ow}: {exc}") from None
    return bg


class _Fields:
    """An element entry's fields, read with errors that name the entry."""

    def __init__(self, entry, where, inputs, budget=None, signals=()):
        self.entry = entry
        self.where = where
        self.inputs = inputs
        self.budget = budget
        self.signals = {sympy.Symbol(n): Signal(n) for n in signals}

    def sub(self, key):
        """The fields of the object under ``key`` (an expression block's outputs)."""
        return _Fields(self.entry.get(key, {}), f"{self.where}, field '{key}'", self.inputs,
                       self.budget)

    def _parse(self, text, where):
        expr = parse_expression(text, self.inputs, where, self.budget)
        return expr.xreplace(self.signals) if self.signals else expr

    def has(self, key):
        return key in self.entry

    def error(self, text, field=None):
        at = f", field '{field}'" if field else ""
        return ModelFileError(f"{self.where}{at}: {text}")

    def exclusive(self, key, others):
        both = [o for o in others if o in self.entry]
        if both:
            raise self.error(f"'{key}' cannot be given together with {both}")

    def expr(self, key):
        if key not in self.entry:
            raise self.error("is missing", key)
        return self._parse(self.entry[key], f"{self.where}, field '{key}'")

    def expr_list(self, key):
        value = self.entry[key]
        if not isinstance(value, list):
            raise self.error(f"expected a list of expressions; got {_json_type(value)}", key)
        return [self._parse(v, f"{self.where}, field '{key}[{i}]'")
                for i, v in enumerate(value)]

    def matrix(self, key):
        rows = self.entry.get(key)
        if not (isinstance(rows, list) and rows and all(isinstance(r, list) for r in rows)
                and len({len(r) for r in rows}) == 1 and rows[0]):
            raise self.error("expected a non-empty list of equal-length rows of expressions",
                             key)
        return sympy.Matrix([[self._parse(v, f"{self.where}, field '{key}[{i}][{j}]'")
                              for j, v in enumerate(row)] for i, row in enumerate(rows)])

    def names(self, key):
        if key not in self.entry:
            raise self.error("is missing", key)
        return _string_list(self.entry[key], f"{self.where}, field '{key}'")


def _element_from(entry, index, inputs, where, budget=None):
    if not isinstance(entry, dict):
        raise ModelFileError(f"{where}: elements[{index}]: expected an object; got "
                             f"{_json_type(entry)}")
    name, kind = entry.get("name"), entry.get("type")
    if not isinstance(name, str) or not name.isidentifier():
        raise ModelFileError(f"{where}: elements[{index}]: 'name' is {name!r}; expected "
                             f"an identifier")
    ew = f"{where}: element '{name}'"
    if kind not in ELEMENT_TYPES:
        raise ModelFileError(f"{ew}: unknown element type {kind!r}; expected one of "
                             f"{sorted(ELEMENT_TYPES)}")
    ew = f"{where}: element '{name}' ({kind})"
    _, _, build, allowed = ELEMENT_TYPES[kind]
    blocky = issubclass(ELEMENT_TYPES[kind][0], (Block, EffortSensor, FlowSensor))
    extra = {"name", "type", "defaults"} | (set() if blocky else {"signals"})
    _check_keys(entry, allowed | extra, {"name", "type"}, ew)
    signals = _string_list(entry.get("signals", []), f"{ew}, field 'signals'")
    for n in signals:
        if not n.isidentifier():
            raise ModelFileError(f"{ew}, field 'signals': {n!r} is not a signal name")
    fields = _Fields(entry, ew, inputs, budget, signals)
    try:
        el = build(name, fields)
    except ModelFileError:
        raise
    except BondGraphError as exc:
        raise ModelFileError(f"{ew}: {exc}") from None
    except (TypeError, ValueError, ArithmeticError, AttributeError) as exc:
        raise ModelFileError(f"{ew}: cannot build the element: {exc}") from None
    defaults = entry.get("defaults", {})
    if not isinstance(defaults, dict):
        raise ModelFileError(f"{ew}, field 'defaults': expected an object "
                             f"{{parameter: number}}; got {_json_type(defaults)}")
    # Defaults the element made itself (a number written as text, "r": "0.5",
    # is a parameter R_<name> with that default) are kept; the file's are added.
    for pname, value in defaults.items():
        dw = f"{ew}, field 'defaults'"
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ModelFileError(f"{dw}: '{pname}' is {value!r:.40}; expected a number")
        if not isinstance(pname, str) or not all(p.isidentifier() for p in pname.split(".")):
            raise ModelFileError(f"{ew}, field 'defaults': {pname!r} is not a parameter name")
        _check_symbol(pname, dw, "a parameter")
        try:
            number = float(value)
        except OverflowError:
            number = float("inf")
        if not math.isfinite(number):
            text = repr(value) if isinstance(value, float) else f"an integer of " \
                f"{len(str(abs(value)))} digits"
            raise ModelFileError(f"{dw}: '{pname}' is {text}; expected a finite number of "
                                 f"double precision")
        el.defaults[sympy.Symbol(pname)] = number
    return el


def _check_symbol(name, where, what):
    """ModelFileError if ``name`` cannot be ``what`` (a parameter, an input): a
    reserved name, or one that is not NFKC-normalised."""
    taken = meaning(name) if "." not in name else None
    if taken is not None:
        raise ModelFileError(f"{where}: {name!r} cannot be {what}: it is reserved ({taken}); "
                             f"rename it")
    problem = normalisation_problem(name)
    if problem is not None:
        raise ModelFileError(f"{where}: {name!r} {problem}")


def _check_keys(obj, allowed, required, where):
    unknown = sorted(set(obj) - set(allowed))
    if unknown:
        raise ModelFileError(f"{where}: unknown field(s) {unknown}; expected "
                             f"{sorted(allowed)}")
    missing = sorted(set(required) - set(obj))
    if missing:
        raise ModelFileError(f"{where}: missing field(s) {missing}")


def _list(value, where):
    if not isinstance(value, list):
        raise ModelFileError(f"{where} must be a list; got {_json_type(value)}")
    return value


def _string_list(value, where):
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ModelFileError(f"{where} must be a list of strings; got "
                             f"{json.dumps(value)[:80]}")
    return list(value)


def _json_type(value):
    return {dict: "an object", list: "a list", str: "a string", bool: "a boolean",
            int: "a number", float: "a number", type(None): "null"}.get(type(value),
                                                                       type(value).__name__)
