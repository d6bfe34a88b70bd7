"""The well file: field units against hand conversions, every malformed field
refused by its path and line, the vertical example equal to the drilling case's
defaults, the deviated examples, and `bondgraph run drilling --well`."""

import json
import math
import os
import re

import numpy as np
import pytest

from bondgraph.exceptions import BondGraphError, ParameterError
from bondgraph_components.wells.units import UnitProblem, to_internal
from bondgraph_components.wells.wellfile import Well, WellFileError, read_well

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WELLS = os.path.join(ROOT, "examples", "wells")
VERTICAL = os.path.join(WELLS, "vertical.yaml")
DEVIATED = os.path.join(WELLS, "deviated.yaml")

# Exact definitions (NIST SP 811): the hand values the registry must reproduce.
IN, FT, LB, GAL, G0 = 0.0254, 0.3048, 0.45359237, 3.785411784e-3, 9.80665
LBF = LB * G0


@pytest.mark.parametrize("text, kind, expected", [
    ("12.25 in", "length", 12.25 * IN),
    ("12 1/4 in", "length", 12.25 * IN),          # pint alone reads 12 * 1 / 4 in
    ("8 1/2 in", "length", 0.2159),
    ("2 13/16 in", "length", (2 + 13 / 16) * IN),
    ("3/4 in", "length", 0.75 * IN),
    ("5000 ft", "length", 1524.0),
    ("19.5 lb/ft", "linear_weight", 29.0192),       # the brief's 29.02 kg/m
    ("286 N/m", "linear_weight", 286 / G0),
    ("10 ppg", "density", 1198.264),                # 10 lb / US gal
    ("1.2 sg", "density", 1200.0),
    ("1 klbf", "force", 4448.2216),
    ("25 klbf", "force", 25e3 * LBF),
    ("100 kN", "force", 1e5),
    ("15000 ft*lbf", "torque", 15000 * FT * LBF),
    ("120 rpm", "rotary_speed", 120.0),
    ("12.566370614359172 rad/s", "rotary_speed", 120.0),
    ("3 deg/30 m", "build_rate", 3.0),               # pint alone reads (3 deg / 30) m
    ("3 deg/100 ft", "build_rate", 3.0 * 30 / (100 * FT)),
    ("60 deg", "angle", 60.0),
    ("20 m/h", "speed", 20 / 3600),
    ("60 ft/h", "speed", 60 * FT / 3600),
    ("200 GPa", "modulus", 200e9),
    ("2 min", "time", 120.0),
    ("1e3", "length", 1000.0),                      # YAML 1.1 leaves "1e3" a string
    (2620, "length", 2620.0),                       # plain numbers: the field's unit
    (0.3, "dimensionless", 0.3),
])
def test_field_units_are_converted_to_si(text, kind, expected):
    assert to_internal(text, kind) == pytest.approx(expected, rel=2e-6)


def test_the_brief_hand_values_to_their_printed_digits():
    assert round(to_internal("19.5 lb/ft", "linear_weight"), 2) == 29.02
    assert round(to_internal("10 ppg", "density"), 1) == 1198.3
    assert round(to_internal("1 klbf", "force"), 2) == 4448.22


@pytest.mark.parametrize("value, kind, match", [
    ("25 klbf", "length", r"'25 klbf' is a force; expected a length"),
    ("12 in", "force", r"is a length; expected a force"),
    ("5000 ftt", "length", r"unknown unit 'ftt' \(did you mean 'ft'\?\)"),
    ("1 Hz", "rotary_speed", r"ambiguous as a rotary speed"),
    ("3 deg", "build_rate", r"is an angle; expected a build rate"),
    ("12 25 in", "length", r"a number inside the unit"),
    ("nan", "length", r"not a finite number"),
    (float("nan"), "force", r"not a finite number"),
    (float("inf"), "force", r"not a finite number"),
    (True, "length", r"not a number"),
    ("0.3 m", "dimensionless", r"has a unit"),
])
def test_a_value_of_the_wrong_kind_is_refused_by_what_it_is(value, kind, match):
    with pytest.raises(UnitProblem, match=match):
        to_internal(value, kind)


# -- malformed files ----------------------------------------------------------------
def _edited(tmp_path, old, new, count=1):
    text = open(VERTICAL).read()
    assert old in text, old
    edited = text.replace(old, new, count)
    path = tmp_path / "well.yaml"
    path.write_text(edited)
    return path, edited


