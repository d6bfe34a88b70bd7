"""Stage 5: the values left to the numeric layer.

Each is a symbol in the equations and a record of how to compute it
(:mod:`.records`): the history value of each :class:`~bondgraph.delay.Delayed`,
and the switching effort of each stick-slip element, which must enter the
rates linearly so that the numeric layer can solve for it.
"""

from __future__ import annotations

import sympy

from ..delay import Delayed
from ..exceptions import UnresolvableError
from ..symbols import Input
from .algebra import replace, sub
from .records import DelayedValue, SwitchingEffort

__all__ = ["delays", "switching"]


def delays(d, rates):
    """Replace every Delayed in the rates by a history-value symbol (kept in
    ``d.delay_symbols`` for the outputs).

    Parameters
    ----------
    d : Derivation
    rates : list
        ``(state, expression)``.

    Returns
    -------
    (rates, tuple of DelayedValue)
    """
    d.delay_symbols = {}
    found = set()
    for _, expr in rates:
        found |= expr.atoms(Delayed)
    for expr in d.flat.outputs.values():
        found |= sympy.sympify(expr).atoms(Delayed)
    specs = []
    for k, dv in enumerate(sorted(found, key=sympy.default_sort_key)):
        if dv.value.atoms(Delayed) or dv.along.atoms(Delayed):
            raise UnresolvableError(f"a Delayed value inside another ({dv}) is not "
                                    f"supported; delay the outer expression once")
        sym = sympy.Dummy(f"h{k}")
        d.delay_symbols[dv] = sym
        specs.append(DelayedValue(sym, dv.value, dv.lag, dv.along, dv.initial,
                                  dv.running_max))
    if not specs:
        return rates, ()
    for spec in specs:
        bad = {s for s in spec.expr.free_symbols | spec.along.free_symbols
               if isinstance(s, Input) or s in d.all_velocities}
        if bad:
            raise UnresolvableError(
                f"Delayed({spec.expr}, {spec.lag}, along={spec.along}) uses "
                f"{sorted(map(str, bad))}; a delayed value and its variable must be "
                f"expressions of states, time and parameters")
    return [(s, replace(expr, d.delay_symbols)) for s, expr in rates], tuple(specs)


def switching(d, found, values, D_values, Ds_absorbed, rhs, mass, mom, res):
    """The stick-slip efforts' records; check that each enters linearly.

    Parameters
    ----------
    d : Derivation
    found : list
        ``(element, effort symbol, inward-flow variable)``.
    values, D_values, Ds_absorbed : dict
        The values of the bond variables and of the placeholders D.
    rhs, mass, mom, res : sympy.ImmutableMatrix or None
        The rates, mass matrix, momenta and residuals.

    Returns
    -------
    list of SwitchingEffort
    """
    out = []
    for el, tau, flow_var in found:
        flow = sub(sub(sub(flow_var, values), D_values), Ds_absorbed)
        flow = d.delay_sub(flow)
        table = d.sig_sub.get(el.name, {})
        slip, static, band = (d.delay_sub(sub(sub(e.xreplace(table), values), D_values))
                              for e in el.switching_law(flow))
        for label, m in (("mass matrix", mass), ("momenta", mom),
                         ("algebraic residuals", res)):
            if m is not None and any(e.has(tau) for e in m):
                raise UnresolvableError(
                    f"StickSlip '{el.name}': its effort enters the {label}; a stick-slip "
                    f"element must act on a port whose effort only drives rates (not "
                    f"through an algebraic loop or a dependent inertia)", [el.name])
        for e in rhs:
            if e.has(tau) and sympy.diff(e, tau, 2) != 0:
                raise UnresolvableError(
                    f"StickSlip '{el.name}': the state equations are not linear in its "
                    f"effort; it must act through junctions and transformers only",
                    [el.name])
        if flow.has(tau) or any(isinstance(s, Input) for s in flow.free_symbols):
            raise UnresolvableError(
                f"StickSlip '{el.name}': its flow {flow} depends on "
                f"{'its own effort' if flow.has(tau) else 'an input'}; holding that flow "
                f"still needs its time derivative. Drive the relative speed with a "
                f"function of t or a state instead", [el.name])
        out.append(SwitchingEffort(el.name, tau, flow, slip, static, band))
    return out
