"""Resistive elements.

``R(name, r)`` is linear, ``e = r f``; power ``e f = r f²`` is dissipated
(bond drawn into the element)::

    ─────⇀ R        e = r·f        (resistance causality: f in, e out)
                    f = e / r      (conductance causality: e in, f out)

A nonlinear law is given as a function of the inward flow, ``law=lambda f:
...``, returning the effort, or as an expression in the symbol ``f_<name>``;
its inverse (``inverse=lambda e: ...``, or an expression in ``e_<name>``) may
be given for conductance causality. Without one, the equation step solves the law
symbolically when the solution is unique and otherwise keeps it as an implicit
equation that the numeric layer solves.
"""

import sympy

from ..exceptions import ParameterError
from ..symbols import as_expression
from .base import Element, Free

__all__ = ["R"]


class R(Element):
    """Resistor (one port): ``e = r f`` or ``e = law(f)``."""
    kind = "R"
    port_names = ("p",)

    def __init__(self, name, r=None, law=None, inverse=None):
        super().__init__(name)
        flow, effort = sympy.Dummy("f"), sympy.Dummy("e")
        if (r is None) == (law is None):
            raise ParameterError(
                f"element '{name}' (R): give exactly one of r (a resistance) or law "
                f"(effort as a function of flow); got r={r!r}, law={law!r}")
        if r is not None:
            self.r = self._param(r, f"R_{name}", "r")
            self._flow, self._effort = flow, effort
            self.effort_law = self.r * flow
            self.flow_law = effort / self.r
        else:
            self.r = None
            self._flow, self._effort = flow, effort
            # An expression is written in the flow f_<name> (the inverse in e_<name>).
            self.effort_law = as_expression(_call(law, flow, name, "law",
                                                  sympy.Symbol(f"f_{name}")),
                                            f"element '{name}' (R): law")
            self.flow_law = (as_expression(_call(inverse, effort, name, "inverse",
                                                 sympy.Symbol(f"e_{name}")),
                                           f"element '{name}' (R): inverse")
                             if inverse is not None else None)

    def causal_rule(self):
        return Free()

    def expressions(self):
        return [e for e in (self.effort_law, self.flow_law) if e is not None]

    def laws(self, pv, effort_out):
        f_in, e = pv["p"].f, pv["p"].e
        if effort_out["p"]:
            return [(("e", "p"), self.effort_law.xreplace({self._flow: f_in}))]
        if self.flow_law is None:
            solutions = _solve_unique(self.effort_law - self._effort, self._flow)
            if solutions is None:
                # Kept implicit: 0 = law(f) - e, with the inward flow unknown.
                return [(("f", "p"), None, self.effort_law.xreplace({self._flow: f_in}) - e)]
            self.flow_law = solutions
        return [(("f", "p"), self.flow_law.xreplace({self._effort: e}))]

    def dissipation(self, pv):
        return pv["p"].e * pv["p"].f


def _call(fn, arg, name, what, named):
    if isinstance(fn, str):
        fn = as_expression(fn, f"element '{name}' (R): {what}")
    if isinstance(fn, sympy.Basic):
        return fn.xreplace({named: arg})
    if not callable(fn):
        raise ParameterError(
            f"element '{name}' (R): {what} must be an expression in {named} or a function "
            f"of one SymPy symbol; got {fn!r}")
    try:
        return fn(arg)
    except Exception as exc:  # the user's function; re-raised with its name
        raise ParameterError(
            f"element '{name}' (R): calling {what} on a SymPy symbol failed: {exc}") from exc


def _solve_unique(expr, var):
    try:
        sols = sympy.solve(expr, var, dict=False)
    except (NotImplementedError, ValueError):
        return None
    if isinstance(sols, list) and len(sols) == 1:
        return sols[0]
    return None
