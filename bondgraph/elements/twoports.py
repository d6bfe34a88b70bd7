"""Transformers and gyrators, plain and modulated, and the multiport transformer.

Ports ``p1`` (power in) and ``p2`` (power out)::

    ─────⇀ TF ─────⇀        f₂ = n f₁,  e₁ = n e₂        (power e₁f₁ = e₂f₂)
      p1   n    p2
    ─────⇀ GY ─────⇀        e₁ = r f₂,  e₂ = r f₁
      p1   r    p2

``TF`` and ``GY`` take a constant modulus (a number, parameter or expression of
parameters); ``MTF`` and ``MGY`` take an expression that may also contain
states, inputs and time.

:class:`MultiportTF` generalises TF to a matrix ``T`` (m×n): ``n`` ports on
side a, ``m`` on side b, with ``f_b = T f_a`` and ``e_a = Tᵀ e_b``; its
causality is fixed (flows enter on side a, efforts on side b), which is how a
drill string's coordinates drive the velocity of a point along it.
"""

import sympy

from ..exceptions import ParameterError
from .base import Element, Fixed, Gyrate, Transfer, check_name

__all__ = ["TF", "GY", "MTF", "MGY", "MultiportTF"]


class _TwoPort(Element):
    port_names = ("p1", "p2")
    modulated = False
    _prefix = "?"

    def __init__(self, name, modulus):
        super().__init__(name)
        self.modulus = self._param(modulus, f"{self._prefix}_{name}", "modulus", nonzero=True)
        if self.modulus == 0:
            raise ParameterError(f"element '{name}' ({self.kind}): modulus is 0; "
                                 f"expected a non-zero modulus")

    def expressions(self):
        return [self.modulus]


class TF(_TwoPort):
    """Transformer: ``f₂ = n f₁``, ``e₁ = n e₂``.

    Parameters
    ----------
    name : str
    modulus : number, str or sympy.Expr
        ``n`` (flow ratio port 2 / port 1); a number becomes the parameter ``n_<name>``.
    """
    kind = "TF"
    _prefix = "n"

    def causal_rule(self):
        return Transfer(("p1", "p2"))

    def laws(self, pv, effort_out):
        n = self.modulus
        f1, f2_out = pv["p1"].f, -pv["p2"].f
        if effort_out["p1"]:
            return [(("e", "p1"), n * pv["p2"].e), (("f", "p2"), -n * f1)]
        return [(("e", "p2"), pv["p1"].e / n), (("f", "p1"), f2_out / n)]


class GY(_TwoPort):
    """Gyrator: ``e₁ = r f₂``, ``e₂ = r f₁``.

    Parameters
    ----------
    name : str
    modulus : number, str or sympy.Expr
        ``r`` (effort per flow, e.g. N·m/A); a number becomes the parameter ``r_<name>``.
    """
    kind = "GY"
    _prefix = "r"

    def causal_rule(self):
        return Gyrate(("p1", "p2"))

    def laws(self, pv, effort_out):
        r = self.modulus
        f1, f2_out = pv["p1"].f, -pv["p2"].f
        if effort_out["p1"]:
            return [(("e", "p1"), r * f2_out), (("e", "p2"), r * f1)]
        return [(("f", "p1"), pv["p2"].e / r), (("f", "p2"), -pv["p1"].e / r)]


class MTF(TF):
    """Modulated transformer: ``n`` may depend on states, inputs and time.

    Parameters
    ----------
    name : str
    modulus : number, str or sympy.Expr
        ``n`` (an expression of states, inputs and time); a number becomes the parameter ``n_<name>``.
    """
    kind = "MTF"
    modulated = True


class MGY(GY):
    """Modulated gyrator: ``r`` may depend on states, inputs and time.

    Parameters
    ----------
    name : str
    modulus : number, str or sympy.Expr
        ``r`` (an expression of states, inputs and time); a number becomes the parameter ``r_<name>``.
    """
    kind = "MGY"
    modulated = True


class MultiportTF(Element):
    """Matrix (modulated) transformer: ``f_b = T f_a``, ``e_a = Tᵀ e_b``.

    Parameters
    ----------
    name : str
    matrix : sympy.Matrix (m×n)
        The modulus; may depend on states, inputs and time.
    a_ports, b_ports : sequence of str
        Port names of side a (n, flows in) and side b (m, efforts in).
    """
    kind = "MTF"

    def __init__(self, name, matrix, a_ports, b_ports):
        self.matrix = sympy.Matrix(matrix)
        a_ports, b_ports = tuple(a_ports), tuple(b_ports)
        for p in a_ports + b_ports:
            check_name(p, f"port of '{name}'")
        if self.matrix.shape != (len(b_ports), len(a_ports)):
            raise ParameterError(
                f"element '{name}' (MultiportTF): matrix is {self.matrix.shape[0]}×"
                f"{self.matrix.shape[1]}; expected {len(b_ports)}×{len(a_ports)} "
                f"(rows = b ports, columns = a ports)")
        if len(set(a_ports + b_ports)) != len(a_ports) + len(b_ports):
            raise ParameterError(f"element '{name}' (MultiportTF): port names repeat: "
                                 f"{a_ports + b_ports}")
        self.a_ports, self.b_ports = a_ports, b_ports
        self.port_names = a_ports + b_ports
        super().__init__(name)

    def causal_rule(self):
        fixed = {p: True for p in self.a_ports}
        fixed.update({p: False for p in self.b_ports})
        return Fixed(fixed)

    def expressions(self):
        return list(self.matrix)

    def laws(self, pv, effort_out):
        T = self.matrix
        out = []
        for i, a in enumerate(self.a_ports):
            out.append((("e", a), sum((T[j, i] * pv[b].e for j, b in enumerate(self.b_ports)
                                       if T[j, i] != 0), sympy.S.Zero)))
        for j, b in enumerate(self.b_ports):
            flow_out = sum((T[j, i] * pv[a].f for i, a in enumerate(self.a_ports)
                            if T[j, i] != 0), sympy.S.Zero)
            out.append((("f", b), -flow_out))
        return out
