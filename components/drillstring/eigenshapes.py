"""Mode shapes from the string layout's own eigenproblems (note D3 of docs/physics.md).

The global shapes of :mod:`bondgraph_components.drillstring.modes` (a uniform rod's
sines, a uniform clamped-free beam) converge slowly on a stepped string: they
cannot bend where the rigidity steps. Here each family is instead the set of
eigenfunctions of the string's own continuous problem, so that a Ritz model
with ``n`` of them has the first ``n`` natural frequencies of the continuous
string (and diagonal modal matrices):

* :class:`RodModes`, axial and torsional: ``(S u')' + rho omega^2 u = 0`` section
  by section (``S = EA`` or ``G I_p``, ``rho = mu`` or the polar moment per
  length), ``u(0) = 0`` (a clamped top) or ``S u'(0) = 0`` (a free top: a
  constant hook load), and ``S u'(L) = (m_b omega^2 - k_b) u(L)`` at the bit
  (the BHA's mass or polar inertia, a spring ``k_b`` of the rock). The top's
  motion is the string's rigid coordinate, so the shapes must vanish there:
  a free top's eigenfunctions ``phi_j`` enter as ``phi_j - phi_j(0)``, which
  with the rigid coordinate span every ``phi_j`` exactly.
  Exact piecewise-trigonometric eigenfunctions; the frequencies are the roots
  of the Pruefer phase of the transfer matrices, which increases strictly with
  ``omega``: the ``j``-th root is where it reaches ``(j - 1) pi``, bracketed
  and solved by Brent's method, so no root is missed or found twice however
  close the roots are.
* :class:`BeamModes`, lateral: ``(EI w'')'' - (T w')' = mu_xy omega^2 w``, the
  top clamped, a free bit carrying the BHA's mass, or the string held
  laterally (pinned: ``w = 0``, free to turn) at given depths, the bit and
  stabilisers; ``T(z)`` the static effective tension. Solved by cubic Hermite
  finite elements (nodes on every section boundary and support, graded
  towards them and the clamp, where the tension puts boundary layers of width
  ``sqrt(EI / T)``), sparse shift-invert Lanczos below a shift proved to lie
  under the whole spectrum by a banded Cholesky factorisation. The shapes are
  the finite-element functions themselves: piecewise cubics, integrated
  exactly by the element-aligned Gauss rule :meth:`BeamModes.rule`, so the
  Ritz model reproduces the finite-element frequencies to rounding, and those
  converge to the continuous ones like ``h^4``.

Normalisation as the uniform families: ``int_0^1 u^2 ds = 1/2`` with
``u'(0) > 0`` (a uniform rod without a BHA gives ``sin((2j - 1) pi s / 2)``
exactly; a free top: ``phi_j(0) > 0``), ``int_0^1 w^2 ds = 1`` with
``w''(0) < 0``.
"""

from __future__ import annotations

import math

import numpy as np

from .section import ParameterError

__all__ = ["RodModes", "BeamModes", "critical_load"]


# -- axial and torsional: the stepped rod ----------------------------------------------

