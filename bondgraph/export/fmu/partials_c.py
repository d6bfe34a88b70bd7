"""Exact partial derivatives for an FMU's directional derivatives, in C:
``B = d(dx/dt)/du``, ``C = dy/dx``, ``D = dy/du`` of an explicit model.

Explicit: no velocities solved from a mass matrix, no algebraic unknowns,
and an analytic model Jacobian (:func:`bondgraph.numeric.ccode.c_source`
decides that: no ``Max``/``Min``/``Piecewise``, at most 20 000 expression
nodes). Then the right-hand side and the outputs are expressions of
``(t, x, u, p)`` alone and SymPy differentiates them directly (each by the
symbols it contains). Other models take central differences along the seed
in the FMU (:mod:`bondgraph.export.fmu.core_c`).
"""

from ...numeric.ccode import _block, _CPrinter, _sparse_jacobian, c_symbol_table

__all__ = ["exact_partials", "partials_c"]


def exact_partials(eqs, jac_analytic):
    """Whether :func:`partials_c` applies to ``eqs``."""
    return bool(jac_analytic) and not eqs.velocities and not eqs.algebraic


def partials_c(eqs, out_exprs):
    """``static int bg_fmu_partials(t, x, u, p, B, C, D)``, row-major:
    ``B[i*NU + j] = d dx_i/d u_j``, ``C[i*NX + j] = d y_i/d x_j``,
    ``D[i*NU + j] = d y_i/d u_j``.

    Parameters
    ----------
    eqs : StateEquations
        An explicit model (:func:`exact_partials`).
    out_exprs : sequence of SymPy expressions
        The outputs, in value-reference order.
    """
    nx, nu, ny = len(eqs.states), len(eqs.inputs), len(out_exprs)
    xs, us = list(eqs.states), list(eqs.inputs)
    groups = [("B", _sparse_jacobian(list(eqs.rhs), us), nu),
              ("C", _sparse_jacobian(list(out_exprs), xs), nx),
              ("D", _sparse_jacobian(list(out_exprs), us), nu)]
    exprs, targets = [], []
    for name, entries, width in groups:
        exprs += [d for _, _, d in entries]
        targets += [f"{name}[{i * width + j}]" for i, j, _ in entries]
    lines = ["static int bg_fmu_partials(double t, const double *x, const double *u, "
             "const double *p, double *B, double *C, double *D)", "{",
             "    (void)t; (void)x; (void)u; (void)p;",
             f"    for (int i = 0; i < {nx * nu}; ++i) B[i] = 0.0;",
             f"    for (int i = 0; i < {ny * nx}; ++i) C[i] = 0.0;",
             f"    for (int i = 0; i < {ny * nu}; ++i) D[i] = 0.0;"]
    lines += _block(exprs, c_symbol_table(eqs), _CPrinter(), targets, tag="pd")
    lines += ["    return BG_OK;", "}"]
    return "\n".join(lines)
