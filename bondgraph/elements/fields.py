"""Multiport storage fields: C-field, I-field and IC-field.

Each field has one port per coordinate, named after it. States are named
``q_<field>.<coord>`` (displacements) and ``p_<field>.<coord>`` (momenta).

C-field, energy ``H(q)``: ``q̇ᵢ = fᵢ``, ``eᵢ = ∂H/∂qᵢ`` (efforts out).

I-field, energy ``H(p)``: ``ṗᵢ = eᵢ``, ``fᵢ = ∂H/∂pᵢ`` (flows out).

IC-field (mechanical coordinates; flows out at every port), in one of two forms:

* Hamiltonian, ``H(q, p)``::

      q̇ᵢ = fᵢ = ∂H/∂pᵢ,      ṗᵢ = eᵢ − ∂H/∂qᵢ

* Lagrangian, kinetic co-energy ``T = ½ q̇ᵀ M(q) q̇`` and potential ``V(q)``,
  with ``p = M(q) q̇``::

      M(q) q̇ = p,    fᵢ = q̇ᵢ,    ṗᵢ = eᵢ + ∂T/∂qᵢ|q̇ − ∂V/∂qᵢ

  The mass matrix is never inverted symbolically: the velocities are left as
  the solution of ``M(q) v = p``, which the numeric layer solves (Cholesky).

Expressions are given as functions of the coordinate (and momentum) symbols,
``mass_matrix=lambda q: ...``, or as expressions in symbols passed as
``coords`` (those symbols are then replaced by the field's state symbols).
"""

import sympy

from ..exceptions import ParameterError
from ..symbols import as_expression
from .base import Element, Preferred, check_name

__all__ = ["CField", "IField", "ICField"]


class _Field(Element):
    def __init__(self, name, coords):
        coords = list(coords)
        if not coords:
            raise ParameterError(f"element '{name}' ({self.kind}): coords is empty; "
                                 f"expected at least one coordinate")
        names = [c.name if isinstance(c, sympy.Symbol) else c for c in coords]
        for c in names:
            check_name(c, f"coordinate of '{name}'")
        if len(set(names)) != len(names):
            raise ParameterError(f"element '{name}' ({self.kind}): coordinate names repeat: "
                                 f"{names}")
        self.coord_names = tuple(names)
        self.port_names = tuple(names)
        self._given = [c for c in coords if isinstance(c, sympy.Symbol)]
        super().__init__(name)

    def _q(self):
        return [sympy.Symbol(f"q_{self.name}.{c}") for c in self.coord_names]

    def _p(self):
        return [sympy.Symbol(f"p_{self.name}.{c}") for c in self.coord_names]

    def _take(self, value, args, what, matrix=False):
        """Evaluate a user function on symbols, or rename the symbols of a given
        expression to the field's states."""
        if callable(value):
            try:
                value = value(*args)
            except Exception as exc:  # the user's function
                raise ParameterError(f"element '{self.name}' ({self.kind}): calling {what} "
                                     f"on the coordinate symbols failed: {exc}") from exc
        where = f"element '{self.name}' ({self.kind}): {what}"
        value = sympy.Matrix(_entries(value, where)) if matrix else as_expression(value, where)
        if self._given:
            value = value.xreplace(dict(zip(self._given, args[0])))
        return value


class CField(_Field):
    """Capacitive field with energy ``H(q)``; ``energy=lambda q: ...``.

    Parameters
    ----------
    name : str
    coords : sequence of str
        The coordinate (port) names; the states are ``q_<name>.<coord>``.
    energy : callable or sympy.Expr
        ``H(q)`` [J]: a function of the list of states, or an expression in
        symbols named as ``coords``.
    """
    kind = "C-field"

    def __init__(self, name, coords, energy):
        super().__init__(name, coords)
        self.q = tuple(self._q())
        self.energy = self._take(energy, (list(self.q),), "energy")
        self.efforts = tuple(sympy.diff(self.energy, qi) for qi in self.q)

    def state_symbols(self):
        return self.q

    def causal_rule(self):
        return Preferred({c: True for c in self.coord_names})

    def expressions(self):
        return [self.energy]

    def laws(self, pv, effort_out):
        outs = [(("e", c), e) for c, e in zip(self.coord_names, self.efforts)]
        rates = [(qi, pv[c].f) for c, qi in zip(self.coord_names, self.q)]
        return outs, rates


class IField(_Field):
    """Inertial field with energy ``H(p)``; ``energy=lambda p: ...``.

    Parameters
    ----------
    name : str
    coords : sequence of str
        The coordinate (port) names; the states are ``p_<name>.<coord>``.
    energy : callable or sympy.Expr
        ``H(p)`` [J]: a function of the list of states, or an expression in
        symbols named as ``coords``.
    """
    kind = "I-field"

    def __init__(self, name, coords, energy):
        super().__init__(name, coords)
        self.p = tuple(self._p())
        self.energy = self._take(energy, (list(self.p),), "energy")
        self.flows = tuple(sympy.diff(self.energy, pi) for pi in self.p)

    def state_symbols(self):
        return self.p

    def causal_rule(self):
        return Preferred({c: False for c in self.coord_names})

    def expressions(self):
        return [self.energy]

    def laws(self, pv, effort_out):
        outs = [(("f", c), f) for c, f in zip(self.coord_names, self.flows)]
        rates = [(pi, pv[c].e) for c, pi in zip(self.coord_names, self.p)]
        return outs, rates


