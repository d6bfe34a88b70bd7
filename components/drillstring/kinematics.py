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

The mode shapes are global (the whole string's fixed-free shapes,
:mod:`bondgraph_components.drillstring.modes`); the string itself may have several
sections with their own diameters and material, a lumped bottom-hole
assembly and drilling fluid (:class:`~bondgraph_components.drillstring.layout.StringLayout`):
every property per length is piecewise constant in ``s`` and every modal
integral is taken section by section (:mod:`bondgraph_components.drillstring.basis`).

Kinetic energy
--------------
``T = 1/2 qdot^T M(q) qdot``. Two derivations of ``M(q)``:

* axisymmetric sections (thin ring or tube) with the exact twist rotation:
  a closed form (:mod:`bondgraph_components.drillstring.axisymmetric`), for any
  layout, fluid added mass and BHA body (with an imbalance) included;
* otherwise (the paper's eccentric line mass, an imbalance distributed over
  the pipe, the Taylor rotation): symbolic quadrature over ``s`` of the
  integrand in the cross-section's mass moments
  (:mod:`bondgraph_components.drillstring.quadrature`), for one uniform section.

Both give ``dT/dq`` at fixed velocities without differentiating ``M``.

Potential energy
----------------
Strain (eqs. 15-20), with the rigidities of each section::

    V_strain = 1/2 q^T K q,   K = blkdiag(0_4, 1/L^3 int EI N''N'' (x and y),
                                          1/L int EA Z'Z', 1/L int GI_p Y'Y').

Gravity (physics note 7; the virtual work of ``g dm`` along +z through the
centre line, eqs. 21-23 done consistently), with the buoyed weight per
length ``w`` of each section and the BHA's buoyed weight ``W_b`` at the bit
(note D2)::

    V_g = -L int_0^1 w(s) a_z(s) ds - W_b a_z(1).

Tension stiffening (note D4): with ``foreshortening=True`` the axial position
of the centre line includes the shortening of its projection by the lateral
deflection above it::

    a_z(s) = z + Z(s) q_z - 1/(2L) [q_x^T F(s) q_x + q_y^T F(s) q_y],
    F(s) = int_0^s N'(sigma) N'(sigma)^T dsigma,

