"""Exact first derivatives of the staged equations, fast for ``Max``/``Min``.

SymPy differentiates ``Max(a, b)`` into ``Heaviside``-weighted branches, but
every intermediate ``Max`` and ``Heaviside`` it builds is simplified by its
constructor, which queries the assumptions of the (large) arguments: on the
drill string's wall contact that took tens of seconds. Here each ``Max``/``Min``
node is first replaced by a placeholder symbol ``m_k`` with its definition
kept aside, so the expressions are differentiated as if ``m_k`` were a
variable; the chain rule then adds ``∂E/∂m_k · dm_k/dw`` with::

    d Max(a, b)/dw = H(a − b) da/dw + H(b − a) db/dw
    d Min(a, b)/dw = H(b − a) da/dw + H(a − b) db/dw      (H(0) = ½)

which is exact away from the switching surface ``a = b`` and the mean of the
two one-sided derivatives on it. ``H`` is a :class:`Step` that SymPy never
simplifies. Nested ``Max`` are handled the same way, innermost first. Code
generated from the result evaluates each ``m_k`` once, before the
derivatives that use it (see :class:`Partials`).

Nothing here imports numpy: this is the last symbolic step before code.
"""

import sympy

__all__ = ["Step", "Partials", "opaque_switches"]


class Step(sympy.Function):
    """The unit step ``H(a)`` with ``H(0) = ½``, left unevaluated by SymPy.

    Printed as ``heaviside(a)`` in Python and ``bg_heaviside(a)`` in C, the
    helpers the generated code of :mod:`bondgraph.numeric` defines.
    """
    nargs = 1

    def _pythoncode(self, printer):
        return f"heaviside({printer._print(self.args[0])})"

    def _ccode(self, printer):
        return f"bg_heaviside({printer._print(self.args[0])})"


def opaque_switches(exprs):
    """Replace every ``Max``/``Min`` node of ``exprs`` by a placeholder.

    Returns
    -------
    (list, list)
        The expressions with placeholders, and ``[(m_k, func, args)]`` in
        evaluation order (the args of a later entry may use earlier ``m``).
    """
    exprs = [sympy.sympify(e) for e in exprs]
    nodes = set()
    for e in exprs:
        nodes |= e.atoms(sympy.Max, sympy.Min)
    if not nodes:
        return exprs, []
    # Inner nodes first: a node's depth is the number of switch nodes inside it.
    depth = {n: sum(1 for a in n.args for _ in a.atoms(sympy.Max, sympy.Min)) for n in nodes}
    mapping, defs = {}, []
    for k, node in enumerate(sorted(nodes, key=lambda n: (depth[n], sympy.default_sort_key(n)))):
        m = sympy.Dummy(f"m{k}")
        args = tuple(a.xreplace(mapping) if mapping else a for a in node.args)
        defs.append((m, node.func, args))
        mapping[node] = m
    # xreplace matches outermost first, so nested nodes map to their own placeholder.
    return [e.xreplace(mapping) for e in exprs], defs


def _switch_weights(func, args):
    """``[(w_i, a_i)]`` with ``d func(args) = Σ w_i d a_i``."""
    out = []
    for i, a in enumerate(args):
        w = sympy.S.One
        for j, b in enumerate(args):
            if j != i:
                w *= Step(a - b) if func is sympy.Max else Step(b - a)
        out.append((w, a))
    return out


class Partials:
    """Sparse first derivatives of several expression groups.

    Parameters
    ----------
    groups : dict
        ``{name: list of expressions}`` (e.g. ``"f"``: the right-hand side).
    variables : dict
        ``{name: sequence of symbols}`` to differentiate by (e.g. ``"x"``,
        ``"u"``, ``"v"``, ``"z"``).
    wrt : dict, optional
        ``{group: variable names}``: which derivatives a group needs (default:
        by every variable; an empty list for a group needed as values only).

    Attributes
    ----------
    switches : list
        ``[(m_k, func, args)]``: the placeholders, in evaluation order.
    values : dict
        ``{group: expressions with placeholders}``.
    entries : dict
        ``{(group, variable): [(row, col, derivative)]}``, nonzero entries only;
        the derivatives may use the placeholders.
    """

    def __init__(self, groups, variables, wrt=None):
        names = list(groups)
        flat = [e for g in names for e in groups[g]]
        reduced, self.switches = opaque_switches(flat)
        self.values, k = {}, 0
        for g in names:
            n = len(groups[g])
            self.values[g] = reduced[k:k + n]
            k += n
        self._index = {}
        for vname, syms in variables.items():
            for j, s in enumerate(syms):
                self._index[s] = (vname, j)
        self._total = {}                 # (placeholder, symbol) -> total derivative
        self._depends = {}               # placeholder -> set of variable symbols it needs
        for m, _, args in self.switches:
            dep = set()
            for a in args:
                for s in a.free_symbols:
                    if s in self._index:
                        dep.add(s)
                    elif s in self._depends:
                        dep |= self._depends[s]
            self._depends[m] = dep
        self._defs = {m: (func, args) for m, func, args in self.switches}
        wrt = {g: list((wrt or {}).get(g, variables)) for g in names}
        self.entries = {(g, v): [] for g in names for v in wrt[g]}
        for g in names:
            wanted = {s for v in wrt[g] for s in variables[v]}
            for i, e in enumerate(self.values[g]):
                for s, d in self._gradient(e, wanted):
                    vname, j = self._index[s]
                    self.entries[(g, vname)].append((i, j, d))

    def _symbols_of(self, e):
        found = set()
        for s in e.free_symbols:
            if s in self._index:
                found.add(s)
            elif s in self._depends:
                found |= self._depends[s]
        return found

    def _gradient(self, e, wanted):
        """``[(symbol, de/dsymbol)]`` over the wanted variables ``e`` depends on."""
        out = []
        todo = self._symbols_of(e) & wanted
        if not todo:
            return out
        placeholders = [m for m in e.free_symbols if m in self._defs]
        partial_m = {m: sympy.diff(e, m) for m in placeholders}
        for s in sorted(todo, key=lambda s: self._index[s]):
            # Terms summed once: adding one by one re-sorts a growing Add.
            terms = [sympy.diff(e, s)] if s in e.free_symbols else []
            terms += [partial_m[m] * self._total_of(m, s) for m in placeholders
                      if s in self._depends[m]]
            d = sympy.Add(*terms)
            if d != 0:
                out.append((s, d))
        return out

    def _total_of(self, m, s):
        key = (m, s)
        if key not in self._total:
            func, args = self._defs[m]
            terms = []
            for w, a in _switch_weights(func, args):
                parts = [sympy.diff(a, s)] if s in a.free_symbols else []
                parts += [sympy.diff(a, inner) * self._total_of(inner, s)
                          for inner in a.free_symbols
                          if inner in self._defs and s in self._depends[inner]]
                da = sympy.Add(*parts)
                if da != 0:
                    terms.append(w * da)
            self._total[key] = sympy.Add(*terms)
        return self._total[key]
