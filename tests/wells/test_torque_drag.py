"""Soft-string torque and drag against closed forms written here (straight inclined
hole, capstan on arcs in three planes, a build arc under tension solved as an ODE,
rotation without axial motion, a vertical well), against Johancsik's scalar form,
against welleng's TorqueDrag, and bad input refused by name."""

import math
import warnings

import numpy as np
import pytest

from bondgraph.exceptions import ParameterError
from bondgraph_components.drillstring.layout import Mud, StringLayout
from bondgraph_components.drillstring.section import PipeSection
from bondgraph_components.wells import HoleSection, Trajectory, build_and_hold, vertical
from bondgraph_components.wells.torque_drag import (drag_chart, torque_and_drag,
                                                    truncate_string)

IN = 0.0254
RHO = 7850.0


def pipe(L, od=5.0, idia=4.276, name="dp"):
    return PipeSection(L=L, OD=od * IN, ID=idia * IN, rho=RHO, cross_section="tube", name=name)


def layout(*sections, mud=1200.0, **kw):
    return StringLayout(tuple(sections), mud=Mud(density=mud), **kw)


def open_hole(bottom, mu=0.3, d=8.5 * IN):
    return [HoleSection("open hole", bottom, d, mu)]


# -- straight inclined hole -----------------------------------------------------------
@pytest.mark.parametrize("inc", [0.0, 25.0, 60.0, 90.0])
def test_straight_inclined_hole(inc):
    L, L1, mu1, mu2 = 3000.0, 1200.0, 0.2, 0.35
    tr = Trajectory.from_survey([0, L], [inc, inc], [40, 40])
    hole = [HoleSection("casing", L1, 0.2245, mu1, cased=True),
            HoleSection("open", L, 0.2159, mu2)]
    s = layout(pipe(L))
    w = float(s.buoyed_weight_per_length[0])
    i = math.radians(inc)
    drag = w * math.sin(i) * (mu1 * L1 + mu2 * (L - L1))
    out = torque_and_drag(tr, s, hole, "trip_out")
    into = torque_and_drag(tr, s, hole, "trip_in")
    rot = torque_and_drag(tr, s, hole, "rotate_off_bottom")
    assert math.isclose(out.hook_load, w * L * math.cos(i) + drag, rel_tol=1e-12, abs_tol=1e-6)
    assert math.isclose(into.hook_load, w * L * math.cos(i) - drag, rel_tol=1e-12, abs_tol=1e-6)
    assert math.isclose(rot.hook_load, w * L * math.cos(i), rel_tol=1e-12, abs_tol=1e-6)
    r = 2.5 * IN
    assert math.isclose(rot.surface_torque, r * drag, rel_tol=1e-12, abs_tol=1e-9)
    assert np.allclose(out.side_force, w * math.sin(i), rtol=1e-12, atol=1e-9)
    # Tripping does not turn the string; rotating does not drag it.
    assert out.surface_torque == 0 and into.surface_torque == 0
    # Reaming out: the friction splits along the slip velocity (v, omega r).
    v, rpm = 0.3, 60.0
    vt = rpm * math.pi / 30 * r
    ream = torque_and_drag(tr, s, hole, "trip_out", block_speed=v, rpm=rpm)
    ua, ut = v / math.hypot(v, vt), vt / math.hypot(v, vt)
    assert math.isclose(ream.hook_load, w * L * math.cos(i) + ua * drag, rel_tol=1e-12,
                        abs_tol=1e-6)
    assert math.isclose(ream.surface_torque, ut * r * drag, rel_tol=1e-12, abs_tol=1e-9)


