"""Every drilling option from ``bondgraph run drilling --set NAME=VALUE``: the
generic parsing of lists and JSON values, the drilling case's conversion to
the types the build reads, and the refusals by name."""

import json
import re

import pytest

from bondgraph.cli import main
from bondgraph.exceptions import UsageError
from bondgraph.resolve import parse_settings
from bondgraph_models import drilling
from bondgraph_models.drilling.options import _options

SECTIONS_JSON = '[["pipe", 2400, 0.127, 0.1086], ["collars", 200, 0.2032, 0.0714]]'

#: option -> (the --set items, the value the build reads). Every key of
#: DEFAULTS must be here: an option added without a command-line form fails.
FROM_CLI = {
    "rpm": (["rpm=45"], 45),
    "omega": (["omega=4.2"], 4.2),
    "wob": (["wob=80e3"], 80e3),
    "bit": (["bit=rgd"], "rgd"),
    "sections": ([f"sections={SECTIONS_JSON}"],
                 (("pipe", 2400, 0.127, 0.1086), ("collars", 200, 0.2032, 0.0714))),
    "mud_density": (["mud_density=1100"], 1100),
    "hole_diameter": (["hole_diameter=0.2159"], 0.2159),
    "bit_diameter": (["bit_diameter=0.3"], 0.3),
    "contact_friction": (["contact_friction=0.25"], 0.25),
    "contact_regularisation": (["contact_regularisation=0.02"], 0.02),
    "contact_stiffness": (["contact_stiffness=1e11"], 1e11),
    "stabilisers": (["stabilisers=18,36,54"], (18.0, 36.0, 54.0)),
    "stabiliser_clearance": (["stabiliser_clearance=0.003"], 0.003),
    "pipe_stations": (["pipe_stations=800,1600"], (800.0, 1600.0)),
    "bha_mass": (["bha_mass=600"], 600),
    "bha_inertia": (["bha_inertia=7"], 7),
    "imbalance": (["imbalance=0.01"], 0.01),
    "torsional_fluid_damping": (["torsional_fluid_damping=0.5"], 0.5),
    "lateral_fluid_damping": (["lateral_fluid_damping=0.5"], 0.5),
    "damping_ratios": (['damping_ratios={"psi": [0.1, 0.3]}'], (0.01, 0.01, 0.1, (0.1, 0.3))),
    "n_x": (["n_x=2"], 2),
    "n_y": (["n_y=0"], 0),
    "n_z": (["n_z=3"], 3),
    "n_r": (["n_r=1"], 1),
    "shapes": (["shapes=clamped-free", "lateral_supports=none"], "clamped-free"),
    "lateral_supports": (["lateral_supports=bit"], "bit"),
    "basis_wob": (["basis_wob=90e3"], 90e3),
    "I_td": (["I_td=100"], 100),
    "K_factor": (["K_factor=2"], 2),
    "controller": (["controller=softtorque"], "softtorque"),
    "rock_stiffness": (["rock_stiffness=2e8"], 2e8),
    "rock_damping": (["rock_damping=2e6"], 2e6),
    "band": (["band=0.002"], 0.002),
    "t_end": (["t_end=0.5"], 0.5),
    "schedule": (['schedule={"t": [0, 10, 20], "rpm": [0, 60, 60], "wob": [0, 0, 5e4], '
                  '"off_bottom": 0.5}'],
                 {"t": (0.0, 10.0, 20.0), "rpm": (0.0, 60.0, 60.0), "wob": (0.0, 0.0, 5e4),
                  "off_bottom": 0.5}),
}


@pytest.fixture
def captured(monkeypatch):
    """The drilling case's run() replaced by one that only converts and checks
    the options it is given (what the real run does first), so that the
    command line's whole path is exercised without a build."""
    got = []

    def run(out_dir, t_end=None, **options):
        if t_end is not None:
            options["t_end"] = t_end
        got.append(_options(options))

    monkeypatch.setattr(drilling, "run", run)
    return got


def test_the_table_covers_every_option():
    assert set(FROM_CLI) == set(drilling.DEFAULTS)