class RodModes:
    """Eigenfunctions of a stepped rod, a lumped inertia (and a spring) at the bit.

    Parameters
    ----------
    depths : array_like
        Section boundaries ``[0, z_1, ..., L]`` [m].
    stiffness : array_like
        ``S`` per section (``EA`` [N] or ``G I_p`` [N m^2]).
    inertia : array_like
        ``rho`` per section (mass [kg/m] or polar moment [kg m] per length).
    tip : float
        The lumped mass [kg] or polar inertia [kg m^2] at the bit.
    n : int
        Number of modes.
    top : {"clamped", "free"}
        The top's condition (``u(0) = 0`` or ``S u'(0) = 0``).
    tip_stiffness : float
        A spring [N/m or N m/rad] from the bit to ground (the rock).
    """

    def __init__(self, depths, stiffness, inertia, tip: float, n: int, top: str = "clamped",
                 tip_stiffness: float = 0.0):
        if top not in ("clamped", "free"):
            raise ParameterError(f"rod modes: top={top!r}; expected 'clamped' or 'free'")
        if not math.isfinite(tip_stiffness) or tip_stiffness < 0:
            raise ParameterError(f"rod modes: tip_stiffness={tip_stiffness!r}; expected a "
                                 f"stiffness >= 0")
        self.z = np.asarray(depths, dtype=float)
        self.L = float(self.z[-1])
        self.S = np.asarray(stiffness, dtype=float)
        self.rho = np.asarray(inertia, dtype=float)
        self.tip, self.top, self.k_tip = float(tip), top, float(tip_stiffness)
        self.n = int(n)
        self.lengths = np.diff(self.z)
        self.slowness = np.sqrt(self.rho / self.S)          # kappa / omega
        self.impedance = np.sqrt(self.S * self.rho)          # S kappa / omega
        # A free top without a spring at the bit has a rigid mode at omega = 0:
        # it is the rigid coordinate, not a shape.
        self._skip = 1 if (top == "free" and self.k_tip == 0.0) else 0
        self.omega = np.array([self._root(j + self._skip) for j in range(1, self.n + 1)])
        # Per mode and section: value and force at the section's top, wavenumber.
        self.a = np.zeros((self.n, len(self.S)))
        self.b = np.zeros_like(self.a)            # F / (S kappa): the sine amplitude
        self.kappa = np.outer(self.omega, self.slowness)
        self.offset = np.zeros(self.n)            # phi(0): subtracted from the values
        for i, w in enumerate(self.omega):
            u, f = (0.0, 1.0) if top == "clamped" else (1.0, 0.0)
            norm = mean = 0.0
            for k, (le, S, kap) in enumerate(zip(self.lengths, self.S, self.kappa[i])):
                a, b = u, f / (S * kap)
                self.a[i, k], self.b[i, k] = a, b
                c, s = math.cos(kap * le), math.sin(kap * le)
                s2, c2 = math.sin(2 * kap * le), math.cos(2 * kap * le)
                norm += (a * a * (le / 2 + s2 / (4 * kap)) + b * b * (le / 2 - s2 / (4 * kap))
                         + a * b * (1 - c2) / (2 * kap))
                mean += (a * s + b * (1 - c)) / kap
                u, f = a * c + b * s, S * kap * (b * c - a * s)
            c0 = self.a[i, 0]
            # int (phi - c0)^2 dz = int phi^2 - 2 c0 int phi + c0^2 L.
            norm = norm - 2 * c0 * mean + c0 * c0 * self.L if top == "free" else norm
            scale = 1.0 / math.sqrt(2.0 * norm / self.L)     # int_0^1 u^2 ds = 1/2
            self.a[i] *= scale
            self.b[i] *= scale
            self.offset[i] = self.a[i, 0] if top == "free" else 0.0

    def phase(self, omega: float) -> float:
        """The Pruefer phase at the bit less the tip condition's: strictly increasing
        in ``omega``, ``(j - 1) pi`` at the ``j``-th natural frequency (the rigid
        mode of a free rod counted as the first)."""
        theta = 0.0 if self.top == "clamped" else math.pi / 2
        for k, (le, sl) in enumerate(zip(self.lengths, self.slowness)):
            theta += omega * sl * le
            if k + 1 < len(self.lengths):
                # tan(theta) = S kappa u / F: u and F are continuous, the
                # impedance steps; the branch (quadrant) is kept.
                ratio = self.impedance[k + 1] / self.impedance[k]
                m = math.floor(theta / math.pi)
                r = theta - m * math.pi
                theta = m * math.pi + math.atan2(ratio * math.sin(r), math.cos(r))
        # The bit: F = (m omega^2 - k) u, i.e. tan(theta) = S kappa / (m omega^2 - k).
        return theta - math.atan2(1.0, (self.tip * omega - self.k_tip / omega)
                                  / self.impedance[-1])

    def _root(self, j: int) -> float:
        from scipy.optimize import brentq
        target = (j - 1) * math.pi
        travel = float(self.slowness @ self.lengths)       # the wave's travel time
        hi = (j - 0.5) * math.pi / travel
        lo = 1e-9 * hi
        while self.phase(hi) <= target:
            lo, hi = hi, 2.0 * hi
        return brentq(lambda w: self.phase(w) - target, lo, hi, xtol=1e-15 * hi,
                      rtol=4 * np.finfo(float).eps, maxiter=500)

    def values(self, s, derivative: int = 0) -> np.ndarray:
        """``d^j u_i / ds^j`` at ``s`` (array): shape ``(n,) + s.shape``."""
        s = np.asarray(s, dtype=float)
        z = np.clip(s.ravel() * self.L, 0.0, self.L)
        k = np.clip(np.searchsorted(self.z, z, side="right") - 1, 0, len(self.S) - 1)
        x = z - self.z[k]
        kap = self.kappa[:, k]
        ph = kap * x + derivative * math.pi / 2
        out = (self.a[:, k] * np.cos(ph) + self.b[:, k] * np.sin(ph)) * (kap * self.L) ** derivative
        if derivative == 0:
            out = out - self.offset[:, None]
        return out.reshape((self.n,) + s.shape)