# -- capstan --------------------------------------------------------------------------
def capstan_case(plane):
    """A weightless string on one arc of 90 degrees, radius 100 m."""
    R, turn = 100.0, 90.0
    arc = R * math.radians(turn)
    if plane == "horizontal":         # a turn at 90 deg inclination
        stations = [(0, 90, 10), (arc, 90, 10 + turn)]
    elif plane == "vertical":         # a build from vertical to horizontal
        stations = [(0, 0, 30), (arc, 90, 30)]
    else:                             # inclination and azimuth both change
        t1 = np.array([math.sin(0.3), 0.0, math.cos(0.3)])
        ax = np.array([0.3, 0.8, -0.2])
        ax -= (ax @ t1) * t1
        ax /= np.linalg.norm(ax)
        t2 = np.cross(ax, t1)                          # 90 deg from t1 about ax
        inc2 = math.degrees(math.acos(t2[2]))
        azi2 = math.degrees(math.atan2(t2[1], t2[0]))
        stations = [(0, math.degrees(0.3), 0.0), (arc, inc2, azi2)]
    return Trajectory.from_stations(stations), arc, math.radians(turn), R


@pytest.mark.parametrize("plane", ["horizontal", "vertical", "tilted"])
def test_capstan_on_a_weightless_arc(plane):
    tr, arc, beta, R = capstan_case(plane)
    mu, T1 = 0.3, 50e3
    s = layout(pipe(arc), mud=RHO)                    # buoyancy cancels the weight
    assert abs(s.buoyed_weight_per_length[0]) < 1e-9
    hole = open_hole(arc, mu)
    errors = []
    for h in (10.0, 5.0, 1.0):
        out = torque_and_drag(tr, s, hole, "trip_out", overpull=T1, element_length=h)
        into = torque_and_drag(tr, s, hole, "trip_in", overpull=T1, element_length=h)
        # Implicit midpoint: log(T2/T1) = 2n atanh(mu beta_e/2) = mu beta (1 + (mu beta_e)^2/12).
        be = h / R
        bound = mu ** 3 * beta * be ** 2 / 12
        e_out = out.hook_load / (T1 * math.exp(mu * beta)) - 1
        e_in = into.hook_load / (T1 * math.exp(-mu * beta)) - 1
        assert abs(e_out - bound) < 0.05 * bound + 1e-12
        assert abs(e_in + bound) < 0.05 * bound + 1e-12
        errors.append(e_out)
    assert 3.9 < errors[0] / errors[1] < 4.1               # second order in h
    rot = torque_and_drag(tr, s, hole, "rotate_off_bottom", overpull=T1)
    assert np.allclose(rot.axial_force, T1, rtol=1e-12)
    # Side force T / R everywhere, torque mu r T beta.
    assert np.allclose(rot.side_force, T1 / R, rtol=1e-6)
    assert math.isclose(rot.surface_torque, mu * 2.5 * IN * T1 * beta, rel_tol=1e-6)


# -- a build under tension: the sign of the curvature term ----------------------------
def test_build_arc_under_tension_matches_the_ode_solution():
    """Pulling out through a build from vertical to horizontal, radius R, with the bit
    in tension: n = T/R - w sin(theta) (tension to the high side, weight to the low
    side), dT/dtheta = -R w cos(theta) - mu (T - R w sin(theta)), theta from the top:
    T = A cos + B sin + C exp(-mu theta), A = -2 mu R w/(1+mu^2),
    B = R w (mu^2 - 1)/(1+mu^2)."""
    R, mu, Tb = 30 / math.radians(3.0), 0.3, 400e3
    arc = R * math.pi / 2
    tr = Trajectory.from_survey([0, arc], [0, 90], [0, 0])
    s = layout(pipe(arc))
    w = float(s.buoyed_weight_per_length[0])
    A, B = -2 * mu * R * w / (1 + mu ** 2), R * w * (mu ** 2 - 1) / (1 + mu ** 2)
    C = (Tb - B) * math.exp(mu * math.pi / 2)
    theta = np.linspace(0, math.pi / 2, 200)
    T = A * np.cos(theta) + B * np.sin(theta) + C * np.exp(-mu * theta)
    assert np.all(T / R > w * np.sin(theta))          # the regime of the closed form
    res = torque_and_drag(tr, s, open_hole(arc, mu), "trip_out", overpull=Tb)
    th = res.md / R
    expect = A * np.cos(th) + B * np.sin(th) + C * np.exp(-mu * th)
    assert np.abs(res.axial_force / expect - 1).max() < 1e-6
    # Had the weight and the tension been added (the other sign), the top would be far off.
    T_added = _ode_added_sign(R, w, mu, Tb)
    assert abs(T_added / res.hook_load - 1) > 0.02