@pytest.mark.parametrize("name", sorted(FROM_CLI))
def test_every_option_is_settable_from_the_command_line(name, captured, tmp_path, capsys):
    items, expected = FROM_CLI[name]
    argv = ["run", "drilling", "--out", str(tmp_path)]
    for item in items:
        argv += ["--set", item]
    assert main(argv) == 0, capsys.readouterr().err
    (o,) = captured
    assert o[name] == expected
    assert type(o[name]) is type(expected)
    # The others keep their defaults (basis_wob follows the weight on bit).
    others = {k for k in drilling.DEFAULTS if k != name} - {i.partition("=")[0] for i in items}
    for k in others - {"basis_wob"}:
        assert o[k] == drilling.DEFAULTS[k], k


@pytest.mark.parametrize("text,expected", [
    ("18,36", [18, 36]),
    ("18,", [18]),
    ("0.02", 0.02),
    ("a, b ,c", ["a", "b", "c"]),
    ('[["pipe", 2400, 0.127, 0.1086]]', [["pipe", 2400, 0.127, 0.1086]]),
    ('{"x": 0.02}', {"x": 0.02}),
    ('"1,2"', "1,2"),
    ("none", None),
])
def test_generic_parsing_of_lists_and_json(text, expected):
    assert parse_settings([f"v={text}"]) == {"v": expected}


@pytest.mark.parametrize("text,match", [
    ("v=[1, 2", r"--set v=\[1, 2: not a JSON value"),
    ("v=1,,2", r"--set v=1,,2: an empty item"),
])
def test_generic_parsing_refuses_by_name(text, match):
    with pytest.raises(UsageError, match=match):
        parse_settings([text])


@pytest.mark.parametrize("value,expected", [
    (0.02, (0.02, 0.02, 0.02, 0.02)),
    ([0.01, 0.02, 0.1, 0.2], (0.01, 0.02, 0.1, 0.2)),
    ((0.01, 0.01, 0.1, (0.1, 0.2)), (0.01, 0.01, 0.1, (0.1, 0.2))),
    ({"x": 0.05, "y": 0.05}, (0.05, 0.05, 0.1, (0.1, 0.2))),
])
def test_damping_ratios_forms(value, expected):
    assert _options(dict(damping_ratios=value))["damping_ratios"] == expected


def test_one_flat_section_and_dicts():
    o = _options(dict(sections=["pipe", 2400, 0.127, 0.1086]))
    assert o["sections"] == (("pipe", 2400, 0.127, 0.1086),)
    layout = drilling.layout_for(_options(dict(sections=json.loads(
        '[{"name": "pipe", "length": 2400, "OD": 0.127, "ID": 0.1086}]'))))
    assert layout.L == 2400.0 and layout.sections[0].OD == 0.127


def test_a_conversion_is_idempotent_and_the_defaults_are_their_own_form():
    o = _options({})
    assert _options(dict(o)) == o
    assert all(o[k] == v for k, v in drilling.DEFAULTS.items() if k != "basis_wob")


@pytest.mark.parametrize("item,match", [
    ("stabilisers=a,b", r"stabilisers=\['a', 'b'\]: item 'a' is not a number"),
    ("pipe_stations=x", r"pipe_stations='x'; expected a list of depths"),
    ("damping_ratios=1,2", r"damping_ratios=\[1, 2\]; expected one ratio for all modes"),
    ('damping_ratios={"q": 1}', r"damping_ratios=\{'q': 1\}: unknown groups \['q'\]"),
    ("damping_ratios=-0.1", r"damping_ratios=-0.1: x ratio -0.1"),
    ("n_x=1.5", r"n_x=1.5; expected a whole number of modes >= 0"),
    ("band=0", r"band=0; expected a finite number > 0"),
    ("rock_damping=-1", r"rock_damping=-1; expected a finite number >= 0"),
    ("controller=3", r"controller=3; expected a controller's name"),
    ("sections=7", r"sections=7; expected a preset name"),
    ("sections=[1, 2", r"--set sections=\[1, 2: not a JSON value"),
    ('schedule={"t": [0, 5, 3], "rpm": [0, 1, 2]}',
     r"schedule\['t'\]\[2\] = 3; expected a time >= 5"),
    ('schedule={"t": [0], "wob": [1], "hook_load": [2]}',
     r"schedule has both 'wob' and 'hook_load'"),
])
def test_bad_values_are_refused_naming_the_option(item, match, captured, tmp_path, capsys):
    status = main(["run", "drilling", "--out", str(tmp_path), "--set", item])
    err = capsys.readouterr().err
    # The drilling case's refusal is a ParameterError (status 1); a value the
    # parser cannot read is a usage error (2).
    assert status == (2 if "JSON" in match else 1)
    assert re.search(match, err), err
    assert not captured