def _line_of(text, needle):
    return next(i + 1 for i, line in enumerate(text.splitlines()) if needle in line)


STATIONS = "  stations:\n    - [0 m, 0, 0]\n    - [1000 m, 0, 0]\n    - {}\n    - [2620 m, 0, 0]"


@pytest.mark.parametrize("old, new, field, at, match", [
    ("string:", "strng:", "strng", "strng:", r"unknown key 'strng' \(did you mean 'string'"),
    ("    od: 8 in\n", "    odd: 8 in\n", "string[0].odd", "odd: 8 in",
     r"did you mean 'od'"),
    ("od: 8 in", "od: 25 klbf", "string[0].od", "25 klbf",
     r"'25 klbf' is a force; expected a length"),
    ("length: 144 m", "length: -144 m", "string[4].length", "-144 m", r"is negative"),
    ("length: 140 m", "length: 140 meterz", "string[5].length", "meterz",
     r"unknown unit 'meterz'"),
    ("id: 3 in", "id: .nan", "string[5].id", ".nan", r"not a finite number"),
    ("length: 2300 m", "length: 2310 m", "string", "string:",
     r"2630.00 m long and the hole's measured depth is 2620.00 m \(\+10.00 m\); "
     r"expected the bit on bottom"),
    ("length: 2300 m", "length: 2290 m", "string", "string:", r"\(-10.00 m\)"),
    ("bottom: 2620 m", "bottom: 2600 m", "hole[1].bottom", "2600 m",
     r"expected the hole sections to end at the trajectory's MD"),
    ("  mass: 500 kg", "  mass: 500 kg\n  mass: 400 kg", "bit.mass", "400 kg",
     r"given twice"),
    ("type: heavy_weight", "type: heavyweight", "string[5].type", "heavyweight",
     r"did you mean 'heavy_weight'"),
    ("    length: 144 m", "    length: 144 m\n    weight: 19.5 lb/ft", "string[4].weight",
     "19.5 lb/ft", r"0.13 times the steel body's own 223.11 kg/m"),
    ("gauge: 12 1/8 in        # 1/8 in under gauge", "gauge: 12 in", "string[3].gauge",
     "gauge: 12 1/8 in", r"another gauge than the first"),
    ("diameter: 12 1/4 in", "diameter: 13 in", "bit.diameter", "13 in",
     r"larger than the bottom hole's diameter"),
    ("law: velocity_weakening", "law: pdc", "bit_law.law", "pdc",
     r"expected one of velocity_weakening, rgd"),
    ("rpm: 60 rpm", "rpm: 1 Hz", "operating.rpm", "1 Hz", r"ambiguous as a rotary speed"),
    ("wob: 97347 N", "wob: 97347 m", "operating.wob", "97347 m",
     r"is a length; expected a force"),
    ("  profile: vertical\n  md: 2620 m", STATIONS.format("[900 m, 0, 0]"),
     "trajectory.stations[2]", "[900 m", r"station 2: md=900.0; expected > 1000.0 m"),
    ("  profile: vertical\n  md: 2620 m", STATIONS.format("[1500 m, 190 deg, 0]"),
     "trajectory.stations[2]", "190 deg", r"inclination=190.0; expected 0 <= inclination"),
    ("  profile: vertical\n  md: 2620 m", STATIONS.format("[1500 m, .nan, 0]"),
     "trajectory.stations[2][1]", ".nan", r"not a finite number"),
    ("  profile: vertical", "  profile: build_and_hold\n  kick_off: 500 m\n"
     "  build_rate: 0 deg/30 m\n  inclination: 30 deg", "trajectory.build_rate",
     "0 deg/30 m", r"build_rate=0.0; expected a finite number > 0"),
    ("  profile: vertical", "  profile: vertikal", "trajectory.profile", "vertikal",
     r"did you mean 'vertical'"),
])
def test_a_malformed_field_is_refused_with_its_path_and_line(tmp_path, old, new, field, at,
                                                             match):
    path, text = _edited(tmp_path, old, new)
    with pytest.raises(WellFileError, match=match) as info:
        read_well(path)
    err = info.value
    assert isinstance(err, ParameterError) and isinstance(err, BondGraphError)
    assert (err.field, err.line, err.source) == (field, _line_of(text, at), str(path))
    assert str(err).startswith(f"{path}:{err.line}: {field}: ")


