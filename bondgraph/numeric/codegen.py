"""Python source for the numeric right-hand side, with common subexpressions
eliminated. This is where numbers first appear: the only module of the
pipeline that turns SymPy expressions into code.

The generated functions follow one calling convention, ``f(t, x, u, p)``,
with ``x``, ``u`` and ``p`` ordered as the StateEquations' ``states``,
``inputs`` and ``parameters``; their names are written into the source as
comments. For the staged form (see :mod:`bondgraph.equations`), ``rhs``
first solves the algebraic unknowns (Newton, warm-started), then the
velocities (Cholesky of the SPD mass matrix), then evaluates ``f``.
"""

import keyword

import sympy
from sympy.printing.pycode import PythonCodePrinter

from ..exceptions import MissingSymbolError

__all__ = ["python_source", "symbol_table", "check_symbols"]


class _Printer(PythonCodePrinter):
    """Prints with bare function names (``cos``), resolved in the namespace the
    code runs in: ``math`` for scalar code, ``numpy`` for vectorised code."""

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.as_base_exp()
        if exp == sympy.S.Half:
            return f"sqrt({self._print(base)})"
        if exp == -1:
            return f"(1/{self.parenthesize(base, 50)})"
        if exp.is_Integer and 1 < exp <= 4:
            b = self.parenthesize(base, 60)
            # Parenthesised: the printer puts a Pow in a denominator without
            # brackets (x/y**2 -> "x/y**2"), so a bare "y*y" would print x/y*y.
            return "(" + "*".join([b] * int(exp)) + ")"
        return super()._print_Pow(expr, rational=rational)

    names = {}

    def _print_Symbol(self, expr):
        try:
            return self.names[expr]
        except KeyError:
            return super()._print_Symbol(expr)

    _print_Dummy = _print_Symbol

    def _print_Heaviside(self, expr):
        return f"heaviside({self._print(expr.args[0])})"

    def _print_Piecewise(self, expr):
        return f"({super()._print_Piecewise(expr)})"


def symbol_table(eqs):
    """Code names for every symbol: ``x_i``, ``u_i``, ``p_i``, ``v_i``, ``z_i``, ``t``,
    and ``s_i`` (switching efforts), ``h_i`` (history values)."""
    table = {eqs.time: sympy.Symbol("t")}
    for prefix, syms in (("x", eqs.states), ("u", eqs.inputs), ("p", eqs.parameters),
                         ("v", eqs.velocities), ("z", eqs.algebraic),
                         ("s", [sw.symbol for sw in eqs.switching]),
                         ("h", [d.symbol for d in eqs.delays])):
        for i, s in enumerate(syms):
            table[s] = sympy.Symbol(f"{prefix}_{i}")
    return table


def check_symbols(eqs, expressions, what):
    """Raise MissingSymbolError if an expression has an undeclared symbol."""
    declared = set(symbol_table(eqs))
    for expr in expressions:
        extra = sympy.sympify(expr).free_symbols - declared
        if extra:
            raise MissingSymbolError(
                f"{what} of '{eqs.name}' uses {sorted(map(str, extra))}, which are not "
                f"states, inputs, parameters or time of the model")


def _unpack(names, vector):
    if not names:
        return []
    if len(names) == 1:
        return [f"    {names[0]}, = {vector}"]
    return [f"    {', '.join(names)} = {vector}"]


def _header(eqs, fname, args, doc):
    lines = [f"def {fname}({', '.join(args)}):", f'    """{doc}']
    for label, syms in (("x", eqs.states), ("u", eqs.inputs), ("p", eqs.parameters)):
        if syms and label in args:
            lines.append(f"    {label}: " + ", ".join(f"[{i}] {s}" for i, s in enumerate(syms)))
    lines.append('    """')
    return lines


def _body(exprs, table, printer, targets):
    """CSE'd assignments of ``exprs`` to the code names in ``targets``.

    Symbols are renamed while printing (``printer.names``), not by
    substitution: rebuilding expressions re-evaluates every ``Max`` of a wall
    contact, which cost seconds on a drill string.
    """
    exprs = [sympy.sympify(e) for e in exprs]
    temps, reduced = sympy.cse(exprs, symbols=sympy.numbered_symbols("c_", cls=sympy.Dummy),
                               optimizations=None, order="none")
    printer.names = {s: t.name for s, t in table.items()}
    printer.names.update({s: f"c_{i}" for i, (s, _) in enumerate(temps)})
    lines = [f"    {printer.names[s]} = {printer.doprint(e)}" for s, e in temps]
    lines += [f"    {tgt} = {printer.doprint(e)}" for tgt, e in zip(targets, reduced)]
    return lines


