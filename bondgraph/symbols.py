"""Symbols with a meaning the equation layer recognises.

Everything free in an element's expressions is classified by kind:

* ``t`` (this module's :data:`t`, or any ``Symbol("t")``) is time;
* an :class:`Input` is an external input ``u`` supplied at simulation time;
* the state symbols of storage elements (``p_J1``, ``q_spring``) are states;
* anything else is a parameter, whose value may be given a default by the
  element that created it or at simulation time.
"""

from __future__ import annotations

import math
import numbers

import sympy

from .exceptions import ParameterError

__all__ = ["t", "Input", "Signal", "inputs", "as_parameter", "as_expression"]

#: Time.
t = sympy.Symbol("t")


class Signal(sympy.Symbol):
    """The value of an element's signal input ``name``, inside its expressions:
    ``MSe("motor", Signal("torque"))``. A symbol class of its own, so it never
    equals a parameter of the same name."""


class Input(sympy.Symbol):
    """An external input signal, e.g. ``Input("V")``.

    An Input is a SymPy symbol of its own class, so it never equals a parameter
    of the same name. Its value is given to :func:`bondgraph.simulate` as a
    number or a function of time.

    Parameters
    ----------
    name : str
    derivative : str, optional
        The name of the input that carries this one's time derivative. It is
        used only when the equations need ``du/dt`` -- a storage element in
        derivative causality driven by the input (a voltage source across a
        capacitor: ``i = C dV/dt``). Without it the derivative is the input
        ``<name>_dot``. Either way it is an ordinary input of the equations,
        listed in :attr:`StateEquations.input_derivatives
        <bondgraph.equations.StateEquations>`; :func:`bondgraph.simulate`
        takes it by name, or with the input as a pair of functions
        ``inputs={"V": (V, dV)}``, and sets it to 0 for a constant input.

    Examples
    --------
    >>> Input("V", derivative="dV").derivative
    dV
    >>> Input("V").derivative
    V_dot
    >>> Input("V", derivative="dV") == Input("V")
    False
    """

    def __new__(cls, name, derivative=None, **assumptions):
        if derivative is None:
            return super().__new__(cls, name, **assumptions)
        if isinstance(derivative, sympy.Symbol):
            derivative = derivative.name
        if not isinstance(derivative, str) or not derivative or derivative == name:
            raise ParameterError(
                f"input '{name}': derivative={derivative!r}; expected the name of another "
                f"input (a non-empty string other than '{name}')")
        # Not SymPy's cached constructor: the declaration is part of the
        # symbol's identity, like a Dummy's index.
        cls._sanitize(assumptions, cls)
        obj = sympy.Symbol.__xnew__(cls, name, **assumptions)
        obj._derivative_name = derivative
        return obj

    _derivative_name = None

    @property
    def derivative(self):
        """The input that carries ``d(self)/dt`` (see the class docstring)."""
        return Input(self._derivative_name or f"{self.name}_dot")

    @property
    def declared_derivative(self):
        """The name given as ``derivative=``, or None."""
        return self._derivative_name

    def _hashable_content(self):
        return super()._hashable_content() + ((self._derivative_name,)
                                              if self._derivative_name else ())

    def _sympyrepr(self, printer):
        text = printer._print_Symbol(self)
        if self._derivative_name:
            text = f"{text[:-1]}, derivative={self._derivative_name!r})"
        return text

    def __getnewargs_ex__(self):
        args, kwargs = super().__getnewargs_ex__()
        if self._derivative_name:
            kwargs = dict(kwargs, derivative=self._derivative_name)
        return args, kwargs


def inputs(names: str) -> tuple[Input, ...]:
    """Create several inputs at once: ``u1, u2 = inputs("u1 u2")``.

    Parameters
    ----------
    names : str
        Names separated by spaces or commas.

    Returns
    -------
    tuple of Input
    """
    return tuple(Input(n) for n in names.replace(",", " ").split())


def as_parameter(value: float | str | sympy.Expr, symbol_name: str, element: str, what: str, positive: bool = False,
                 nonzero: bool = False) -> tuple[sympy.Expr, dict]:
    """Turn a user-given parameter into a SymPy expression.

    A number becomes a named parameter symbol (``symbol_name``) whose default
    value is recorded, so that a parameter study needs no rebuild; a string
    becomes a symbol of that name; a SymPy expression is taken as it is.

    Parameters
    ----------
    value : number, str or sympy.Expr
        What the user gave (in the element's units).
    symbol_name : str
        The parameter symbol's name for a number (``"C_spring"``).
    element : str
        The element's name, for error messages.
    what : str
        The parameter's role (``"compliance"``), for error messages.
    positive, nonzero : bool
        Require a number > 0 / != 0.

    Returns
    -------
    (sympy.Expr, dict)
        The expression and ``{symbol: default}`` for a number (else empty).
    """
    if isinstance(value, sympy.Basic):
        if value.is_number:
            return _number_parameter(complex(value).real if value.is_real is not False
                                     else value, symbol_name, element, what, positive, nonzero)
        return value, {}
    if isinstance(value, str):
        if not value.isidentifier():
            raise ParameterError(
                f"element '{element}': parameter '{what}' given as the string {value!r}; "
                f"expected a number, a SymPy expression or an identifier-like symbol name")
        from .names import check_parameter_name
        check_parameter_name(value, element, what)
        return sympy.Symbol(value), {}
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return _number_parameter(float(value), symbol_name, element, what, positive, nonzero)
    raise ParameterError(
        f"element '{element}': parameter '{what}' given as {value!r} "
        f"({type(value).__name__}); expected a number, a SymPy expression or a symbol name")


def _number_parameter(value, symbol_name, element, what, positive, nonzero):
    if not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ParameterError(
            f"element '{element}': parameter '{what}' = {value!r}; expected a finite real number")
    if positive and value <= 0:
        raise ParameterError(
            f"element '{element}': parameter '{what}' = {value!r}; expected a positive number")
    if nonzero and value == 0:
        raise ParameterError(
            f"element '{element}': parameter '{what}' = 0; expected a non-zero number")
    sym = sympy.Symbol(symbol_name)
    return sym, {sym: float(value)}


def as_expression(value: sympy.Basic | float | str, where: str) -> sympy.Basic:
    """A user-given expression as a SymPy object.

    SymPy objects are taken as they are and numbers become SymPy numbers; a
    string is read by the model-file parser
    (:func:`bondgraph.export.expr_parser.parse_expression`: never evaluated as
    code, ``t`` is time, ``E`` and ``pi`` the constants), so that text means
    the same in the Python API and in model files.

    Parameters
    ----------
    value : sympy.Basic, number or str
    where : str
        Names the owner in the ParameterError raised for anything else.
    """
    if isinstance(value, sympy.Basic):
        return value
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return sympy.sympify(value)
    if isinstance(value, str):
        from .exceptions import ModelFileError
        from .export.expr_parser import parse_expression
        try:
            return parse_expression(value, where=where)
        except ModelFileError as exc:
            raise ParameterError(str(exc)) from None
    raise ParameterError(f"{where}: got {value!r:.60} ({type(value).__name__}); expected a "
                         f"SymPy expression, a number or an expression as text")
