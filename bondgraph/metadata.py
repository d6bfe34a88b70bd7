"""What a model's names mean: a description and a unit for each parameter,
state, input, output, build option or metric name.

Plots of a parameter study and an FMU's ``modelDescription.xml`` show these
instead of the internal names. Three sources, the first that names a
variable wins (:func:`describe`):

1. what the caller gives (``export_fmu(units=..., descriptions=...)``,
   ``bondgraph sweep --label NAME=TEXT``);
2. the table the model's module declares as ``VARIABLES`` (a registered
   case's module, see :data:`bondgraph.cases.OPTIONAL`; the module of a
   ``module:function`` factory): name -> ``"description [unit]"``,
   ``(description, unit)`` or ``{"description": ..., "unit": ...}``; a name
   may be a glob pattern (``"q_string.ds.qpsi*"``), tried after the exact
   names, in the table's order, whose text may name the variable it matched
   as ``{name}`` (the last part of a dotted name); a dict under a factory's
   name holds that factory's own entries (:func:`declared`);
3. the graph's elements (:func:`from_graph`): what a parameter an element
   made from a number is (``"compliance of C:spring"``), what a state is
   (``"momentum of I:mass"``), an output's expression. The graph knows no
   units (a C element is a spring or a capacitor), so these carry none.

Examples
--------
>>> table = parse_table({"c_drive.setpoint": ("top-drive set-point", "rad/s"),
...                      "q_*": "a displacement [m]"})
>>> label("c_drive.setpoint", table), label("q_spring", table), label("k", table)
('top-drive set-point [rad/s]', 'a displacement [m]', 'k')
"""

from __future__ import annotations

import fnmatch
import importlib
from typing import Any, NamedTuple

from .exceptions import ParameterError

__all__ = ["Meaning", "parse_table", "lookup", "label", "describe", "declared",
           "for_spec", "from_graph", "metric_label", "KIND_ROLES"]


class Meaning(NamedTuple):
    """A description and a unit (None when unknown).

    Parameters
    ----------
    description : str
    unit : str or None
    """
    description: str
    unit: str | None = None

    @property
    def label(self) -> str:
        """``"description [unit]"`` (without the brackets when there is no unit)."""
        return f"{self.description} [{self.unit}]" if self.unit else self.description


def _parse_entry(name, entry):
    if isinstance(entry, Meaning):
        return entry
    if isinstance(entry, str):
        text = entry.strip()
        if text.endswith("]") and "[" in text:
            head, _, unit = text[:-1].rpartition("[")
            return Meaning(head.strip() or name, unit.strip() or None)
        return Meaning(text or name)
    if isinstance(entry, (tuple, list)) and len(entry) == 2:
        desc, unit = entry
        if isinstance(desc, str) and (unit is None or isinstance(unit, str)):
            return Meaning(desc or name, unit or None)
    if isinstance(entry, dict) and set(entry) <= {"description", "unit"}:
        return _parse_entry(name, (entry.get("description", name), entry.get("unit")))
    raise ParameterError(f"variables[{name!r}] = {entry!r:.80}; expected 'description "
                         f"[unit]', (description, unit) or {{'description': ..., 'unit': ...}}")


def parse_table(table: dict | None) -> dict[str, Meaning]:
    """A declared table as name -> :class:`Meaning`.

    Parameters
    ----------
    table : dict or None
        Name or glob pattern -> ``"description [unit]"``, ``(description,
        unit)`` or ``{"description": ..., "unit": ...}``.

    Returns
    -------
    dict

    Raises
    ------
    ParameterError
        For a key that is not a string or an entry of none of these forms.
    """
    out = {}
    for name, entry in (table or {}).items():
        if not isinstance(name, str) or not name:
            raise ParameterError(f"variables: key {name!r}; expected a name or a pattern")
        out[name] = _parse_entry(name, entry)
    return out


def lookup(table: dict[str, Meaning], name: str) -> Meaning | None:
    """The meaning of ``name`` in ``table``: the exact entry, else the first
    glob pattern that matches it; None if neither.

    Parameters
    ----------
    table : dict
        From :func:`parse_table`.
    name : str
    """
    hit = table.get(name)
    if hit is not None:
        return hit
    for pattern, meaning in table.items():
        if any(c in pattern for c in "*?[") and fnmatch.fnmatchcase(name, pattern):
            # A pattern's text names the variable it matched by "{name}"
            # (the last part of a dotted name): "lateral modal coordinate qx2".
            text = meaning.description.replace("{name}", name.rsplit(".", 1)[-1])
            return Meaning(text, meaning.unit)
    return None


def label(name: str, *tables: dict[str, Meaning]) -> str:
    """An axis label for ``name``: ``"description [unit]"`` from the first
    table that knows it, else the name itself.

    Parameters
    ----------
    name : str
    *tables : dict
        From :func:`parse_table`, the first wins.
    """
    for table in tables:
        hit = lookup(table, name)
        if hit is not None:
            return hit.label
    return name