def _ode_added_sign(R, w, mu, Tb):
    """The same pull with n = T/R + w sin(theta), integrated by a fine RK4."""
    def f(th, T):
        return -R * w * math.cos(th) - mu * (T + R * w * math.sin(th))
    n = 2000
    h = -(math.pi / 2) / n
    th, T = math.pi / 2, Tb
    for _ in range(n):
        k1 = f(th, T)
        k2 = f(th + h / 2, T + h / 2 * k1)
        k3 = f(th + h / 2, T + h / 2 * k2)
        k4 = f(th + h, T + h * k3)
        T += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        th += h
    return T


# -- rotating off bottom on a 3-D survey ----------------------------------------------
MD = np.array([0, 300, 600, 750, 900, 1050, 1200, 1500, 1800, 2100, 2400, 2700, 3000.0])
INC = np.array([0, 0, 0.5, 6, 14, 22, 30, 38, 45, 45, 40, 30, 28.0])
AZI = np.array([0, 0, 120, 350, 355, 2, 10, 20, 25, 25, 30, 40, 41.0])


def test_rotating_without_axial_motion_is_the_buoyed_weight_component():
    tr = Trajectory.from_survey(MD, INC, AZI)
    dp, dc = pipe(2800.0), pipe(200.0, od=6.5, idia=2.8125, name="collars")
    s = layout(dp, dc, bha_mass=2000.0, bha_inertia=10.0)
    hole = [HoleSection("casing", 1500.0, 0.2245, 0.2, True), HoleSection("open", 3000.0,
                                                                           0.2159, 0.3)]
    res = torque_and_drag(tr, s, hole, "rotate_off_bottom", rpm=80.0)
    tvd = tr.position_at(res.md)[:, 2]
    below = np.array([float(s.weight_below(z)[0]) for z in res.md])      # vertical check
    w = s.buoyed_weight_per_length
    # T(z) = BHA cos I_bit + sum over sections of w (TVD gained below z).
    Tz = s.bha_buoyed_weight * math.cos(float(tr.inclination_at(3000.0)))
    expect = Tz + w[0] * np.clip(tvd_at(tr, 2800.0) - tvd, 0, None) \
        + w[1] * (tvd_at(tr, 3000.0) - np.maximum(tvd, tvd_at(tr, 2800.0)))
    assert np.abs(res.axial_force - expect).max() < 1e-6
    assert res.hook_load < below[0]                   # less than the vertical string's
    # Torque: Johancsik's scalar form, with Delta I taken going up the element.
    i = tr.inclination_at(res.md)
    a = np.unwrap(tr.at(res.md).azimuth)
    T = 0.5 * (res.axial_force[:-1] + res.axial_force[1:])
    ibar = 0.5 * (i[:-1] + i[1:])
    wh = res.weight_per_length * np.diff(res.md)
    N = np.sqrt((T * np.diff(a) * np.sin(ibar)) ** 2 + (T * -np.diff(i) + wh * np.sin(ibar)) ** 2)
    n_bha = s.bha_buoyed_weight * math.sin(i[-1])
    M = np.sum(res.friction * N * res.pipe_od / 2) + 0.3 * n_bha * dc.OD / 2
    assert math.isclose(res.surface_torque, M, rel_tol=2e-5)
    # Element by element they agree to second order in the dogleg, away from the
    # vertical, where the scalar form's azimuth is undefined (it is 31 % off on the
    # element leaving the vertical at 300 m, and 6e-4 just below 600 m, where the
    # azimuth swings by 130 deg at 0.5 deg inclination).
    steep = ibar > math.radians(5)
    assert np.max(np.abs(res.normal_force[steep] / N[steep] - 1)) < 1e-6


def tvd_at(tr, md):
    return float(tr.position_at(md)[2])


