"""One-port storage elements, in Hamiltonian form.

``C`` stores potential energy in its displacement ``q`` (state ``q_<name>``)::

    ─────⇀ C      q̇ = f,   e = ∂H/∂q  (linear: H = q²/(2c), e = q/c)

``I`` stores kinetic energy in its momentum ``p`` (state ``p_<name>``)::

    ─────⇀ I      ṗ = e,   f = ∂H/∂p  (linear: H = p²/(2m), f = p/m)

A linear element takes its parameter (compliance ``c``, inertance ``m``); a
nonlinear one takes ``energy=`` (H) or ``law=`` (the effort of a C, the flow of
an I), each a function of the state symbol or an expression in it:
``C("spring", law=lambda q: k*q**3)`` or, the same,
``C("spring", law=k*Symbol("q_spring")**3)``. Integral
causality is preferred; in derivative causality the equation step eliminates
the element (see :mod:`bondgraph.equations`).
"""

import sympy

from ..exceptions import ParameterError
from ..symbols import as_expression
from .base import Element, Preferred

__all__ = ["C", "I"]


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
        if value is not None:
            self.parameter = self._param(value, f"{self._symbol_prefix}_{name}",
                                         self._param_name, positive=True)
            if self.state in getattr(self.parameter, "free_symbols", ()):
                raise ParameterError(
                    f"element '{name}' ({self.kind}): {self._param_name} given as "
                    f"{self.parameter}, which is this element's own state {self.state}; "
                    f"choose another parameter name")
            self.energy = self.state ** 2 / (2 * self.parameter)
            self.output = self.state / self.parameter
        else:
            self.parameter = None
            if energy is not None:
                self.energy = as_expression(_call(energy, self.state, self),
                                            f"element '{name}' ({self.kind}): energy")
                self.output = sympy.diff(self.energy, self.state)
            else:
                self.output = as_expression(_call(law, self.state, self),
                                            f"element '{name}' ({self.kind}): law")
                dummy = sympy.Dummy("s")
                self.energy = sympy.integrate(self.output.xreplace({self.state: dummy}),
                                              (dummy, 0, self.state))

    @property
    def is_linear(self):
        """Whether the output is proportional to the state (a constant parameter)."""
        return sympy.diff(self.output, self.state, 2) == 0 \
            and self.output.xreplace({self.state: 0}) == 0

    def state_symbols(self):
        return (self.state,)

    def causal_rule(self):
        return Preferred({"p": self._integral_effort_out})

    def expressions(self):
        return [self.energy, self.output]


class C(_Storage):
    """Capacitive storage (spring, compliance): ``q̇ = f``, ``e = ∂H/∂q``.

    Parameters
    ----------
    name : str
    c : number, symbol or expression, optional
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
    m : number, symbol or expression, optional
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
