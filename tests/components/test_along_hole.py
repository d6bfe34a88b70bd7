"""The drill string along a deviated hole (note W6 of docs/physics.md): gravity
along the path, the wall's support of the string pressed on it, and Coulomb
friction along the whole string, against hand formulas (soft-string torque
and drag of a straight inclined hole, Dawson and Paslay's buckling load), the
vertical model with the gravity scaled by cos i, and the energy balance."""

import math

import numpy as np
import pytest
import sympy

from bondgraph import C, One, R, Sf, Zero, derive_equations, simulate
from bondgraph.exceptions import ParameterError
from bondgraph.numeric import numeric_model
from bondgraph_components.drillstring import DrillString, Mud, PipeSection, StringLayout
from bondgraph_components.drillstring import string_energy
from bondgraph_components.drillstring.along_hole import AlongHole, as_along_hole, straight_hole
from bondgraph_components.drillstring.eigenshapes import critical_load
from bondgraph_components.drillstring.equilibrium import axial_loads
from bondgraph_components.hole_friction import add_hole_friction, hole_friction_field
from bondgraph_components.top_support import add_top_support

IN = 0.0254
HOLE = 12.25 * IN
V_EPS = 0.01          # the default regularisation speed [m/s]


def layout(bha_mass=0.0, mud=1200.0, pipe=1800.0, g=9.81):
    """Drill pipe over collars in a 12 1/4 in hole (the default well's sections)."""
    secs = (PipeSection(L=pipe, OD=5 * IN, ID=4.276 * IN, cross_section="tube", name="dp",
                        g=g),
            PipeSection(L=180.0, OD=8 * IN, ID=2.8125 * IN, cross_section="tube", name="dc",
                        g=g))
    return StringLayout(secs, bha_mass=bha_mass, bha_inertia=6.0 if bha_mass else 0.0,
                        mud=Mud(mud, HOLE))


def build_and_hold(lay, kop=400.0, build=math.radians(3.0) / 30, hold=math.radians(50.0),
                   friction=0.0, hole_diameter=None):
    """A planar build-and-hold path with the rotating soft-string side force
    N = |T di/dz - w sin i| (the friction-free tension, no weight on bit)."""
    L = lay.L
    end = kop + hold / build
    md = np.unique(np.concatenate([np.linspace(0, L, 161), lay.depths, [kop, end]]))
    inc = np.clip((md - kop) * build, 0.0, hold)
    rate = np.where((md > kop) & (md < end), build, 0.0)
    path = AlongHole(md=md, inclination=inc, side_force=0.0, friction=0.0)
    k = np.clip(np.searchsorted(lay.depths[1:-1], md, side="left"), 0, 1)
    T = path.axial_weight_below(lay, md)
    side = np.abs(T * rate - lay.buoyed_weight_per_length[k] * np.sin(inc))
    return AlongHole(md=md, inclination=inc, side_force=side, friction=friction,
                     hole_diameter=hole_diameter)


# -- the path's arrays and their integrals ----------------------------------------------

@pytest.mark.parametrize("fields,match", [
    (dict(md=[0, 10, 5]), r"md decreases from 10.0 to 5.0 m at sample 2"),
    (dict(md=[1, 10, 20]), r"md starts at 1.0 m; expected 0"),
    (dict(inclination=[0, 0.1, 3.5]), r"inclination 3.5 rad at md 20.0 m; expected 0 <= "),
    (dict(inclination=[0, float("nan"), 0]), r"inclination holds NaN or infinity at sample 1"),
    (dict(side_force=[0, -1, 0]), r"side_force -1.0 at md 10.0 m; expected values >= 0"),
    (dict(friction=[0.2, 0.2]), r"friction has shape \(2,\); expected one value per md"),
    (dict(md=[0, 10, 10, 10], inclination=[0] * 4, side_force=0, friction=0),
     r"md repeats a depth three times"),
    (dict(hole_diameter=0.0), r"hole_diameter 0.0 m at md 0.0 m; expected diameters > 0"),
])
def test_bad_paths_are_refused_by_name(fields, match):
    good = dict(md=[0, 10, 20], inclination=[0, 0.1, 0.2], side_force=[0, 1, 2],
                friction=0.25)
    with pytest.raises(ParameterError, match=match):
        AlongHole(**{**good, **fields})