# -- lateral: the tensioned stepped beam ------------------------------------------------

def _hermite(xi, le):
    """Cubic Hermite functions on an element of length ``le`` and their first
    two derivatives in ``z`` at local ``xi`` in [0, 1]: arrays (3, 4, ...)."""
    xi, le = np.broadcast_arrays(np.asarray(xi, dtype=float), np.asarray(le, dtype=float))
    n = np.array([1 - 3 * xi**2 + 2 * xi**3, le * (xi - 2 * xi**2 + xi**3),
                  3 * xi**2 - 2 * xi**3, le * (-xi**2 + xi**3)])
    d1 = np.array([-6 * xi + 6 * xi**2, le * (1 - 4 * xi + 3 * xi**2),
                   6 * xi - 6 * xi**2, le * (-2 * xi + 3 * xi**2)]) / le
    d2 = np.array([-6 + 12 * xi, le * (-4 + 6 * xi), 6 - 12 * xi,
                   le * (-2 + 6 * xi)]) / le**2
    return np.stack([n, d1, d2])


_GAUSS = tuple(0.5 * (a + 1.0) if i == 0 else 0.5 * a
               for i, a in enumerate(np.polynomial.legendre.leggauss(4)))


def _graded(a: float, b: float, h: float, h0: float, ratio: float = 1.25) -> np.ndarray:
    """Element edges on [a, b]: sizes growing geometrically from ``h0`` at both
    ends to at most ``h`` in the middle."""
    width = b - a
    if h0 >= h or width <= 2 * h:
        m = max(1, int(math.ceil(width / h)))
        return a + width * np.arange(m + 1) / m
    grow = []
    size = h0
    while size < h and 2 * (sum(grow) + size) < width:
        grow.append(size)
        size *= ratio
    side = float(sum(grow))
    middle = width - 2 * side
    m = max(1, int(math.ceil(middle / h)))
    steps = np.concatenate([grow, np.full(m, middle / m), grow[::-1]])
    edges = a + np.concatenate([[0.0], np.cumsum(steps)])
    edges[-1] = b
    return edges