so that gravity, acting through it, adds the geometric stiffness of the
weight hanging below each point, ``1/2 q_x^T K_g q_x`` with
``K_g = 1/L int_0^1 W_below(s) N' N'^T ds``, and every axial force at a point
(the bit's reaction) acts through ``Gamma(s) = da(s)/dq`` on the lateral
coordinates as well: a compressive bit force softens the lateral modes. The
model stays Hamiltonian: the foreshortening is part of the potential and of
the point maps, not of the kinetic energy (its axial velocity is second order
in the deflection).

Along a deviated hole (``along_hole``, note W6): ``z`` is the measured depth
along the path and gravity acts on the axial motion with its component along
the path, ``w(s) cos i(s)`` (and ``W_b cos i(1)`` at the bit), in ``V_g`` and
so in ``W_below`` of ``K_g``::

    V_g = -L int_0^1 w(s) cos i(s) a_z(s) ds - W_b cos i(1) a_z(1).

Its transverse part (and the tension in the bends) is balanced by the wall at
the reference and is not a force in ``V_g``; to second order that side force
``N`` holds the string on the wall of radial clearance ``r_c``: with a hole
diameter, ``V_g`` has the support ``1/2 L int (N / r_c) |u_xy|^2 ds`` of the
lateral deflection, added to ``K_g``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import sympy as sp

from .along_hole import as_along_hole
from .axisymmetric import AxisymmetricMass, _quad as _quad_form
from .basis import ModalBasis, resolve_shapes
from .layout import StringLayout, as_layout
from .modes import MODE_INDICES
from .quadrature import ROTATIONS, default_quad_nodes, quadrature_mass
from .section import ParameterError, PipeSection
from bondgraph.checks import is_finite_number, is_integer

__all__ = ["StringEnergy", "string_energy", "ROTATIONS", "default_quad_nodes",
           "coordinate_names"]


def coordinate_names(n_x: int = 4, n_y: int = 4, n_z: int = 4, n_r: int = 2) -> list[str]:
    """Names of the generalised coordinates, in order.

    ``["x", "y", "z", "theta", "qx1", ..., "qy1", ..., "qz1", ..., "qpsi1", ...]``.
    """
    names = ["x", "y", "z", "theta"]
    for prefix, n in (("qx", n_x), ("qy", n_y), ("qz", n_z), ("qpsi", n_r)):
        names += [f"{prefix}{k}" for k in range(1, n + 1)]
    return names


@dataclass(frozen=True)
class StringEnergy:
    """Energies and kinematic maps of a drill string.

    Built by :func:`string_energy`; all attributes are derived, none is
    edited afterwards.

    Attributes
    ----------
    section : PipeSection or StringLayout
        As given to :func:`string_energy`.
    layout : StringLayout
        The sections, BHA body and fluid (one section for a PipeSection).
    n_x, n_y, n_z, n_r : int
        Mode counts (lateral x, lateral y, axial, torsional).
    rotation : {"exact", "taylor"}
    mode_index : {"corrected", "paper"}
        Wavenumbers of the axial and torsional shapes (physics note 1).
    foreshortening : bool
        Tension stiffening through the centre line's foreshortening (note D4).
    method : {"closed", "quadrature"}
        How ``M(q)`` was derived (see the module docstring).
    quad_nodes : int
        Gauss nodes of the twist-dependent integrals (quadrature path).
    q, dq : tuple of sympy.Symbol
        Coordinates (see :func:`coordinate_names`) and velocities
        (``"<name>_dot"`` unless given).
    mass_matrix : sympy.ImmutableMatrix (n_q, n_q)
        ``M(q)``, symmetric, [kg], [kg m], [kg m^2] by entry.
    stiffness : numpy.ndarray (n_q, n_q)
        Strain stiffness ``K`` [N/m, N, N m]; zero on the rigid coordinates.
    geometric_stiffness : numpy.ndarray (n_q, n_q)
        The Hessian of the gravity potential's foreshortening part: the
        lateral stiffness from the weight below each point [N/m]; zero without
        foreshortening. Along a hole with a diameter it includes the wall's
        support ``K_w = L int (N / r_c) N N^T ds`` (note W6).
    strain_energy : sympy.Expr
        ``V_strain = 1/2 q^T K q`` [J].
    shapes : {"clamped-free", "layout"}
        The mode-shape families (note D3).
    lateral_supports : tuple of float
        Depths [m] where the lateral shapes vanish (the string held there).
    bit_load : float
        The weight on bit [N] the lateral layout shapes were computed at.
    axial_top, bit_stiffness : str, float
        The ends of the layout's axial eigenproblem (:func:`string_energy`).
    gravity_potential : sympy.Expr
        ``V_g(q)`` [J], zero at ``z = q_z = 0`` (with the foreshortening term).
    along_hole : AlongHole or None
        The deviated hole the string follows (note W6); None: vertical.
    """

    section: object
    layout: StringLayout
    n_x: int
    n_y: int
    n_z: int
    n_r: int
    rotation: str
    mode_index: str
    foreshortening: bool
    method: str
    quad_nodes: int
    q: tuple
    dq: tuple
    mass_matrix: sp.ImmutableMatrix
    stiffness: np.ndarray
    geometric_stiffness: np.ndarray
    strain_energy: sp.Expr
    gravity_potential: sp.Expr
    _basis: ModalBasis = field(repr=False, compare=False)
    _gradient: object = field(default=None, repr=False, compare=False)
    shapes: str = "clamped-free"
    lateral_supports: tuple = ()
    bit_load: float = 0.0
    axial_top: str = "clamped"
    bit_stiffness: float = 0.0
    along_hole: object = None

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

    @property
    def L(self) -> float:
        return self.layout.L

    @property
    def axial_buoyed_weight(self) -> float:
        """The buoyed weight's component along the path [N]: what the hook
        carries off bottom (the layout's buoyed weight in a vertical hole)."""
        if self.along_hole is None:
            return self.layout.buoyed_weight
        return self.along_hole.axial_buoyed_weight(self.layout)

    @cached_property
    def kinetic_energy(self) -> sp.Expr:
        """``T = 1/2 qdot^T M(q) qdot`` [J] (eq. 13)."""
        dq = sp.Matrix(self.dq)
        return sp.Rational(1, 2) * (dq.T * self.mass_matrix * dq)[0, 0]

    def kinetic_gradient(self, v=None) -> tuple:
        """``dT/dq`` at fixed velocities ``v``: n_q expressions in ``q`` and ``v``,
        equal to ``diff(1/2 v^T M(q) v, q_i)`` but built without differentiating
        ``M`` (see the two derivations in the module docstring).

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
    def _check_s(self, s_p) -> float:
        s_p = float(s_p)
        if not 0.0 <= s_p <= 1.0:
            raise ParameterError(f"s_p={s_p!r}; expected a position z/L in [0, 1]")
        return s_p

    def _slice(self, key):
        return self.q[self.groups[key]]

    def centreline_position(self, s_p: float) -> sp.ImmutableMatrix:
        """Centre-line point ``a(s_p)`` in {0} [m], 3x1 (with the foreshortening
        of its axial position when :attr:`foreshortening` is on)."""
        s_p = self._check_s(s_p)
        n_lat = max(self.n_x, self.n_y)
        N = self._basis.values("N", s_p)
        Z = self._basis.values("Z", s_p)
        ux = _comb(N[:self.n_x], self._slice("qx"))
        uy = _comb(N[:self.n_y], self._slice("qy"))
        uz = _comb(Z, self._slice("qz"))
        x, y, z, theta = self.q[:4]
        c, s = sp.cos(theta), sp.sin(theta)
        az = z + uz
        if self.foreshortening and n_lat:
            F = self._basis.slope_gram_to(s_p) / self.L
            az = az - (_quad_form(F[:self.n_x, :self.n_x], self._slice("qx"))
                       + _quad_form(F[:self.n_y, :self.n_y], self._slice("qy"))) / 2
        return sp.ImmutableMatrix([x + c * ux - s * uy, y + s * ux + c * uy, az])

    def centreline_jacobian(self, s_p: float) -> sp.ImmutableMatrix:
        """``Gamma(s_p, q) = d a(s_p) / dq``, 3 x n_q (eq. 29, physics note 8).

        A force ``F`` given in {0} and acting at the centre line at ``s_p``
        has the generalised force ``Gamma^T F``. Unlike eq. 29 there is no
        ``2 pi`` factor: the force acts at one point, not per unit angle.
        """
        return self.centreline_position(s_p).jacobian(self.q).as_immutable()

    def twist(self, s_p: float) -> sp.Expr:
        """``psi(s_p) = Y(s_p) q_psi`` [rad]."""
        y = self._basis.values("Y", self._check_s(s_p))
        return _comb(y, self._slice("qpsi"))

    def rotation_jacobian(self, s_p: float) -> sp.ImmutableMatrix:
        """``Lambda(s_p) = d phi / d qdot``, ``phi = theta + psi(s_p)``, 1 x n_q (eq. 30).

        A torque ``T`` about z at ``s_p`` has the generalised force
        ``Lambda^T T``; ``Lambda qdot`` is the absolute spin rate there
        (physics note 9 uses it at ``s_p = 1``).
        """
        phi = self.q[3] + self.twist(s_p)
        return sp.ImmutableMatrix([[sp.diff(phi, v) for v in self.q]])

    def shape_values(self, s) -> dict:
        """Numeric shapes at positions ``s`` (array): ``{"N": (n_lat, K), "Z", "Y"}``."""
        s = np.asarray(s, dtype=float)
        return {key: self._basis.values(key, s) for key in ("N", "Z", "Y")}

    def tip_slope_gram(self) -> np.ndarray:
        """``F(1) / L`` (n_lat x n_lat) [1/m]: an axial force ``P`` at the bit,
        compressive, adds ``-P F(1)/L`` to the lateral stiffness (note D4)."""
        return self._basis.slope_gram_to(1.0) / self.L

    def distributed_form(self, lateral=0.0, axial=0.0, polar=0.0) -> sp.ImmutableMatrix:
        """The matrix ``D(q)`` of ``1/2 qdot^T D qdot = 1/2 int [c_xy |a_dot_xy|^2 +
        c_z a_dot_z^2 + c_r (theta_dot + psi_dot)^2] dz`` for coefficients per
        length (one number, or one per section): the Rayleigh dissipation
        function of viscous damping along the string in the inertial frame
        (note D5). Axisymmetric sections with the exact rotation only."""
        if self.method != "closed":
            raise ParameterError("distributed damping needs the closed-form kinematics "
                                 "(an axisymmetric section with rotation='exact')")
        n = len(self.layout.sections)
        per = [np.broadcast_to(np.asarray(c, dtype=float), (n,)) for c in
               (lateral, axial, polar)]
        form = AxisymmetricMass(self._basis, (self.n_x, self.n_y, self.n_z, self.n_r), self.q,
                                lateral=per[0], axial=per[1], polar=per[2],
                                tip=(0.0, 0.0, 0.0))
        return form.mass_matrix()

    # -- modal damping (eq. 27, physics note 10) ---------------------------
    @cached_property
    def _mass_at_rest(self) -> np.ndarray:
        zero = {v: 0 for v in self.q}
        return np.array(self.mass_matrix.xreplace(zero).evalf(), dtype=float)

    def mass_at_rest(self) -> np.ndarray:
        """``M(q = 0)`` as numbers."""
        return self._mass_at_rest.copy()

    def equilibrium_stiffness(self) -> np.ndarray:
        """The stiffness of the linearisation at the static equilibrium the shapes
        were computed for: ``K`` plus, with the foreshortening, the geometric
        stiffness of the weight below and of the design bit load,
        ``K_g - bit_load F(1) / L`` on the lateral blocks (note D4) [N/m, N, N m]."""
        K = self.stiffness + self.geometric_stiffness
        if self.foreshortening and self.bit_load:
            F = self.tip_slope_gram()
            for key, n in (("qx", self.n_x), ("qy", self.n_y)):
                g = self.groups[key]
                K[g, g] = K[g, g] - self.bit_load * F[:n, :n]
        return K

    def modal_stiffness(self) -> np.ndarray:
        """``k_i``, the diagonal of :meth:`equilibrium_stiffness` on the elastic
        coordinates, in the order of ``q[4:]``: without the foreshortening the
        strain stiffness ``K_ii`` (eq. 27); with it the lateral modes' stiffness
        includes the tension's, which dominates them (note D5)."""
        return np.diag(self.equilibrium_stiffness())[self.elastic].copy()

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
        soft = [(str(c), float(v)) for c, v, x in zip(self.names[4:], k, xi)
                if v <= 0 and x > 0]
        if soft:
            # A ratio of a mode that is not stiff at the equilibrium has no
            # meaning: the string has buckled under the bit load (note D2).
            raise ParameterError(
                f"modal damping: the modal stiffness of {soft[0][0]} is {soft[0][1]:.4g} <= 0 "
                f"at the equilibrium (bit_load={self.bit_load!r} N buckles the modal "
                f"model); expected a bit load below the critical one")
        return 2.0 * xi * np.sqrt(np.clip(k * m, 0.0, None))


def _comb(values, syms) -> sp.Expr:
    return sp.Add(*[sp.Float(float(c)) * x for c, x in zip(values, syms) if c != 0.0])


def _check_count(name: str, value) -> int:
    if not is_integer(value) or value < 0:
        raise ParameterError(f"{name}={value!r}; expected an integer >= 0")
    return int(value)


def _stiffness(basis: ModalBasis, counts, layout: StringLayout, foreshortening: bool,
               along_hole=None):
    n_x, n_y, n_z, n_r = counts
    n_q = 4 + n_x + n_y + n_z + n_r
    L = layout.L
    ix = list(range(4, 4 + n_x))
    iy = list(range(4 + n_x, 4 + n_x + n_y))
    iz = list(range(4 + n_x + n_y, 4 + n_x + n_y + n_z))
    ipsi = list(range(n_q - n_r, n_q))
    K = np.zeros((n_q, n_q))
    Kl = basis.curvature_gram(layout.EI) / L**3
    K[np.ix_(ix, ix)] = Kl[:n_x, :n_x]
    K[np.ix_(iy, iy)] = Kl[:n_y, :n_y]
    K[np.ix_(iz, iz)] = basis.slope_gram(layout.EA, n_z) / L
    K[np.ix_(ipsi, ipsi)] = basis.slope_gram(layout.GI_p, n_r, family="Y") / L
    Kg = np.zeros((n_q, n_q))
    if foreshortening and max(n_x, n_y):
        # K_g = 1/L int W_below(s) N' N'^T ds (note D4).
        below = layout.weight_below(basis.s * L) if along_hole is None else \
            along_hole.axial_weight_below(layout, basis.s * L)
        kg = basis.weighted(below, basis.N[1], basis.N[1]) / L
        Kg[np.ix_(ix, ix)] = kg[:n_x, :n_x]
        Kg[np.ix_(iy, iy)] = kg[:n_y, :n_y]
    if along_hole is not None and along_hole.supports and max(n_x, n_y):
        # The wall's support of the string pressed on it, K_w = L int k_w N N^T
        # with k_w = N / r_c (note W6): the second-order part of the side
        # force about the contact line, as K_g is of the weight.
        kw = L * basis.weighted(along_hole.support_per_length(layout, basis.s * L),
                                basis.N[0], basis.N[0])
        Kg[np.ix_(ix, ix)] += kw[:n_x, :n_x]
        Kg[np.ix_(iy, iy)] += kw[:n_y, :n_y]
    for A in (K, Kg):
        A.setflags(write=False)
    return K, Kg


def string_energy(section: PipeSection | StringLayout | None = None, n_x: int = 4,
                  n_y: int = 4, n_z: int = 4, n_r: int = 2, rotation: str = "exact",
                  quad_nodes: int | None = None, q=None, dq=None,
                  mode_index: str = "corrected", foreshortening: bool = False,
                  shapes: str = "auto", lateral_supports=(), bit_load: float = 0.0,
                  elements: int = 1200, axial_top: str = "clamped",
                  bit_stiffness: float = 0.0, along_hole=None) -> StringEnergy:
    """Derive the mass matrix and potential energies of a drill string.

    Parameters
    ----------
    section : PipeSection or StringLayout, optional
        One uniform section (``PipeSection()``, Table 1 with the consistent
        wall and the ring section, by default) or a layout of several
        sections with a BHA body and drilling fluid.
    n_x, n_y, n_z, n_r : int, optional
        Numbers of lateral-x, lateral-y, axial and torsional modes (paper
        default 4, 4, 4, 2: 18 coordinates). Zero is allowed for each; the
        shapes are verified up to 50 per direction.
    rotation : {"exact", "taylor"}, optional
        Twist rotation ``R(psi)`` (physics note 6): ``"exact"`` (default) or
        the paper's Taylor form (cos to 4th, sin to 3rd order), which is
        not a rotation and loses 11 % of ``cos^2 + sin^2`` at 1.5 rad.
    quad_nodes : int, optional
        Gauss nodes for the integrals that depend on ``psi(s)`` (quadrature
        path only); default :func:`default_quad_nodes`.
    q, dq : sequence of sympy.Symbol, optional
        Coordinate and velocity symbols to use instead of the defaults
        ``Symbol(name)`` and ``Symbol(name + "_dot")``.
    mode_index : {"corrected", "paper"}, optional
        Axial and torsional wavenumbers ``(2k - 1) pi / 2`` (default) or the
        printed ``(2k + 1) pi / 2`` (physics note 1).
    foreshortening : bool, optional
        Tension stiffening (note D4); off by default, as in the paper.
    shapes : {"auto", "clamped-free", "layout"}, optional
        Mode shapes (note D3, :data:`~bondgraph_components.drillstring.basis.SHAPES`):
        the uniform string's (the paper's eqs. 4-5) or the eigenfunctions of
        the layout's own axial, torsional and (tensioned) lateral problems, so
        that ``n`` modes have the continuous string's first ``n`` frequencies.
        ``"auto"`` (default): the uniform shapes for the paper's string (one
        section in air, no BHA, no supports, no foreshortening), the layout's
        otherwise. With the layout's shapes choose each mode count by the
        highest frequency to resolve (docs/physics.md, note D3).
    lateral_supports : sequence of float, optional
        Depths [m] where the string is held laterally (pinned: the bit in the
        hole it cuts, stabilisers); layout shapes only. None by default: the
        bit is laterally free.
    bit_load : float, optional
        The weight on bit [N] whose static tension ``W_below(z) - bit_load``
        the layout's lateral shapes are computed at (with the foreshortening;
        without it they are the bending modes). Default 0: hanging.
    elements : int, optional
        About this many finite elements for the layout's lateral shapes.
    axial_top : {"clamped", "free"}, optional
        The top's axial condition in the layout's axial eigenproblem: clamped
        (default) or free (a constant hook load, as the drilling model's). The
        shapes vanish at the top either way (its motion is ``z``); free-top
        eigenfunctions enter less their top value, so that with ``z`` the
        first ``n_z`` frequencies with a free top are exact.
    bit_stiffness : float, optional
        An axial spring [N/m] at the bit in that eigenproblem (the rock under
        the bit); default 0.
    along_hole : AlongHole or dict, optional
        The deviated hole the string follows (note W6,
        :mod:`~bondgraph_components.drillstring.along_hole`): gravity along
        the path on the axial motion and in the tension, and with its hole
        diameter the wall's lateral support. None (default): a vertical hole.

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
    layout = as_layout(section)
    n_x, n_y, n_z, n_r = (_check_count(k, v) for k, v in
                          (("n_x", n_x), ("n_y", n_y), ("n_z", n_z), ("n_r", n_r)))
    if rotation not in ROTATIONS:
        raise ParameterError(f"rotation={rotation!r}; expected one of {ROTATIONS}")
    if mode_index not in MODE_INDICES:
        raise ParameterError(f"mode_index={mode_index!r}; expected one of {MODE_INDICES}")
    n_lat = max(n_x, n_y)
    if quad_nodes is None:
        quad_nodes = default_quad_nodes(n_lat, n_r)
    elif not is_integer(quad_nodes) or quad_nodes < 1:
        raise ParameterError(f"quad_nodes={quad_nodes!r}; expected an integer >= 1")

    names = coordinate_names(n_x, n_y, n_z, n_r)
    q = tuple(sp.Symbol(n) for n in names) if q is None else tuple(q)
    dq = tuple(sp.Symbol(n + "_dot") for n in names) if dq is None else tuple(dq)
    for label, seq in (("q", q), ("dq", dq)):
        if len(seq) != len(names):
            raise ParameterError(f"{label} has {len(seq)} symbols; expected {len(names)}")
    counts = (n_x, n_y, n_z, n_r)
    supports = tuple(sorted(float(z) for z in (lateral_supports or ())))
    if shapes == "auto" and mode_index == "paper" and not supports:
        shapes = "clamped-free"        # the printed index belongs to the uniform sines
    if shapes == "auto" and (axial_top != "clamped" or bit_stiffness):
        shapes = "layout"              # only the layout's rods have other ends
    shapes = resolve_shapes(shapes, layout, supports, tension=bool(foreshortening))
    if shapes == "layout" and mode_index != "corrected":
        raise ParameterError(f"mode_index={mode_index!r} with shapes='layout': the layout's "
                             f"eigenfunctions start at the fundamental; expected "
                             f"mode_index='corrected' or shapes='clamped-free'")
    if not is_finite_number(bit_load):
        raise ParameterError(f"bit_load={bit_load!r}; expected a force in N")
    if not is_integer(elements) or elements < 8:
        raise ParameterError(f"elements={elements!r}; expected an integer >= 8")
    if axial_top not in ("clamped", "free"):
        raise ParameterError(f"axial_top={axial_top!r}; expected 'clamped' or 'free'")
    if not is_finite_number(bit_stiffness) or bit_stiffness < 0:
        raise ParameterError(f"bit_stiffness={bit_stiffness!r}; expected a stiffness >= 0 "
                             f"in N/m")
    if shapes == "clamped-free" and (axial_top != "clamped" or bit_stiffness):
        raise ParameterError(f"axial_top={axial_top!r}, bit_stiffness={bit_stiffness!r} with "
                             f"shapes='clamped-free': the uniform sines are a clamped-free "
                             f"rod's; expected shapes='layout'")
    closed = rotation == "exact" and all(sec.axisymmetric for sec in layout.sections)
    if not closed:
        if len(layout.sections) != 1 or layout.bha_mass or layout.bha_inertia \
                or layout.mud.density:
            raise ParameterError(
                f"cross_section={layout.sections[0].cross_section!r} with rotation="
                f"{rotation!r} is derived by symbolic quadrature, for one uniform section "
                f"in air; for several sections, a BHA body or drilling fluid use an "
                f"axisymmetric section ('ring' or 'tube') with rotation='exact' (an "
                f"imbalance then goes on the BHA body: bha_eccentricity)")
        if shapes != "clamped-free":
            raise ParameterError(
                f"shapes={shapes!r} needs the closed-form kinematics (axisymmetric "
                f"sections, rotation='exact'); cross_section="
                f"{layout.sections[0].cross_section!r} with rotation={rotation!r} uses "
                f"the uniform string's shapes: expected shapes='clamped-free'")
    along_hole = as_along_hole(along_hole)
    if along_hole is not None:
        along_hole.check_covers(layout.L)
    basis = ModalBasis(layout, n_lat, n_z, n_r, index=mode_index, shapes=shapes,
                       bit_load=float(bit_load), tension=bool(foreshortening),
                       supports=supports, elements=int(elements), axial_top=axial_top,
                       bit_stiffness=float(bit_stiffness), along_hole=along_hole)

    if closed:
        mass = AxisymmetricMass(basis, counts, q)
        M, gradient = mass.mass_matrix(), mass.kinetic_gradient
    else:
        M, gradient = quadrature_mass(layout.sections[0], counts, rotation, quad_nodes, q,
                                      index=mode_index)

    K, Kg = _stiffness(basis, counts, layout, foreshortening, along_hole)
    nz = np.nonzero(K)
    v_strain = sp.Rational(1, 2) * sp.Add(*[sp.Float(K[a, b]) * q[a] * q[b]
                                            for a, b in zip(*nz)])

    # Gravity, physics note 7 / note D2, through the centre line (with the
    # foreshortening of note D4): V_g = -L int w a_z ds - W_b a_z(1).
    L = layout.L
    iz = slice(4 + n_x + n_y, 4 + n_x + n_y + n_z)
    w = layout.buoyed_weight_per_length
    if along_hole is None:
        total = L * basis.total(w) + layout.bha_buoyed_weight
        f_z = L * basis.sine_mean(w, n_z) + layout.bha_buoyed_weight * basis.Z_tip
    else:
        # The component along the path (note W6); the rigid z's share exact on
        # the path's pieces, so that the hook's value balances it to rounding.
        total = along_hole.axial_buoyed_weight(layout)
        w_a = along_hole.axial_weight_per_length(layout, basis.s * L)
        f_z = L * basis.node_mean(w_a, basis.Z[0][:n_z]) + layout.bha_buoyed_weight \
            * float(along_hole.cos_inclination(L)) * basis.Z_tip
    v_grav = -sp.Float(total) * q[2] - _comb(f_z, q[iz])
    if foreshortening or (along_hole is not None and along_hole.supports):
        v_grav = v_grav + sp.Rational(1, 2) * _quad_form(Kg, q)

    return StringEnergy(
        section=section if section is not None else layout.sections[0], layout=layout,
        n_x=n_x, n_y=n_y, n_z=n_z, n_r=n_r, rotation=rotation, mode_index=mode_index,
        foreshortening=bool(foreshortening), method="closed" if closed else "quadrature",
        quad_nodes=int(quad_nodes), q=q, dq=dq, mass_matrix=sp.ImmutableMatrix(M),
        stiffness=K, geometric_stiffness=Kg, strain_energy=v_strain,
        gravity_potential=v_grav, _basis=basis, _gradient=gradient,
        shapes=shapes, lateral_supports=supports, bit_load=float(bit_load),
        axial_top=axial_top, bit_stiffness=float(bit_stiffness), along_hole=along_hole,
    )