def stage_entries(eqs, target):
    """The nonzero upper-triangle entries of M, then the momenta, with the code
    targets they are assigned to (``target(i, j)`` names an entry of M)."""
    n = len(eqs.velocities)
    M = eqs.mass_matrix
    entries, targets = [], []
    for i in range(n):
        for j in range(i, n):
            if M[i, j] != 0:
                entries.append(M[i, j])
                targets.append(target(i, j))
    entries += list(eqs.momenta)
    targets += [f"b[{i}]" for i in range(n)]
    return entries, targets


def python_source(eqs, what="rhs", extra=None):
    """Python source of one generated function.

    Parameters
    ----------
    eqs : StateEquations
    what : {"rhs", "residual", "energy", "outputs"}
        ``rhs(t, x, u, p)`` returns dx/dt; ``residual(z, t, x, u, p)`` returns
        ``(g, dg/dz)`` of the algebraic unknowns; ``stage(t, x, u, p, z)``
        returns ``(M, b)``; ``energy`` and ``outputs`` evaluate H and named
        outputs and accept arrays (``x`` of shape (n, k)).
    extra : dict, optional
        For ``"outputs"``: the named expressions to evaluate.

    Returns
    -------
    str
    """
    table = symbol_table(eqs)
    printer = _Printer({"fully_qualified_modules": False, "inline": True,
                        "allow_unknown_functions": False})
    xs = [table[s].name for s in eqs.states]
    us = [table[s].name for s in eqs.inputs]
    ps = [table[s].name for s in eqs.parameters]
    vs = [table[s].name for s in eqs.velocities]
    zs = [table[s].name for s in eqs.algebraic]
    pre = _unpack(xs, "x") + _unpack(us, "u") + _unpack(ps, "p")
    ss = [table[sw.symbol].name for sw in eqs.switching]
    hs = [table[d.symbol].name for d in eqs.delays]
    if what == "rhs":
        check_symbols(eqs, list(eqs.rhs), "the right-hand side")
        lines = _header(eqs, "rhs", ["t", "x", "u", "p"], f"dx/dt of '{eqs.name}'.")
        lines += pre
        if hs:
            # History values first: nothing else depends on them but the rates.
            lines.append("    h = _history_values(t, x, u, p)")
            lines += _unpack(hs, "h")
        if zs:
            lines.append("    z = _solve_algebraic(t, x, u, p)")
            lines += _unpack(zs, "z")
        if vs:
            lines.append("    M, b = stage(t, x, u, p" + (", z" if zs else ", None") + ")")
            lines.append("    v, _factor = _solve_spd_factor(M, b)")
            lines += _unpack(vs, "v")
        if ss:
            # Rates at zero switching effort; the switching stage adds R tau.
            lines.append("    " + " = ".join(ss) + " = 0.0")
        n = len(xs)
        lines.append(f"    dx = empty({n})")
        lines += _body(list(eqs.rhs), table, printer, [f"dx[{i}]" for i in range(n)])
        if ss:
            lines.append("    dx = _switch(t, x, u, p, " + ("z" if zs else "None") + ", "
                         + ("v" if vs else "None") + ", " + ("h" if hs else "None") + ", "
                         + ("_factor" if vs else "None") + ", dx)")
        lines.append("    return dx")
        return "\n".join(lines) + "\n"
    if what == "switch_parts":
        return _switch_source(eqs, table, printer, pre, zs, vs, hs)
    if what in ("delay_query", "delay_sample", "delay_initial"):
        return _delay_source(eqs, what, table, printer, pre)
    if what == "stage":
        n = len(vs)
        entries, targets = stage_entries(eqs, lambda i, j: f"M[{i}, {j}]")
        check_symbols(eqs, entries, "the mass matrix")
        lines = _header(eqs, "stage", ["t", "x", "u", "p", "z"],
                        f"Mass matrix (upper triangle) and momenta of '{eqs.name}'.")
        lines += pre + _unpack(zs, "z")
        lines += [f"    M = zeros(({n}, {n}))", f"    b = empty({n})"]
        lines += _body(entries, table, printer, targets)
        lines.append("    return M, b")
        return "\n".join(lines) + "\n"
    if what == "residual":
        g = list(eqs.residuals)
        jac = sympy.Matrix(g).jacobian(list(eqs.algebraic))
        m = len(zs)
        lines = _header(eqs, "residual", ["z", "t", "x", "u", "p"],
                        f"Residuals of the algebraic unknowns of '{eqs.name}', and their "
                        f"Jacobian.")
        lines += _unpack(zs, "z") + pre
        lines += [f"    g = empty({m})", f"    J = empty(({m}, {m}))"]
        lines += _body(g + list(jac), table, printer,
                       [f"g[{i}]" for i in range(m)] +
                       [f"J[{i}, {j}]" for i in range(m) for j in range(m)])
        lines.append("    return g, J")
        return "\n".join(lines) + "\n"
    if what in ("energy", "outputs"):
        named = {"H": eqs.energy} if what == "energy" else dict(extra or {})
        check_symbols(eqs, list(named.values()), f"the {what}")
        lines = _header(eqs, what, ["t", "x", "u", "p", "v", "z", "s", "h"],
                        f"Vectorised {what} of '{eqs.name}'; returns a dict of arrays.")
        lines += pre + _unpack(vs, "v") + _unpack(zs, "z") + _unpack(ss, "s") \
            + _unpack(hs, "h")
        keys = list(named)
        tmp = [f"_o{i}" for i in range(len(keys))]
        lines += _body([named[k] for k in keys], table, printer, tmp)
        lines.append("    return {" + ", ".join(f"{k!r}: {v}" for k, v in zip(keys, tmp)) + "}")
        return "\n".join(lines) + "\n"
    raise ValueError(f"unknown function {what!r}; expected rhs, stage, residual, energy or "
                     f"outputs")


