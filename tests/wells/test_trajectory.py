"""Minimum-curvature trajectory: against wellpathpy and welleng, against circular
arcs written here (planar and tilted in 3-D), the parallel-transport frame, and
bad surveys refused by name."""

import math

import numpy as np
import pytest

from bondgraph.exceptions import ParameterError
from bondgraph_components.wells import SurveyError, Trajectory

# A deviated 3-D survey: vertical start, kick-off, build and turn across north
# (350 -> 20 deg), a drop and a short near-vertical stretch at the start.
MD = np.array([0, 300, 600, 750, 900, 1050, 1200, 1500, 1800, 2100, 2400, 2700, 3000.0])
INC = np.array([0, 0, 0.5, 6, 14, 22, 30, 38, 45, 45, 40, 30, 28.0])
AZI = np.array([0, 0, 120, 350, 355, 2, 10, 20, 25, 25, 30, 40, 41.0])


def reference_positions_wellpathpy(md, inc, azi):
    import wellpathpy as wp
    pos = wp.deviation(md=md, inc=inc, azi=azi).minimum_curvature()
    return np.column_stack([pos.northing, pos.easting, pos.depth])


def test_stations_agree_with_wellpathpy_and_welleng():
    import warnings

    from welleng.survey import Survey
    tr = Trajectory.from_survey(MD, INC, AZI)
    ref = reference_positions_wellpathpy(MD, INC, AZI)
    assert np.abs(tr.positions - ref).max() < 1e-6
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")         # welleng's grid-convergence note
        s = Survey(md=MD, inc=INC, azi=AZI)
    ref2 = np.column_stack([s.n, s.e, s.tvd])
    assert np.abs(tr.positions - ref2).max() < 1e-6
    # And the interpolation passes through the stations.
    p = tr.at(MD)
    assert np.abs(p.position - tr.positions).max() < 1e-9
    assert np.abs(p.inclination - np.radians(INC)).max() < 1e-12
    # The dogleg severity of each interval against wellpathpy's (deg/30 m).
    from wellpathpy.mincurve import minimum_curvature
    dls = minimum_curvature(MD, INC, AZI, course_length=30)[3]
    assert np.allclose(tr.at(MD[:-1]).dogleg_severity, dls[1:], atol=1e-6)


def test_classical_component_formulas():
    # The classical component form: cos beta and the ratio factor, station by station.
    tr = Trajectory.from_survey(MD, INC, AZI)
    i, a = np.radians(INC), np.radians(AZI)
    cb = np.cos(i[1:] - i[:-1]) - np.sin(i[:-1]) * np.sin(i[1:]) * (1 - np.cos(a[1:] - a[:-1]))
    beta = np.arccos(np.clip(cb, -1, 1))
    assert np.allclose(tr.dogleg, beta, atol=1e-7)
    rf = np.where(beta > 1e-12, 2 / np.maximum(beta, 1e-300) * np.tan(beta / 2), 1.0)
    dmd = np.diff(MD)
    dn = dmd / 2 * (np.sin(i[:-1]) * np.cos(a[:-1]) + np.sin(i[1:]) * np.cos(a[1:])) * rf
    dtvd = dmd / 2 * (np.cos(i[:-1]) + np.cos(i[1:])) * rf
    assert np.allclose(np.diff(tr.positions[:, 0]), dn, atol=1e-9)
    assert np.allclose(np.diff(tr.positions[:, 2]), dtvd, atol=1e-9)


def circle(center, u, v, radius, phi):
    """Points and unit tangents of the circle c + R (cos phi u + sin phi v)."""
    phi = np.asarray(phi)[:, None]
    p = center + radius * (np.cos(phi) * u + np.sin(phi) * v)
    t = -np.sin(phi) * u + np.cos(phi) * v
    return p, t


def angles(t):
    inc = np.degrees(np.arccos(np.clip(t[:, 2], -1, 1)))
    azi = np.degrees(np.arctan2(t[:, 1], t[:, 0]))
    return inc, azi