# -- vertical well --------------------------------------------------------------------
def test_vertical_well_hook_load_and_neutral_point():
    tr = vertical(2620.0)
    s = layout(pipe(2300.0), pipe(140.0, idia=3.0, name="hw"),
               pipe(180.0, od=8.0, idia=2.8125, name="collars"), bha_mass=500.0,
               bha_inertia=6.0)
    hole = open_hole(2620.0, 0.3, 12.25 * IN)
    for op in ("trip_in", "trip_out", "rotate_off_bottom"):
        res = torque_and_drag(tr, s, hole, op)
        assert math.isclose(res.hook_load, s.buoyed_weight, rel_tol=1e-12)
        assert np.all(res.normal_force == 0) and res.surface_torque == 0
        assert np.allclose(res.axial_force, s.weight_below(res.md), rtol=1e-12)
    wob, tob = 97.3e3, 8e3
    drill = torque_and_drag(tr, s, hole, "rotate_on_bottom", wob=wob, bit_torque=tob)
    assert math.isclose(drill.hook_load, s.buoyed_weight - wob, rel_tol=1e-12)
    assert np.allclose(drill.torque, tob)
    w_dc = float(s.buoyed_weight_per_length[2])
    assert math.isclose(drill.neutral_point, 2620.0 - (wob - s.bha_buoyed_weight) / w_dc,
                        rel_tol=1e-12)


# -- welleng --------------------------------------------------------------------------
def _welleng(tr, s, hole, step, flip, wob, tob, radius_fix=False):
    from welleng.architecture import BHA, WellBore
    from welleng.survey import Survey
    from welleng.torque_drag import TorqueDrag

    class Flipped(TorqueDrag):
        # welleng takes Delta I = I_bot - I_top with Johancsik's plus sign, which adds the
        # tension's pull and the weight in a build; going up the element it is I_top - I_bot.
        def get_inc_delta(self):
            super().get_inc_delta()
            self.inc_delta = -self.inc_delta

        def get_weight_buoyed_and_radius(self):
            # welleng walks the elements from the bit up but their radii top down.
            super().get_weight_buoyed_and_radius()
            if radius_fix:
                self.radius = self.radius[::-1]

    L = s.L
    md = np.union1d(np.arange(0, L, step), [h.bottom_md for h in hole] + list(s.depths[1:]))
    q = tr.at(md)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        survey = Survey(md=md, inc=np.degrees(q.inclination), azi=np.degrees(q.azimuth))
        wb = WellBore("wb", 0, L, method="top_down")
        for h in hole:
            wb.add_section(id=h.diameter, bottom=h.bottom_md, coeff_friction_sliding=h.friction,
                           name=h.name)
        bha = BHA("string", 0, L)
        for k, sec in reversed(list(enumerate(s.sections))):
            extra = {} if k == 0 else {"length": sec.L}
            bha.add_section(od=sec.OD, unit_weight=sec.mu * sec.g, density=RHO / 1000,
                            name=sec.name, **extra)
        return (Flipped if flip else TorqueDrag)(survey, wb, bha,
                                                 fluid_density=s.mud.density / 1000,
                                                 wob=wob, tob=tob)


