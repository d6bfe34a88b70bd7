"""Which knowns (states and inputs) each unknown of an FMU (a state
derivative or an output) depends on: the ``dependencies`` of
``ModelStructure`` (FMI 2.0 ``<Derivatives>``/``<Outputs>``, FMI 3.0
``<ContinuousStateDerivative>``/``<Output>``).

Read from the symbols of the staged form: an expression depends on the
states and inputs it contains; if it contains a velocity ``v`` (solved from
``M v = b``), also on every state and input of ``M`` and ``b``; if it
contains an algebraic unknown ``z`` (``g(z) = 0``), also on every state and
input of the residuals. The lists may therefore name a known the value does
not depend on after all (a superset, which the standard allows: it promises
no zero there), never miss one.
"""

import sympy

__all__ = ["dependencies"]


def dependencies(eqs, exprs):
    """The knowns of each expression.

    Parameters
    ----------
    eqs : StateEquations
    exprs : sequence of SymPy expressions
        In terms of time, states, inputs, parameters, velocities and
        algebraic unknowns.

    Returns
    -------
    list of list of str
        Per expression, the names of the states and inputs it depends on, in
        the order states then inputs.
    """
    knowns = list(eqs.states) + list(eqs.inputs)
    known_set = set(knowns)
    z_set, v_set = set(eqs.algebraic), set(eqs.velocities)

    def direct(e):
        return sympy.sympify(e).free_symbols

    via_z = set()
    for r in getattr(eqs, "residuals", ()) if z_set else ():
        via_z |= direct(r) & known_set
    via_v = set()
    if v_set:
        stage = set()
        for e in list(eqs.mass_matrix) + list(eqs.momenta):
            stage |= direct(e)
        via_v = (stage & known_set) | (via_z if stage & z_set else set())
    out = []
    for e in exprs:
        syms = direct(e)
        deps = syms & known_set
        if syms & v_set:
            deps |= via_v
        if syms & z_set:
            deps |= via_z
        out.append([s.name for s in knowns if s in deps])
    return out
