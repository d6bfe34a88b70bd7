"""Delayed values: an expression's value at an earlier point of a monotone variable.

``Delayed(y, lag, along=a)`` stands, inside any element law, for ``y`` at the
past instant ``t*`` when the variable ``a`` was ``a(t) - lag``::

    Delayed(y, lag, a)(t) = y(t*),    a(t*) = a(t) - lag.

With ``along=t`` (the default) it is the transport delay ``y(t - lag)``. With
``along`` a monotone state such as a bit's angle ``Phi``, ``lag = 2 pi / n``
gives ``y`` one blade-passage earlier: the state-dependent delay of a drag
bit's depth of cut (Richard, Germay & Detournay 2007) becomes a constant
delay in the angle.

How the delay is integrated
---------------------------
The equation step replaces each distinct ``Delayed`` by a symbol (a
*history value*, :class:`~bondgraph.equations.DelayedValue`). The numeric
layers keep a history of ``(t, a, y, da/dt, dy/dt)`` recorded after every
accepted integration step, and evaluate a history value by finding the
interval where ``a`` passed ``a(t) - lag`` and interpolating there with cubic
Hermite polynomials in time (both ``a(t)`` and ``y(t)``; fourth-order
accurate, like the integrator's own dense output). Only new maxima of ``a``
are recorded, so the history is a function of ``a`` even when ``a`` runs
back for a while (a bit turning backwards re-crosses rock already cut). The
step size must stay below the delay, which the integrators check (a step
longer than the time ``a`` takes to advance by ``lag`` would read a history
that is not yet written). Before the start, the history is constant: ``y``
at the start plus ``initial`` (an expression of parameters).

Refining the history means refining the steps it is recorded at: the
convergence of a delayed model is shown by halving ``max_step`` (tests, and
the bit-rock example).
"""

import sympy

__all__ = ["Delayed"]


class Delayed(sympy.Function):
    """``Delayed(y, lag, along=t, initial=0)``: ``y`` when ``along`` was
    ``along(t) - lag`` (see the module docstring).

    Parameters
    ----------
    y : expression
        Of states, time and parameters.
    lag : expression
        Positive; parameters (or a number).
    along : expression, optional
        A variable that grows with time (a state, or ``t``); default ``t``.
    initial : expression, optional
        The history before the start is ``y(start) + initial``.
    """

    nargs = 4

    @classmethod
    def eval(cls, *args):
        return None          # never evaluated: the numeric layer looks it up

    def __new__(cls, y, lag, along=None, initial=0, **kwargs):
        from .symbols import t
        along = t if along is None else along
        return super().__new__(cls, sympy.sympify(y), sympy.sympify(lag),
                               sympy.sympify(along), sympy.sympify(initial), **kwargs)

    @property
    def value(self):
        return self.args[0]

    @property
    def lag(self):
        return self.args[1]

    @property
    def along(self):
        return self.args[2]

    @property
    def initial(self):
        return self.args[3]

    def _eval_derivative(self, s):
        # History values are inputs to the right-hand side at each evaluation;
        # their dependence on the current state (through along(t)) is left to
        # finite-difference Jacobians.
        return sympy.S.Zero