def test_agreement_with_welleng_on_a_build_and_hold():
    L = 4000.0
    tr = build_and_hold(L, 800.0, 3.0, 60.0, 30.0)
    # One OD for the whole string first: welleng pairs the element radii top-down with
    # the elements taken bottom-up, which only matters when the OD changes (below).
    s = layout(pipe(3800.0), pipe(200.0, idia=3.0, name="hw"))
    hole = [HoleSection("casing", 1500.0, 0.2245, 0.2, True), HoleSection("open", L, 0.2159,
                                                                           0.3)]
    wob, tob = 80e3, 4e3
    ours = {op: torque_and_drag(tr, s, hole, op) for op in ("trip_out", "trip_in",
                                                            "rotate_off_bottom")}
    ours["drill"] = torque_and_drag(tr, s, hole, "rotate_on_bottom", wob=wob, bit_torque=tob)
    # As published, 30 m stations: the rotating loads do not see the sign; they agree to
    # the stations' discretisation (1e-4).
    td = _welleng(tr, s, hole, 30.0, False, wob, tob)
    assert abs(td.tension["rotating"][0] / ours["rotate_off_bottom"].hook_load - 1) < 2e-4
    assert abs(td.tension["drilling"][0] / ours["drill"].hook_load - 1) < 2e-4
    # ... while in pick-up welleng adds weight and tension in the build: 3 % high.
    assert td.tension["pickup"][0] / ours["trip_out"].hook_load - 1 > 0.02
    assert td.torque["rotating"][0] / ours["rotate_off_bottom"].surface_torque - 1 > 0.05
    # With Delta I going up the element and 1 m stations, everything agrees to welleng's
    # explicit (first-order) step: 4e-5 at 1 m, halving with the step (measured).
    td = _welleng(tr, s, hole, 1.0, True, wob, tob)
    pairs = [(td.tension["pickup"][0], ours["trip_out"].hook_load),
             (td.tension["slackoff"][0], ours["trip_in"].hook_load),
             (td.tension["rotating"][0], ours["rotate_off_bottom"].hook_load),
             (td.tension["drilling"][0], ours["drill"].hook_load),
             (td.torque["rotating"][0], ours["rotate_off_bottom"].surface_torque),
             (td.torque["drilling"][0], ours["drill"].surface_torque)]
    for theirs, mine in pairs:
        assert abs(theirs / mine - 1) < 1e-4, (theirs, mine)


def test_welleng_torque_with_collars_needs_the_radii_in_order():
    """With collars (another OD) welleng's torque also needs the radii in the order of
    its elements: 9 % low as published, 3e-5 with both corrections."""
    L = 4000.0
    tr = build_and_hold(L, 800.0, 3.0, 60.0, 30.0)
    hole = [HoleSection("casing", 1500.0, 0.2245, 0.2, True), HoleSection("open", L, 0.2159,
                                                                           0.3)]
    s2 = layout(pipe(3600.0), pipe(400.0, od=6.5, idia=2.8125, name="collars"))
    mine = torque_and_drag(tr, s2, hole, "rotate_off_bottom").surface_torque
    theirs = _welleng(tr, s2, hole, 1.0, True, None, None).torque["rotating"][0]
    assert theirs / mine - 1 < -0.05
    theirs = _welleng(tr, s2, hole, 1.0, True, None, None, radius_fix=True).torque["rotating"][0]
    assert abs(theirs / mine - 1) < 1e-4


# -- drag chart -----------------------------------------------------------------------
def test_drag_chart_in_a_straight_inclined_hole():
    inc, L = 50.0, 2000.0
    tr = Trajectory.from_survey([0, L], [inc, inc], [0, 0])
    s = layout(pipe(1800.0), pipe(200.0, od=6.5, idia=2.8125, name="collars"))
    mus = [0.1, 0.25, 0.4]
    depths = np.array([100.0, 150.0, 500.0, 1999.0, 2000.0])
    ch = drag_chart(tr, s, open_hole(L), mus, depths)
    i = math.radians(inc)
    for j, d in enumerate(depths):
        part = truncate_string(s, d)
        assert math.isclose(part.L, d, rel_tol=1e-12)
        W = part.buoyed_weight
        assert math.isclose(ch.free_weight[j], W, rel_tol=1e-12)
        for k, mu in enumerate(mus):
            assert math.isclose(ch.hook_load["trip_out"][k, j], W * (math.cos(i) + mu * math.sin(i)),
                                rel_tol=1e-11)
            assert math.isclose(ch.hook_load["trip_in"][k, j], W * (math.cos(i) - mu * math.sin(i)),
                                rel_tol=1e-11)
            assert math.isclose(ch.hook_load["rotate_off_bottom"][k, j], W * math.cos(i),
                                rel_tol=1e-11)
    # The collars go in first.
    assert truncate_string(s, 150.0).sections[0].name == "collars"
    assert [x.name for x in truncate_string(s, 500.0).sections] == ["dp", "collars"]


