"""Symbolic energy of the floating-frame drill string against independent numerics."""

import numpy as np
import pytest
import scipy.linalg
import sympy as sp

from bondgraph_components.drillstring.kinematics import (coordinate_names, default_quad_nodes,
                                               string_energy)
from bondgraph_components.drillstring.modes import (gauss_legendre, lateral_betas, lateral_shapes,
                                          sine_shapes, sine_wavenumbers)
from bondgraph_components.drillstring.section import ParameterError, PipeSection

COUNTS = (4, 4, 4, 2)
_CACHE = {}


def energy(cross_section="ring", rotation="exact", counts=COUNTS, quad_nodes=None,
           section=None):
    key = (cross_section, rotation, counts, quad_nodes, section)
    if key not in _CACHE:
        sec = section or PipeSection(cross_section=cross_section)
        _CACHE[key] = string_energy(sec, *counts, rotation=rotation, quad_nodes=quad_nodes)
    return _CACHE[key]


_MASS = {}


def mass_function(e):
    # The energies are cached (energy()); so are their mass functions: an
    # 18-DOF lambdify costs seconds and several tests read the same one.
    if id(e) not in _MASS:
        _MASS[id(e)] = (e, sp.lambdify([e.q], e.mass_matrix, "numpy"))
    return _MASS[id(e)][1]


def random_q(rng, counts=COUNTS, twist=1.0):
    nx, ny, nz, nr = counts
    return np.concatenate([
        rng.uniform(-1, 1, 3), rng.uniform(-np.pi, np.pi, 1),
        rng.uniform(-0.5, 0.5, nx), rng.uniform(-0.5, 0.5, ny),
        rng.uniform(-0.01, 0.01, nz), twist * rng.uniform(-1, 1, nr)])


# -- independent reference: material point, complex-step Jacobian, dense sums --

def _rot(a, taylor=False):
    if taylor:
        c, s = 1 - a**2 / 2 + a**4 / 24, a - a**3 / 6
    else:
        c, s = np.cos(a), np.sin(a)
    return c, s


def _points(section, q, counts, s, rho2, taylor):
    """Material points p(s_k, rho2) of eq. (2), shape (3, K); q may be complex."""
    nx, ny, nz, nr = counts
    x, y, z, th = q[:4]
    i = 4
    qx = q[i:i + nx]; i += nx
    qy = q[i:i + ny]; i += ny
    qz = q[i:i + nz]; i += nz
    qp = q[i:i + nr]
    N = lateral_shapes(max(nx, ny), s)
    ux, uy = qx @ N[:nx], qy @ N[:ny]
    uz = qz @ sine_shapes(nz, s)
    psi = qp @ sine_shapes(nr, s)
    cp, sp_ = _rot(psi, taylor)
    # u + R(psi) rho in frame {1}, then R(theta) and r.
    v1 = ux + cp * rho2[0] - sp_ * rho2[1]
    v2 = uy + sp_ * rho2[0] + cp * rho2[1]
    v3 = uz + rho2[2] + 0 * psi
    ct, st = np.cos(th), np.sin(th)
    return np.array([x + ct * v1 - st * v2, y + st * v1 + ct * v2, z + v3])