def test_invalid_yaml_is_refused_with_its_line(tmp_path):
    path, text = _edited(tmp_path, "  mass: 500 kg", "  mass: [500 kg")
    with pytest.raises(WellFileError, match=r"not valid YAML") as info:
        read_well(path)
    assert info.value.line == _line_of(text, "[500 kg") + 1     # where the parser stopped


def test_a_schedule_with_time_going_back_is_refused_at_its_row(tmp_path):
    path, text = _edited(tmp_path, "operating:", "schedule:\n  - {t: 0 s, rpm: 0, wob: 0}\n"
                         "  - {t: 10 s, rpm: 60 rpm, wob: 0}\n"
                         "  - {t: 5 s, rpm: 60 rpm, wob: 97 kN}\noperating:")
    with pytest.raises(WellFileError, match=r"t = 5 s after t = 10 s") as info:
        read_well(path)
    assert (info.value.field, info.value.line) == ("schedule[2].t", _line_of(text, "t: 5 s"))


def test_drilling_extras_are_checked_by_the_case_at_their_line(tmp_path):
    from bondgraph_models import drilling
    path, text = _edited(tmp_path, "operating:", "drilling:\n  n_xx: 3\noperating:")
    with pytest.raises(WellFileError, match=r"unknown option\(s\) \['n_xx'\].*did you mean "
                                            r"'n_x'") as info:
        drilling.well_options(path)
    assert (info.value.field, info.value.line) == ("drilling.n_xx", _line_of(text, "n_xx"))
    path, text = _edited(tmp_path, "operating:", "drilling:\n  rpm: 3\noperating:")
    with pytest.raises(WellFileError, match=r"'rpm' is set by the well's operating.rpm"):
        read_well(path)


def test_a_dict_without_a_file_names_the_field():
    import yaml
    data = yaml.safe_load(open(VERTICAL))
    data["string"][2]["od"] = "8 inx"
    with pytest.raises(WellFileError, match=r"^string\[2\].od: '8 inx': unknown unit 'inx' "
                                            r"\(did you mean 'in'\?\)"):
        Well.from_dict(data)


# -- the examples -------------------------------------------------------------------
def _defaults():
    from bondgraph_models.drilling.options import _options, layout_for
    o = _options({})
    return o, layout_for(o)


def test_the_vertical_file_is_the_default_well():
    """Its options give the defaults' layout (section by section, weights and
    rigidities), mud, hole, bit, stations, weight on bit and speed."""
    from bondgraph_components.bit_laws import VELOCITY_WEAKENING
    from bondgraph_models.drilling.options import _options, _stations, bit_radius, layout_for
    o0, lay0 = _defaults()
    w = read_well(VERTICAL)
    o1 = _options(w.options())
    for lay1 in (layout_for(o1), w.layout()):
        assert [s.name for s in lay1.sections] == [s.name for s in lay0.sections]
        for attr in ("mu", "mu_lateral", "polar", "EI", "EA", "GI_p",
                     "buoyed_weight_per_length", "depths"):
            np.testing.assert_allclose(getattr(lay1, attr), getattr(lay0, attr), rtol=1e-9)
        for attr in ("buoyed_weight", "weight", "bha_mass", "bha_inertia", "bha_buoyed_weight",
                     "L"):
            assert getattr(lay1, attr) == pytest.approx(getattr(lay0, attr), rel=1e-9), attr
        assert lay1.mud.density == lay0.mud.density
        assert lay1.mud.hole_diameter == pytest.approx(lay0.mud.hole_diameter, rel=1e-12)
    for name in ("hole_diameter", "mud_density", "wob", "rpm", "contact_friction",
                 "stabiliser_clearance", "bha_mass", "bha_inertia"):
        assert o1[name] == pytest.approx(o0[name], rel=1e-9), name
    assert o1["stabilisers"] == o0["stabilisers"] == (18.0, 36.0)
    assert (o1["bit"], o1["controller"]) == (o0["bit"], o0["controller"])
    assert bit_radius(o1) == pytest.approx(bit_radius(o0), rel=1e-12)
    for name in ("mu_static", "mu_coulomb", "gamma"):
        assert o1[name] == VELOCITY_WEAKENING[name]
    # The contact stations: depths, clearances and radii of the bit, the
    # stabilisers and the pipe body.
    for a, b in zip(_stations(o1, layout_for(o1)), _stations(o0, lay0)):
        np.testing.assert_allclose(a, b, rtol=1e-9)


