"""The symbolic steps several stages take: substitution and linear solves."""

from __future__ import annotations

import sympy

from ..exceptions import UnresolvableError
from ..symbols import substitute

__all__ = ["replace", "solve_linear", "sub"]


def sub(expr, values):
    """``expr`` with ``values`` substituted (None stays None).

    Parameters
    ----------
    expr : sympy.Expr or None
    values : dict
    """
    if expr is None:
        return None
    if not values:
        return expr
    return replace(expr, values)


def replace(expr, table):
    """``expr.xreplace(table)``, except that the Min and Max it rebuilds stay
    unevaluated (:func:`bondgraph.symbols.substitute`)."""
    if not isinstance(expr, sympy.Basic):
        if isinstance(expr, sympy.MatrixBase):
            return expr.applyfunc(lambda e: substitute(e, table))
        return expr.xreplace(table)
    return substitute(expr, table)


def solve_linear(A, b, message, names):
    """The solution of ``A x = b``; UnresolvableError(``message``, ``names``)
    if ``A`` is singular.

    Parameters
    ----------
    A, b : sympy.Matrix
    message : str
    names : list of str
        The elements involved.
    """
    # The determinant only where it is cheap: a singular larger system fails in LU.
    if A.shape[0] <= 4 and sympy.simplify(A.det(method="berkowitz")) == 0:
        raise UnresolvableError(message, names)
    try:
        return A.LUsolve(b)
    except (ValueError, ZeroDivisionError):
        raise UnresolvableError(message, names) from None
