"""Symbolic energy of the floating-frame drill string (paper eqs. 1-24, 27-30).

Kinematics
----------
Frames (paper Fig. 2): inertial {0}; the floating frame {1} at ``r = [x, y, z]``
rotated by ``theta`` about z; the twisted section frame {2} at the deformed
centre line, rotated by a further ``psi(s)``. z points down, ``s = z/L``
runs from the top (0, clamped) to the bit (1, free). A material point is
(eq. 2 with the corrections of docs/physics.md)::

    p(s, rho) = r + R(theta) [ u(s) + R(psi(s)) rho ]          (1)
              = a(s) + B(s) rho,
    u(s)   = [N(s) q_x, N(s) q_y, Z(s) q_z],   psi(s) = Y(s) q_psi,
    a      = r + R(theta) u      (centre line),   B = R(theta) R(psi),

``R`` a rotation about z (eq. 1), ``rho`` the position in the cross-section
in frame {2}. The generalised coordinates are::

    q = [x, y, z, theta, qx1..qx_nx, qy1..qy_ny, qz1..qz_nz, qpsi1..qpsi_nr].

Kinetic energy
--------------
``p`` is affine in ``rho``, so the integral over the cross-section is exact
in terms of its mass moments per length (``mu``, ``m1 = int rho dm``,
``Sigma = int rho rho^T dm``, see :class:`PipeSection`)::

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
shared by every entry.

Potential energy
----------------
Strain (eqs. 15-20)::

    V_strain = 1/2 q^T K q,   K = blkdiag(0_4, EI/L^3 int N''N'' (x and y),
                                          EA/L int Z'Z', GI_p/L int Y'Y').

Gravity (physics note 7; the virtual work of ``g dm`` along +z through the
material point, eqs. 21-23 done consistently)::

    V_g = -g L int_0^1 [ mu a_z + (B m1)_z ] ds = -g mu L (z + int(Z) q_z),

the first-moment term vanishing because ``m1`` lies in the section plane.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from numbers import Integral

import numpy as np
import sympy as sp

from .modes import (DENSE_NODES, gauss_legendre, lateral_betas, lateral_shapes,
                    modal_integrals, sine_shapes, sine_wavenumbers)
from .section import ParameterError, PipeSection

__all__ = ["StringEnergy", "string_energy", "ROTATIONS", "default_quad_nodes",
           "coordinate_names"]

#: Twist rotation models (physics note 6).
ROTATIONS = ("exact", "taylor")


def coordinate_names(n_x: int = 4, n_y: int = 4, n_z: int = 4, n_r: int = 2) -> list[str]:
    """Names of the generalised coordinates, in order.

    ``["x", "y", "z", "theta", "qx1", ..., "qy1", ..., "qz1", ..., "qpsi1", ...]``.
    """
    names = ["x", "y", "z", "theta"]
    for prefix, n in (("qx", n_x), ("qy", n_y), ("qz", n_z), ("qpsi", n_r)):
        names += [f"{prefix}{k}" for k in range(1, n + 1)]
    return names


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


@dataclass(frozen=True)
class StringEnergy:
    """Energies and kinematic maps of one drill-string section.

    Built by :func:`string_energy`; all attributes are derived, none is
    edited afterwards.

    Attributes
    ----------
    section : PipeSection
    n_x, n_y, n_z, n_r : int
        Mode counts (lateral x, lateral y, axial, torsional).
    rotation : {"exact", "taylor"}
    quad_nodes : int
        Gauss nodes of the twist-dependent integrals.
    q, dq : tuple of sympy.Symbol
        Coordinates (see :func:`coordinate_names`) and velocities
        (``"<name>_dot"`` unless given).
    mass_matrix : sympy.ImmutableMatrix (n_q, n_q)
        ``M(q)``, symmetric, [kg], [kg m], [kg m^2] by entry.
    stiffness : numpy.ndarray (n_q, n_q)
        ``K`` [N/m, N, N m]; diagonal, zero on the rigid coordinates.
    strain_energy : sympy.Expr
        ``V_strain = 1/2 q^T K q`` [J].
    gravity_potential : sympy.Expr
        ``V_g(q)`` [J], zero at ``z = q_z = 0``.
    """

    section: PipeSection
    n_x: int
    n_y: int
    n_z: int
    n_r: int
    rotation: str
    quad_nodes: int
    q: tuple
    dq: tuple
    mass_matrix: sp.ImmutableMatrix
    stiffness: np.ndarray
    strain_energy: sp.Expr
    gravity_potential: sp.Expr
    _centreline: sp.ImmutableMatrix = field(repr=False)
    _shape_symbols: tuple = field(repr=False)
    _gradient: object = field(default=None, repr=False, compare=False)

    # -- bookkeeping -------------------------------------------------------
    @property
    def n_q(self) -> int:
        """Number of generalised coordinates ``4 + n_x + n_y + n_z + n_r``."""
        return len(self.q)

    @property
    def names(self) -> list[str]:
        return [str(v) for v in self.q]

    @property
    def groups(self) -> dict[str, slice]:
        """Index slices of the coordinate groups ``"r", "theta", "qx", "qy", "qz", "qpsi"``."""
        i = 4
        out = {"r": slice(0, 3), "theta": slice(3, 4)}
        for key, n in (("qx", self.n_x), ("qy", self.n_y), ("qz", self.n_z), ("qpsi", self.n_r)):
            out[key] = slice(i, i + n)
            i += n
        return out

    @property
    def elastic(self) -> slice:
        """Index slice of the elastic coordinates (everything after ``theta``)."""
        return slice(4, self.n_q)

    @cached_property
    def kinetic_energy(self) -> sp.Expr:
        """``T = 1/2 qdot^T M(q) qdot`` [J] (eq. 13)."""
        dq = sp.Matrix(self.dq)
        return sp.Rational(1, 2) * (dq.T * self.mass_matrix * dq)[0, 0]

    def kinetic_gradient(self, v=None) -> tuple:
        """``dT/dq`` at fixed velocities ``v``: n_q expressions in ``q`` and ``v``.

        Exact (the same quadrature as :attr:`mass_matrix`) and equal to
        ``diff(1/2 v^T M(q) v, q_i)``, but built without differentiating
        ``M``: the modal-integral part of ``M`` is differentiated entry by
        entry, each only with respect to the coordinates it contains, and the
        node-sum part is the sum over the quadrature nodes ``s_k`` of the
        derivatives of the energy density, through the point quantities
        ``u(s_k)``, ``psi(s_k)`` and ``theta``::

            dT/dq_i = ... + L sum_k w_k N_i(s_k) [dt/du_x]_k      (q_i in q_x)
                          + L sum_k w_k Y_j(s_k) [dt/dpsi]_k      (q_i = q_psi_j)

        so that each node's bracket is one subexpression shared by every
        coordinate of its group.

        Parameters
        ----------
        v : sequence of sympy.Symbol, optional
            Velocity symbols; :attr:`dq` by default.
        """
        v = tuple(self.dq) if v is None else tuple(v)
        if len(v) != self.n_q:
            raise ParameterError(f"v has {len(v)} symbols; expected {self.n_q}")
        return self._gradient(v)

    @property
    def potential_energy(self) -> sp.Expr:
        """``V_strain + V_g`` [J]."""
        return self.strain_energy + self.gravity_potential

    # -- point maps --------------------------------------------------------
    def _at(self, s_p: float) -> dict:
        s_p = float(s_p)
        if not 0.0 <= s_p <= 1.0:
            raise ParameterError(f"s_p={s_p!r}; expected a position z/L in [0, 1]")
        n_sym, z_sym, y_sym = self._shape_symbols
        sub = {}
        for syms, values in ((n_sym, lateral_shapes(len(n_sym), s_p)),
                             (z_sym, sine_shapes(len(z_sym), s_p)),
                             (y_sym, sine_shapes(len(y_sym), s_p))):
            sub.update({a: sp.Float(v) for a, v in zip(syms, values)})
        return sub

    def centreline_position(self, s_p: float) -> sp.ImmutableMatrix:
        """Centre-line point ``a(s_p) = r + R(theta) u(s_p)`` in {0} [m], 3x1."""
        return self._centreline.xreplace(self._at(s_p))

    def centreline_jacobian(self, s_p: float) -> sp.ImmutableMatrix:
        """``Gamma(s_p, q) = d a(s_p) / dq``, 3 x n_q (eq. 29, physics note 8).

        A force ``F`` given in {0} and acting at the centre line at ``s_p``
        has the generalised force ``Gamma^T F``. Unlike eq. 29 there is no
        ``2 pi`` factor: the force acts at one point, not per unit angle.
        """
        return self.centreline_position(s_p).jacobian(self.q).as_immutable()

    def twist(self, s_p: float) -> sp.Expr:
        """``psi(s_p) = Y(s_p) q_psi`` [rad]."""
        y = sine_shapes(self.n_r, float(s_p))
        qpsi = self.q[self.groups["qpsi"]]
        return sp.Add(*[sp.Float(v) * c for v, c in zip(y, qpsi)])

    def rotation_jacobian(self, s_p: float) -> sp.ImmutableMatrix:
        """``Lambda(s_p) = d phi / d qdot``, ``phi = theta + psi(s_p)``, 1 x n_q (eq. 30).

        A torque ``T`` about z at ``s_p`` has the generalised force
        ``Lambda^T T``; ``Lambda qdot`` is the absolute spin rate there
        (physics note 9 uses it at ``s_p = 1``).
        """
        self._at(s_p)  # validates s_p
        phi = self.q[3] + self.twist(s_p)
        return sp.ImmutableMatrix([[sp.diff(phi, v) for v in self.q]])

    # -- modal damping (eq. 27, physics note 10) ---------------------------
    @cached_property
    def _mass_at_rest(self) -> np.ndarray:
        zero = {v: 0 for v in self.q}
        return np.array(self.mass_matrix.xreplace(zero).evalf(), dtype=float)

    def modal_stiffness(self) -> np.ndarray:
        """``k_i = K_ii`` of the elastic coordinates, in the order of ``q[4:]``."""
        return np.diag(self.stiffness)[self.elastic].copy()

    def modal_mass(self) -> np.ndarray:
        """``m_i = M_ii(q = 0)`` of the elastic coordinates."""
        return np.diag(self._mass_at_rest)[self.elastic].copy()

    def modal_damping(self, xi) -> np.ndarray:
        """Modal damping coefficients ``R_i = 2 xi_i sqrt(k_i m_i)`` (eq. 27).

        Parameters
        ----------
        xi : float or array_like (n_q - 4,)
            Damping ratios of the elastic coordinates.

        Returns
        -------
        ndarray (n_q - 4,)
            Coefficients of ``-R_i qdot_i``. They act on the elastic
            coordinates, i.e. in the rotating frame {1}: such rotating
            damping destabilises the lateral modes above the first lateral
            critical speed (physics note 10).
        """
        k, m = self.modal_stiffness(), self.modal_mass()
        given = xi
        try:
            xi = np.broadcast_to(np.asarray(xi, dtype=float), k.shape)
        except ValueError:
            raise ParameterError(
                f"xi={given!r}; expected a scalar or {k.size} damping ratios") from None
        if np.any(xi < 0) or not np.all(np.isfinite(xi)):
            raise ParameterError(f"xi={given!r}; expected finite damping ratios >= 0")
        return 2.0 * xi * np.sqrt(k * m)


def _check_count(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, Integral) or value < 0:
        raise ParameterError(f"{name}={value!r}; expected an integer >= 0")
    return int(value)


class _Integrator:
    """Integrates placeholder polynomials over ``s`` (times ``L``)."""

    def __init__(self, shapes, integrals, psi_gens, psi_at_nodes, nodes, weights, L):
        # shapes: {placeholder: (family, index)}, family "N" or "S" (sine).
        self.shapes = shapes
        self.ints = integrals
        self.psi_gens = psi_gens            # placeholders carrying psi(s)
        self.psi_at_nodes = psi_at_nodes    # list of {gen: expr at node k}
        self.L = float(L)
        self.w = np.asarray(weights)
        n_lat = max([i for f, i in shapes.values() if f == "N"], default=-1) + 1
        n_sin = max([i for f, i in shapes.values() if f == "S"], default=-1) + 1
        self.values = {"N": lateral_shapes(n_lat, nodes), "S": sine_shapes(n_sin, nodes)}
        dense = gauss_legendre(DENSE_NODES)[0]
        self.dense = (dense, {"N": lateral_shapes(n_lat, dense), "S": sine_shapes(n_sin, dense)})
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
                 psi_at_nodes, s_nodes, w_nodes):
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
                 "qz": sine_shapes(n_sin, s), "qpsi": sine_shapes(n_sin, s)}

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


def string_energy(section: PipeSection | None = None, n_x: int = 4, n_y: int = 4,
                  n_z: int = 4, n_r: int = 2, rotation: str = "exact",
                  quad_nodes: int | None = None, q=None, dq=None) -> StringEnergy:
    """Derive the mass matrix and potential energies of a drill string.

    Parameters
    ----------
    section : PipeSection, optional
        Geometry, material and cross-section model; ``PipeSection()`` (Table
        1 with the consistent wall, ring section) by default.
    n_x, n_y, n_z, n_r : int, optional
        Numbers of lateral-x, lateral-y, axial and torsional modes (paper
        default 4, 4, 4, 2: 18 coordinates). Zero is allowed for each; the
        shapes are verified up to 16 per direction.
    rotation : {"exact", "taylor"}, optional
        Twist rotation ``R(psi)`` (physics note 6): ``"exact"`` (default) or
        the paper's Taylor form (cos to 4th, sin to 3rd order), which is
        not a rotation and loses 11 % of ``cos^2 + sin^2`` at 1.5 rad.
    quad_nodes : int, optional
        Gauss nodes for the integrals that depend on ``psi(s)``; default
        :func:`default_quad_nodes`. Unused (no such integrals) for the ring
        section with the exact rotation.
    q, dq : sequence of sympy.Symbol, optional
        Coordinate and velocity symbols to use instead of the defaults
        ``Symbol(name)`` and ``Symbol(name + "_dot")``.

    Returns
    -------
    StringEnergy

    Examples
    --------
    >>> e = string_energy(n_x=1, n_y=1, n_z=1, n_r=1)
    >>> e.names
    ['x', 'y', 'z', 'theta', 'qx1', 'qy1', 'qz1', 'qpsi1']
    >>> bool(e.mass_matrix.is_symmetric())
    True
    """
    section = PipeSection() if section is None else section
    if not isinstance(section, PipeSection):
        raise ParameterError(f"section={section!r}; expected a PipeSection")
    n_x, n_y, n_z, n_r = (_check_count(k, v) for k, v in
                          (("n_x", n_x), ("n_y", n_y), ("n_z", n_z), ("n_r", n_r)))
    if rotation not in ROTATIONS:
        raise ParameterError(f"rotation={rotation!r}; expected one of {ROTATIONS}")
    n_lat, n_sin = max(n_x, n_y), max(n_z, n_r)
    if quad_nodes is None:
        quad_nodes = default_quad_nodes(n_lat, n_r)
    elif isinstance(quad_nodes, bool) or not isinstance(quad_nodes, Integral) or quad_nodes < 1:
        raise ParameterError(f"quad_nodes={quad_nodes!r}; expected an integer >= 1")

    names = coordinate_names(n_x, n_y, n_z, n_r)
    q = tuple(sp.Symbol(n) for n in names) if q is None else tuple(q)
    dq = tuple(sp.Symbol(n + "_dot") for n in names) if dq is None else tuple(dq)
    for label, seq in (("q", q), ("dq", dq)):
        if len(seq) != len(names):
            raise ParameterError(f"{label} has {len(seq)} symbols; expected {len(names)}")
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
    y_nodes = sine_shapes(n_r, s_nodes)
    psi_at_nodes = []
    for kk in range(quad_nodes):
        psi_k = sp.Add(*[sp.Float(y_nodes[j, kk]) * c for j, c in enumerate(grp["qpsi"])])
        if rotation == "exact" and n_r:
            psi_at_nodes.append({psi_gens[0]: sp.cos(psi_k), psi_gens[1]: sp.sin(psi_k)})
        elif n_r:
            psi_at_nodes.append({psi: psi_k})
    integrate = _Integrator(shapes, modal_integrals(n_lat, n_sin), psi_gens, psi_at_nodes,
                            s_nodes, w_nodes, section.L)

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
        psi_at_nodes=psi_at_nodes, s_nodes=s_nodes, w_nodes=w_nodes)

    # Strain energy, eqs. 15-20.
    ints = modal_integrals(n_lat, n_sin)
    K = np.zeros((n_q, n_q))
    L = section.L
    gs = {key: [q.index(c) for c in grp[key]] for key in grp}
    K[np.ix_(gs["qx"], gs["qx"])] = section.EI / L**3 * ints.lateral_curvature[:n_x, :n_x]
    K[np.ix_(gs["qy"], gs["qy"])] = section.EI / L**3 * ints.lateral_curvature[:n_y, :n_y]
    K[np.ix_(gs["qz"], gs["qz"])] = section.EA / L * ints.sine_slope[:n_z, :n_z]
    K[np.ix_(gs["qpsi"], gs["qpsi"])] = section.GI_p / L * ints.sine_slope[:n_r, :n_r]
    K.setflags(write=False)
    nz = np.nonzero(K)
    v_strain = sp.Rational(1, 2) * sp.Add(*[sp.Float(K[a, b]) * q[a] * q[b] for a, b in zip(*nz)])

    # Gravity, physics note 7: V_g = -g int (mu a_z + (B m1)_z) ds L.
    g = sp.Float(section.g)
    v_dens = -g * (mu * centreline[2] + (B * m1)[2])
    v_grav = integrate(reduce(v_dens.xreplace(to_placeholders).xreplace(psi_sub)))
    v_grav = v_grav.xreplace(from_placeholders)

    return StringEnergy(
        section=section, n_x=n_x, n_y=n_y, n_z=n_z, n_r=n_r, rotation=rotation,
        quad_nodes=int(quad_nodes), q=q, dq=dq, mass_matrix=sp.ImmutableMatrix(M),
        stiffness=K, strain_energy=v_strain, gravity_potential=v_grav,
        _centreline=sp.ImmutableMatrix(centreline), _shape_symbols=(n_sym, z_sym, y_sym),
        _gradient=gradient,
    )