def reference_mass(section, q, counts=COUNTS, taylor=False, n_s=120, n_alpha=12):
    s, w = gauss_legendre(n_s)
    r_bar, t_w = section.mean_radius, section.wall_thickness
    if section.cross_section == "paper":
        rhos, weights = [np.array([r_bar, 0, 0])], [2 * np.pi * section.rho * t_w * r_bar]
    else:
        # Ring; an imbalance e is a ring whose density varies as
        # 1 + 2 (e / r) cos(alpha): mass mu, first moment mu e e_x and the
        # ring's second moment, as PipeSection states.
        alphas = 2 * np.pi * np.arange(n_alpha) / n_alpha
        rhos = [r_bar * np.array([np.cos(a), np.sin(a), 0.0]) for a in alphas]
        e = section.eccentricity
        weights = [section.rho * t_w * r_bar * 2 * np.pi / n_alpha * (1 + 2 * e / r_bar * np.cos(a))
                   for a in alphas]
    n_q = len(q)
    h = 1e-30
    M = np.zeros((n_q, n_q))
    for rho2, wa in zip(rhos, weights):
        J = np.empty((3, n_q, len(s)))
        for k in range(n_q):
            qc = q.astype(complex)
            qc[k] += 1j * h
            J[:, k, :] = _points(section, qc, counts, s, rho2, taylor).imag / h
        M += wa * section.L * np.einsum("ikn,iln,n->kl", J, J, w)
    return M


# -- tests ---------------------------------------------------------------------

def test_coordinate_names_and_shapes():
    e = energy()
    assert e.names == coordinate_names(*COUNTS)
    assert e.names[:6] == ["x", "y", "z", "theta", "qx1", "qx2"]
    assert e.names[-2:] == ["qpsi1", "qpsi2"]
    assert [str(v) for v in e.dq][:4] == ["x_dot", "y_dot", "z_dot", "theta_dot"]
    assert e.n_q == 18 and e.mass_matrix.shape == (18, 18)
    assert e.mass_matrix.is_symmetric()
    assert e.quad_nodes == 24
    g = e.groups
    assert [e.names[i] for i in range(18)][g["qz"]] == ["qz1", "qz2", "qz3", "qz4"]


# Default: both rotations on the closed-form (ring) path and the exact rotation
# on the quadrature path; the other variants (7.6 s) under `slow`.
@pytest.mark.parametrize("cross_section, rotation", [
    ("ring", "exact"), ("ring", "taylor"),
    # The quadrature path (paper, eccentricity) stays checked by default by
    # the complex-step gradient at 18 DOF; its direct quadrature (3 s) is slow.
    pytest.param("paper", "exact", marks=pytest.mark.slow),
    pytest.param("paper", "taylor", marks=pytest.mark.slow),
    pytest.param(0.004, "exact", marks=pytest.mark.slow),
    pytest.param(0.004, "taylor", marks=pytest.mark.slow)])
def test_mass_matrix_matches_direct_quadrature(cross_section, rotation):
    e = energy(cross_section, rotation)
    f = mass_function(e)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = random_q(rng)
        M = np.array(f(q), dtype=float)
        ref = reference_mass(e.section, q, taylor=(rotation == "taylor"))
        np.testing.assert_allclose(M, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())
        np.testing.assert_allclose(M, M.T, rtol=0, atol=0)
        assert np.linalg.eigvalsh(M).min() > 0


def test_reference_detects_a_wrong_section():
    # The comparison above can fail: ring and paper differ at a generic q.
    rng = np.random.default_rng(3)
    q = random_q(rng)
    M_paper = np.array(mass_function(energy("paper"))(q), dtype=float)
    ref_ring = reference_mass(PipeSection(), q)
    assert np.abs(M_paper - ref_ring).max() > 1e-3 * np.abs(ref_ring).max()


def test_linearised_frequencies_are_the_continuous_ones():
    for section, counts in ((PipeSection(), (16, 16, 16, 16)),
                            (PipeSection.paper_table1(), (4, 4, 4, 2))):
        e = string_energy(section, *counts)
        n = counts[0]
        el = e.elastic
        M0 = np.array(e.mass_matrix.xreplace({v: 0 for v in e.q}), dtype=float)[el, el]
        K = e.stiffness[el, el]
        w2 = scipy.linalg.eigh(K, M0, eigvals_only=True)
        L, mu = section.L, section.mu
        b, g = lateral_betas(n), sine_wavenumbers(n)
        lateral = (b / L) ** 2 * np.sqrt(section.EI / mu)
        axial = g / L * np.sqrt(section.EA / mu)
        torsion = g[:counts[3]] / L * np.sqrt(section.GI_p / section.J_mu)
        expected = np.sort(np.concatenate([lateral, lateral, axial, torsion]))
        np.testing.assert_allclose(np.sqrt(np.sort(w2)), expected, rtol=1e-9)
    # physics note 3: the printed wall lowers every frequency by sqrt(2).
    lat = lambda sec: (lateral_betas(1)[0] / sec.L) ** 2 * np.sqrt(sec.EI / sec.mu)
    assert lat(PipeSection.paper_table1()) / lat(PipeSection()) == pytest.approx(2**-0.5)


