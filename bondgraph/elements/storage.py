"""One-port storage elements, in Hamiltonian form.

``C`` stores potential energy in its displacement ``q`` (state ``q_<name>``)::

    ─────⇀ C      q̇ = f,   e = ∂H/∂q  (linear: H = q²/(2c), e = q/c)

``I`` stores kinetic energy in its momentum ``p`` (state ``p_<name>``)::

    ─────⇀ I      ṗ = e,   f = ∂H/∂p  (linear: H = p²/(2m), f = p/m)

A linear element takes its parameter (compliance ``c``, inertance ``m``); a
nonlinear one takes ``energy=`` (H) or ``law=`` (the effort of a C, the flow of
an I), each a function of the state symbol or an expression in it:
``C("spring", law=lambda q: k*q**3)`` or, the same,
``C("spring", law=k*Symbol("q_spring")**3)``. The energy of a ``law=``
element is its integral from 0, computed when first needed and once per
distinct law (:func:`law_energy`). Integral causality is preferred, and
offered to nonlinear storage before linear storage (see
:mod:`bondgraph.causality`); in derivative causality the equation step
eliminates the element (see :mod:`bondgraph.equations`).
"""

import sympy

from ..exceptions import ParameterError
from ..symbols import as_expression
from .base import Element, Preferred

__all__ = ["C", "I", "law_energy"]


class _Storage(Element):
    port_names = ("p",)
    _state_prefix = "?"
    _param_name = "?"
    _symbol_prefix = "?"
    #: True when integral causality sets the effort (C), False when it sets the flow (I).
    _integral_effort_out = None

    def __init__(self, name, value=None, energy=None, law=None):
        super().__init__(name)
        self.state = sympy.Symbol(f"{self._state_prefix}_{name}")
        given = [k for k, v in (("value", value), ("energy", energy), ("law", law))
                 if v is not None]
        if len(given) != 1:
            raise ParameterError(
                f"element '{name}' ({self.kind}): give exactly one of "
                f"{self._param_name}, energy= or law=; got {given or 'none'}")
        self._linear = None
        # The energy of a law= element is integrated when first asked for
        # (see `energy`), not here.
        self._energy = None
        if value is not None:
            self.parameter = self._param(value, f"{self._symbol_prefix}_{name}",
                                         self._param_name, positive=True)
            if self.state in getattr(self.parameter, "free_symbols", ()):
                raise ParameterError(
                    f"element '{name}' ({self.kind}): {self._param_name} given as "
                    f"{self.parameter}, which is this element's own state {self.state}; "
                    f"choose another parameter name")
            self._energy = self.state ** 2 / (2 * self.parameter)
            self.output = self.state / self.parameter
            self._linear = True
        else:
            self.parameter = None
            if energy is not None:
                self._energy = as_expression(_call(energy, self.state, self),
                                             f"element '{name}' ({self.kind}): energy")
                self.output = sympy.diff(self._energy, self.state)
            else:
                self.output = as_expression(_call(law, self.state, self),
                                            f"element '{name}' ({self.kind}): law")

    @property
    def energy(self):
        """The stored energy ``H(state)``; for a ``law=`` element, the integral of
        the law from 0, computed on first use and once per distinct law."""
        if self._energy is None:
            self._energy = law_energy(self.output, self.state)
        return self._energy

    @property
    def is_linear(self):
        """Whether the output is proportional to the state (a constant parameter)."""
        if self._linear is None:
            self._linear = sympy.diff(self.output, self.state, 2) == 0 \
                and self.output.xreplace({self.state: 0}) == 0
        return self._linear

    def state_symbols(self):
        return (self.state,)

    def causal_rule(self):
        return Preferred({"p": self._integral_effort_out}, linear=self.is_linear)

    def expressions(self):
        return [self.energy, self.output]


class C(_Storage):
    """Capacitive storage (spring, compliance): ``q̇ = f``, ``e = ∂H/∂q``.

    Parameters
    ----------
    name : str
    c : number, str or sympy.Expr, optional
        Compliance (1/stiffness); linear law ``e = q/c``.
    energy, law : callable, optional
        ``H(q)`` or ``e(q)`` for a nonlinear element.
    """
    kind = "C"
    _state_prefix = "q"
    _param_name = "c"
    _symbol_prefix = "C"
    _integral_effort_out = True

    def __init__(self, name, c=None, energy=None, law=None):
        super().__init__(name, c, energy, law)

    def laws(self, pv, effort_out):
        """Integral causality: the effort out, and the state's rate."""
        return [(("e", "p"), self.output)], [(self.state, pv["p"].f)]


