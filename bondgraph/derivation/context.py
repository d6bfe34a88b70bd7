"""The variables of one derivation, shared by its stages.

A :class:`Derivation` names every bond's effort and flow, every signal
output, and which element owns each state; the stages read these and record
in it what later stages need (the derivative inputs used, the outputs that
are port variables, the history-value symbols).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from .algebra import replace

__all__ = ["Derivation", "PortVars"]


@dataclass
class PortVars:
    """The variables of one port, as an element's laws see them."""
    e: sympy.Symbol
    f: sympy.Expr      # inward flow
    sign: int
    bond: int


class Derivation:
    """The variables of the derivation of ``flat`` under ``causality``.

    Attributes
    ----------
    e, f : list of sympy.Dummy
        The effort and flow of each bond (the flow in the bond's direction).
    sig : dict
        ``{(element, output): variable}`` of every signal output.
    bond_of : dict
        ``{port: (bond index, sign)}``, the sign that of the inward flow.
    var_order : dict
        A deterministic order of all variables (tearing ties, unknowns).
    all_states, all_velocities : set
        Of every element, in integral causality or not.
    order : dict
        ``{state: index of its element}``, the order of the rates.
    input_derivatives : dict
        ``{input: the input carrying its time derivative}``, for those needed.
    """

    def __init__(self, flat, causality):
        self.flat = flat
        self.cz = causality
        self.elements = flat.elements
        nb = len(flat.bonds)
        self.e = [sympy.Dummy(f"e{k}") for k in range(nb)]
        self.f = [sympy.Dummy(f"f{k}") for k in range(nb)]
        self.all_states = set()
        self.all_velocities = set()
        self.order = {}
        for i, el in enumerate(flat.elements.values()):
            for sym in el.state_symbols():
                self.all_states.add(sym)
                self.order[sym] = i
            self.all_velocities |= set(getattr(el, "v", ()))
        self.bond_of = {}
        for k, b in enumerate(flat.bonds):
            self.bond_of[b.tail] = (k, -1)
            self.bond_of[b.head] = (k, +1)
        self.var_order = {v: 2 * k + i for i, vs in enumerate((self.e, self.f))
                          for k, v in enumerate(vs)}
        self.input_derivatives = {}
        # Signals: every output is a variable resolved with the bond variables.
        self.sig = {(name, o): sympy.Dummy(f"s_{name}.{o}")
                    for name, el in self.elements.items() for o in el.signal_outputs}
        base = 2 * len(self.e)
        self.var_order.update({v: base + i for i, v in enumerate(self.sig.values())})
        self.sig_owner = {v: name for (name, _), v in self.sig.items()}
        #: {element: {Signal placeholder: variable}} of the elements with inputs.
        self.sig_sub = {}
        #: Names of the outputs that are port variables (set by assemble).
        self.port_outputs = set()
        #: {Delayed: history-value symbol} (set by numeric_values.delays).
        self.delay_symbols = {}

    def pv(self, el):
        """``{port name: PortVars}`` of element ``el``."""
        out = {}
        for pname, port in el._ports.items():
            k, sign = self.bond_of[port]
            out[pname] = PortVars(self.e[k], sign * self.f[k], sign, k)
        return out

    def delay_sub(self, expr):
        """``expr`` with its Delayed values replaced by their symbols."""
        table = self.delay_symbols
        expr = sympy.sympify(expr)
        return replace(expr, table) if table else expr