def test_ring_exact_mass_matrix_independent_of_twist():
    # physics note 5: every term linear in the ring point integrates to zero.
    qpsi = {sp.Symbol("qpsi1"), sp.Symbol("qpsi2")}
    assert not (energy("ring", "exact").mass_matrix.free_symbols & qpsi)
    assert energy("paper", "exact").mass_matrix.free_symbols >= qpsi
    assert energy("ring", "taylor").mass_matrix.free_symbols >= qpsi


# Slow: 9 s; the paper section's exact rotation stays covered by the mass-matrix quadrature
# and complex-step gradient tests
@pytest.mark.slow
def test_paper_and_eccentricity_rbar_agree_with_exact_rotation():
    sec = PipeSection()
    e1 = energy("paper")
    e2 = energy(sec.mean_radius)
    q = random_q(np.random.default_rng(11))
    np.testing.assert_allclose(mass_function(e1)(q), mass_function(e2)(q), rtol=1e-12,
                               atol=1e-12 * sec.mu * sec.L)


# The paper section (4 s of symbolic build) under `slow`: the rotation's
# approximation is the same, and the ring shows it in the section's own inertia.
@pytest.mark.parametrize("cross_section", [
    "ring", pytest.param("paper", marks=pytest.mark.slow)])
def test_taylor_rotation_close_at_small_twist_wrong_at_large(cross_section):
    ex, ta = energy(cross_section, "exact"), energy(cross_section, "taylor")
    fe, ft = mass_function(ex), mass_function(ta)
    # Spin and twist rates on an undeformed string: all of T then comes from
    # the section's rotation, where R(psi) enters (translations would
    # otherwise dwarf it).
    dq = np.zeros(18)
    dq[3], dq[-2:] = 2.0, [0.5, -0.3]
    q = np.zeros(18)
    q[3] = 0.4

    def rel(psi_tip):
        q2 = q.copy()
        q2[-2:] = [psi_tip, 0.0]               # psi(1) = qpsi1 = psi_tip
        Te, Tt = dq @ fe(q2) @ dq, dq @ ft(q2) @ dq
        return abs(Tt - Te) / abs(Te)

    assert rel(0.1) < 1e-6
    assert rel(1.5) > 1e-2


# Three symbolic builds of the paper section (6 s): under `slow`; the default
# run checks the node rule on the twist integrals themselves (below).
@pytest.mark.slow
def test_quadrature_node_convergence_paper_section():
    q = random_q(np.random.default_rng(2), twist=2.0)
    ref = np.array(mass_function(energy("paper", quad_nodes=32))(q), dtype=float)
    scale = np.abs(ref).max()
    errs = {}
    for n in (8, 24):
        M = np.array(mass_function(energy("paper", quad_nodes=n))(q), dtype=float)
        errs[n] = np.abs(M - ref).max() / scale
    assert errs[8] > 1e-6          # too few nodes is visibly wrong ...
    assert errs[24] < 1e-13        # ... and the default is converged.