def tilted_arc():
    rng = np.random.default_rng(7)
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    v = np.cross(u, rng.normal(size=3))
    v /= np.linalg.norm(v)
    radius = 400.0
    phi0, phi1 = 0.3, 1.5                      # a 69 deg arc
    return u, v, radius, phi0, phi1


def test_interpolation_is_exact_on_a_tilted_circular_arc():
    u, v, radius, phi0, phi1 = tilted_arc()
    _, t = circle(np.zeros(3), u, v, radius, [phi0, phi1])
    inc, azi = angles(t)
    arc = radius * abs(phi1 - phi0)
    tr = Trajectory.from_survey([100.0, 100.0 + arc], inc, azi)
    phis = np.linspace(phi0, phi1, 41)
    p, tt = circle(np.zeros(3), u, v, radius, phis)
    p0, _ = circle(np.zeros(3), u, v, radius, [phi0])
    q = tr.at(100.0 + radius * np.abs(phis - phi0))
    assert np.abs(q.position - (p - p0)).max() < 1e-9 * radius
    assert np.abs(q.tangent - tt).max() < 1e-12
    assert np.allclose(q.curvature, 1 / radius, rtol=1e-12)
    # Parallel transport along a planar curve keeps the frame's angle to the plane.
    w = np.cross(u, v)
    assert np.ptp(q.normal @ w) < 1e-12 and np.ptp(q.binormal @ w) < 1e-12


def test_build_section_against_the_closed_form():
    from bondgraph_components.wells import build_and_hold
    K, rate, I, A = 600.0, 3.0, 60.0, 30.0
    for spacing in (None, 30.0, 7.0):
        tr = build_and_hold(3000.0, K, rate, I, A, station_spacing=spacing)
        kappa = math.radians(rate) / 30.0
        R = 1 / kappa
        Lb = math.radians(I) / kappa
        md = np.linspace(0, 3000, 3001)
        theta = np.clip(kappa * (md - K), 0, math.radians(I))
        inbuild = (md > K) & (md < K + Lb)
        tvd = np.where(md <= K, md, K + R * np.sin(theta))
        dep = np.where(md <= K, 0, R * (1 - np.cos(theta)))
        hold = md >= K + Lb
        tvd = np.where(hold, K + R * math.sin(math.radians(I))
                       + (md - K - Lb) * math.cos(math.radians(I)), tvd)
        dep = np.where(hold, R * (1 - math.cos(math.radians(I)))
                       + (md - K - Lb) * math.sin(math.radians(I)), dep)
        q = tr.at(md)
        assert np.abs(q.position[:, 2] - tvd).max() < 1e-8
        assert np.abs(q.position[:, 0] - dep * math.cos(math.radians(A))).max() < 1e-8
        assert np.abs(q.position[:, 1] - dep * math.sin(math.radians(A))).max() < 1e-8
        assert np.abs(q.inclination - theta).max() < 1e-12
        assert np.allclose(q.dogleg_severity[inbuild], rate, rtol=1e-12)
        assert np.all(q.dogleg_severity[hold[:-1].nonzero()[0]] < 1e-9)
        # A planar well's parallel-transport normal is its high side, dt/dI.
        th = q.inclination
        a = math.radians(A)
        high = np.column_stack([np.cos(th) * math.cos(a), np.cos(th) * math.sin(a), -np.sin(th)])
        assert np.abs(q.normal - high).max() < 1e-12
    assert np.allclose(tr.curvature_at([K - 1, K + 1]), [0, kappa])
    assert np.allclose(tr.inclination_at(K + 0.5 * Lb), 0.5 * math.radians(I))