def test_a_path_must_reach_the_bit_and_name_its_arrays():
    lay = layout()
    short = AlongHole(md=[0, 1000], inclination=[0, 0], side_force=0, friction=0)
    with pytest.raises(ParameterError, match=r"md ends at 1000.0 m, above the bit at 1980.0"):
        string_energy(lay, 1, 1, 1, 1, along_hole=short)
    with pytest.raises(ParameterError, match=r"missing \['friction'\], unknown \['mu'\]"):
        as_along_hole(dict(md=[0, 1], inclination=[0, 0], side_force=0, mu=0.2))


def test_integrals_are_exact_for_the_sampled_path():
    # A build at k rad/m from 0: TVD = sin(k z)/k; a step in the side force
    # and a friction factor linear in md: int mu N by hand.
    k = math.radians(3.0) / 30
    md = [0.0, 300.0, 500.0, 500.0, 900.0]
    path = AlongHole(md=md, inclination=[k * z for z in md], side_force=[10, 10, 10, 40, 40],
                     friction=[0.1, 0.3, 0.5, 0.5, 0.1])
    z = np.array([0.0, 120.0, 500.0, 777.0, 900.0])
    assert path.cos_integral(z) == pytest.approx(np.sin(k * z) / k, rel=1e-13, abs=1e-12)
    # mu = 0.1 + 0.2 z/300 on [0, 300], 0.3 + 0.2 (z - 300)/200 on [300, 500],
    # 0.5 - 0.4 (z - 500)/400 on [500, 900]; N = 10, then 40.
    hand = 10 * (0.1 + 0.3) / 2 * 300 + 10 * (0.3 + 0.5) / 2 * 200 + 40 * (0.5 + 0.1) / 2 * 400
    assert path.integral(0, 900, "friction", "side_force") == pytest.approx(hand, rel=1e-14)
    part = 10 * (0.2 + 0.3) / 2 * 150 + 10 * (0.3 + 0.5) / 2 * 200 + 40 * (0.5 + 0.4) / 2 * 100
    assert path.integral(150, 600, "friction", "side_force") == pytest.approx(part, rel=1e-14)
    # Product of two linear functions on one piece: Simpson is exact.
    quad = path.integral(20, 280, "friction", "friction")
    ref = np.trapezoid((0.1 + 0.2 * (x := np.linspace(20, 280, 200001)) / 300) ** 2, x)
    assert quad == pytest.approx(ref, rel=1e-9)


def test_friction_cells_tile_the_string_and_carry_the_whole_load():
    lay = layout()
    path = build_and_hold(lay, friction=0.3)
    cells = path.friction_cells(lay, 40)
    assert cells.length.sum() == pytest.approx(lay.L, rel=1e-14)
    assert cells.side.sum() == pytest.approx(path.integral(0, lay.L, "side_force"), rel=1e-13)
    assert cells.load.sum() == pytest.approx(0.3 * cells.side.sum(), rel=1e-13)
    # No cell crosses the collars' top at 1800 m; each has its section's radius.
    edges = np.concatenate([[0], np.cumsum(cells.length)])
    assert np.any(np.isclose(edges, 1800.0, atol=1e-9))
    assert set(np.round(cells.radius, 6)) == {round(2.5 * IN, 6), round(4 * IN, 6)}


# -- gravity along the path ----------------------------------------------------------

def test_a_straight_hole_is_the_vertical_string_with_gravity_times_cos_i():
    # Without the wall's support, the string in a straight hole at i is the
    # vertical string whose g is g cos i: the same axial loads, tension and
    # lateral shapes; the hook and the neutral point by hand.
    i = math.radians(35.0)
    lay = layout(bha_mass=500.0)
    path = straight_hole(lay, i, friction=0.0)
    e = string_energy(lay, 2, 1, 3, 1, foreshortening=True, lateral_supports=(lay.L,),
                      bit_load=60e3, along_hole=path)
    ref = string_energy(layout(bha_mass=500.0, g=9.81 * math.cos(i)), 2, 1, 3, 1,
                        foreshortening=True, lateral_supports=(lay.L,), bit_load=60e3)
    # To the eigensolver's rounding of the lateral shapes (two solves).
    assert np.allclose(e.geometric_stiffness, ref.geometric_stiffness, rtol=1e-9, atol=1e-9)
    rng = np.random.default_rng(3)
    q = dict(zip(e.q, rng.normal(size=e.n_q) * 0.1))
    assert float(e.gravity_potential.xreplace(q)) == pytest.approx(
        float(ref.gravity_potential.xreplace(q)), rel=1e-10)
    hand = sum(w * sec.L for w, sec in zip(lay.buoyed_weight_per_length, lay.sections)) \
        * math.cos(i) + lay.bha_buoyed_weight * math.cos(i)
    assert e.axial_buoyed_weight == pytest.approx(hand, rel=1e-14)
    loads = axial_loads(lay, 60e3, along_hole=path)
    assert loads.hook_load == pytest.approx(hand - 60e3, rel=1e-14)
    # The neutral point: in the collars, where w_c cos i (L - z) + W_bha cos i = WOB.
    w_c = lay.buoyed_weight_per_length[1] * math.cos(i)
    assert loads.neutral_point == pytest.approx(
        lay.L - (60e3 - lay.bha_buoyed_weight * math.cos(i)) / w_c, abs=1e-6)