@pytest.mark.parametrize("n_lat, n_r", [(4, 2), (8, 4), (16, 4)])
def test_default_node_rule_resolves_twist_integrals(n_lat, n_r):
    # Numpy-only check of default_quad_nodes on the integrands that carry
    # cos/sin(psi(s)), at 2 rad of twist spread over all torsional modes.
    K = default_quad_nodes(n_lat, n_r)
    rng = np.random.default_rng(0)
    qp = rng.standard_normal(n_r)
    qp *= 2.0 / np.abs(qp).sum()

    def integrals(nodes):
        s, w = gauss_legendre(nodes)
        N, Y = lateral_shapes(n_lat, s), sine_shapes(n_r, s)
        psi = qp @ Y
        return [((A * f * w) @ Bm.T) for f in (np.cos(psi), np.sin(psi))
                for A, Bm in ((N, Y), (Y, Y), (N, np.ones((1, len(s)))))]

    for a, b in zip(integrals(K), integrals(400)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


def test_potentials():
    e = energy("paper")
    sec = e.section
    q = dict(zip(e.names, e.q))
    gamma = sine_wavenumbers(4)
    expected = -sec.g * sec.mu * sec.L * (q["z"] + sum(q[f"qz{k + 1}"] / gamma[k] for k in range(4)))
    assert sp.expand(e.gravity_potential - expected).xreplace(
        {v: 1.0 for v in e.q}) == pytest.approx(0.0, abs=1e-6)
    assert e.gravity_potential.free_symbols == {q["z"], q["qz1"], q["qz2"], q["qz3"], q["qz4"]}
    # Strain energy is 1/2 q^T K q with the eq. 18 blocks.
    K = e.stiffness
    b = lateral_betas(4)
    np.testing.assert_allclose(np.diag(K)[4:8], sec.EI / sec.L**3 * b**4)
    np.testing.assert_allclose(np.diag(K)[12:16], sec.EA / sec.L * gamma**2 / 2)
    np.testing.assert_allclose(np.diag(K)[16:], sec.GI_p / sec.L * gamma[:2] ** 2 / 2)
    np.testing.assert_array_equal(K[:4, :], 0.0)
    qv = np.random.default_rng(1).normal(size=18)
    Vs = float(e.strain_energy.xreplace(dict(zip(e.q, qv))))
    assert Vs == pytest.approx(0.5 * qv @ K @ qv, rel=1e-12)


def test_point_maps_against_complex_step():
    e = energy("ring")
    rng = np.random.default_rng(4)
    q = random_q(rng)
    for s_p in (0.0, 0.3, 1.0):
        pos = sp.lambdify([e.q], e.centreline_position(s_p))(q).ravel()
        ref = _points(e.section, q, COUNTS, np.array([s_p]), np.zeros(3), False)[:, 0]
        np.testing.assert_allclose(pos, ref, rtol=1e-13, atol=1e-13)
        Gam = np.array(sp.lambdify([e.q], e.centreline_jacobian(s_p))(q), dtype=float)
        Jref = np.empty((3, 18))
        for k in range(18):
            qc = q.astype(complex)
            qc[k] += 1e-30j
            Jref[:, k] = _points(e.section, qc, COUNTS, np.array([s_p]), np.zeros(3),
                                 False)[:, 0].imag / 1e-30
        np.testing.assert_allclose(Gam, Jref, rtol=1e-13, atol=1e-13)
        lam = np.array(e.rotation_jacobian(s_p), dtype=float).ravel()
        expected = np.zeros(18)
        expected[3] = 1.0
        expected[-2:] = sine_shapes(2, s_p)
        np.testing.assert_allclose(lam, expected, atol=1e-15)
        assert float(e.twist(s_p).xreplace(dict(zip(e.q, q)))) == pytest.approx(
            expected[-2:] @ q[-2:], abs=1e-14)
    assert np.array(e.rotation_jacobian(1.0), dtype=float)[0, -2:] == pytest.approx([1, -1])


def test_modal_damping_numbers():
    e = energy("ring")
    sec = e.section
    k, m = e.modal_stiffness(), e.modal_mass()
    L = sec.L
    np.testing.assert_allclose(m[:8], sec.mu * L)
    np.testing.assert_allclose(m[8:12], sec.mu * L / 2)
    np.testing.assert_allclose(m[12:], sec.J_mu * L / 2)
    np.testing.assert_allclose(k, np.diag(e.stiffness)[4:])
    xi = np.r_[[0.01] * 8, [0.1] * 4, 0.1, 0.2]
    R = e.modal_damping(xi)
    np.testing.assert_allclose(R, 2 * xi * np.sqrt(k * m))
    assert R[-1] == pytest.approx(2 * 0.2 * np.sqrt(k[-1] * m[-1]))


def test_zero_modes_allowed():
    e = string_energy(PipeSection(cross_section="paper"), n_x=0, n_y=2, n_z=0, n_r=0)
    assert e.names == ["x", "y", "z", "theta", "qy1", "qy2"]
    q = np.array([0.1, -0.2, 0.3, 0.7, 0.2, -0.1])
    np.testing.assert_allclose(mass_function(e)(q), reference_mass(e.section, q, (0, 2, 0, 0)),
                               rtol=1e-10, atol=1e-10 * e.section.mu * e.section.L)
    assert e.gravity_potential == pytest.approx(
        -e.section.g * e.section.mu * e.section.L * sp.Symbol("z"))


def test_paper_default_18_dof_builds_for_both_sections():
    # Build time is measured in benchmarks/drillstring_build.py, not here.
    for cs in ("ring", "paper"):
        e = string_energy(PipeSection(cross_section=cs))
        assert e.n_q == 18 and e.mass_matrix.shape == (18, 18)
        assert e.mass_matrix.is_symmetric()
        assert e.quad_nodes == 24


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_x=-1), r"n_x=-1; expected an integer >= 0"),
    (dict(n_r=1.5), r"n_r=1\.5; expected an integer >= 0"),
    (dict(rotation="approx"), r"rotation='approx'; expected one of \('exact', 'taylor'\)"),
    (dict(quad_nodes=0), r"quad_nodes=0; expected an integer >= 1"),
    (dict(q=sp.symbols("a b")), r"q has 2 symbols; expected 18"),
    (dict(section="steel"), r"section='steel'; expected a PipeSection"),
])
def test_string_energy_validation(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        string_energy(**kwargs)


def test_point_and_damping_validation():
    e = energy()
    with pytest.raises(ParameterError, match=r"s_p=1\.5; expected a position z/L in \[0, 1\]"):
        e.centreline_jacobian(1.5)
    with pytest.raises(ParameterError, match=r"xi=.*expected finite damping ratios >= 0"):
        e.modal_damping(-0.1)


@pytest.mark.slow
def test_build_52_and_56_dof():
    for counts in ((16, 16, 16, 0), (16, 16, 16, 4)):
        for cs in ("ring", "paper"):
            e = string_energy(PipeSection(cross_section=cs), *counts)
            assert e.mass_matrix.is_symmetric()


@pytest.mark.slow
def test_mass_matrix_56_dof_paper_matches_direct_quadrature():
    counts = (16, 16, 16, 4)
    e = energy("paper", "exact", counts=counts)
    q = random_q(np.random.default_rng(9), counts=counts, twist=1.0)
    M = np.array(mass_function(e)(q), dtype=float)
    ref = reference_mass(e.section, q, counts=counts, n_s=200)
    np.testing.assert_allclose(M, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())


# -- kinetic gradient dT/dq at fixed velocities ----------------------------------

def _gradient_functions(e, counts):
    g = e.kinetic_gradient()
    return sp.lambdify([e.q, e.dq], list(g), "numpy"), g


# By default the closed-form (ring) path with the exact rotation; the gradient
# of the quadrature path and of the Taylor rotation is checked by default at 18
# DOF by complex steps (test_kinetic_gradient_18_dof_complex_step), and against
# sympy.diff here under `slow` (27 s of sympy.diff).
@pytest.mark.parametrize("cross_section, rotation", [
    ("ring", "exact"),
    pytest.param("ring", "taylor", marks=pytest.mark.slow),
    pytest.param("paper", "exact", marks=pytest.mark.slow),
    pytest.param("paper", "taylor", marks=pytest.mark.slow),
    pytest.param(0.004, "exact", marks=pytest.mark.slow),
    pytest.param(0.004, "taylor", marks=pytest.mark.slow)])
def test_kinetic_gradient_equals_sympy_diff(cross_section, rotation):
    # Against diff(1/2 v^T M v, q_i) of the very same M, at random (q, v);
    # asymmetric mode counts catch index mix-ups between the groups.
    counts = (2, 1, 1, 2)
    e = energy(cross_section, rotation, counts=counts)
    f, g = _gradient_functions(e, counts)
    T = e.kinetic_energy
    ref = sp.lambdify([e.q, e.dq], [sp.diff(T, qi) for qi in e.q], "numpy")
    rng = np.random.default_rng(11)
    for _ in range(3):
        q = random_q(rng, counts=counts, twist=1.5)
        v = rng.uniform(-2, 2, e.n_q)
        a, b = np.array(f(q, v), dtype=float), np.array(ref(q, v), dtype=float)
        scale = np.abs(b).max()
        assert scale > 0
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * scale)
    assert len(g) == e.n_q and all(not gi.has(sp.Dummy) for gi in g)
    assert g[0] == 0 and g[1] == 0 and g[2] == 0  # T does not depend on r