def test_the_deviated_file_converts_its_field_units():
    """Every number of deviated.yaml from its field value by hand (NIST factors)."""
    w = read_well(DEVIATED)
    o = w.options()
    assert o["mud_density"] == pytest.approx(11 * LB / GAL, rel=1e-12)
    assert o["wob"] == pytest.approx(15e3 * LBF, rel=1e-12)
    assert (o["hole_diameter"], o["bit_diameter"]) == (pytest.approx(0.2159),) * 2
    assert o["contact_friction"] == 0.3 and o["bit"] == "rgd" and o["rpm"] == 120.0
    assert o["stabiliser_clearance"] == pytest.approx((8.5 - 8.375) / 2 * IN, rel=1e-12)
    # Stabiliser centres: above 30 ft of MWD, then 5 ft + 31 ft + half a 5 ft body.
    np.testing.assert_allclose(w.stabilisers, [32.5 * FT, 68.5 * FT], rtol=1e-12)
    lay = w.layout()
    by_name = {s.name: s for s in lay.sections}
    dp, hw = by_name["drill pipe"], by_name["heavy-weight pipe"]
    # The tally is 4000 m within the 0.5 m tolerance; the drill pipe at the top
    # takes up the rest, so that the bit is on bottom.
    tally = (30 + 5 + 31 + 5 + 6 * 31 + 32 + 15 * 31 + 12369) * FT
    assert w.tally == pytest.approx(tally, rel=1e-12) and abs(tally - 4000) < 0.5
    assert dp.L == pytest.approx(12369 * FT + 4000 - tally, rel=1e-12)
    assert lay.L == pytest.approx(4000.0, rel=1e-14)
    assert hw.L == pytest.approx(15 * 31 * FT, rel=1e-12)
    # The weight per foot with the tool joints is the section's mass per length.
    assert dp.mu == pytest.approx(22.6 * LB / FT, rel=1e-12)
    assert hw.mu == pytest.approx(49.3 * LB / FT, rel=1e-12)
    assert dp.rho == pytest.approx(22.6 * LB / FT / (math.pi / 4 * (5**2 - 4.276**2) * IN**2))
    # Buoyed weight by hand: g (mass per length - mud density x steel area) per
    # section, plus the bit's body (steel of the bottom section).
    rho_m = 11 * LB / GAL
    hand = sum(9.81 * s.L * (s.mu - rho_m * math.pi / 4 * (s.OD**2 - s.ID**2))
               for s in lay.sections) + 55 * 9.81 * (1 - rho_m / 7850)
    assert lay.buoyed_weight == pytest.approx(hand, rel=1e-12)
    assert w.string_length == pytest.approx(4000.0, rel=1e-14) and w.md == 4000.0
    # Adjacent equal collars are one section; a stabiliser with a body is its own.
    assert [s.name for s in lay.sections][-5:] == [
        "6 3/4 in drill collars", "stabiliser", "6 3/4 in drill collars", "stabiliser", "MWD"]


def test_the_deviated_trajectory_and_its_survey_variant():
    w, s = read_well(DEVIATED), read_well(os.path.join(WELLS, "deviated_survey.yaml"))
    t, ts = w.trajectory(), s.trajectory()
    assert t.md_total == 4000.0 and abs(ts.md_total - 4000.0) < 0.1
    end = t.at(4000.0)
    assert math.degrees(float(end.inclination)) == pytest.approx(60.0, abs=1e-9)
    # Build-and-hold by hand: R = 30 m / (2.5 deg), end of build at 600 m + 720 m.
    R = 30.0 / math.radians(2.5)
    tvd = 600.0 + R * math.sin(math.radians(60)) + (4000.0 - 1320.0) * 0.5
    assert float(end.position[2]) == pytest.approx(tvd, rel=1e-9)
    md = np.linspace(0.0, 3999.9, 81)
    # The survey lists the same path every 100 ft, rounded to 0.01 deg.
    assert np.max(np.abs(t.at(md).position - ts.at(md).position)) < 0.5
    holes = w.hole_sections()
    assert [(h.bottom_md, h.cased, h.friction) for h in holes] == [(2800.0, True, 0.2),
                                                                  (4000.0, False, 0.3)]
    assert holes[0].diameter == pytest.approx(8.681 * IN)
    # The same options but the top section, which ends the string at the survey's MD.
    a, b = s.options(), w.options()
    sec_a, sec_b = a.pop("sections"), b.pop("sections")
    assert a == b and sec_a[1:] == sec_b[1:]
    top_a, top_b = dict(sec_a[0]), dict(sec_b[0])
    assert top_a.pop("length") - top_b.pop("length") == pytest.approx(ts.md_total - 4000.0)
    assert top_a == top_b
    assert s.layout().L == pytest.approx(ts.md_total, rel=1e-14)


