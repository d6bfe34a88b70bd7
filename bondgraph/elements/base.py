"""Ports, the element base class and the causal rules elements declare.

Power convention
----------------
A bond runs from its tail to its head; ``e * f`` is the power flowing from
tail to head. Elements state their laws in *inward* variables: at every port
the effort is the bond's effort, and the inward flow is ``+f`` when the bond's
head is at the port and ``-f`` when its tail is::

        tail           head
    A ──────────────⇀ B        power e·f flows from A into B;
                               for B the inward flow is +f, for A it is -f.

Laws written that way hold whichever way the user draws a bond.

Causality is described per port from the element's point of view: a port is
*effort-out* when the element sets the effort on its bond (and so receives the
flow), and *flow-out* otherwise.
"""

import copy
from dataclasses import dataclass

import sympy

from ..exceptions import InvalidPortError, ParameterError
from ..symbols import Signal, substitute

__all__ = ["Port", "Element", "Fixed", "Preferred", "Free", "Transfer", "Gyrate",
           "ExactlyOne", "check_name"]


# -- causal rules --------------------------------------------------------------
# Small value objects that the causality assignment interprets; `effort_out`
# maps port name -> True when the element sets that port's effort.

@dataclass(frozen=True)
class Fixed:
    """The element's causality is fixed (sources, rectangular transformers)."""
    effort_out: dict


@dataclass(frozen=True)
class Preferred:
    """Storage: the integral causality; any other is derivative causality.

    ``linear`` marks storage whose law is linear in its state: it is offered
    integral causality after the nonlinear storage, so that when one of them
    must take derivative causality it is the one eliminated explicitly."""
    effort_out: dict
    linear: bool = False


@dataclass(frozen=True)
class Free:
    """Either causality is fine (resistors)."""


@dataclass(frozen=True)
class Transfer:
    """Transformer: exactly one of the two ports is effort-out."""
    ports: tuple


@dataclass(frozen=True)
class Gyrate:
    """Gyrator: both ports effort-out, or both flow-out."""
    ports: tuple


@dataclass(frozen=True)
class ExactlyOne:
    """Junction: exactly one port has ``effort_out == value``.

    0-junction: exactly one port receives the effort (``value=False``);
    1-junction: exactly one port sets the effort (``value=True``).
    """
    value: bool


class Port:
    """A named port of an element; written ``"element.port"``.

    Parameters
    ----------
    element : Element
        The element the port belongs to.
    name : str
        The port's name within the element (``"p"``, ``"a"``, ``"1"``).
    """

    __slots__ = ("element", "name")

    def __init__(self, element, name):
        self.element = element
        self.name = name

    def __repr__(self):
        return f"Port({self.element.name}.{self.name})"

    def __str__(self):
        return f"{self.element.name}.{self.name}"

    def __eq__(self, other):
        return isinstance(other, Port) and other.element is self.element \
            and other.name == self.name

    def __hash__(self):
        return hash((id(self.element), self.name))


def check_name(name, what="element"):
    """Return ``name`` if it is an identifier in NFKC normal form, else raise
    ParameterError."""
    if not isinstance(name, str) or not name.isidentifier():
        raise ParameterError(
            f"{what} name {name!r} is not valid; expected an identifier (letters, "
            f"digits and '_', not starting with a digit; '.' is reserved for "
            f"'element.port' and for sub-models)")
    from ..names import normalisation_problem
    problem = normalisation_problem(name)
    if problem is not None:
        raise ParameterError(f"{what} name {name!r} {problem}")
    return name


