"""Mass matrix by symbolic quadrature: the path for sections that are not
axisymmetric (the paper's eccentric line mass, an imbalance) or for the
paper's Taylor twist rotation, on a uniform string.

The material point is affine in its position ``rho`` in the cross-section,
``p(s, rho) = a(s) + B(s) rho`` with ``B = R(theta) R(psi(s))``, so the
integral over the cross-section is exact in terms of its mass moments per
length (``mu``, ``m1 = int rho dm``, ``Sigma = int rho rho^T dm``, see
:class:`PipeSection`)::

    T = 1/2 L int_0^1 [ mu |a'|^2 + 2 a'^T B' m1 + tr(B'^T B' Sigma) ] ds,

dots being time derivatives. Hence ``T = 1/2 qdot^T M(q) qdot`` with::

    M = L int_0^1 [ mu Ja^T Ja + Ja^T G + G^T Ja + H ] ds,
    Ja = da/dq,  G[:, l] = (dB/dq_l) m1,  H_kl = tr((dB/dq_k)^T (dB/dq_l) Sigma).

SymPy forms the integrand with the mode-shape *values* as placeholder
symbols. Terms whose s-dependence is only a product of shapes are replaced
by the constant modal integrals (:func:`modes.modal_integrals`); terms that
also carry ``cos psi(s)``, ``sin psi(s)`` (exact rotation with an eccentric
section) or powers of ``psi(s)`` (Taylor rotation) are integrated by
Gauss-Legendre quadrature, with one ``cos``/``sin`` of ``psi(s_k)`` per node
shared by every entry. ``dT/dq`` at fixed velocities is built without
differentiating ``M`` (:class:`_GradientBuilder`).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from .modes import (DENSE_NODES, gauss_legendre, lateral_betas, lateral_shapes,
                    modal_integrals, sine_shapes, sine_wavenumbers)

__all__ = ["quadrature_mass", "default_quad_nodes", "ROTATIONS"]

#: Twist rotation models (physics note 6).
ROTATIONS = ("exact", "taylor")


def default_quad_nodes(n_lateral: int, n_sine: int) -> int:
    """Default Gauss node count for the twist-dependent integrals.

    The integrands are products such as ``N_i(s) Y_j(s) cos(psi(s))`` or
    ``Y_i Y_j cos(psi)``, whose bandwidth on ``[0, 1]`` is about
    ``Omega = max(beta_nl + gamma_ns, 2 gamma_ns)`` plus that of
    ``cos(psi(s))``. The rule ``max(24, ceil(Omega) + 8)`` gives 24 nodes for
    the paper's 4 lateral + 2 torsional modes, where it is accurate to
    ~1e-13 up to 2 rad and ~1e-10 at 6 rad of twist (see the convergence
    tests); large twists carried by high torsional modes need more nodes.

    Parameters
    ----------
    n_lateral, n_sine : int
        Largest lateral and sine (axial/torsional) mode counts.

    Returns
    -------
    int
    """
    if n_sine == 0:
        return 24  # no twist, no twist-dependent integral: the count is moot
    b = lateral_betas(n_lateral)[-1] if n_lateral else 0.0
    g = sine_wavenumbers(n_sine)[-1] if n_sine else 0.0
    omega = max(b + g, 2.0 * g)
    return int(max(24, int(np.ceil(omega)) + 8))


def _rz(angle, cos, sin) -> sp.Matrix:
    # Paper eq. (1): rotation about z by `angle`.
    c, s = cos(angle), sin(angle)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _taylor_cos(x):
    # Paper: cosine to 4th order (physics note 6).
    return sp.series(sp.cos(x), x, 0, 5).removeO()


def _taylor_sin(x):
    # Paper: sine to 3rd order.
    return sp.series(sp.sin(x), x, 0, 4).removeO()


def _reduce_pythagorean(expr, c, s):
    """Rewrite ``s**k`` as ``s**(k % 2) (1 - c**2)**(k // 2)`` in a polynomial.

    Brings a polynomial in ``c = cos``, ``s = sin`` to its normal form modulo
    ``c^2 + s^2 = 1`` (degree <= 1 in ``s``), so that identities such as the
    orthogonality of a rotation cancel exactly.
    """
    expr = sp.expand(expr)
    if not expr.has(s):
        return expr
    out = []
    for term in sp.Add.make_args(expr):
        k = int(term.as_powers_dict().get(s, 0))
        if k >= 2:
            term = term / s**k * s**(k % 2) * (1 - c**2) ** (k // 2)
        out.append(term)
    return sp.expand(sp.Add(*out))



class _Integrator:
    """Integrates placeholder polynomials over ``s`` (times ``L``)."""

    def __init__(self, shapes, integrals, psi_gens, psi_at_nodes, nodes, weights, L,
                 index="corrected"):
        # shapes: {placeholder: (family, index)}, family "N" or "S" (sine).
        self.shapes = shapes
        self.ints = integrals
        self.psi_gens = psi_gens            # placeholders carrying psi(s)
        self.psi_at_nodes = psi_at_nodes    # list of {gen: expr at node k}
        self.L = float(L)
        self.w = np.asarray(weights)
        n_lat = max([i for f, i in shapes.values() if f == "N"], default=-1) + 1
        n_sin = max([i for f, i in shapes.values() if f == "S"], default=-1) + 1
        self.values = {"N": lateral_shapes(n_lat, nodes),
                       "S": sine_shapes(n_sin, nodes, index=index)}
        dense = gauss_legendre(DENSE_NODES)[0]
        self.dense = (dense, {"N": lateral_shapes(n_lat, dense),
                              "S": sine_shapes(n_sin, dense, index=index)})
        self._const_cache = {}
        self._node_cache = {}

    def _const(self, key) -> float:
        # int_0^1 prod(shape^e) ds
        if key in self._const_cache:
            return self._const_cache[key]
        factors = [(self.shapes[a], e) for a, e in key]
        degree = sum(e for _, e in factors)
        fams = {f for (f, _), _ in factors}
        if degree == 0:
            val = 1.0
        elif degree == 1:
            (f, i), _ = factors[0]
            val = (self.ints.lateral_mean if f == "N" else self.ints.sine_mean)[i]
        elif degree == 2 and len(fams) == 1:
            idx = [i for (f, i), e in factors for _ in range(e)]
            f = fams.pop()
            val = (self.ints.lateral_gram if f == "N" else self.ints.sine_gram)[idx[0], idx[1]]
        else:
            # Products across families never arise in the ring section; keep
            # them correct anyway with the dense rule.
            s, vals = self.dense
            prod = np.ones_like(s)
            for (f, i), e in factors:
                prod = prod * vals[f][i] ** e
            val = float(prod @ gauss_legendre(DENSE_NODES)[1])
        self._const_cache[key] = float(val)
        return float(val)

    def _node_sum(self, shape_key, psi_key) -> sp.Expr:
        # sum_k w_k prod(shape(s_k)^e) prod(psi_gen(s_k)^e): one expression
        # shared by every matrix entry that needs it.
        key = (shape_key, psi_key)
        if key in self._node_cache:
            return self._node_cache[key]
        coef = self.w.copy()
        for a, e in shape_key:
            f, i = self.shapes[a]
            coef = coef * self.values[f][i] ** e
        terms = []
        for k, ck in enumerate(coef):
            if ck == 0.0:
                continue
            mono = sp.Mul(*[self.psi_at_nodes[k][g] ** e for g, e in psi_key])
            terms.append(sp.Float(ck) * mono)
        val = sp.Add(*terms)
        self._node_cache[key] = val
        return val

    def __call__(self, expr) -> sp.Expr:
        """``L int_0^1 expr ds`` for an expanded polynomial in the placeholders."""
        return sp.Add(*self.split(expr))

    def split(self, expr) -> tuple:
        """``L int_0^1 expr ds`` as ``(part by modal integrals, part by node sums)``."""
        groups: dict = {}
        for term in sp.Add.make_args(sp.expand(expr)):
            shape_key, psi_key, rest = [], [], []
            for base, e in term.as_powers_dict().items():
                if base in self.shapes:
                    shape_key.append((base, int(e)))
                elif base in self.psi_gens:
                    psi_key.append((base, int(e)))
                else:
                    rest.append(base**e)
            key = (tuple(sorted(shape_key, key=lambda t: t[0].dummy_index)),
                   tuple(sorted(psi_key, key=lambda t: t[0].dummy_index)))
            groups.setdefault(key, []).append(sp.Mul(*rest))
        const, nodal = [], []
        for (shape_key, psi_key), rests in groups.items():
            coeff = sp.Add(*rests)
            if coeff == 0:
                continue
            if psi_key:
                nodal.append(self.L * coeff * self._node_sum(shape_key, psi_key))
            else:
                val = self._const(shape_key)
                if val != 0.0:
                    const.append(sp.Float(self.L * val) * coeff)
        return sp.Add(*const), sp.Add(*nodal)



class _GradientBuilder:
    """``dT/dq`` at fixed velocities (see :meth:`StringEnergy.kinetic_gradient`)."""

    def __init__(self, q, n, const_entries, rotation, section, mu, m1, sigma, psi_gens, psi,
                 psi_at_nodes, s_nodes, w_nodes, index="corrected"):
        self.index = index
        self.q, self.n, self.const_entries = q, n, const_entries
        self.rotation, self.L = rotation, float(section.L)
        self.mu, self.m1, self.sigma = mu, m1, sigma
        self.psi_gens, self.psi = psi_gens, psi
        self.psi_at_nodes, self.s_nodes, self.w_nodes = psi_at_nodes, s_nodes, w_nodes
        self._density = None

    def _nodal_density(self):
        # The twist-dependent part of the kinetic-energy density, a polynomial in
        # point placeholders: theta (ct, st), velocities, u, u_dot, psi, psi_dot.
        if self._density is not None:
            return self._density
        P = dict(ct=sp.Dummy("ct"), st=sp.Dummy("st"), vth=sp.Dummy("vth"),
                 psid=sp.Dummy("psid"))
        vr = [sp.Dummy(f"v{a}") for a in "xyz"]
        u = [sp.Dummy(f"u{a}") for a in "xyz"]
        ud = [sp.Dummy(f"ud{a}") for a in "xyz"]
        ct, st = P["ct"], P["st"]
        R = sp.Matrix([[ct, -st, 0], [st, ct, 0], [0, 0, 1]])
        dR = sp.Matrix([[-st, -ct, 0], [ct, -st, 0], [0, 0, 0]])
        if self.rotation == "exact":
            cp, spp = self.psi_gens
            Rp = sp.Matrix([[cp, -spp, 0], [spp, cp, 0], [0, 0, 1]])
            dRp = sp.Matrix([[-spp, -cp, 0], [cp, -spp, 0], [0, 0, 0]])
        else:
            Rp = _rz(self.psi, _taylor_cos, _taylor_sin)
            dRp = sp.diff(Rp, self.psi)
        adot = sp.Matrix(vr) + dR * sp.Matrix(u) * P["vth"] + R * sp.Matrix(ud)
        Bdot = dR * Rp * P["vth"] + R * dRp * P["psid"]
        dens = (self.mu / 2 * (adot.T * adot)[0, 0] + (adot.T * Bdot * self.m1)[0, 0]
                + (Bdot.T * Bdot * self.sigma).trace() / 2)
        dens = _reduce_pythagorean(dens, ct, st)
        if self.rotation == "exact":
            dens = _reduce_pythagorean(dens, cp, spp)
        nodal = sp.Add(*[t for t in sp.Add.make_args(dens) if t.has(*self.psi_gens)])
        if self.rotation == "exact":
            d_psi = -spp * sp.diff(nodal, cp) + cp * sp.diff(nodal, spp)
        else:
            d_psi = sp.diff(nodal, self.psi)
        parts = {"theta": sp.expand(-st * sp.diff(nodal, ct) + ct * sp.diff(nodal, st)),
                 "qx": sp.diff(nodal, u[0]), "qy": sp.diff(nodal, u[1]),
                 "qz": sp.diff(nodal, u[2]), "qpsi": sp.expand(d_psi)}
        # Factored (e.g. (theta_dot + psi_dot) (...)), so that a node weight
        # times a bracket stays one product: a number times a bare sum would be
        # distributed by SymPy, losing the bracket shared by the coordinates.
        parts = {k: sp.factor(e) if e != 0 else e for k, e in parts.items()}
        self._density = (P, vr, u, ud, parts)
        return self._density

    def __call__(self, v):
        q = self.q
        n_q = len(q)
        grad = [[] for _ in range(n_q)]
        # Modal-integral part: 1/2 v^T M_c v, entry by entry.
        qset = set(q)
        for (k, l), entry in self.const_entries.items():
            if entry == 0:
                continue
            weight = v[k] * v[l] if k != l else v[k] ** 2 / 2
            for sym in entry.free_symbols & qset:
                d = sp.diff(entry, sym)
                if d != 0:
                    grad[q.index(sym)].append(weight * d)
        if self.psi_at_nodes:
            self._add_nodal(v, grad)
        return tuple(sp.Add(*g) for g in grad)

    def _add_nodal(self, v, grad):
        P, vr, u, ud, parts = self._nodal_density()
        n_x, n_y, n_z, n_r = self.n
        q = self.q
        idx = {}
        i = 4
        for key, m in (("qx", n_x), ("qy", n_y), ("qz", n_z), ("qpsi", n_r)):
            idx[key] = list(range(i, i + m))
            i += m
        s, w = self.s_nodes, self.w_nodes
        n_lat, n_sin = max(n_x, n_y), max(n_z, n_r)
        shape = {"qx": lateral_shapes(n_lat, s), "qy": lateral_shapes(n_lat, s),
                 "qz": sine_shapes(n_sin, s, index=self.index),
                 "qpsi": sine_shapes(n_sin, s, index=self.index)}

        def comb(values, syms):
            return sp.Add(*[sp.Float(c) * x for c, x in zip(values, syms) if c != 0.0])

        theta = q[3]
        base = {P["ct"]: sp.cos(theta), P["st"]: sp.sin(theta), P["vth"]: v[3],
                vr[0]: v[0], vr[1]: v[1], vr[2]: v[2]}
        live = {key: e for key, e in parts.items() if e != 0 and (key == "theta" or idx[key])}
        for kk in range(len(s)):
            sub = dict(base)
            for a, key in enumerate(("qx", "qy", "qz")):
                vals = shape[key][:len(idx[key]), kk]
                sub[u[a]] = comb(vals, [q[j] for j in idx[key]])
                sub[ud[a]] = comb(vals, [v[j] for j in idx[key]])
            sub[P["psid"]] = comb(shape["qpsi"][:n_r, kk], [v[j] for j in idx["qpsi"]])
            sub.update(self.psi_at_nodes[kk])
            for key, expr in live.items():
                g = expr.xreplace(sub)
                if g == 0:
                    continue
                if key == "theta":
                    grad[3].append(sp.Float(self.L * w[kk]) * g)
                    continue
                vals = shape[key][:len(idx[key]), kk]
                for j, c in zip(idx[key], vals):
                    if c != 0.0:
                        grad[j].append(sp.Float(self.L * w[kk] * c) * g)


def quadrature_mass(section, counts, rotation, quad_nodes, q, index="corrected"):
    """``M(q)`` of a uniform ``section`` by symbolic quadrature (module docstring).

    Returns
    -------
    (sympy.ImmutableMatrix, callable)
        The mass matrix and ``gradient(v)``, ``dT/dq`` at fixed velocities ``v``.
    """
    n_x, n_y, n_z, n_r = counts
    n_lat, n_sin = max(n_x, n_y), max(n_z, n_r)
    n_q = len(q)
    grp = {}
    i = 4
    for key, n in (("qx", n_x), ("qy", n_y), ("qz", n_z), ("qpsi", n_r)):
        grp[key] = q[i:i + n]
        i += n
    x, y, z, theta = q[:4]

    # Placeholders for the shape values at a generic s (shared by x and y).
    n_sym = tuple(sp.Dummy(f"N{k + 1}") for k in range(n_lat))
    z_sym = tuple(sp.Dummy(f"Z{k + 1}") for k in range(n_z))
    y_sym = tuple(sp.Dummy(f"Y{k + 1}") for k in range(n_r))
    shapes = {a: ("N", k) for k, a in enumerate(n_sym)}
    shapes.update({a: ("S", k) for k, a in enumerate(z_sym)})
    shapes.update({a: ("S", k) for k, a in enumerate(y_sym)})
    ct, st = sp.Dummy("ct"), sp.Dummy("st")
    to_placeholders = {sp.cos(theta): ct, sp.sin(theta): st}
    from_placeholders = {ct: sp.cos(theta), st: sp.sin(theta)}

    # Centre line a = r + R(theta) u (eq. 10) and its Jacobian.
    u = sp.Matrix([
        sum((n_sym[k] * c for k, c in enumerate(grp["qx"])), sp.Integer(0)),
        sum((n_sym[k] * c for k, c in enumerate(grp["qy"])), sp.Integer(0)),
        sum((z_sym[k] * c for k, c in enumerate(grp["qz"])), sp.Integer(0)),
    ])
    centreline = sp.Matrix([x, y, z]) + _rz(theta, sp.cos, sp.sin) * u
    Ja = centreline.jacobian(q).xreplace(to_placeholders)

    # Section orientation B = R(theta) R(psi(s)), psi(s) = Y(s) q_psi (eq. 7).
    psi = sp.Dummy("psi")
    psi_of_s = sum((y_sym[k] * c for k, c in enumerate(grp["qpsi"])), sp.Integer(0))
    if n_r == 0:
        r_psi = sp.eye(3)
        psi_gens, psi_sub, reduce_psi = (), {}, None
    elif rotation == "exact":
        cp, spp = sp.Dummy("cp"), sp.Dummy("sp")
        r_psi = _rz(psi, sp.cos, sp.sin)
        psi_gens, psi_sub, reduce_psi = (cp, spp), {sp.cos(psi): cp, sp.sin(psi): spp}, (cp, spp)
    else:
        r_psi = _rz(psi, _taylor_cos, _taylor_sin)
        psi_gens, psi_sub, reduce_psi = (psi,), {}, None
    B = _rz(theta, sp.cos, sp.sin) * r_psi
    rot_idx = [3] + list(range(n_q - n_r, n_q))
    dB = {3: sp.diff(B, theta)}
    for k in range(n_q - n_r, n_q):
        # Chain rule through psi(s): dB/dq_psi_k = dB/dpsi * Y_k(s).
        dB[k] = sp.diff(B, psi) * sp.diff(psi_of_s, q[k])
    dB = {k: v.xreplace(to_placeholders).xreplace(psi_sub) for k, v in dB.items()}

    mu = sp.Float(section.mu)
    m1 = sp.Matrix([sp.Float(v) for v in section.first_moment])
    sigma = sp.Matrix(3, 3, [sp.Float(v) for v in section.second_moment.ravel()])
    G = {k: dB[k] * m1 for k in rot_idx}

    def reduce(expr):
        expr = _reduce_pythagorean(expr, ct, st)
        if reduce_psi is not None:
            expr = _reduce_pythagorean(expr, *reduce_psi)
        return expr

    # Quadrature nodes for the psi-dependent terms: psi(s_k) as an expression.
    s_nodes, w_nodes = gauss_legendre(quad_nodes)
    y_nodes = sine_shapes(n_r, s_nodes, index=index)
    psi_at_nodes = []
    for kk in range(quad_nodes):
        psi_k = sp.Add(*[sp.Float(y_nodes[j, kk]) * c for j, c in enumerate(grp["qpsi"])])
        if rotation == "exact" and n_r:
            psi_at_nodes.append({psi_gens[0]: sp.cos(psi_k), psi_gens[1]: sp.sin(psi_k)})
        elif n_r:
            psi_at_nodes.append({psi: psi_k})
    integrate = _Integrator(shapes, modal_integrals(n_lat, n_sin, index=index), psi_gens,
                            psi_at_nodes, s_nodes, w_nodes, section.L, index=index)

    cols = [Ja[:, k] for k in range(n_q)]
    entries, const_entries = {}, {}
    for k in range(n_q):
        for l in range(k, n_q):
            dens = mu * (cols[k].T * cols[l])[0, 0]
            if k in G:
                dens += (cols[l].T * G[k])[0, 0]
            if l in G:
                dens += (cols[k].T * G[l])[0, 0]
            if k in G and l in G:
                dens += (dB[k].T * dB[l] * sigma).trace()
            dens = reduce(dens)
            if dens == 0:
                entries[k, l] = const_entries[k, l] = sp.S.Zero
                continue
            const, nodal = integrate.split(dens)
            const = const.xreplace(from_placeholders)
            entries[k, l] = const + nodal.xreplace(from_placeholders)
            const_entries[k, l] = const
    M = sp.Matrix(n_q, n_q, lambda a, b: entries[min(a, b), max(a, b)])
    gradient = _GradientBuilder(
        q=q, n=(n_x, n_y, n_z, n_r), const_entries=const_entries, rotation=rotation,
        section=section, mu=mu, m1=m1, sigma=sigma, psi_gens=psi_gens, psi=psi,
        psi_at_nodes=psi_at_nodes, s_nodes=s_nodes, w_nodes=w_nodes, index=index)
    return sp.ImmutableMatrix(M), gradient