def test_a_vertical_path_is_the_vertical_model():
    lay = layout(bha_mass=500.0)
    path = straight_hole(lay, 0.0, friction=0.0, hole_diameter=HOLE)
    e = string_energy(lay, 2, 2, 2, 2, foreshortening=True, lateral_supports=(lay.L,),
                      along_hole=path)
    ref = string_energy(lay, 2, 2, 2, 2, foreshortening=True, lateral_supports=(lay.L,))
    assert e.axial_buoyed_weight == pytest.approx(lay.buoyed_weight, rel=1e-14)
    # To the eigensolver's rounding of the lateral shapes (two solves).
    for a, b in ((e.geometric_stiffness, ref.geometric_stiffness), (e.stiffness, ref.stiffness),
                 (e.mass_at_rest(), ref.mass_at_rest())):
        assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(b).max())
    q = dict(zip(e.q, np.random.default_rng(4).normal(size=e.n_q)))
    assert float(e.gravity_potential.xreplace(q)) == pytest.approx(
        float(ref.gravity_potential.xreplace(q)), rel=1e-10)


def test_dawson_paslay_load_of_a_long_string_on_the_low_side():
    # Horizontal hole (no axial weight): the string is compressed uniformly by
    # the bit load and held on the wall by N / r_c = w / r_c; a long beam on
    # that foundation buckles at 2 sqrt(EI k) (Dawson and Paslay 1984:
    # F_s = 2 sqrt(E I w sin i / r_c)). Pinned at the bit, clamped at the top.
    pipe = PipeSection(L=1000.0, OD=5 * IN, ID=4.276 * IN, cross_section="tube", name="dp")
    lay = StringLayout((pipe,), mud=Mud(1200.0, 8.5 * IN))
    w = lay.buoyed_weight_per_length[0]
    path = straight_hole(lay, math.pi / 2, friction=0.3, hole_diameter=8.5 * IN)
    r_c = (8.5 * IN - pipe.OD) / 2
    dawson = 2 * math.sqrt(pipe.EI * w / r_c)
    got = critical_load(lay, supports=(lay.L,), along_hole=path, elements=2400)
    # The discrete half-wave count shifts a 1000 m string's load by < 1e-5.
    assert got == pytest.approx(dawson, rel=1e-4)
    # Without the wall's support the same string buckles under ~1/300 of it.
    bare = critical_load(lay, supports=(lay.L,), along_hole=straight_hole(lay, math.pi / 2))
    assert bare < dawson / 100


# -- the distributed friction: a pure dissipator ----------------------------------------

def _field_numbers(field):
    flows = list(field._flows)
    veps = sympy.Symbol("veps_hole")
    return sympy.lambdify([flows, veps], list(field.efforts), "numpy")


