"""Synthetic profiles against their closed forms, the survey reader (units, aliases,
errors naming file, line and column, nothing written), and hole sections."""

import math
import os

import numpy as np
import pytest

from bondgraph.exceptions import ParameterError
from bondgraph_components.wells import (HoleSection, HoleSections, SurveyError, Trajectory,
                                        build_and_hold, friction_at, horizontal,
                                        read_survey_csv, s_shape, vertical)

FT = 0.3048


# -- profiles -------------------------------------------------------------------------
def test_vertical_profile():
    tr = vertical(2500.0)
    q = tr.at(np.linspace(0, 2500, 11))
    assert np.allclose(q.position, np.column_stack([np.zeros(11), np.zeros(11),
                                                    np.linspace(0, 2500, 11)]), atol=1e-12)
    assert np.all(q.curvature == 0)


def test_s_shape_end_point_closed_form():
    K, b, I, H, d, F = 500.0, 2.0, 40.0, 800.0, 1.5, 10.0
    tr = s_shape(4000.0, K, b, I, H, d, final_inclination=F, azimuth=90.0)
    Rb, Rd = 30 / math.radians(b), 30 / math.radians(d)
    i, f = math.radians(I), math.radians(F)
    Lb, Ld = i * Rb, (i - f) * Rd
    tail = 4000.0 - K - Lb - H - Ld
    tvd = K + Rb * math.sin(i) + H * math.cos(i) + Rd * (math.sin(i) - math.sin(f)) \
        + tail * math.cos(f)
    dep = Rb * (1 - math.cos(i)) + H * math.sin(i) + Rd * (math.cos(f) - math.cos(i)) \
        + tail * math.sin(f)
    end = tr.positions[-1]
    assert abs(end[2] - tvd) < 1e-8 and abs(end[1] - dep) < 1e-8 and abs(end[0]) < 1e-8
    # The drop section's rate and the final inclination.
    mid_drop = K + Lb + H + Ld / 2
    assert math.isclose(float(tr.at(mid_drop).dogleg_severity), d, rel_tol=1e-12)
    assert math.isclose(float(tr.inclination_at(3990.0)), f, rel_tol=1e-12)


def test_horizontal_reaches_ninety_degrees_at_tvd_kickoff_plus_radius():
    tr = horizontal(3000.0, 1000.0, 6.0, azimuth=45.0, station_spacing=None)
    R = 30 / math.radians(6.0)
    end_build = 1000.0 + R * math.pi / 2
    q = tr.at(end_build)
    assert math.isclose(float(q.inclination), math.pi / 2, rel_tol=1e-14)
    assert abs(q.position[2] - (1000.0 + R)) < 1e-9
    assert abs(np.hypot(q.position[0], q.position[1]) - R) < 1e-9
    assert len(tr) == 4            # 0, kick-off, end of build, TD: the arcs are exact as is


@pytest.mark.parametrize("call, words", [
    (lambda: build_and_hold(1000.0, 900.0, 3.0, 60.0), ["segments end at MD", "md_total=1000.0"]),
    (lambda: build_and_hold(3000.0, 500.0, 0.0, 60.0), ["build_rate=0.0", "> 0"]),
    (lambda: build_and_hold(3000.0, -1.0, 3.0, 60.0), ["kick_off=-1.0", ">= 0"]),
    (lambda: build_and_hold(3000.0, 500.0, 3.0, 0.0), ["inclination=0.0"]),
    (lambda: build_and_hold(3000.0, 500.0, 3.0, math.nan), ["inclination=nan"]),
    (lambda: s_shape(4000.0, 500, 2, 30, 100, 2, final_inclination=35), ["final_inclination=35"]),
    (lambda: horizontal(1500.0, 1000.0, 3.0), ["horizontal", "segments end"]),
    (lambda: vertical(-1.0), ["md_total=-1.0"]),
])
def test_bad_profiles_are_refused_by_name(call, words):
    with pytest.raises(ParameterError) as err:
        call()
    for w in words:
        assert w in str(err.value), str(err.value)


