"""Buckling in the inclined hole: the published constants, the vertical floor, and
the flagged ranges of a drilling state against an independent evaluation of the
compression and the critical loads along the well."""

import math

import numpy as np
import pytest

from bondgraph.exceptions import ParameterError
from bondgraph_components.drillstring.layout import Mud, StringLayout
from bondgraph_components.drillstring.section import PipeSection
from bondgraph_components.wells import HoleSection, Trajectory, build_and_hold, horizontal
from bondgraph_components.wells.buckling import (buckling_check, critical_loads,
                                                 helical_critical_load,
                                                 sinusoidal_critical_load,
                                                 vertical_critical_loads)
from bondgraph_components.wells.torque_drag import torque_and_drag

IN = 0.0254


def pipe(L, od=5.0, idia=4.276, name="dp"):
    return PipeSection(L=L, OD=od * IN, ID=idia * IN, rho=7850.0, cross_section="tube",
                       name=name)


def test_published_constants_and_the_vertical_floor():
    dp = pipe(100.0)
    ei, w, r = dp.EI, 250.0, (8.5 * IN - dp.OD) / 2
    i = math.radians(60)
    fs = float(sinusoidal_critical_load(ei, w, i, r))
    assert math.isclose(fs, 2 * math.sqrt(ei * w * math.sin(i) / r), rel_tol=1e-15)
    # 5 in x 4.276 in pipe: EI = 1.19e6 N m^2, r = 0.0445 m -> F_s = 152 kN at 60 deg.
    assert 150e3 < fs < 155e3
    assert math.isclose(float(helical_critical_load(ei, w, i, r, "chen")), math.sqrt(2) * fs,
                        rel_tol=1e-15)
    assert math.isclose(float(helical_critical_load(ei, w, i, r, "wu")),
                        (2 * math.sqrt(2) - 1) * fs, rel_tol=1e-15)
    vs, vh = vertical_critical_loads(ei, w)
    assert math.isclose(float(vs), 2.55 * (ei * w * w) ** (1 / 3), rel_tol=1e-14)
    assert math.isclose(float(vh), 5.55 * (ei * w * w) ** (1 / 3), rel_tol=1e-14)
    # The floor: vertical at 0 deg, Dawson-Paslay above the angle where they meet.
    s, h = critical_loads(ei, w, np.radians([0.0, 0.5, 30.0, 90.0]), r)
    assert math.isclose(s[0], vs, rel_tol=1e-14) and math.isclose(h[0], vh, rel_tol=1e-14)
    cross = math.asin(min(1.0, (float(vs) / 2) ** 2 * r / (ei * w)))
    assert math.degrees(cross) < 30
    assert math.isclose(s[2], float(sinusoidal_critical_load(ei, w, math.radians(30), r)),
                        rel_tol=1e-15)
    with pytest.raises(ParameterError, match="helical model='euler'"):
        helical_critical_load(ei, w, i, r, "euler")


def drilling_horizontal(wob, shoe=None):
    tr = horizontal(3500.0, 1500.0, 6.0)
    s = StringLayout((pipe(3300.0), pipe(200.0, od=6.5, idia=2.8125, name="collars")),
                     mud=Mud(density=1200.0))
    if shoe is None:
        hole = [HoleSection("open", 3500.0, 8.5 * IN, 0.3)]
    else:
        hole = [HoleSection("casing", shoe, 8.68 * IN, 0.2, cased=True),
                HoleSection("open", 3500.0, 8.5 * IN, 0.3)]
    return tr, s, hole, torque_and_drag(tr, s, hole, "rotate_on_bottom", wob=wob,
                                        bit_torque=5e3)


def independent_state(tr, s, wob, md_mid, hole_d=8.5 * IN):
    """Per element: 0, 1 (sinusoidal) or 2 (helical), from the closed-form compression
    of a rotating string (C = WOB - sum of w Delta TVD below) and the critical loads."""
    w = s.buoyed_weight_per_length
    top_dc = s.depths[1]

    def tvd(md):
        return tr.position_at(md)[..., 2]
    C = np.where(md_mid >= top_dc, wob - w[1] * (tvd(s.L) - tvd(md_mid)),
                 wob - w[1] * (tvd(s.L) - tvd(top_dc)) - w[0] * (tvd(top_dc) - tvd(md_mid)))
    k = (md_mid >= top_dc).astype(int)
    ei = np.array([sec.EI for sec in s.sections])[k]
    r = (hole_d - np.array([sec.OD for sec in s.sections])[k]) / 2
    sin_i = np.sin(tr.inclination_at(md_mid))
    cube = np.cbrt(ei * w[k] ** 2)
    fs = np.maximum(2 * np.sqrt(ei * w[k] * sin_i / r), 2.55 * cube)
    fh = np.maximum(2 * (2 * math.sqrt(2) - 1) * np.sqrt(ei * w[k] * sin_i / r), 5.55 * cube)
    state = np.where(C > fh, 2, np.where(C > fs, 1, 0))
    near = (np.abs(C - fs) < 1e-6 * fs) | (np.abs(C - fh) < 1e-6 * fh)
    return state, near, C