@pytest.mark.parametrize("cross_section, rotation", [("paper", "exact"), ("ring", "taylor")])
def test_kinetic_gradient_18_dof_complex_step(cross_section, rotation):
    # Default 18 coordinates: complex-step derivative of 1/2 v^T M(q) v.
    e = energy(cross_section, rotation)
    f, _ = _gradient_functions(e, COUNTS)
    Mf = mass_function(e)
    rng = np.random.default_rng(5)
    q = random_q(rng, twist=1.5)
    v = rng.uniform(-2, 2, e.n_q)
    h = 1e-30
    ref = np.empty(e.n_q)
    for i in range(e.n_q):
        qc = q.astype(complex)
        qc[i] += 1j * h
        ref[i] = (0.5 * v @ np.array(Mf(qc), dtype=complex) @ v).imag / h
    a = np.array(f(q, v), dtype=float)
    np.testing.assert_allclose(a, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_kinetic_gradient_zero_modes_and_custom_velocities():
    e = string_energy(PipeSection(cross_section="paper"), n_x=0, n_y=2, n_z=0, n_r=0)
    w = sp.symbols("w0:6")
    g = e.kinetic_gradient(w)
    T = sp.Rational(1, 2) * (sp.Matrix(w).T * e.mass_matrix * sp.Matrix(w))[0, 0]
    for gi, qi in zip(g, e.q):
        assert sp.expand(gi - sp.diff(T, qi)) == 0
    with pytest.raises(ParameterError, match=r"v has 2 symbols; expected 6"):
        e.kinetic_gradient(w[:2])


def test_drill_string_field_uses_the_kinetic_gradient():
    from bondgraph_components.drillstring import DrillString
    ds = DrillString("s", PipeSection(cross_section="paper"), n_x=1, n_y=1, n_z=1, n_r=1)
    grad = ds.field.kinetic_gradient
    assert grad is not None and len(grad) == 8
    states = set(ds.field.q) | set(ds.field.v)
    assert set().union(*(gi.free_symbols for gi in grad)) <= states
    # Renamed to the field's symbols: equal to the energy's gradient.
    back = {**dict(zip(ds.field.q, ds.energy.q)), **dict(zip(ds.field.v, ds.energy.dq))}
    for a, b in zip(grad, ds.energy.kinetic_gradient()):
        assert sp.expand(a.xreplace(back) - b) == 0
