"""Generated numeric code for the stages of a StateEquations and their exact
first derivatives: what :func:`~bondgraph.analysis.linearize` and
:func:`~bondgraph.analysis.equilibrium` evaluate.

The staged form (see :mod:`bondgraph.equations`) is evaluated stage by stage::

    0      = g(t, x, z, u)        z by Newton with ∂g/∂z
    M v    = b                    M, b of (t, x, z, u); v by Cholesky
    dx/dt  = f(t, x, z, v, u)
    y      = h(t, x, z, v, u)     the chosen outputs

and differentiated by the implicit-function theorem, stage after stage, for
``w`` in ``{x, u}``::

    dz/dw = −(∂g/∂z)⁻¹ ∂g/∂w
    dv/dw = M⁻¹ (∂r/∂w + ∂r/∂z dz/dw),     r = b − M v at fixed v
    df/dw = ∂f/∂w + ∂f/∂z dz/dw + ∂f/∂v dv/dw     (the same for h)

The partial derivatives are symbolic and exact (:class:`Partials`, fast for
``Max``/``Min``); only the solves are numeric. A stage the equations gain
later (a new field of StateEquations) is one more block here; equations with
a field this module does not know raise
:class:`~bondgraph.exceptions.UnsupportedModelError` rather than being
linearised wrongly.
"""

import dataclasses
import math

import numpy as np
import sympy

from ..exceptions import (MissingSymbolError, OperatingPointError, ParameterError,
                          UnsupportedModelError)
from ..numeric.codegen import _Printer, check_symbols
from .derivatives import Partials

__all__ = ["StagedModel", "staged_model", "KNOWN_FIELDS"]

#: The fields of StateEquations this module understands. A new stage added to
#: the core (signal blocks, switching efforts, delayed values) appears as a new
#: field; until it is handled here it is refused by name.
KNOWN_FIELDS = frozenset({
    "name", "time", "states", "inputs", "parameters", "defaults", "rhs", "velocities",
    "mass_matrix", "momenta", "algebraic", "residuals", "energy", "outputs", "causality",
    "bond_values"})


def check_supported(eqs, what):
    """Raise UnsupportedModelError if ``eqs`` has a stage unknown to ``what``."""
    extra = []
    for f in dataclasses.fields(eqs):
        if f.name in KNOWN_FIELDS:
            continue
        value = getattr(eqs, f.name)
        if value is None or (hasattr(value, "__len__") and len(value) == 0):
            continue                      # an empty new stage changes nothing
        extra.append(f.name)
    if extra:
        raise UnsupportedModelError(
            f"{what} of '{eqs.name}': the equations have stage(s) {extra} that {what} does "
            f"not handle yet (it handles algebraic unknowns, the mass-matrix stage and the "
            f"right-hand side)")


def _scalar_namespace():
    ns = {name: getattr(math, name) for name in dir(math) if not name.startswith("_")}
    ns.update(abs=abs, max=max, min=min, np=np,
              heaviside=lambda a: 1.0 if a > 0 else (0.5 if a == 0 else 0.0),
              sign=lambda a: math.copysign(1.0, a) if a != 0 else 0.0,
              Max=max, Min=min, inf=math.inf, nan=math.nan)
    return ns


class _Function:
    """One generated Python function ``fn(t, x, u, p, z, v) -> dict of arrays``.

    ``dense`` maps an output name to ``(shape, [(index tuple, expression)])``;
    the switch placeholders the expressions use are evaluated first.
    """

    def __init__(self, name, dense, switches, table, label):
        printer = _Printer({"fully_qualified_modules": False, "inline": True,
                            "allow_unknown_functions": False})
        printer.names = dict(table)
        exprs, targets = [], []
        lines = [f"def {name}(t, x, u, p, z, v):"]
        for key, (shape, entries) in dense.items():
            lines.append(f"    {key} = np.zeros({tuple(shape)!r})")
            for idx, e in entries:
                exprs.append(e)
                targets.append(f"{key}[{', '.join(map(str, idx))}]")
        used = set().union(*(sympy.sympify(e).free_symbols for e in exprs)) if exprs else set()
        needed = self._needed(switches, used)
        for k, (m, func, args) in enumerate(switches):
            if m not in needed:
                continue
            printer.names[m] = f"m_{k}"
            fn = "max" if func is sympy.Max else "min"
            lines.append(f"    m_{k} = {fn}({', '.join(printer.doprint(a) for a in args)})")
        if exprs:
            temps, reduced = fast_cse(exprs)
            for i, (s, _) in enumerate(temps):
                printer.names[s] = f"c_{i}"
            lines += [f"    {printer.names[s]} = {printer.doprint(e)}" for s, e in temps]
            lines += [f"    {tgt} = {printer.doprint(e)}" for tgt, e in zip(targets, reduced)]
        lines.append("    return {" + ", ".join(f"{k!r}: {k}" for k in dense) + "}")
        self.source = "\n".join(lines) + "\n"
        ns = _scalar_namespace()
        exec(compile(self.source, f"<bondgraph:{label}:{name}>", "exec"), ns)
        self._fn = ns[name]

    @staticmethod
    def _needed(switches, used):
        needed = {m for m, _, _ in switches if m in used}
        for m, _, args in reversed(switches):
            if m in needed:
                for a in args:
                    needed |= {s for s in a.free_symbols if any(s is w for w, _, _ in switches)}
        return needed

    def __call__(self, t, x, u, p, z, v):
        return self._fn(t, x, u, p, z, v)