class ICField(_Field):
    """Mechanical IC-field, Hamiltonian (``hamiltonian=``) or Lagrangian
    (``mass_matrix=`` and ``potential=``) form; see the module docstring.

    Parameters
    ----------
    name : str
    coords : sequence of str or sympy.Symbol
        Coordinate names (ports, in order).
    hamiltonian : callable(q, p) or expression, optional
    mass_matrix : callable(q) or Matrix, optional
        Symmetric positive definite ``M(q)``.
    potential : callable(q) or expression, optional
        ``V(q)``; zero if omitted.
    kinetic_gradient : callable(q, v) or sequence, optional
        ``∂T/∂q`` at fixed velocities, if the caller can give it more cheaply
        than differentiating ``½ vᵀ M(q) v``.
    """
    kind = "IC-field"

    def __init__(self, name, coords, hamiltonian=None, mass_matrix=None, potential=None,
                 kinetic_gradient=None):
        super().__init__(name, coords)
        if (hamiltonian is None) == (mass_matrix is None):
            raise ParameterError(
                f"element '{name}' (IC-field): give exactly one of hamiltonian= or "
                f"mass_matrix= (with potential=)")
        self.q, self.p = tuple(self._q()), tuple(self._p())
        self.v = tuple(sympy.Symbol(f"v_{name}.{c}") for c in self.coord_names)
        n = len(self.q)
        if hamiltonian is not None:
            if potential is not None:
                raise ParameterError(f"element '{name}' (IC-field): potential= goes with "
                                     f"mass_matrix=; include it in the hamiltonian instead")
            self.form = "hamiltonian"
            self.hamiltonian = self._take(hamiltonian, (list(self.q), list(self.p)),
                                          "hamiltonian") if callable(hamiltonian) \
                else self._rename_qp(as_expression(hamiltonian,
                                                   f"element '{name}' (IC-field): hamiltonian"))
            self.mass_matrix = None
            self.potential = None
            self.kinetic_gradient = None
        else:
            self.form = "lagrangian"
            M = self._take(mass_matrix, (list(self.q),), "mass_matrix", matrix=True)
            if M.shape != (n, n):
                raise ParameterError(f"element '{name}' (IC-field): mass_matrix is "
                                     f"{M.shape[0]}×{M.shape[1]}; expected {n}×{n}")
            if any(sympy.simplify(M[i, j] - M[j, i]) != 0
                   for i in range(n) for j in range(i + 1, n) if M[i, j] != M[j, i]):
                raise ParameterError(f"element '{name}' (IC-field): mass_matrix is not "
                                     f"symmetric; expected M = Mᵀ")
            self.mass_matrix = M
            self.potential = (self._take(potential, (list(self.q),), "potential")
                              if potential is not None else sympy.S.Zero)
            self.hamiltonian = None
            if kinetic_gradient is not None:
                grad = kinetic_gradient(list(self.q), list(self.v)) \
                    if callable(kinetic_gradient) else kinetic_gradient
                grad = tuple(as_expression(g, f"element '{name}' (IC-field): "
                                              f"kinetic_gradient[{i}]")
                             for i, g in enumerate(grad))
                if len(grad) != n:
                    raise ParameterError(f"element '{name}' (IC-field): kinetic_gradient "
                                         f"has {len(grad)} entries; expected {n}")
                self.kinetic_gradient = grad
            else:
                self.kinetic_gradient = None

    def _rename_qp(self, expr):
        if not self._given:
            return expr
        return expr.xreplace(dict(zip(self._given, self.q)))

    def state_symbols(self):
        return self.q + self.p

    def causal_rule(self):
        return Preferred({c: False for c in self.coord_names})

    def expressions(self):
        if self.form == "hamiltonian":
            return [self.hamiltonian]
        return list(self.mass_matrix) + [self.potential] + list(self.kinetic_gradient or ())

    def symbol_renames(self, new_name):
        mapping = super().symbol_renames(new_name)
        for c, vi in zip(self.coord_names, self.v):
            mapping[vi] = sympy.Symbol(f"v_{new_name}.{c}")
        return mapping


def _entries(value, where):
    """A matrix given as nested sequences, with every entry read by
    :func:`~bondgraph.symbols.as_expression` (text is parsed, never evaluated)."""
    if isinstance(value, (list, tuple)):
        return [_entries(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, sympy.MatrixBase):
        return value
    return as_expression(value, where)
