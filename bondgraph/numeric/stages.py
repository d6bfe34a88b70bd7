"""The expressions behind the two stages the numeric layers add to the
right-hand side: the stick-slip efforts (switching) and the history values
(delays). SymPy only; the Python and C generators print them.

Switching (see :mod:`bondgraph.elements.friction`): at every evaluation the
rates are affine in the switching efforts ``tau``, ``dx/dt = x0_dot + R tau``,
and each element's flow ``phi`` changes at ``dphi/dt = F_x dx/dt + F_t +
F_v dv/dt`` with ``dv/dt = M^{-1} W dx/dt``. :func:`switching_parts` returns
``phi``, ``F_t``, the slip, static and band laws and the sparse entries of
``R = d rhs / d tau``, ``F_x = d phi / dx``, ``F_v = d phi / dv`` and
``W = d(b - M v)/dx`` (at fixed ``v``).

Delays (see :mod:`bondgraph.delay`): :func:`delay_parts` returns, per
history value, the query point ``along - lag``, and, for recording the
history after a step, ``along`` and ``y`` and their rates written with the
rates ``dx`` of the step (placeholder symbols, see ``rate_symbols``), and
the initial offsets.
"""

from dataclasses import dataclass

import sympy

__all__ = ["switching_parts", "delay_parts", "SwitchingParts", "DelayParts",
           "sparse_jacobian"]


def sparse_jacobian(exprs, wrt):
    """``[(row, col, d expr_row / d wrt_col)]`` for the nonzero entries only:
    each expression is differentiated by the symbols it contains, which keeps
    big sparse models (a chain of 200 bodies) fast to differentiate."""
    index = {s: j for j, s in enumerate(wrt)}
    out = []
    for i, e in enumerate(exprs):
        e = sympy.sympify(e)
        for s in sorted(e.free_symbols & set(index), key=lambda s: index[s]):
            d = sympy.diff(e, s)
            if d != 0:
                out.append((i, index[s], d))
    return out


@dataclass(frozen=True)
class SwitchingParts:
    phi: list
    phi_t: list
    slip: list
    static: list
    band: list
    R: list          # (state row i, effort k, expr)
    Fx: list         # (effort k, state j, expr)
    Fv: list         # (effort k, velocity j, expr)
    W: list          # (velocity row i, state j, expr)


def switching_parts(eqs):
    """The switching stage's expressions (module docstring), or None."""
    if not eqs.switching:
        return None
    taus = [sw.symbol for sw in eqs.switching]
    xs, vs = list(eqs.states), list(eqs.velocities)
    phi = [sw.flow for sw in eqs.switching]
    R = sparse_jacobian(list(eqs.rhs), taus)
    Fx = sparse_jacobian(phi, xs)
    Fv = sparse_jacobian(phi, vs) if vs else []
    W = []
    if vs and Fv:
        Mv = eqs.mass_matrix * sympy.Matrix(vs)
        W = sparse_jacobian([eqs.momenta[i] - Mv[i] for i in range(len(vs))], xs)
    return SwitchingParts(phi=phi, phi_t=[sympy.diff(f, eqs.time) for f in phi],
                          slip=[sw.slip for sw in eqs.switching],
                          static=[sw.static for sw in eqs.switching],
                          band=[sw.band for sw in eqs.switching], R=R, Fx=Fx, Fv=Fv, W=W)


@dataclass(frozen=True)
class DelayParts:
    query: list      # along - lag, per history value
    along: list
    value: list
    along_rate: list  # in the symbols rate_symbols (dx/dt of the step)
    value_rate: list
    initial: list
    rate_symbols: tuple


def delay_parts(eqs):
    """The history stage's expressions (module docstring), or None."""
    if not eqs.delays:
        return None
    rates = tuple(sympy.Dummy(f"dx{i}") for i in range(len(eqs.states)))

    def rate(e):
        out = sympy.diff(e, eqs.time)
        for s, r in zip(eqs.states, rates):
            if e.has(s):
                out += sympy.diff(e, s) * r
        return out
    return DelayParts(query=[d.along - d.lag for d in eqs.delays],
                      along=[d.along for d in eqs.delays],
                      value=[d.expr for d in eqs.delays],
                      along_rate=[rate(d.along) for d in eqs.delays],
                      value_rate=[rate(d.expr) for d in eqs.delays],
                      initial=[d.initial for d in eqs.delays], rate_symbols=rates)