def test_hole_friction_is_a_pure_dissipator_and_projects_by_virtual_work():
    rng = np.random.default_rng(11)
    K, n_z, n_r = 12, 3, 2
    Z, Y = rng.normal(size=(n_z, K)), rng.normal(size=(n_r, K))
    loads, radii = rng.uniform(0, 5e3, K), rng.uniform(0.05, 0.15, K)
    field = hole_friction_field("hf", Z, Y, loads, radii, regularisation=V_EPS)
    efforts = _field_numbers(field)
    for _ in range(200):
        f = rng.normal(size=2 + n_z + n_r) * rng.choice([1e-4, 1e-2, 1.0, 10.0])
        e = np.array(efforts(list(f), V_EPS), dtype=float)
        v_a = f[0] + f[2:2 + n_z] @ Z
        v_t = radii * (f[1] + f[2 + n_z:] @ Y)
        c = loads / np.sqrt(v_a ** 2 + v_t ** 2 + V_EPS ** 2)
        # Virtual work: the cells' forces through the rows that give their speeds.
        hand = np.concatenate([[np.sum(c * v_a), np.sum(radii * c * v_t)], Z @ (c * v_a),
                               Y @ (radii * c * v_t)])
        assert np.allclose(e, hand, rtol=1e-12, atol=1e-12 * np.abs(hand).max())
        absorbed = e @ f
        # The string receives -absorbed <= 0, and the field absorbs exactly
        # sum mu N |v|^2 / |v|_reg.
        assert absorbed >= 0
        assert absorbed == pytest.approx(np.sum(c * (v_a ** 2 + v_t ** 2)), rel=1e-10)


def test_hole_friction_on_a_string_at_random_states():
    lay = layout()
    path = build_and_hold(lay, friction=0.3)
    s = DrillString("s", lay, n_x=1, n_y=1, n_z=3, n_r=2, along_hole=path)
    cells = add_hole_friction(s, cells=12)
    field = s.elements["hole_friction"]
    efforts = _field_numbers(field)
    shapes = s.energy.shape_values(cells.z / lay.L)
    rng = np.random.default_rng(5)
    for _ in range(50):
        f = rng.normal(size=len(field.port_names))
        e = np.array(efforts(list(f), V_EPS), dtype=float)
        assert e @ f >= 0
        # The total friction torque on theta: every cell's, r mu N v_t / |v|_reg.
        v_a = f[0] + f[2:5] @ shapes["Z"]
        v_t = cells.radius * (f[1] + f[5:7] @ shapes["Y"])
        torque = np.sum(cells.radius * cells.load * v_t / np.sqrt(v_a**2 + v_t**2 + V_EPS**2))
        assert e[1] == pytest.approx(torque, rel=1e-12)


# -- rigid-string limits: soft-string torque and drag of a straight hole ---------------

def _drive(string, coord, speed, k, c):
    """A block moving at ``speed`` (parameter ``f_block``) that drives ``coord``
    through a line of stiffness ``k`` and damping ``c``; the force on the
    string is the line's, ``e_k_line + e_c_line``."""
    for el in (Sf("block", speed), One("j_block"), Zero("line"), One("j_line"),
               C("k_line", 1.0 / k), R("c_line", c)):
        string.add(el)
    for a, b in (("block", "j_block"), ("j_block", "line"), ("line", f"j_{coord}"),
                 ("line", "j_line"), ("j_line", "k_line"), ("j_line", "c_line")):
        string.connect(a, b)


def _straight_friction(lay, i, mu, speed):
    """mu sum_k r_k w_k sin(i) L_k, each section's regularised by speed(r)."""
    out = []
    for w, sec in zip(lay.buoyed_weight_per_length, lay.sections):
        v = speed(sec.OD / 2)
        out.append(mu * w * math.sin(i) * sec.L * v / math.sqrt(v * v + V_EPS ** 2))
    return out


def test_rotating_off_bottom_top_torque_is_mu_r_w_sin_i_L():
    i, mu, omega = math.radians(40.0), 0.25, 6.0
    lay = layout()
    s = DrillString("s", lay, n_x=0, n_y=0, n_z=0, n_r=0, along_hole=straight_hole(lay, i, mu))
    add_hole_friction(s, cells=40)
    add_top_support(s, stiffness=0.0, damping=0.0, axes=())      # the hook: W cos i
    J = s.energy.mass_at_rest()[3, 3]
    k = 1e6
    _drive(s, "theta", omega, k, 2 * math.sqrt(k * J))
    num = numeric_model(derive_equations(s), "compiled")
    res = simulate(num, (0.0, 1.5), rtol=1e-9, atol=1e-12, t_eval=[1.4, 1.5])
    torque = k * res["q_k_line"][-1]
    per_section = _straight_friction(lay, i, mu, lambda r: r * omega)
    assert torque == pytest.approx(sum(r * f for r, f in zip(
        [sec.OD / 2 for sec in lay.sections], per_section)), rel=1e-7)
    hand = mu * math.sin(i) * sum(sec.OD / 2 * w * sec.L for w, sec in
                                  zip(lay.buoyed_weight_per_length, lay.sections))
    # The regularisation takes (v_eps / r Omega)^2 / 2 = 3.4e-4 of it at most.
    assert torque == pytest.approx(hand, rel=4e-4)
    assert torque < hand
    # A rotating string drags nothing axially: the hook holds it still.
    assert abs(res["q_ds.z"][-1]) < 1e-9