class Element:
    """Base class of every bond-graph element.

    Subclasses set ``kind`` (a short type name such as ``"C"``) and the fixed
    ``port_names`` (junctions instead create a port for every bond attached),
    and implement :meth:`causal_rule`. Their symbolic laws are written in
    inward variables (see the module docstring) and interpreted by
    :mod:`bondgraph.equations`.

    Parameters
    ----------
    name : str
        The element's name: an identifier in NFKC normal form, unique in its
        graph (``.`` is reserved for ``"element.port"`` and sub-models).
    """

    kind = "?"
    port_names = ()
    #: Whether connecting to the element creates a new port (junctions).
    grows_ports = False

    def __init__(self, name):
        self.name = check_name(name)
        #: Default numeric values of the parameter symbols this element created.
        self.defaults = {}
        #: Parameter symbol -> (what it is, "positive" or "nonzero"): the checks
        #: the constructor made, made again on values given at simulation time.
        self.constraints = {}
        self._ports = {p: Port(self, p) for p in self.port_names}

    # -- ports ------------------------------------------------------------------
    @property
    def ports(self):
        """The element's ports, by name (a new dict; editing it changes nothing)."""
        return dict(self._ports)

    def port(self, name=None):
        """The port called ``name``; a one-port element's may be left unnamed,
        and a junction makes a new port when no name is given."""
        if name is None:
            if len(self.port_names) == 1:
                return self._ports[self.port_names[0]]
            if self.grows_ports:
                return self._new_port()
            raise InvalidPortError(
                f"element '{self.name}' ({self.kind}) has ports {list(self.port_names)}; "
                f"name one, e.g. '{self.name}.{self.port_names[0]}'")
        if name in self._ports:
            return self._ports[name]
        raise InvalidPortError(
            f"element '{self.name}' ({self.kind}) has no port '{name}'; its ports are "
            f"{list(self._ports) if self._ports else 'made as bonds are attached'}")

    def _new_port(self):
        index = len(self._ports) + 1
        while str(index) in self._ports:
            index += 1
        port = Port(self, str(index))
        self._ports[port.name] = port
        return port

    def _drop_port(self, port):
        if self.grows_ports:
            self._ports.pop(port.name, None)

    # -- symbolic content ---------------------------------------------------------
    def causal_rule(self):
        """The causal rule the causality assignment applies to this element."""
        raise NotImplementedError

    def expressions(self):
        """Every SymPy expression the element's laws use (for symbol checks)."""
        return []

    def state_symbols(self):
        """The element's state symbols (empty for elements without storage)."""
        return ()

    #: Signal outputs (blocks and sensors have them; see elements.signals).
    signal_outputs = ()

    @property
    def signal_inputs(self):
        """Signal inputs: the names of the :class:`~bondgraph.symbols.Signal`
        placeholders in the element's expressions (a modulated source's)."""
        names = set()
        for e in self.expressions():
            if isinstance(e, sympy.Basic):
                names |= {s.name for s in e.atoms(Signal)}
        return tuple(sorted(names))

    def _param(self, value, symbol_name, what, **checks):
        from ..symbols import Input, as_parameter
        expr, defaults = as_parameter(value, symbol_name, self.name, what, **checks)
        self.defaults.update(defaults)
        rule = "positive" if checks.get("positive") else \
            "nonzero" if checks.get("nonzero") else None
        if rule and type(expr) is sympy.Symbol and not isinstance(expr, Input):
            self.constraints = {**getattr(self, "constraints", {}), expr: (what, rule)}
        return expr

    def symbol_renames(self, new_name):
        """Map this element's own symbols (number-parameters and states) to the
        names they get when the element is renamed ``new_name``."""
        mapping = {}
        suffix = "_" + self.name
        for sym in self.defaults:
            if sym.name.endswith(suffix):
                mapping[sym] = sympy.Symbol(sym.name[: -len(self.name)] + new_name)
        marker = "_" + self.name
        for sym in self.state_symbols():
            # State names are "<letter>_<element><rest>", e.g. "p_J1", "q_ds.theta".
            head, _, rest = sym.name.partition(marker)
            mapping[sym] = type(sym)(head + "_" + new_name + rest)
        return mapping

    def renamed(self, new_name, mapping):
        """A copy called ``new_name`` whose expressions have their symbols
        replaced by ``mapping``.

        Sub-models are flattened this way, so two instances of one sub-model
        never share a state or a parameter that was given as a number.
        """
        new = copy.copy(self)
        new.name = new_name
        new.defaults = {mapping.get(k, k): v for k, v in self.defaults.items()}
        new._ports = {p: Port(new, p) for p in self._ports}
        memo = {}
        for attr, value in vars(self).items():
            if attr not in ("name", "defaults", "_ports"):
                setattr(new, attr, _replace(value, mapping, memo))
        return new

    def __repr__(self):
        return f"{type(self).__name__}({self.name!r})"


def _replace(value, mapping, memo=None):
    if not mapping:
        return value
    memo = {} if memo is None else memo
    if isinstance(value, sympy.MatrixBase):
        return value.applyfunc(lambda e: _rename(e, mapping, memo))
    if isinstance(value, sympy.Basic):
        return _rename(value, mapping, memo)
    if isinstance(value, tuple):
        return tuple(_replace(v, mapping, memo) for v in value)
    if isinstance(value, list):
        return [_replace(v, mapping, memo) for v in value]
    if isinstance(value, dict):
        return {_replace(k, mapping, memo): _replace(v, mapping, memo)
                for k, v in value.items()}
    return value


#: Nodes rebuilt without evaluation when only their symbols are renamed: their
#: constructors simplify the arguments (Max/Min compare every pair), which
#: renaming cannot change, and cost 70 ms each on a wall-contact law.
_UNEVALUATED = (sympy.Max, sympy.Min, sympy.Piecewise)


def _rename(expr, mapping, memo):
    """``expr.xreplace(mapping)`` for a renaming of symbols (see
    :func:`bondgraph.symbols.substitute`)."""
    return substitute(expr, mapping, _UNEVALUATED, memo)