def test_a_survey_file_that_is_refused_names_the_well_field_and_the_survey_line(tmp_path):
    rows = open(os.path.join(WELLS, "deviated_survey.csv")).read().splitlines()
    k = next(i for i, r in enumerate(rows) if r.startswith("3000.0,"))
    rows[k] = "2850.0" + rows[k][6:]                       # MD goes back
    (tmp_path / "survey.csv").write_text("\n".join(rows) + "\n")
    text = open(os.path.join(WELLS, "deviated_survey.yaml")).read().replace(
        "deviated_survey.csv", "survey.csv")
    (tmp_path / "well.yaml").write_text(text)
    with pytest.raises(WellFileError, match=rf"survey.csv, line {k + 1}, column 'MD \(ft\)'"
                                            rf": 2850.0; expected > 2900.0") as info:
        read_well(tmp_path / "well.yaml")
    assert (info.value.field, info.value.line) == ("trajectory.survey",
                                                   _line_of(text, "survey: survey.csv"))


def test_the_schedule_is_the_operating_sequence_option(tmp_path):
    """Rows or columns, in field units: SI inside, rpm as rpm, a step as two
    rows at one time."""
    rows = ("schedule:\n  - {t: 0 s, rpm: 0 rpm, wob: 0 kN}\n"
            "  - {t: 10 s, rpm: 60 rpm, wob: 0 kN}\n"
            "  - {t: 10 s, rpm: 60 rpm, wob: 20 klbf}\n"
            "  - {t: 1 min, rpm: 60 rpm, wob: 20 klbf}\noperating:")
    columns = ("schedule:\n  t: [0 s, 10 s, 10 s, 1 min]\n  rpm: [0, 60, 60, 60]\n"
               "  rop: [0, 0, 18 m/h, 60 ft/h]\noperating:")
    by_rows = dict(t=[0.0, 10.0, 10.0, 60.0], rpm=[0.0, 60.0, 60.0, 60.0],
                   wob=[0.0, 0.0, 20e3 * LBF, 20e3 * LBF])
    by_columns = dict(t=[0.0, 10.0, 10.0, 60.0], rpm=[0.0, 60.0, 60.0, 60.0],
                      rop=[0.0, 0.0, 0.005, 60 * FT / 3600])
    for text, expected in ((rows, by_rows), (columns, by_columns)):
        path, _ = _edited(tmp_path, "operating:", text)
        got = read_well(path).options()["schedule"]
        assert list(got) == list(expected)
        for k in expected:
            np.testing.assert_allclose(got[k], expected[k], rtol=1e-12)
    path, text = _edited(tmp_path, "operating:", "schedule:\n  t: [0, 10]\n  rpm: [0, 60, 60]"
                                                "\noperating:")
    with pytest.raises(WellFileError, match=r"3 values and t has 2") as info:
        read_well(path)
    assert info.value.line == _line_of(text, "rpm: [0, 60, 60]")


def test_the_docs_example_is_a_valid_well(tmp_path):
    """The annotated example of docs/wellfile.md reads (its survey-free form)."""
    doc = open(os.path.join(ROOT, "docs", "wellfile.md")).read()
    block = re.search(r"```yaml\n(# example: .*?)```", doc, re.S).group(1)
    (tmp_path / "well.yaml").write_text(block)
    w = read_well(tmp_path / "well.yaml")
    assert abs(w.string_length - w.md) <= 0.5
    assert w.options()["schedule"]["t"][0] == 0.0