class I(_Storage):
    """Inertial storage (mass, inertance): ``ṗ = e``, ``f = ∂H/∂p``.

    Parameters
    ----------
    name : str
    m : number, str or sympy.Expr, optional
        Inertance (mass, moment of inertia, inductance); ``f = p/m``.
    energy, law : callable, optional
        ``H(p)`` or ``f(p)`` for a nonlinear element.
    """
    kind = "I"
    _state_prefix = "p"
    _param_name = "m"
    _symbol_prefix = "I"
    _integral_effort_out = False

    def __init__(self, name, m=None, energy=None, law=None):
        super().__init__(name, m, energy, law)

    def laws(self, pv, effort_out):
        return [(("f", "p"), self.output)], [(self.state, pv["p"].e)]


#: ∫₀ˣ law, by the law written in placeholder symbols (see law_energy).
_ENERGY_CACHE = {}
_ENERGY_CACHE_SIZE = 4096


def law_energy(law: sympy.Expr, state: sympy.Symbol) -> sympy.Expr:
    """``∫₀^state law(s) ds``, integrated once per distinct law.

    Parameters
    ----------
    law : sympy.Expr
        The element's output (effort of a C, flow of an I) in its state.
    state : sympy.Symbol
        The state symbol.

    ``sympy.integrate`` costs 5–30 ms a law; a model often has many elements
    with the same law and different parameters (``k1*q1**3``, ``k2*q2**3``).
    The law is rewritten in placeholders -- the state and every other free
    symbol, ordered by name, each with the same assumptions (which decide how
    SymPy integrates) -- integrated once, and the result mapped back. When
    the integral has no closed form in the functions generated code
    evaluates, it is the 16-point Gauss–Legendre rule of the law instead.
    """
    others = sorted(law.free_symbols - {state}, key=lambda s: (s.name, type(s).__name__))
    x = sympy.Symbol("_bg_x")
    to_canonical = {state: x}
    to_canonical.update({s: sympy.Symbol(f"_bg_a{i}", **s.assumptions0)
                         for i, s in enumerate(others)})
    key = law.xreplace(to_canonical)
    if key not in _ENERGY_CACHE:
        if len(_ENERGY_CACHE) >= _ENERGY_CACHE_SIZE:
            _ENERGY_CACHE.clear()
        s = sympy.Symbol("_bg_s")
        energy = sympy.integrate(key.xreplace({x: s}), (s, 0, x))
        if not _elementary(energy):
            energy = _gauss_legendre(key, x)
        _ENERGY_CACHE[key] = energy
    back = {v: k for k, v in to_canonical.items()}
    return _ENERGY_CACHE[key].xreplace(back)


#: Functions the generated code (Python and C) evaluates.
_ELEMENTARY = (sympy.exp, sympy.log, sympy.sin, sympy.cos, sympy.tan, sympy.asin,
               sympy.acos, sympy.atan, sympy.atan2, sympy.sinh, sympy.cosh, sympy.tanh,
               sympy.asinh, sympy.acosh, sympy.atanh, sympy.Abs, sympy.sign,
               sympy.Heaviside, sympy.Piecewise, sympy.Max, sympy.Min, sympy.erf,
               sympy.floor, sympy.ceiling)
_GL_RULE = []


def _elementary(expr):
    return not expr.has(sympy.Integral) and all(
        isinstance(f, _ELEMENTARY) for f in expr.atoms(sympy.Function))


def _gauss_legendre(law, x):
    """``∫₀ˣ law`` by the 16-point Gauss–Legendre rule, when SymPy finds no
    closed form in elementary functions (``sin(q³)`` integrates to a
    hypergeometric function, which generated code cannot evaluate). The rule
    is exact for polynomial laws of degree ≤ 31, and for a law smooth on
    ``[0, x]`` accurate to rounding."""
    if not _GL_RULE:
        from sympy.integrals.quadrature import gauss_legendre
        _GL_RULE.extend(zip(*gauss_legendre(16, 20)))
    return x / 2 * sympy.Add(*(w * law.xreplace({x: x * (1 + node) / 2})
                               for node, w in _GL_RULE))


def _call(fn, arg, element):
    """The law as an expression of the state: ``fn`` is a function of the state
    symbol, or an expression already written in it (``q_<name>``/``p_<name>``)."""
    if isinstance(fn, str):
        fn = as_expression(fn, f"element '{element.name}' ({element.kind}): energy/law")
    if isinstance(fn, sympy.Basic):
        return fn
    if not callable(fn):
        raise ParameterError(
            f"element '{element.name}' ({element.kind}): energy=/law= must be an expression "
            f"in {arg} or a function of the state symbol; got {fn!r}")
    try:
        return fn(arg)
    except Exception as exc:  # the user's function
        raise ParameterError(
            f"element '{element.name}' ({element.kind}): calling its energy/law function "
            f"on the state symbol {arg} failed: {exc}") from exc
