"""Integrators that run in C, compiled together with a model's right-hand side.

``RK45`` is the explicit Dormand–Prince 5(4) pair with the step-size control
of :class:`scipy.integrate.RK45`, reproduced step for step: the same initial
step selection (Hairer, Nørsett & Wanner, *Solving ODEs I*, II.4), the same
RMS error norm with ``scale = atol + rtol·max(|y|, |y_new|)``, the same
safety factor 0.9 and factor bounds [0.2, 10] (no growth right after a
rejection), and the same 4th-order dense output (Shampine's ``P`` matrix),
used for output at requested times ``t_eval``. With the same ``rtol``,
``atol``, ``max_step`` and ``first_step`` it takes the same steps as
``solve_ivp(method="RK45")`` up to rounding, and counts ``nfev`` the same
way; only the per-step Python overhead is gone.

Inputs
------
The loop runs without Python, so inputs are given to it as data: every input
is a piecewise-linear table ``(t_k, u_k)`` held constant outside its range
(``numpy.interp`` semantics); a constant is a table of one point. Inputs that
are expressions of time belong in the model itself (an element's law may
use ``bondgraph.t``); they are then compiled with the right-hand side.
Arbitrary Python callables cannot be called from the loop: the ``simulate``
wrapper then uses ``solve_ivp`` with the compiled right-hand side instead.

The loop's C is ``bondgraph/numeric/csrc/rk45.c``; it compiles as it is after
:func:`loops_header` (the prototypes of the model's functions and its sizes,
as constants the model's unit defines, :func:`loops_glue`): one object of
the loops, compiled once per compiler and flags, is linked into every model.
"""

import ctypes

from .static_c import c_file

__all__ = ["CSolution", "C_METHODS", "LOOP_FILES", "loops_glue", "loops_header", "loops_source"]

#: Methods whose stepping loop runs in C.
C_METHODS = ("RK45",)

#: Status codes of ``bg_integrate_rk45``.
STATUS_MESSAGES = {
    0: "The solver successfully reached the end of the integration interval.",
    -1: "Required step size is less than spacing between numbers.",
    -2: "The right-hand side failed",
    -3: "Out of memory while storing the output.",
    -4: "An integration step was longer than a delay (it would read a history not yet "
        "recorded); give max_step below the shortest delay.",
}


class CSolution(ctypes.Structure):
    """Mirror of the C ``bg_solution`` struct (output arrays owned by C)."""
    _fields_ = [("t", ctypes.POINTER(ctypes.c_double)),
                ("y", ctypes.POINTER(ctypes.c_double)),
                ("n", ctypes.c_long), ("cap", ctypes.c_long),
                ("nfev", ctypes.c_long), ("njev", ctypes.c_long), ("nlu", ctypes.c_long),
                ("nsteps", ctypes.c_long), ("nrejected", ctypes.c_long),
                ("status", ctypes.c_int), ("rhs_code", ctypes.c_int),
                ("t_last", ctypes.c_double),
                # The first state (index, else -1) whose trial value or rate was
                # not finite, and the time of that trial.
                ("bad_state", ctypes.c_int), ("t_bad", ctypes.c_double)]



_SIG = "double t, const double *x, const double *u, const double *p"


def loops_header() -> str:
    """What the loops (this module's, :mod:`~bondgraph.numeric.implicit`'s and
    :mod:`~bondgraph.numeric.batch`'s) need of a model to compile on their own:
    the same for every model, so that one compiled object of the loops serves
    them all (:func:`~bondgraph.numeric.toolchain.compile_shared`). The sizes
    are constants the model's unit defines (:func:`loops_glue`)."""
    return "\n".join([
        "#include <math.h>", "#include <string.h>",
        "extern const int bg_nx, bg_nu, bg_nz, bg_nd;",
        f"int bg_rhs({_SIG}, double *z, double *dx);",
        f"int bg_jacobian({_SIG}, double *z, double *J);",
        f"int bg_history_reset({_SIG});",
        f"int bg_history_push({_SIG}, const double *dx);",
        f"int bg_history_overran({_SIG});"]) + "\n"


def loops_glue(eqs, jacobian=True) -> str:
    """What a model's unit adds for the loops: its sizes, and the functions
    the loops name that this model has not (the history of a model without
    delays, the Jacobian of one built without), which the loops never call
    for it (``bg_nd == 0``; the BDF is not offered without a Jacobian)."""
    lines = ["/* For the integration loops (bondgraph.numeric.integrators). */",
             f"const int bg_nx = {len(eqs.states)}, bg_nu = {len(eqs.inputs)}, "
             f"bg_nz = {len(eqs.algebraic)}, bg_nd = {len(eqs.delays)};"]
    unused = "(void)t; (void)x; (void)u; (void)p;"
    if not jacobian:
        lines.append(f"int bg_jacobian({_SIG}, double *z, double *J) "
                     f"{{ {unused} (void)z; (void)J; return -1; }}")
    if not eqs.delays:
        lines += [f"int bg_history_reset({_SIG}) {{ {unused} return 0; }}",
                  f"int bg_history_push({_SIG}, const double *dx) "
                  f"{{ {unused} (void)dx; return 0; }}",
                  f"int bg_history_overran({_SIG}) {{ {unused} return 0; }}"]
    return "\n".join(lines) + "\n"


#: The loops' C files (``bondgraph/numeric/csrc``), in the order they are
#: compiled: the RK45 loop (``bg_integrate_rk45``: input tables, solution
#: storage, RMS norm), the BDF that uses them (:mod:`~bondgraph.numeric.implicit`),
#: the batched RK45 (:mod:`~bondgraph.numeric.batch`).
LOOP_FILES = ("rk45.c", "bdf.c", "batch.c")


def loops_source() -> str:
    """The C of the integration loops (:data:`LOOP_FILES`), compiled after
    :func:`loops_header`."""
    return "".join(c_file(name) for name in LOOP_FILES)