def describe(names, *tables: dict[str, Meaning]) -> dict[str, Meaning]:
    """Name -> :class:`Meaning` of each of ``names`` some table knows; the
    description from the first table that has one, the unit likewise (a
    caller's unit with the model's description, say).

    Parameters
    ----------
    names : iterable of str
    *tables : dict
        From :func:`parse_table` or :func:`from_graph`, in order of precedence.
    """
    out = {}
    for name in names:
        found = [m for m in (lookup(t, name) for t in tables) if m is not None]
        if found:
            unit = next((m.unit for m in found if m.unit), None)
            out[name] = Meaning(found[0].description, unit)
    return out


def declared(module: Any, factory: str | None = None) -> dict[str, Meaning]:
    """The ``VARIABLES`` table a module declares (empty if it has none). An
    entry that is itself a dict is the table of the module's function of that
    name (its build options, say, where two factories of one module both
    take a ``k``): with ``factory``, that table's entries come first.

    Parameters
    ----------
    module : module or None
    factory : str, optional
        The name of the module's factory function the model comes from.
    """
    table = getattr(module, "VARIABLES", None)
    if not isinstance(table, dict):
        return {}
    own = table.get(factory) if factory else None
    shared = {k: v for k, v in table.items() if not isinstance(v, dict)}
    return {**parse_table(own if isinstance(own, dict) else {}), **{
        k: v for k, v in parse_table(shared).items()
        if not isinstance(own, dict) or k not in own}}


def for_spec(spec: str) -> dict[str, Meaning]:
    """The declared table of the model a spec names: a registered case's
    module, or a ``module:function`` factory's module; empty for a model file.

    Parameters
    ----------
    spec : str
        As for :func:`bondgraph.resolve.resolve_model`.
    """
    from .resolve import is_file_spec
    if not isinstance(spec, str) or is_file_spec(spec):
        return {}
    if ":" in spec:
        name, _, function = spec.partition(":")
        try:
            module = importlib.import_module(name)
        except ImportError:
            return {}
        return declared(module, function)
    from .cases import case_module
    return declared(case_module(spec))


#: What the parameter of each element kind made from a number is.
KIND_ROLES = {"Se": "effort", "Sf": "flow", "MSe": "effort", "MSf": "flow",
              "R": "resistance", "C": "compliance", "I": "inertance", "TF": "modulus",
              "GY": "modulus", "constant": "value", "gain": "gain", "integrator": "gain"}

_STATE_ROLES = {"p": "momentum", "q": "displacement", "x": "state"}


def from_graph(graph: Any) -> dict[str, Meaning]:
    """What the elements of ``graph`` (a BondGraph or a flattened one) say
    their names are: their number-parameters, states, inputs and the graph's
    declared outputs. No units (see the module docstring).

    Parameters
    ----------
    graph : BondGraph or FlatGraph
    """
    flat = graph.flatten() if hasattr(graph, "flatten") else graph
    out = {}
    for name, el in getattr(flat, "elements", {}).items():
        owner = f"{el.kind}:{name}"
        params = list(getattr(el, "defaults", {}))
        for sym in params:
            role = KIND_ROLES.get(el.kind) if len(params) == 1 else None
            if role is None:
                role = sym.name[: -len(name) - 1] if sym.name.endswith("_" + name) \
                    else sym.name
            out[sym.name] = Meaning(f"{role} of {owner}")
        for sym in el.state_symbols():
            role = _STATE_ROLES.get(sym.name.partition("_")[0], "state")
            out[sym.name] = Meaning(f"{role} of {owner}")
        value = getattr(el, "value", None)
        if type(value).__name__ == "Input":
            out[value.name] = Meaning(f"input: the {KIND_ROLES.get(el.kind, 'value')} "
                                      f"of {owner}")
    for name, expr in getattr(flat, "outputs", {}).items():
        out[name] = Meaning(f"output: {expr}")
    out.setdefault("H", Meaning("stored energy"))
    return out


#: How a metric's kind reads in a label.
_KIND_WORDS = {"final": "final", "max": "largest", "min": "smallest",
               "absmax": "largest |.| of", "ptp": "peak-to-peak", "mean": "mean",
               "rms": "RMS"}


def metric_label(metric: Any, *tables: dict[str, Meaning]) -> str:
    """An axis label for a study's metric: its own entry in a table, else, for
    a built-in reduction (``final:NAME``), the reduction of the quantity's
    meaning (``"final twist at the bit [rad]"``; a reduction keeps the unit),
    else the metric's name.

    Parameters
    ----------
    metric : Metric
        A :class:`bondgraph.sweep.metrics.Metric`.
    *tables : dict
        From :func:`parse_table`, the first wins.
    """
    name = metric.name
    for table in tables:
        hit = lookup(table, name)
        if hit is not None:
            return hit.label
    kind, quantity = getattr(metric.fn, "kind", None), getattr(metric.fn, "quantity", None)
    if kind is None or quantity is None:
        return name
    for table in tables:
        hit = lookup(table, quantity)
        if hit is not None:
            return Meaning(f"{_KIND_WORDS.get(kind, kind)} {hit.description}", hit.unit).label
    return name