@pytest.fixture(scope="module")
def sliding():
    """The rigid string hanging on a drill line from a block (parameter f_block)."""
    i, mu = math.radians(55.0), 0.3
    lay = layout()
    s = DrillString("s", lay, n_x=0, n_y=0, n_z=0, n_r=0, along_hole=straight_hole(lay, i, mu))
    add_hole_friction(s, cells=40)
    m, k = s.energy.mass_at_rest()[2, 2], 1e7
    _drive(s, "z", 0.0, k, 2 * math.sqrt(k * m))
    num = numeric_model(derive_equations(s), "compiled")
    return lay, i, mu, k, s.axial_buoyed_weight, num


@pytest.mark.parametrize("speed", [-0.3, 0.3], ids=["pulling out", "running in"])
def test_sliding_without_rotation_drags_mu_w_sin_i_L(sliding, speed):
    lay, i, mu, k, W, num = sliding
    # The line stretched by the weight's component along the path: at rest,
    # in equilibrium, when the block starts (z down: pulling out is speed < 0).
    res = simulate(num, (0.0, 2.5), x0={"q_k_line": -W / k}, params={"f_block": speed},
                   rtol=1e-9, atol=1e-12, t_eval=[2.4, 2.5])
    hook = -k * res["q_k_line"][-1]
    drag = sum(_straight_friction(lay, i, mu, lambda r: abs(speed)))
    assert W == pytest.approx(sum(w * sec.L for w, sec in zip(lay.buoyed_weight_per_length,
                                                               lay.sections)) * math.cos(i))
    assert hook == pytest.approx(W - math.copysign(drag, speed), rel=1e-8)
    hand = mu * math.sin(i) * sum(w * sec.L for w, sec in zip(lay.buoyed_weight_per_length,
                                                               lay.sections))
    assert abs(hook - W) == pytest.approx(hand, rel=1e-3)
    assert res["f_ds.theta"][-1] == 0.0       # no torque without a spin


# -- energy: no term of the path creates energy -------------------------------------------

def _energy_run(friction, t_end=2.0):
    lay = layout(bha_mass=500.0)
    path = build_and_hold(lay, friction=friction, hole_diameter=HOLE)
    s = DrillString("s", lay, n_x=1, n_y=1, n_z=2, n_r=2, foreshortening=True,
                    lateral_supports=(lay.L,), along_hole=path)
    add_top_support(s, damping=0.0)               # springs on x, y, z; hook W_a
    if friction:
        add_hole_friction(s, cells=30)
    num = numeric_model(derive_equations(s), "compiled")
    x0 = {"q_ds.qx1": 0.02, "q_ds.qy1": -0.01, "q_ds.qz1": 0.05, "q_ds.qpsi1": 1.0,
          "p_ds.theta": 3e3, "p_ds.z": 2e4, "p_ds.qx1": 1e3}
    t = np.linspace(0.0, t_end, 401)
    res = simulate(num, (0.0, t_end), x0=x0, rtol=1e-12, atol=1e-10, solver="c", t_eval=t)
    # The hook's constant force -W_a does work -W_a z: H + W_a z is the energy.
    return res, res["H"] + s.axial_buoyed_weight * res["q_ds.z"]


def test_energy_is_conserved_along_the_hole_without_dissipation():
    res, E = _energy_run(friction=0.0)
    assert np.ptp(res["q_ds.theta"]) > 0.5 and np.ptp(res["q_ds.z"]) > 1e-3
    assert np.max(np.abs(E - E[0])) <= 1e-9 * np.max(np.abs(res["H"]))


@pytest.mark.slow
def test_the_wall_friction_dissipates_what_the_energy_loses():
    res, E = _energy_run(friction=0.3)
    P = sum(res[f"e_hole_friction.{p}"] * res[f"f_hole_friction.{p}"]
            for p in ("z", "theta", "qz1", "qz2", "qpsi1", "qpsi2"))
    assert np.all(P >= 0)
    assert np.all(np.diff(E) <= 1e-9 * np.max(np.abs(res["H"])))
    lost = np.concatenate([[0.0], np.cumsum(np.diff(res.t) * (P[1:] + P[:-1]) / 2)])
    assert E[0] - E[-1] > 1e3
    assert E[0] - E == pytest.approx(lost, rel=1e-3, abs=1e-6 * (E[0] - E[-1]))