def test_frame_is_transported_without_twist_and_continuous():
    tr = Trajectory.from_survey(MD, INC, AZI)
    # Vertical start at azimuth 0: the documented initial frame is north, east.
    q0 = tr.at(0.0)
    assert np.allclose(q0.normal, [1, 0, 0]) and np.allclose(q0.binormal, [0, 1, 0])
    x = np.linspace(1, 2999, 997)
    x = x[np.min(np.abs(x[:, None] - MD[None]), axis=1) > 2.0]   # inside arcs
    h = 1e-3
    qm, qp, q = tr.at(x - h), tr.at(x + h), tr.at(x)
    dn = (qp.normal - qm.normal) / (2 * h)
    # dN/ds = -kappa (t . N-dot) t only: no component along B (no twist).
    twist = np.abs(np.einsum("ij,ij->i", dn, q.binormal))
    assert twist.max() < 1e-9
    assert np.abs(np.einsum("ij,ij->i", q.normal, q.tangent)).max() < 1e-14
    assert np.allclose(np.cross(q.tangent, q.normal), q.binormal, atol=1e-14)
    # Continuous across the stations, where the arcs join.
    a, b = tr.at(MD[1:-1] - 1e-7), tr.at(MD[1:-1] + 1e-7)
    assert np.abs(a.normal - b.normal).max() < 1e-7
    assert np.abs(a.position - b.position).max() < 1e-6


def test_vectorised_shapes_and_scalars():
    tr = Trajectory.from_stations(list(zip(MD, INC, AZI)))
    q = tr.at(np.array([[100.0, 1000.0], [2000.0, 2500.0]]))
    assert q.position.shape == (2, 2, 3) and q.inclination.shape == (2, 2)
    s = tr.at(1234.5)
    assert s.position.shape == (3,) and s.inclination.shape == ()
    assert tr.md_total == 3000.0 and len(tr) == len(MD)
    assert np.allclose(tr.stations[:, 1], INC)


def test_vertical_path_reports_the_given_azimuth_and_wraps():
    tr = Trajectory.from_survey([0, 100, 200], [0, 0, 0], [45, 45, 45])
    assert np.allclose(tr.at([0, 50, 200]).azimuth, math.radians(45))
    tr = Trajectory.from_survey([0, 100, 200], [10, 10, 10], [-30, 370, 730])
    assert np.allclose(np.degrees(tr.azimuth), [330, 10, 10])
    assert np.allclose(np.degrees(tr.at(150.0).azimuth), 10)


@pytest.mark.parametrize("md, inc, azi, words", [
    ([0, 100, 100], [0, 1, 2], [0, 0, 0], ["station 2", "md=100.0", "strictly increasing"]),
    ([0, 100, 90], [0, 1, 2], [0, 0, 0], ["station 2", "md=90.0", "> 100.0"]),
    ([0, 100, 200], [0, 181, 2], [0, 0, 0], ["station 1", "inclination=181.0", "180"]),
    ([0, 100, 200], [0, -1, 2], [0, 0, 0], ["station 1", "inclination=-1.0"]),
    ([0, 100, 200], [0, np.nan, 2], [0, 0, 0], ["station 1", "inclination=nan", "finite"]),
    ([0, np.inf, 200], [0, 1, 2], [0, 0, 0], ["station 1", "md=inf", "finite"]),
    ([0, 100, 200], [0, 1, 2], [0, np.nan, 0], ["station 1", "azimuth=nan", "finite"]),
    ([0], [0], [0], ["1 station", "at least 2"]),
    ([0, 100], [0, 1, 2], [0, 0, 0], ["2 MD", "3 inclination"]),
    ([-5, 100], [0, 1], [0, 0], ["station 0", "md=-5.0", ">= 0"]),
    ([0, 100], [0, 180], [0, 0], ["stations 0 and 1", "dogleg"]),
])
def test_bad_surveys_are_refused_by_name(md, inc, azi, words):
    with pytest.raises(SurveyError) as err:
        Trajectory.from_survey(md, inc, azi, name="w1")
    assert isinstance(err.value, ParameterError)
    for w in words:
        assert w in str(err.value), str(err.value)


def test_bad_rows_and_queries():
    with pytest.raises(SurveyError, match=r"station 1: row=\(100, 1\)"):
        Trajectory.from_stations([(0, 0, 0), (100, 1)])
    tr = Trajectory.from_survey(MD, INC, AZI)
    with pytest.raises(ParameterError, match=r"md=3001.0 m; expected 0 <= md <= 3000"):
        tr.at([10.0, 3001.0])
    with pytest.raises(ParameterError, match="md=nan"):
        tr.inclination_at(np.nan)