def test_drag_chart_plot_is_written_atomically(tmp_path):
    from bondgraph_components.wells.plots import plot_drag_chart, plot_profiles
    tr = build_and_hold(2000.0, 500.0, 3.0, 45.0)
    s = layout(pipe(2000.0))
    ch = drag_chart(tr, s, open_hole(2000.0), [0.2, 0.3], np.linspace(200, 2000, 6))
    path = tmp_path / "drag.png"
    plot_drag_chart(ch, path)
    res = [torque_and_drag(tr, s, open_hole(2000.0), op) for op in ("trip_in", "trip_out")]
    plot_profiles(res, tmp_path / "profiles.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["drag.png", "profiles.png"]
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ParameterError, match="expected a .png"):
        plot_drag_chart(ch, tmp_path / "drag.txt")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["drag.png", "profiles.png"]


# -- bad input ------------------------------------------------------------------------
TR = build_and_hold(3000.0, 500.0, 3.0, 45.0)
STRING = layout(pipe(3000.0))
HOLE = open_hole(3000.0)


@pytest.mark.parametrize("call, words", [
    (lambda: torque_and_drag(TR, STRING, HOLE, "ream"), ["operation='ream'", "trip_in"]),
    (lambda: torque_and_drag(TR, layout(pipe(3100.0)), open_hole(3100.0), "trip_in"),
     ["3100 m long", "trajectory's MD 3000"]),
    (lambda: torque_and_drag(TR, STRING, open_hole(2500.0), "trip_in"),
     ["3000 m long", "hole's MD 2500", "'open hole'"]),
    (lambda: torque_and_drag(TR, layout(pipe(2000.0)), HOLE, "rotate_on_bottom", wob=1e4),
     ["'rotate_on_bottom'", "2000 m", "reach the bottom"]),
    (lambda: torque_and_drag(TR, STRING, HOLE, "trip_out", wob=1e4), ["wob=10000.0",
                                                                     "0 off bottom"]),
    (lambda: torque_and_drag(TR, STRING, HOLE, "rotate_on_bottom", wob=-1.0), ["wob=-1.0"]),
    (lambda: torque_and_drag(TR, STRING, HOLE, "slide", wob=1e4, overpull=5.0),
     ["overpull=5.0"]),
    (lambda: torque_and_drag(TR, STRING, HOLE, "trip_in", element_length=0.0),
     ["element_length=0.0", "> 0"]),
    (lambda: torque_and_drag(TR, STRING, HOLE, "trip_in", rpm=60.0), ["rpm=60.0",
                                                                     "needs block_speed"]),
    (lambda: torque_and_drag(TR, STRING, HOLE, "rotate_off_bottom", rpm=0.0), ["rpm=0"]),
    (lambda: torque_and_drag(TR, STRING, HOLE, "rotate_off_bottom", block_speed=0.1),
     ["block_speed=0.1", "reaming"]),
    (lambda: torque_and_drag(TR, STRING, HOLE, "slide", wob=1e4, rpm=30.0), ["rpm=30.0",
                                                                            "'slide'"]),
    (lambda: torque_and_drag(TR, STRING, open_hole(3000.0, d=0.1), "trip_in"),
     ["diameter 0.1 m", "OD 0.127 m"]),
    (lambda: torque_and_drag(Trajectory.from_survey([100, 3100], [0, 0], [0, 0]), STRING,
                             HOLE, "trip_in"), ["starts at MD 100", "tie-in"]),
    (lambda: drag_chart(TR, STRING, HOLE, [0.2], [0.0, 100.0]), ["depths=", "(0, 3000]"]),
    (lambda: drag_chart(TR, STRING, HOLE, [-0.2]), ["friction_factors=[-0.2]"]),
    (lambda: drag_chart(TR, STRING, HOLE, [0.2], operations=("slide",)),
     ["operation 'slide'"]),
    (lambda: truncate_string(STRING, 4000.0), ["length=4000.0", "3000 m"]),
])
def test_bad_input_is_refused_by_name(call, words):
    with pytest.raises(ParameterError) as err:
        call()
    for w in words:
        assert w in str(err.value), str(err.value)