# -- the drilling model along the hole ---------------------------------------------------

SMALL = dict(n_x=1, n_y=1, n_z=2, n_r=1)
#: For the axial statics: no lateral modes (the cheapest build).
AXIAL = dict(n_x=0, n_y=0, n_z=2, n_r=1)


def test_without_a_hole_the_drilling_model_is_the_vertical_one():
    from bondgraph_models import drilling
    assert drilling.DEFAULTS["along_hole"] is None
    g = drilling.build(**SMALL)
    lay = g.layout
    assert "hole_friction" not in g.string.elements and g.string.along_hole is None
    hook = g.string.elements["hook"]
    # The hook's law as it was: the vertical buoyed weight less the weight on bit.
    assert sympy.srepr(hook.value) == sympy.srepr(
        -(sympy.Float(lay.buoyed_weight) - sympy.Symbol("W_ob")))
    assert set(g.loads.as_dict()) == {"wob", "buoyed_weight", "hook_load", "neutral_point",
                                      "neutral_section", "compressed_length"}


@pytest.fixture(scope="module")
def inclined():
    """The default well's string in a straight hole at 30 deg, friction 0.25."""
    from bondgraph_models import drilling
    from bondgraph_models.drilling.options import _options, layout_for
    lay = layout_for(_options({}))
    path = straight_hole(lay, math.radians(30.0), friction=0.25).as_option()
    case, eqs, num = drilling.load(backend="numpy", along_hole=path, **AXIAL)
    return case, eqs, num


def test_static_axial_force_at_the_top_of_a_straight_inclined_hole(inclined):
    from bondgraph_models import drilling
    case, eqs, num = inclined
    lay, i, wob = case.layout, math.radians(30.0), case.options["wob"]
    hand = (sum(w * sec.L for w, sec in zip(lay.buoyed_weight_per_length, lay.sections))
            + lay.bha_buoyed_weight) * math.cos(i) - wob
    assert case.loads.hook_load == pytest.approx(hand, rel=1e-13)
    params = drilling.parameters(case)
    x0 = drilling.initial_state(case, eqs, num, params)
    # At the equilibrium Newton finds, the hook's force is the axial force at
    # the top, the rock carries the weight on bit and nothing moves: gravity's
    # axial component on every coordinate balances hook, rock and strain.
    names = eqs.state_names
    rates = num.rhs(0.0, x0, np.zeros(len(eqs.input_names)), num.parameter_vector(params))
    # (The drive starts the rotation: theta and the twist are not at rest.)
    momenta = [k for k, n in enumerate(names) if n.startswith("p_string.ds.")
               and not n.endswith(".theta") and ".qpsi" not in n]
    assert len(momenta) == 3 + AXIAL["n_z"]
    assert np.max(np.abs(rates[momenta])) < 1e-6 * wob
    assert x0[names.index("q_string.rock")] * case.options["rock_stiffness"] == \
        pytest.approx(wob, rel=1e-12)
    res = simulate(num, (0.0, 1e-3), x0=x0, params=params, t_eval=[0.0])
    out = res.evaluate(["e_string.hook", "e_string.hole_friction.z",
                        "e_string.hole_friction.theta"])
    assert -out["e_string.hook"][0] == pytest.approx(hand, rel=1e-13)
    # At rest the wall's friction carries nothing: the static state is the
    # friction-free one.
    assert out["e_string.hole_friction.z"][0] == 0.0
    assert out["e_string.hole_friction.theta"][0] == 0.0
    assert case.loads.as_dict()["side_force_total"] == pytest.approx(
        sum(w * sec.L for w, sec in zip(lay.buoyed_weight_per_length, lay.sections))
        * math.sin(i), rel=1e-13)


@pytest.mark.slow
def test_a_vertical_frictionless_hole_runs_as_the_vertical_well():
    from bondgraph_models import drilling
    from bondgraph_models.drilling.options import _options, layout_for
    path = straight_hole(layout_for(_options({})), 0.0, friction=0.0).as_option()
    runs = [drilling.simulate_drilling(t_end=8.0, **SMALL, **extra)[0]
            for extra in ({}, dict(along_hole=path))]
    a, b = (r["f_string.bit_friction"] for r in runs)
    assert np.ptp(a) > 1.0                       # the bit starts and sticks-slips
    assert np.max(np.abs(a - b)) < 1e-4 * np.max(np.abs(a))