class BeamModes:
    """Lateral eigenfunctions of the stepped, tensioned string (module docstring).

    Parameters
    ----------
    layout : StringLayout
    n : int
        Number of modes.
    bit_load : float
        Compressive force at the bit [N] (the weight on bit): the tension is
        ``T(z) = W_below(z) - bit_load``.
    tension : bool
        Include the geometric stiffness of ``T(z)``; off: bending alone.
    supports : sequence of float
        Depths [m] where the string is held laterally (pinned).
    elements : int
        About this many elements over the string, before the grading.
    along_hole : AlongHole, optional
        A deviated hole: ``W_below`` is the axial component of the weight below
        (:meth:`~bondgraph_components.drillstring.along_hole.AlongHole.axial_weight_below`),
        and with a hole diameter the wall's support ``N / r_c`` per length is
        an elastic foundation under the string.
    """

    def __init__(self, layout, n: int, bit_load: float = 0.0, tension: bool = True,
                 supports=(), elements: int = 1200, along_hole=None):
        self.layout, self.n = layout, int(n)
        self.along_hole = along_hole
        self.bit_load, self.tension = float(bit_load), bool(tension)
        self.supports = tuple(sorted(float(z) for z in supports))
        L = layout.L
        for zs in self.supports:
            if not 0.0 < zs <= L * (1 + 1e-12):
                raise ParameterError(f"lateral support at z={zs!r} m is outside the string; "
                                     f"expected 0 < z <= L = {L!r} m")
        self.L = L
        self.edges = self._mesh(int(elements))
        self.K, self.Kb, self.M, self.M1 = self._assemble()
        self.free = self._free_dofs()
        self.eigenvalues, self.dofs = self._solve()

    # -- mesh and matrices ------------------------------------------------------------
    def _tension(self, z):
        if not self.tension:
            return np.zeros_like(np.asarray(z, dtype=float))
        if self.along_hole is not None:
            return self.along_hole.axial_weight_below(self.layout, z) - self.bit_load
        return self.layout.weight_below(z) - self.bit_load

    def _mesh(self, elements):
        lay, L = self.layout, self.L
        breaks = np.unique(np.concatenate([lay.depths, [min(z, L) for z in self.supports]]))
        h = L / elements
        pieces = []
        for a, b in zip(breaks[:-1], breaks[1:]):
            mid = 0.5 * (a + b)
            k = lay.section_index(mid)
            T = abs(float(self._tension(np.array([a, b])).max())) if self.tension else 0.0
            # The boundary layer at a clamp, a support or a step of EI.
            layer = math.sqrt(lay.EI[k] / T) if T > 0 else h
            pieces.append(_graded(a, b, h, max(layer / 4, 1e-3 * h)))
        return np.unique(np.concatenate(pieces))

    def _assemble(self):
        from scipy import sparse
        lay, z = self.layout, self.edges
        a, le = z[:-1], np.diff(z)
        sec = np.array([lay.section_index(m) for m in a + le / 2])
        EI, mu = lay.EI[sec], lay.mu_lateral[sec]
        x, w = _GAUSS
        H = _hermite(x[None, :], le[:, None])            # (3, 4, E, G)
        T = self._tension(a[:, None] + x[None, :] * le[:, None])
        wl = w[None, :] * le[:, None]                    # (E, G)
        me = np.einsum("ieg,jeg,eg->eij", H[0], H[0], wl * mu[:, None])
        m1 = np.einsum("ieg,jeg,eg->eij", H[0], H[0], wl)
        kb = np.einsum("ieg,jeg,eg->eij", H[1], H[1], wl)
        ke = (np.einsum("ieg,jeg,eg->eij", H[2], H[2], wl * EI[:, None])
              + np.einsum("ieg,jeg,eg->eij", H[1], H[1], wl * T))
        if self.along_hole is not None and self.along_hole.supports:
            # The wall's support of a string pressed on it, N / r_c per length
            # (an elastic foundation; note W6).
            kf = self.along_hole.support_per_length(lay, a[:, None] + x[None, :] * le[:, None])
            ke = ke + np.einsum("ieg,jeg,eg->eij", H[0], H[0], wl * kf)
        ndof = 2 * len(z)
        rows = (2 * np.arange(len(le))[:, None] + np.arange(4)[None, :])
        I = np.repeat(rows, 4, axis=1).ravel()
        J = np.tile(rows, (1, 4)).ravel()

        def glob(e):
            return sparse.csr_matrix((e.ravel(), (I, J)), shape=(ndof, ndof))
        M = glob(me).tolil()
        M[ndof - 2, ndof - 2] += lay.bha_mass
        return glob(ke), glob(kb), M.tocsr(), glob(m1)

    def _free_dofs(self):
        held = {0, 1}                                    # the clamped top
        for zs in self.supports:
            held.add(2 * int(np.argmin(np.abs(self.edges - zs))))
        return np.array([i for i in range(2 * len(self.edges)) if i not in held])

    def _sub(self, A):
        return A[self.free][:, self.free].tocsc()

    # -- the eigenproblem -------------------------------------------------------------
    def _solve(self):
        from scipy.sparse.linalg import eigsh
        if self.n == 0:
            return np.zeros(0), np.zeros((0, 2 * len(self.edges)))
        K, M = self._sub(self.K), self._sub(self.M)
        sigma = _shift_below(K, M)
        k = min(self.n, K.shape[0] - 2)
        vals, vecs = eigsh(K, k=k, M=M, sigma=sigma, which="LM", tol=0.0)
        order = np.argsort(vals)
        vals, vecs = vals[order], vecs[:, order]
        full = np.zeros((k, 2 * len(self.edges)))
        full[:, self.free] = vecs.T
        # int_0^1 w^2 ds = 1 and w''(0) < 0 (as the uniform clamped-free shapes).
        norm = np.sqrt(np.array([v @ (self.M1 @ v) for v in full]) / self.L)
        full /= norm[:, None]
        curv = self.values(np.array([0.0]), 2, dofs=full)[:, 0]
        full *= np.where(curv > 0, -1.0, 1.0)[:, None]
        return vals, full

    @property
    def omega(self) -> np.ndarray:
        """Natural frequencies [rad/s] (negative: the square root of a negative
        eigenvalue, with its sign; a buckled string)."""
        return np.sign(self.eigenvalues) * np.sqrt(np.abs(self.eigenvalues))

    # -- evaluation -------------------------------------------------------------------
    def values(self, s, derivative: int = 0, dofs=None) -> np.ndarray:
        """``d^j w_i / ds^j`` at ``s`` (array), ``j <= 2``: shape ``(n,) + s.shape``."""
        if derivative > 2:
            raise ValueError(f"derivative={derivative!r}; the finite-element shapes have "
                             f"two continuous derivatives at most (expected 0, 1 or 2)")
        dofs = self.dofs if dofs is None else dofs
        s = np.asarray(s, dtype=float)
        z = np.clip(s.ravel() * self.L, 0.0, self.L)
        e = np.clip(np.searchsorted(self.edges, z, side="right") - 1, 0, len(self.edges) - 2)
        le = self.edges[e + 1] - self.edges[e]
        H = _hermite((z - self.edges[e]) / le, le)[derivative]      # (4, K)
        idx = 2 * e[None, :] + np.arange(4)[:, None]                 # (4, K)
        out = np.einsum("ak,nak->nk", H, dofs[:, idx]) * self.L ** derivative
        return out.reshape((dofs.shape[0],) + s.shape)

    def rule(self, a: float = 0.0, b: float = 1.0):
        """Gauss nodes and weights on ``[a, b]`` (in ``s``), four per element piece:
        exact for every product of two shapes (or their derivatives) times a
        property linear in each section."""
        za, zb = a * self.L, b * self.L
        inner = self.edges[(self.edges > za) & (self.edges < zb)]
        cuts = np.concatenate([[za], inner, [zb]])
        x, w = _GAUSS
        le = np.diff(cuts)
        nodes = (cuts[:-1, None] + le[:, None] * x[None, :]).ravel() / self.L
        weights = (le[:, None] * w[None, :]).ravel() / self.L
        return nodes, weights