def _switch_source(eqs, table, printer, pre, zs, vs, hs):
    """``switch_parts(t, x, u, p, z, v, h)``: the arrays of the switching stage."""
    from .stages import switching_parts
    sp = switching_parts(eqs)
    n, m, nv = len(eqs.states), len(eqs.switching), len(eqs.velocities)
    check_symbols(eqs, sp.phi + sp.slip + sp.static + sp.band, "the stick-slip laws")
    lines = _header(eqs, "switch_parts", ["t", "x", "u", "p", "z", "v", "h"],
                    f"Flows, laws and sensitivities of the stick-slip efforts of "
                    f"'{eqs.name}'.")
    lines += pre + _unpack(zs, "z") + _unpack(vs, "v") + _unpack(hs, "h")
    lines += [f"    phi = empty({m})", f"    phit = empty({m})", f"    slip = empty({m})",
              f"    stat = empty({m})", f"    band = empty({m})",
              f"    R = zeros(({n}, {m}))", f"    Fx = zeros(({m}, {n}))",
              f"    Fv = zeros(({m}, {max(nv, 1)}))", f"    W = zeros(({max(nv, 1)}, {n}))"]
    exprs = sp.phi + sp.phi_t + sp.slip + sp.static + sp.band
    targets = ([f"phi[{k}]" for k in range(m)] + [f"phit[{k}]" for k in range(m)]
               + [f"slip[{k}]" for k in range(m)] + [f"stat[{k}]" for k in range(m)]
               + [f"band[{k}]" for k in range(m)])
    for name, entries in (("R", sp.R), ("Fx", sp.Fx), ("Fv", sp.Fv), ("W", sp.W)):
        exprs += [e for _, _, e in entries]
        targets += [f"{name}[{i}, {j}]" for i, j, _ in entries]
    lines += _body(exprs, table, printer, targets)
    lines.append("    return phi, phit, slip, stat, band, R, Fx, "
                 + ("Fv, W" if nv else "None, None"))
    return "\n".join(lines) + "\n"


def _delay_source(eqs, what, table, printer, pre):
    """``delay_query(t, x, u, p)`` (the look-up points), ``delay_sample(t, x, u, p,
    dx)`` (what a step records) and ``delay_initial(p)`` (the offsets)."""
    from .stages import delay_parts
    dp = delay_parts(eqs)
    nd = len(eqs.delays)
    if what == "delay_query":
        check_symbols(eqs, dp.query, "the delay variables")
        lines = _header(eqs, what, ["t", "x", "u", "p"], "Where each history value is read.")
        lines += pre + [f"    out = empty({nd})"]
        lines += _body(dp.query, table, printer, [f"out[{k}]" for k in range(nd)])
        lines.append("    return out")
    elif what == "delay_sample":
        table = dict(table)
        names = [f"r_{i}" for i in range(len(eqs.states))]
        table.update({s: sympy.Symbol(n) for s, n in zip(dp.rate_symbols, names)})
        lines = _header(eqs, what, ["t", "x", "u", "p", "dx"],
                        "Delay variables, values and their rates, to record after a step.")
        lines += pre + _unpack(names, "dx")
        lines += [f"    a = empty({nd})", f"    y = empty({nd})", f"    ad = empty({nd})",
                  f"    yd = empty({nd})"]
        lines += _body(dp.along + dp.value + dp.along_rate + dp.value_rate, table, printer,
                       [f"{v}[{k}]" for v in ("a", "y", "ad", "yd") for k in range(nd)])
        lines.append("    return a, y, ad, yd")
    else:
        lines = _header(eqs, what, ["p"], "The history offsets before the start.")
        lines += _unpack([table[s].name for s in eqs.parameters], "p")
        lines += [f"    out = empty({nd})"]
        lines += _body(dp.initial, table, printer, [f"out[{k}]" for k in range(nd)])
        lines.append("    return out")
    return "\n".join(lines) + "\n"


def safe_identifier(name):
    """A Python identifier derived from a symbol name (for exported code)."""
    out = "".join(ch if ch.isalnum() or ch == "_" else "_" for ch in name)
    if not out or out[0].isdigit() or keyword.iskeyword(out):
        out = "_" + out
    return out