def fast_cse(exprs):
    """Common subexpressions of ``exprs``: ``(replacements, reduced)``.

    SymPy's ``cse`` first searches the whole forest for rewrites of negated
    powers and products (``opt_cse``) even with ``optimizations=None``; on the
    drill string's derivatives that search was three quarters of the time and
    found nothing the printer needs. This runs the tree elimination alone
    (falling back to ``cse`` if SymPy's internals move).
    """
    symbols = sympy.numbered_symbols("_c", cls=sympy.Dummy)
    try:
        from sympy.simplify.cse_main import tree_cse
    except ImportError:           # pragma: no cover - SymPy internals moved
        return sympy.cse(exprs, symbols=symbols, optimizations=None, order="none")
    return tree_cse(list(exprs), symbols, opt_subs={}, order="none")


def _table(eqs):
    table = {eqs.time: "t"}
    for label, syms in (("x", eqs.states), ("u", eqs.inputs), ("p", eqs.parameters),
                        ("z", eqs.algebraic), ("v", eqs.velocities)):
        for i, s in enumerate(syms):
            table[s] = f"{label}[{i}]"
    return table


def _entries(partials, key, rows=None):
    return [((i, j), d) for i, j, d in partials.entries.get(key, [])]


class StagedModel:
    """Stage values and exact partial derivatives of one StateEquations.

    Built once per equations and set of outputs (:func:`staged_model` caches
    it); evaluating at an operating point costs a few generated-code calls
    and small dense solves.
    """

    def __init__(self, eqs, outputs=(), param_inputs=()):
        check_supported(eqs, "linearisation")
        self.equations = eqs
        self.output_names = tuple(outputs)
        bad = [n for n in param_inputs if n not in eqs.parameter_names]
        if bad:
            raise MissingSymbolError(f"'{eqs.name}' has no parameter(s) {bad} to treat as "
                                     f"inputs; its parameters are {list(eqs.parameter_names)}")
        #: Parameters differentiated as inputs (after the model's own inputs); their
        #: values stay in the parameter vector.
        self.param_inputs = tuple(param_inputs)
        self._param_index = [eqs.parameter_names.index(n) for n in self.param_inputs]
        self.input_names = eqs.input_names + self.param_inputs
        out_exprs = [self._output_expr(n) for n in self.output_names]
        check_symbols(eqs, out_exprs, "the outputs")
        self.sizes = dict(x=len(eqs.states), u=len(self.input_names),
                          v=len(eqs.velocities), z=len(eqs.algebraic), y=len(out_exprs))
        u_syms = tuple(eqs.inputs) + tuple(eqs.parameters[i] for i in self._param_index)
        self._variables = {"x": eqs.states, "u": u_syms, "v": eqs.velocities,
                           "z": eqs.algebraic}
        core = _core(eqs, self.param_inputs, self)
        self._g, self._stage, self._derivs = core
        # The outputs have their own (small) generated function, so that a new
        # choice of outputs does not differentiate the right-hand side again.
        self._outputs = self._function("outputs", {"y": out_exprs}, {}, ("x", "u", "v", "z"))

    def _function(self, name, groups, wrt, variables_of_values, values_only=()):
        """Partials of ``groups`` and the generated function returning them."""
        P = Partials(groups, self._variables, wrt)
        dense = {}
        for g, exprs in groups.items():
            if g not in values_only:
                dense[g] = ((len(exprs),), [((i,), e) for i, e in enumerate(P.values[g])])
            for w in wrt.get(g, variables_of_values):
                if self.sizes[w] and exprs:
                    dense[f"{g}_{w}"] = ((len(exprs), self.sizes[w]), _entries(P, (g, w)))
        return self._compile(name, dense, P)

    def _compile(self, name, dense, P):
        return _Function(name, dense, P.switches, _table(self.equations), self.equations.name)

    def _output_expr(self, name):
        eqs = self.equations
        if name in eqs.state_names:
            return eqs.states[eqs.state_names.index(name)]
        if name == "H":
            return eqs.energy
        if name in eqs.outputs:
            return eqs.outputs[name]
        raise MissingSymbolError(unknown_output_message(eqs, name))

    # -- stages -----------------------------------------------------------------------
    def solve_algebraic(self, t, x, u, p, z0=None):
        nz = self.sizes["z"]
        if not nz:
            return np.zeros(0)
        z = np.zeros(nz) if z0 is None else np.array(z0, dtype=float)
        empty = np.zeros(0)
        for _ in range(50):
            out = self._g(t, x, u, p, z, empty)
            try:
                dz = np.linalg.solve(out["g_z"], -out["g"])
            except np.linalg.LinAlgError:
                raise OperatingPointError(
                    f"'{self.equations.name}': the Jacobian ∂g/∂z of the algebraic loop "
                    f"({', '.join(map(str, self.equations.algebraic))}) is singular at this "
                    f"operating point") from None
            z = z + dz
            if np.all(np.abs(dz) <= 1e-12 * (1 + np.abs(z))):
                return z
        raise OperatingPointError(
            f"'{self.equations.name}': Newton on the algebraic loop "
            f"({', '.join(map(str, self.equations.algebraic))}) did not converge at this "
            f"operating point")

    def mass_factor(self, t, x, u, p, z):
        """``(M, cholesky factor, b)`` at the point; OperatingPointError if M is not SPD."""
        out = self._stage(t, x, u, p, z, np.zeros(0))
        M = np.triu(out["M"]) + np.triu(out["M"], 1).T
        try:
            L = np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            w = np.linalg.eigvalsh(M)
            raise OperatingPointError(
                f"'{self.equations.name}': the mass matrix M(x) of the velocities is "
                f"{'singular' if abs(w).min() <= 1e-12 * abs(w).max() else 'not positive definite'}"
                f" at this operating point (eigenvalues from {w.min():.6g} to {w.max():.6g}); "
                f"the velocities {[s.name for s in self.equations.velocities]} cannot be "
                f"solved from M v = p there") from None
        return M, L, out["b"]

    def evaluate(self, t, x, u, p, z0=None):
        """Values and total first derivatives at one point.

        Returns
        -------
        dict
            ``f``, ``y`` (values), ``A = df/dx``, ``B = df/du``, ``C = dy/dx``,
            ``D = dy/du``, ``z``, ``v``.
        """
        nx, nu, nv, ny = (self.sizes[k] for k in ("x", "u", "v", "y"))
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        p = np.asarray(p, dtype=float)
        if self.param_inputs:           # u holds the parameter-inputs last
            k = len(self.equations.inputs)
            p = p.copy()
            p[self._param_index] = u[k:]
            u = u[:k]
        z = self.solve_algebraic(t, x, u, p, z0)
        v = np.zeros(0)
        if nv:
            _, L, b = self.mass_factor(t, x, u, p, z)
            v = _chol_solve(L, b)
        d = self._derivs(t, x, u, p, z, v)
        d.update(self._outputs(t, x, u, p, z, v))
        g_z = self._g(t, x, u, p, z, v)["g_z"] if self.sizes["z"] else None
        total = {}
        for w, n in (("x", nx), ("u", nu)):
            if not n:
                total[("f", w)], total[("y", w)] = np.zeros((nx, 0)), np.zeros((ny, 0))
                continue
            dz = -np.linalg.solve(g_z, d[f"g_{w}"]) if g_z is not None else None
            dv = None
            if nv:
                rhs = d[f"r_{w}"] + (d["r_z"] @ dz if dz is not None else 0.0)
                dv = _chol_solve(L, rhs)
            for g, rows in (("f", nx), ("y", ny)):
                J = d[f"{g}_{w}"].copy() if rows else np.zeros((0, n))
                if rows and dz is not None:
                    J += d[f"{g}_z"] @ dz
                if rows and dv is not None:
                    J += d[f"{g}_v"] @ dv
                total[(g, w)] = J
        return dict(f=d["f"], y=d["y"], A=total[("f", "x")], B=total[("f", "u")],
                    C=total[("y", "x")], D=total[("y", "u")], z=z, v=v)

    # -- names to vectors -------------------------------------------------------------
    def parameter_vector(self, params=None):
        eqs = self.equations
        names = eqs.parameter_names
        values = {s.name: v for s, v in eqs.defaults.items()}
        for k, val in (params or {}).items():
            key = getattr(k, "name", k)
            if key not in names:
                raise MissingSymbolError(f"'{eqs.name}' has no parameter '{key}'; its "
                                         f"parameters are {list(names)}")
            values[key] = val
        missing = [n for n in names if n not in values]
        if missing:
            raise MissingSymbolError(f"'{eqs.name}': no value for parameter(s) {missing}; "
                                     f"give them in params={{name: value}}")
        return _vector(values, names, eqs.name, "parameter")

    def vector(self, given, names, what):
        """A vector in the order of ``names`` from a dict (missing: 0), a sequence or None."""
        eqs = self.equations
        if given is None:
            return np.zeros(len(names))
        if isinstance(given, dict):
            given = {getattr(k, "name", k): v for k, v in given.items()}
            unknown = [k for k in given if k not in names]
            if unknown:
                raise MissingSymbolError(f"'{eqs.name}' has no {what}(s) {unknown}; its "
                                         f"{what}s are {list(names)}")
            return _vector({n: given.get(n, 0.0) for n in names}, names, eqs.name, what)
        arr = np.asarray(given, dtype=float).reshape(-1)
        if arr.shape != (len(names),):
            raise ParameterError(f"'{eqs.name}': {arr.size} {what} values given; expected "
                                 f"{len(names)} ({list(names)})")
        if not np.all(np.isfinite(arr)):
            raise ParameterError(f"'{eqs.name}': {what} values {arr.tolist()}; expected "
                                 f"finite numbers")
        return arr