# -- the drilling case on a well file -------------------------------------------------
def test_the_command_line_takes_a_well_and_set_overrides_it(tmp_path, monkeypatch, capsys):
    """`bondgraph run drilling --well F --set rpm=120` hands the file and the
    override to the case's run (which is stubbed here: the real run is slow)."""
    from bondgraph.cli import main
    from bondgraph.cli.parser import _parser
    from bondgraph_models import drilling
    seen = {}

    def fake_run(out_dir, t_end=None, well=None, **options):
        w, o = drilling.well_options(well, **options)
        seen.update(out=out_dir, t_end=t_end, well=well, options=o)
        return None
    monkeypatch.setattr(drilling, "run", fake_run)
    status = main(["run", "drilling", "--well", VERTICAL, "--set", "rpm=120", "--set",
                   "t_end=0.5", "--out", str(tmp_path / "out")])
    assert status == 0, capsys.readouterr().err
    assert seen["well"] == VERTICAL and seen["t_end"] == 0.5
    assert seen["options"]["rpm"] == 120 and seen["options"]["wob"] == 97347.0
    help_text = _parser(["run", "drilling"])._subparsers._group_actions[0] \
        .choices["run"].format_help()
    assert "--well FILE" in help_text


def test_a_malformed_well_on_the_command_line_writes_nothing(tmp_path, capsys):
    from bondgraph.cli import main
    path, text = _edited(tmp_path, "od: 8 in", "od: 25 klbf")
    out = tmp_path / "out"
    status = main(["run", "drilling", "--well", str(path), "--set", "t_end=0.2",
                   "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 1
    assert f"{path}:{_line_of(text, '25 klbf')}: string[0].od: '25 klbf' is a force" in err
    assert not out.exists()


@pytest.mark.slow
def test_the_drilling_case_runs_on_the_vertical_file(tmp_path, capsys):
    """Built and run from the file (a cold build is ~7 s): the summary's
    equilibrium is the default well's."""
    from bondgraph.cli import main
    o0, lay0 = _defaults()
    status = main(["run", "drilling", "--well", VERTICAL, "--set", "t_end=0.4",
                   "--out", str(tmp_path)])
    out = capsys.readouterr()
    assert status == 0, out.err
    assert "well 'vertical default'" in out.out
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["well"]["name"] == "vertical default" and doc["well"]["md"] == 2620.0
    eq = doc["equilibrium"]
    assert eq["buoyed_weight"] == pytest.approx(lay0.buoyed_weight, rel=1e-9)
    assert eq["hook_load"] == pytest.approx(lay0.buoyed_weight - o0["wob"], rel=1e-9)
    assert eq["neutral_section"] == "drill collars"
    assert doc["run"]["t_end"] == 0.4
    assert {"summary.json", "timeseries.csv", "bit.png"} <= set(os.listdir(tmp_path))


def test_the_case_commands_and_run_arguments_come_through_the_registry():
    """The library's parser knows no well: --well and torque-drag are the
    drilling case's (RUN_ARGUMENTS, COMMANDS), added when the command line
    names them, each with its help."""
    import argparse

    from bondgraph.cases import case_commands
    from bondgraph.cli.parser import _parser
    assert case_commands()["torque-drag"][0] == "drilling"

    def subparsers(p):
        return [a for a in p._actions if isinstance(a, argparse._SubParsersAction)][0].choices
    assert "torque-drag" not in subparsers(_parser(["run", "drilling"]))
    td = subparsers(_parser(["torque-drag", VERTICAL]))["torque-drag"]
    assert all(a.help for a in td._actions)
    assert "torque-drag" in _parser(["--help"]).format_help()
    run = subparsers(_parser(["run", "--out", "x", "drilling", "--well", VERTICAL]))["run"]
    assert "--well" in run._option_string_actions
    assert "--well" not in subparsers(_parser(["run", "case1"]))["run"]._option_string_actions


def _td():
    return pytest.importorskip("bondgraph_components.wells.torque_drag")


def test_torque_drag_of_the_vertical_well_is_its_buoyed_weight(tmp_path, capsys):
    """In a vertical hole there is no side force: every off-bottom hook load is
    the buoyed weight and rotating costs no torque; on bottom the hook carries
    the weight less the WOB and the surface torque is the bit's."""
    _td()
    from bondgraph.cli import main
    status = main(["torque-drag", VERTICAL, "--out", str(tmp_path), "--bit-torque",
                   "5 kN*m"])
    out = capsys.readouterr()
    assert status == 0, out.err
    doc = json.loads((tmp_path / "summary.json").read_text())
    W = read_well(VERTICAL).layout().buoyed_weight
    ops = doc["operations"]
    for op in ("trip_in", "trip_out", "rotate_off_bottom"):
        assert ops[op]["hook_load"] == pytest.approx(W, rel=1e-9), op
    assert ops["rotate_off_bottom"]["surface_torque"] == pytest.approx(0.0, abs=1e-6)
    assert ops["rotate_on_bottom"]["hook_load"] == pytest.approx(W - 97347.0, rel=1e-9)
    assert ops["rotate_on_bottom"]["surface_torque"] == pytest.approx(5e3, rel=1e-9)
    assert {"summary.json", "profiles.csv", "drag_chart.csv", "profiles.png",
            "drag_chart.png"} <= set(os.listdir(tmp_path))
    assert "hook load" in out.out


def test_torque_drag_of_the_deviated_well_is_the_library_s(tmp_path):
    """The command's numbers are those of torque_and_drag on the well's own
    trajectory, layout and hole sections (and the drag chart's)."""
    td = _td()
    from bondgraph_models.drilling.torque_drag import torque_drag
    w = read_well(DEVIATED)
    s = torque_drag(w, str(tmp_path))
    traj, lay, hole = w.trajectory(), w.layout(), w.hole_sections()
    out = td.torque_and_drag(traj, lay, hole, "trip_out")
    assert s["operations"]["trip_out"]["hook_load"] == pytest.approx(out.hook_load, rel=1e-12)
    on = td.torque_and_drag(traj, lay, hole, "rotate_on_bottom", wob=15e3 * LBF,
                            bit_torque=3500 * FT * LBF)
    assert s["operations"]["rotate_on_bottom"]["surface_torque"] == pytest.approx(
        on.surface_torque, rel=1e-12)
    ops = s["operations"]
    # Friction adds pulling out and takes away running in.
    assert ops["trip_out"]["hook_load"] > ops["rotate_off_bottom"]["hook_load"] \
        > ops["trip_in"]["hook_load"]
    assert s["drag_chart"]["friction_factors"] == [0.1, 0.2, 0.3, 0.4]


def test_a_malformed_well_for_torque_drag_writes_nothing(tmp_path, capsys):
    from bondgraph.cli import main
    path, text = _edited(tmp_path, "length: 2300 m", "length: 2310 m")
    out = tmp_path / "out"
    assert main(["torque-drag", str(path), "--out", str(out)]) == 1
    assert "expected the bit on bottom" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:        # argparse's: a bad argument
        main(["torque-drag", VERTICAL, "--out", str(out), "--wob", "3 m"])
    assert info.value.code == 2
    assert "is a length; expected a force" in capsys.readouterr().err
    assert not out.exists()


def test_the_drilling_case_s_refusal_of_a_schedule_cell_points_at_its_row(tmp_path):
    """The case checks the schedule it is given (branch opseq: at most two rows
    at one time, ...) and names the cell as schedule['t'][3]: that is the
    file's schedule[3].t, at its line."""
    from bondgraph_models.drilling.well import well_errors
    path, text = _edited(tmp_path, "operating:", "schedule:\n  - {t: 0 s, rpm: 0}\n"
                         "  - {t: 5 s, rpm: 60}\n  - {t: 5 s, rpm: 60}\n  - {t: 5 s, rpm: 70}\n"
                         "operating:\n  off_bottom: 0.5 m")
    w = read_well(path)
    assert w.options()["schedule"] == dict(t=[0.0, 5.0, 5.0, 5.0], rpm=[0.0, 60.0, 60.0, 70.0],
                                           off_bottom=0.5)
    with pytest.raises(WellFileError, match=r"three rows") as info:
        with well_errors(w):
            raise ParameterError("drilling: schedule['t'][3] = 5.0; expected at most two "
                                 "rows at one time (three rows at 5.0 s)")
    assert (info.value.field, info.value.line) == ("schedule[3].t", _line_of(text, "rpm: 70"))
    with pytest.raises(ParameterError, match=r"schedule\['t'\]") as info:
        with well_errors(w, {"schedule": {}}):          # an override's own refusal
            raise ParameterError("drilling: schedule['t'][3] = 5.0; expected ...")
    assert not isinstance(info.value, WellFileError)
    path, _ = _edited(tmp_path, "operating:", "schedule:\n  - {t: 0 s, wob: 0, rop: 0}\n"
                      "operating:")
    with pytest.raises(WellFileError, match=r"both wob and rop; expected one of"):
        read_well(path)
    path, _ = _edited(tmp_path, "operating:", "operating:\n  off_bottom: 0.5 m")
    with pytest.raises(WellFileError, match=r"operating.off_bottom: an off-bottom start "
                                            r"without a schedule"):
        read_well(path)
