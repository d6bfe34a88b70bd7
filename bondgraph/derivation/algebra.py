"""The symbolic steps several stages take: substitution and linear solves."""

from __future__ import annotations

import sympy

from ..exceptions import UnresolvableError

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
    unevaluated.

    Their arguments were compared when they were first built; evaluating
    them again after a substitution repeats SymPy's pairwise comparisons of
    the arguments (``_find_localzeros``), which took 49 of the RGD drilling
    model's 70 s of derivation, to find nothing a number would not show.
    """
    if not isinstance(expr, sympy.Basic):
        if isinstance(expr, sympy.MatrixBase):
            return expr.applyfunc(lambda e: replace(e, table))
        return expr.xreplace(table)
    memo = {}

    def walk(e):
        found = memo.get(e)
        if found is not None:
            return found
        if e in table:
            out = table[e]
        elif not e.args:
            out = e
        else:
            args = tuple(walk(a) for a in e.args)
            if all(a is b for a, b in zip(args, e.args)):
                out = e
            elif isinstance(e, (sympy.Max, sympy.Min)):
                out = e.func(*args, evaluate=False)
            else:
                out = e.func(*args)
        memo[e] = out
        return out

    return walk(expr)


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
