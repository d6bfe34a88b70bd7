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
from .language.atoms import Input, Signal
from .checks import is_number

__all__ = ["t", "Input", "Signal", "inputs", "as_parameter", "as_expression", "substitute"]

#: Time.
t = sympy.Symbol("t")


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
    if is_number(value):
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
    (:func:`bondgraph.language.parser.parse_expression`: never evaluated as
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
    if is_number(value):
        return sympy.sympify(value)
    if isinstance(value, str):
        from .exceptions import ModelFileError
        from .language.parser import parse_expression
        try:
            return parse_expression(value, where=where)
        except ModelFileError as exc:
            raise ParameterError(str(exc)) from None
    raise ParameterError(f"{where}: got {value!r:.60} ({type(value).__name__}); expected a "
                         f"SymPy expression, a number or an expression as text")


def substitute(expr: sympy.Basic, mapping: dict, unevaluated: tuple = (sympy.Max, sympy.Min),
               memo: dict | None = None) -> sympy.Basic:
    """``expr.xreplace(mapping)``, sharing the rebuilt subtrees and rebuilding
    the nodes of the classes ``unevaluated`` without evaluation.

    Their constructors simplify the arguments (Max and Min compare every
    pair: SymPy's ``_find_localzeros``); the arguments were compared when the
    node was first built, and a substitution of symbols finds nothing there
    a number would not show (it took 49 of the RGD drilling model's 70 s of
    profiled derivation).

    Parameters
    ----------
    expr : sympy.Basic
    mapping : dict
        What replaces what (as for ``xreplace``).
    unevaluated : tuple of type
        The node classes rebuilt with ``evaluate=False``.
    memo : dict, optional
        Subtrees already rebuilt (shared between calls with one mapping).
    """
    memo = {} if memo is None else memo

    def walk(e):
        found = memo.get(e)
        if found is not None:
            return found
        if e in mapping:
            out = mapping[e]
        elif not e.args:
            out = e
        else:
            args = tuple(walk(a) for a in e.args)
            if all(a is b for a, b in zip(args, e.args)):
                out = e
            elif isinstance(e, unevaluated):
                out = e.func(*args, evaluate=False)
            else:
                out = e.func(*args)
        memo[e] = out
        return out

    return walk(expr)