def _core(eqs, param_inputs, sm):
    """The generated functions of the stages and of ``f`` (cached per equations)."""
    import weakref
    key = (id(eqs), tuple(param_inputs))
    hit = _CORE.get(key)
    if hit is not None and hit[0]() is eqs:
        return hit[1]
    nv, nz = len(eqs.velocities), len(eqs.algebraic)
    g_fn = stage_fn = None
    if nz:
        g_fn = sm._function("algebraic", {"g": list(eqs.residuals)}, {"g": ["z"]}, ())
    groups, wrt = {"f": list(eqs.rhs)}, {"f": ["x", "u", "v", "z"]}
    if nv:
        M = eqs.mass_matrix
        Mv = M * sympy.Matrix(eqs.velocities)
        upper = [(i, j) for i in range(nv) for j in range(i, nv) if M[i, j] != 0]
        P = Partials({"M": [M[i, j] for i, j in upper], "b": list(eqs.momenta)},
                     sm._variables, {"M": [], "b": []})
        stage_fn = sm._compile("stage", {
            "M": ((nv, nv), [(ij, e) for ij, e in zip(upper, P.values["M"])]),
            "b": ((nv,), [((i,), e) for i, e in enumerate(P.values["b"])])}, P)
        groups["r"] = [eqs.momenta[i] - Mv[i] for i in range(nv)]
        wrt["r"] = ["x", "u", "z"]
    if nz:
        groups["g"] = list(eqs.residuals)
        wrt["g"] = ["x", "u", "z"]
    derivs = sm._function("partials", groups, wrt, (), values_only=("r", "g"))
    value = (g_fn, stage_fn, derivs)
    for k in [k for k, (ref, _) in _CORE.items() if ref() is None]:
        del _CORE[k]
    _CORE[key] = (weakref.ref(eqs), value)
    return value