@pytest.mark.parametrize("wob", [150e3, 400e3])
def test_flagged_ranges_of_a_horizontal_well_drilling(wob):
    tr, s, hole, res = drilling_horizontal(wob)
    rep = buckling_check(res)
    state, near, C = independent_state(tr, s, wob, res.md_mid)
    assert np.abs(rep.compression - C).max() < 1e-6 * wob
    assert np.array_equal(rep.state[~near], state[~near])
    # The ranges cover the flagged elements exactly, one state and section each.
    flagged = np.zeros(len(state), bool)
    for iv in rep.intervals:
        inside = (res.md_mid > iv.top_md) & (res.md_mid < iv.bottom_md)
        assert np.all(rep.state[inside] == ("none", "sinusoidal", "helical").index(iv.state))
        assert iv.max_compression == pytest.approx(rep.compression[inside].max())
        flagged |= inside
    assert np.array_equal(flagged, rep.state > 0)
    # The stiff collars do not buckle. Near the neutral point, in the vertical hole, the
    # pipe is flagged under the floor's loads; in the lateral (F_s = 154 kN for this
    # pipe, F_h = 282 kN) 150 kN is stable and 400 kN helical.
    assert not [iv for iv in rep.intervals if iv.string_section == "collars"]
    assert rep.buckled and rep.intervals[0].top_md < 1500.0
    lateral = rep.state[(res.md_mid > 2000.0) & (res.md_mid < 3300.0)]
    assert np.all(lateral == (0 if wob == 150e3 else 2))


def test_ranges_split_at_the_casing_shoe():
    rep = buckling_check(drilling_horizontal(200e3, shoe=2600.0)[3])
    above = [iv for iv in rep.intervals if iv.hole_section == "casing"]
    below = [iv for iv in rep.intervals if iv.hole_section == "open"]
    assert above[-1].bottom_md == 2600.0 and below[0].top_md == 2600.0
    assert above[-1].state == below[0].state == "sinusoidal"


def test_no_flags_in_tension():
    tr = build_and_hold(3000.0, 500.0, 3.0, 40.0)
    s = StringLayout((pipe(3000.0),), mud=Mud(density=1200.0))
    res = torque_and_drag(tr, s, [HoleSection("open", 3000.0, 8.5 * IN, 0.3)], "trip_out")
    rep = buckling_check(res)
    assert not rep.buckled and rep.intervals == () and np.all(rep.compression <= 1e-9)


def test_contact_support_in_a_build_is_the_curved_hole_onset():
    """In a build under compression the side force is w sin I + F kappa, so flagging
    F > 2 sqrt(EI n / r) is flagging F above
    F_c = (2 EI kappa / r) (1 + sqrt(1 + r w sin I / (EI kappa^2)))."""
    R = 30 / math.radians(4.0)
    arc = R * math.pi / 2
    tr = Trajectory.from_survey([0, arc], [0, 90], [0, 0])
    dp = pipe(arc)
    s = StringLayout((dp,), mud=Mud(density=1200.0))
    hole = [HoleSection("open", arc, 8.5 * IN, 0.3)]
    res = torque_and_drag(tr, s, hole, "rotate_on_bottom", wob=250e3, bit_torque=1e3)
    contact = buckling_check(res, support="contact")
    gravity = buckling_check(res)
    r = (8.5 * IN - dp.OD) / 2
    kappa, w = 1 / R, float(s.buoyed_weight_per_length[0])
    inc = res.inclination
    fc = 2 * dp.EI * kappa / r * (1 + np.sqrt(1 + r * w * np.sin(inc) / (dp.EI * kappa ** 2)))
    fc = np.maximum(fc, 2.55 * (dp.EI * w * w) ** (1 / 3))
    C = contact.compression
    clear = np.abs(C - fc) > 1e-6 * fc          # not on the threshold itself
    assert np.all((contact.state[clear] > 0) == (C[clear] > fc[clear]))
    assert np.all(contact.sinusoidal[C > 0] >= gravity.sinusoidal[C > 0])
    assert gravity.buckled and (contact.state > 0).sum() < (gravity.state > 0).sum()


def test_bad_options():
    res = drilling_horizontal(50e3)[3]
    with pytest.raises(ParameterError, match="support='wall'"):
        buckling_check(res, support="wall")
    with pytest.raises(ParameterError, match="expected a TorqueDragResult"):
        buckling_check(None)
