"""Symbols with a meaning the equation layer recognises.

Everything free in an element's expressions is classified by kind:

* ``t`` (this module's :data:`t`, or any ``Symbol("t")``) is time;
* an :class:`Input` is an external input ``u`` supplied at simulation time;
* the state symbols of storage elements (``p_J1``, ``q_spring``) are states;
* anything else is a parameter, whose value may be given a default by the
  element that created it or at simulation time.
"""

import math
import numbers

import sympy

from .exceptions import ParameterError

__all__ = ["t", "Input", "inputs", "as_parameter", "as_expression"]

#: Time.
t = sympy.Symbol("t")


class Input(sympy.Symbol):
    """An external input signal, e.g. ``Input("V")``.

    An Input is a SymPy symbol of its own class, so it never equals a parameter
    of the same name. Its value is given to :func:`bondgraph.simulate` as a
    number or a function of time.
    """


def inputs(names):
    """Create several inputs at once: ``u1, u2 = inputs("u1 u2")``."""
    return tuple(Input(n) for n in names.replace(",", " ").split())


def as_parameter(value, symbol_name, element, what, positive=False, nonzero=False):
    """Turn a user-given parameter into a SymPy expression.

    A number becomes a named parameter symbol (``symbol_name``) whose default
    value is recorded, so that a parameter study needs no rebuild; a string
    becomes a symbol of that name; a SymPy expression is taken as it is.

    Returns ``(expression, defaults)``.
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


def as_expression(value, where):
    """A user-given expression as a SymPy object.

    SymPy objects are taken as they are and numbers become SymPy numbers; a
    string is read by the model-file parser
    (:func:`bondgraph.export.expr_parser.parse_expression`: never evaluated as
    code, ``t`` is time, ``E`` and ``pi`` the constants), so that text means
    the same in the Python API and in model files. ``where`` names the owner
    in the ParameterError raised for anything else.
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