# -- survey files ---------------------------------------------------------------------
STATIONS = [(0, 0, 0), (1500, 0, 0), (2000, 15, 40), (2500, 30, 45), (4000, 32, 50)]


def write(tmp_path, text, name="s.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def rows(stations, delim=", "):
    return "\n".join(delim.join(str(v) for v in row) for row in stations) + "\n"


@pytest.mark.parametrize("header, factor, kw", [
    ("MD (ft), Inc (deg), Azi (deg)", FT, {}),
    ("md [m],INC,AZ", 1.0, {}),
    ("Measured Depth (m), Incl, Azimuth", 1.0, {}),
    ("md_ft, inc_deg, azm", FT, {}),
    ("MD, INC, AZI", FT, {"length_unit": "ft"}),
    ("MD (ft), INC, AZI", FT, {"length_unit": "ft"}),
])
def test_reading_units_and_aliases(tmp_path, header, factor, kw):
    path = write(tmp_path, header + "\n" + rows(STATIONS))
    tr = read_survey_csv(path, **kw)
    md, inc, azi = np.array(STATIONS, dtype=float).T
    ref = Trajectory.from_survey(md * factor, inc, azi)
    assert np.allclose(tr.md, md * factor) and np.allclose(tr.positions, ref.positions)
    assert tr.name == "s"


def test_delimiters_comments_extra_columns_and_bom(tmp_path):
    text = ("\ufeff# exported by a survey tool\n\nStation;MD (m);TVD;Inc;Azi;Tool\n"
            + "".join(f"{k};{r[0]};0;{r[1]};{r[2]};MWD\n" for k, r in enumerate(STATIONS)))
    tr = read_survey_csv(write(tmp_path, text))
    assert np.allclose(tr.stations, np.array(STATIONS, dtype=float))
    text = "MD(m)\tINC\tAZI\n" + rows(STATIONS, "\t")
    assert np.allclose(read_survey_csv(write(tmp_path, text, "t.csv")).md,
                       [r[0] for r in STATIONS])
    text = "MD(m) INC AZI\n" + rows(STATIONS, "   ")
    assert np.allclose(read_survey_csv(write(tmp_path, text, "w.csv")).md,
                       [r[0] for r in STATIONS])


@pytest.mark.parametrize("text, kw, words", [
    ("MD, INC, AZI\n" + rows(STATIONS), {}, ["line 1", "'MD'", "no length unit"]),
    ("MD (yd), INC, AZI\n" + rows(STATIONS), {}, ["line 1", "length unit 'yd'"]),
    ("MD (m), INC (rad), AZI\n" + rows(STATIONS), {}, ["INC (rad)", "'rad'", "degrees"]),
    ("MD (m), INC, AZI\n" + rows(STATIONS), {"length_unit": "ft"}, ["header says 'm'",
                                                                     "length_unit='ft'"]),
    ("MD (m), INC, AZI\n" + rows(STATIONS), {"length_unit": "furlong"}, ["'furlong'"]),
    ("MD (m), AZI\n0, 0\n100, 0\n", {}, ["no inclination column"]),
    ("MD (m), INC, AZI, Az\n0, 0, 0, 0\n", {}, ["'AZI' and 'Az'", "azimuth"]),
    ("MD (m), INC, AZI\n0, 0, 0\n100, x1, 0\n", {}, ["line 3", "column 'INC'", "'x1'",
                                                       "a number"]),
    ("MD (m), INC, AZI\n0, 0, 0\n100, 1\n", {}, ["line 3", "2 field(s)"]),
    ("# c\nMD (ft), INC, AZI\n0, 0, 0\n\n500, 1, 0\n400, 2, 0\n", {},
     ["line 6", "'MD (ft)'", "400.0", "> 500.0", "line 5"]),
    ("MD (m), INC, AZI\n0, 0, 0\n100, 190, 0\n", {}, ["line 3", "'INC'", "190.0",
                                                       "0 <= inclination <= 180"]),
    ("MD (m), INC, AZI\n0, 0, 0\n100, nan, 0\n", {}, ["line 3", "nan", "finite"]),
    ("MD (m), INC, AZI\n0, 0, 0\n", {}, ["1 station", "at least 2"]),
    ("# nothing\n\n", {}, ["no header"]),
])
def test_bad_files_name_file_line_and_column(tmp_path, text, kw, words):
    path = write(tmp_path, text, "bad.csv")
    before = sorted(os.listdir(tmp_path))
    with pytest.raises(SurveyError) as err:
        read_survey_csv(path, **kw)
    msg = str(err.value)
    assert msg.startswith("bad.csv"), msg
    for w in words:
        assert w in msg, msg
    assert sorted(os.listdir(tmp_path)) == before      # nothing written


# -- hole sections --------------------------------------------------------------------
HOLE = [HoleSection("13 3/8 in casing", 1500.0, 0.3155, 0.2, cased=True),
        HoleSection("12 1/4 in open hole", 4000.0, 0.3112, 0.35)]


def test_friction_and_diameter_lookup_vectorised():
    md = np.array([0.0, 10.0, 1500.0, 1500.0 + 1e-9, 4000.0])
    assert np.allclose(friction_at(HOLE, md), [0.2, 0.2, 0.2, 0.35, 0.35])
    hs = HoleSections(HOLE)
    assert np.allclose(hs.diameter_at(md[:, None] * np.ones(2)),
                       np.where(md[:, None] <= 1500, 0.3155, 0.3112) * np.ones(2))
    assert hs.bottom == 4000.0 and len(hs) == 2 and hs[1].name.startswith("12")
    assert np.allclose(hs.with_friction(0.1).frictions, 0.1)
    assert np.allclose(hs.with_friction([0.15, 0.4]).frictions, [0.15, 0.4])
    with pytest.raises(ParameterError, match="md=4001.0 m; expected 0 <= md <= 4000"):
        hs.friction_at(4001.0)
    with pytest.raises(ParameterError, match="3 friction factors; expected 1 or 2"):
        hs.with_friction([0.1, 0.2, 0.3])


@pytest.mark.parametrize("kw, words", [
    (dict(name="", bottom_md=10, diameter=0.2, friction=0.2), ["name=''"]),
    (dict(name="a", bottom_md=-10, diameter=0.2, friction=0.2), ["'a'", "bottom_md=-10", "> 0"]),
    (dict(name="a", bottom_md=10, diameter=0.0, friction=0.2), ["diameter=0.0"]),
    (dict(name="a", bottom_md=10, diameter=0.2, friction=-0.1), ["friction=-0.1", ">= 0"]),
    (dict(name="a", bottom_md=math.nan, diameter=0.2, friction=0.2), ["bottom_md=nan"]),
    (dict(name="a", bottom_md=10, diameter=0.2, friction=True), ["friction=True"]),
    (dict(name="a", bottom_md=10, diameter=0.2, friction=0.2, cased="yes"), ["cased='yes'"]),
])
def test_bad_hole_sections_name_the_field(kw, words):
    with pytest.raises(ParameterError) as err:
        HoleSection(**kw)
    for w in words:
        assert w in str(err.value), str(err.value)


def test_hole_sections_must_go_down():
    with pytest.raises(ParameterError, match=r"hole section 1 'b': bottom_md=900.0 m; expected "
                                             r"> 1000.0 m, the bottom of 'a'"):
        HoleSections([HoleSection("a", 1000, 0.3, 0.2), HoleSection("b", 900, 0.25, 0.3)])
    with pytest.raises(ParameterError, match="none given"):
        HoleSections([])
    with pytest.raises(ParameterError, match="item 0"):
        HoleSections([(1000, 0.3, 0.2)])