def _shift_below(K, M):
    """A shift below every eigenvalue of ``(K, M)``: ``K - sigma M`` positive
    definite, proved by its banded Cholesky factorisation."""
    from scipy.linalg import LinAlgError, cholesky_banded
    n = K.shape[0]
    # A coarse estimate of the lowest eigenvalue: a few Rayleigh quotients of
    # smooth vectors would do; the diagonal ratio bounds the scale.
    scale = float(np.max(np.abs(K.diagonal() / M.diagonal())))
    sigma = -1e-12 * scale
    for _ in range(200):
        A = (K - sigma * M).todia()
        ab = np.zeros((4, n))
        for off in range(4):
            d = A.diagonal(off)
            ab[3 - off, off:] = d
        try:
            cholesky_banded(ab, lower=False, check_finite=False)
            return sigma
        except LinAlgError:
            sigma = 4.0 * sigma
    raise ParameterError("lateral modes: no shift below the spectrum was found; the "
                         "string's lateral eigenproblem is unbounded below")


def critical_load(layout, supports=(), elements: int = 1200, along_hole=None) -> float:
    """The compressive bit force [N] at which the string hanging under its own
    buoyed weight buckles laterally, held at ``supports`` [m] (pinned) and
    clamped at the top: the smallest ``P`` with ``K(W_below - P)`` singular.

    Parameters
    ----------
    layout : StringLayout
    supports : sequence of float
        Depths [m] held laterally (the bit ``L``, stabilisers); none: a free bit.
    elements : int
        About this many elements before the grading.
    along_hole : AlongHole, optional
        A deviated hole: the tension of the axial component of the weight,
        and with a hole diameter the wall's support ``N / r_c`` (note W6): a
        long string in a straight inclined hole then buckles at Dawson and
        Paslay's ``2 sqrt(EI w sin i / r_c)``.
    """
    from scipy.sparse.linalg import eigsh
    beam = BeamModes(layout, 0, bit_load=0.0, tension=True, supports=supports,
                     elements=elements, along_hole=along_hole)
    K, Kb = beam._sub(beam.K), beam._sub(beam.Kb)
    # K (hanging, in tension) and Kb = int w'^2 are positive definite: 0 lies
    # below the pencil's spectrum, and the nearest eigenvalue is the lowest.
    val = eigsh(K, k=1, M=Kb, sigma=0.0, which="LM", tol=0.0, return_eigenvectors=False)
    return float(val[0])