_CORE = {}


def _vector(values, names, model, what):
    out = np.empty(len(names))
    for i, n in enumerate(names):
        try:
            out[i] = float(values[n])
        except (TypeError, ValueError):
            raise ParameterError(f"'{model}': {what} '{n}' = {values[n]!r}; expected a real "
                                 f"number") from None
        if not np.isfinite(out[i]):
            raise ParameterError(f"'{model}': {what} '{n}' = {values[n]!r}; expected a "
                                 f"finite number")
    return out


def _chol_solve(L, b):
    from scipy.linalg import solve_triangular
    y = solve_triangular(L, b, lower=True)
    return solve_triangular(L.T, y, lower=False)


def unknown_output_message(eqs, name):
    import difflib
    valid = list(eqs.state_names) + ["H"] + sorted(eqs.outputs)
    close = difflib.get_close_matches(name, valid, n=3)
    hint = f"; did you mean {close}?" if close else ""
    shown = valid if len(valid) <= 60 else valid[:60] + [f"... ({len(valid) - 60} more)"]
    return (f"'{eqs.name}' has no output '{name}'{hint} Valid outputs are the states, 'H' "
            f"and the named outputs: {shown}")


_CACHE = {}


def staged_model(eqs, outputs=(), param_inputs=()):
    """The :class:`StagedModel` of ``eqs`` with ``outputs``, built once per
    equations object, output tuple and parameter-inputs (kept while the
    equations live)."""
    import weakref
    key = (id(eqs), tuple(outputs), tuple(param_inputs))
    hit = _CACHE.get(key)
    if hit is not None and hit[0]() is eqs:
        return hit[1]
    model = StagedModel(eqs, outputs, param_inputs)
    # Drop entries whose equations are gone, then keep this one.
    for k in [k for k, (ref, _) in _CACHE.items() if ref() is None]:
        del _CACHE[k]
    _CACHE[key] = (weakref.ref(eqs), model)
    return model