@pytest.mark.slow
def test_steady_rotation_the_drive_supplies_bit_and_wall_torque():
    # At 200 rpm the bit turns steadily; the motor's torque is the bit's plus
    # the wall's friction along the string (the drive has no damping, R_d = 0,
    # and the twist is steady): soft-string "rotating on bottom". On the C
    # loop (solve_ivp's default steps leave a torsional ripple of 2e-5).
    from bondgraph_models import drilling
    from bondgraph_models.drilling.options import _options, layout_for
    path = straight_hole(layout_for(_options({})), math.radians(30.0), friction=0.25)
    case, eqs, num = drilling.load(along_hole=path.as_option(), **SMALL)
    params = drilling.parameters(case, rpm=200.0)
    x0 = drilling.initial_state(case, eqs, num, params)
    # The start's torsional ringing has decayed below 1e-6 of the speed by 80 s.
    res = simulate(num, (0.0, 100.0), x0=x0, params=params, t_eval=np.linspace(80, 100, 201))
    out = res.evaluate(["e_drive.motor", "e_string.bit_friction",
                        "e_string.hole_friction.theta", "f_string.bit_friction"])
    assert np.ptp(out["f_string.bit_friction"]) < 1e-5 * np.mean(out["f_string.bit_friction"])
    lay, i = case.layout, math.radians(30.0)
    omega = 200 * 2 * math.pi / 60
    wall = sum(r * f for r, f in zip([sec.OD / 2 for sec in lay.sections],
                                     _straight_friction(lay, i, 0.25, lambda r: r * omega)))
    # The BHA body at the bit presses on the wall with its weight across the path.
    r_b = lay.sections[-1].OD / 2
    wall += 0.25 * lay.bha_buoyed_weight * math.sin(i) * r_b / math.hypot(1, V_EPS / (r_b * omega))
    assert np.mean(out["e_string.hole_friction.theta"]) == pytest.approx(wall, rel=1e-8)
    assert np.mean(out["e_drive.motor"]) == pytest.approx(
        np.mean(out["e_string.bit_friction"]) + wall, rel=1e-6)


def test_a_soft_string_solution_feeds_the_dynamics():
    # The wells helpers' torque and drag for rotating on bottom, in a
    # build-and-hold hole, read as the path: the hook load the dynamics hold
    # is the soft-string one, and the wall's friction torque the cells carry
    # when the whole string turns is its surface torque less the bit's.
    from bondgraph_components.wells import HoleSection, build_and_hold as profile
    from bondgraph_components.wells.torque_drag import torque_and_drag
    from bondgraph_components.drillstring.along_hole import from_torque_drag
    lay = layout(bha_mass=500.0)
    path = profile(lay.L, kick_off=400.0, build_rate=3.0, inclination=50.0)
    hole = [HoleSection("open hole", lay.L, HOLE, 0.25)]
    td = torque_and_drag(path, lay, hole, "rotate_on_bottom", wob=60e3, bit_torque=5e3)
    along = from_torque_drag(td, path)
    loads = axial_loads(lay, 60e3, along_hole=along)
    assert loads.hook_load == pytest.approx(td.hook_load, rel=1e-10)
    cells = along.friction_cells(lay, 40)
    assert np.sum(cells.load * cells.radius) == pytest.approx(td.surface_torque - 5e3,
                                                              rel=1e-10)
    # A straight hole's soft-string side force is the weight across the path.
    td = torque_and_drag(profile(lay.L, kick_off=0.0, build_rate=30.0, inclination=30.0,
                                 station_spacing=None), lay, hole, "rotate_on_bottom", wob=60e3)
    straight = from_torque_drag(td)
    mid = (td.md[1:] + td.md[:-1]) / 2
    mid = mid[mid > 40.0]                           # below the 1 deg/m kick-off arc
    k = np.clip(np.searchsorted(lay.depths[1:-1], mid), 0, 1)
    w_sin = lay.buoyed_weight_per_length[k] * math.sin(math.radians(30.0))
    assert np.allclose(straight.value("side_force", mid), w_sin, rtol=1e-9)
