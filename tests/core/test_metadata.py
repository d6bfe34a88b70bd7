"""What a model's names mean (bondgraph.metadata): the forms a table takes, the
order names are looked up in, a factory's own entries, and what a graph's
elements say without a table."""

import pytest

from bondgraph import C, BondGraph, I, One, R, Se
from bondgraph import metadata as md
from bondgraph.exceptions import ParameterError


def test_the_forms_of_an_entry():
    table = md.parse_table({"a": "speed [rad/s]", "b": "a ratio", "c": ("force", "N"),
                            "d": {"description": "length", "unit": "m"}, "e": ("mass", None)})
    assert table == {"a": md.Meaning("speed", "rad/s"), "b": md.Meaning("a ratio"),
                     "c": md.Meaning("force", "N"), "d": md.Meaning("length", "m"),
                     "e": md.Meaning("mass")}
    assert [table[k].label for k in "abe"] == ["speed [rad/s]", "a ratio", "mass"]


@pytest.mark.parametrize("entry, match", [
    ((1, "m"), r"variables\['x'\] = \(1, 'm'\); expected 'description \[unit\]'"),
    ({"text": "x"}, r"variables\['x'\] = \{'text': 'x'\}"),
    (3.0, r"variables\['x'\] = 3.0"),
])
def test_a_bad_entry_is_refused_naming_it(entry, match):
    with pytest.raises(ParameterError, match=match):
        md.parse_table({"x": entry})
    with pytest.raises(ParameterError, match="key 5; expected a name"):
        md.parse_table({5: "five"})


def test_exact_names_before_patterns_and_the_first_pattern_wins():
    table = md.parse_table({"q_*": ("a displacement of {name}", "m"),
                            "q_s*": ("never reached", "mm"), "q_spring": ("extension", "m")})
    assert md.lookup(table, "q_spring") == md.Meaning("extension", "m")
    assert md.lookup(table, "q_string.ds.qx2") == md.Meaning("a displacement of qx2", "m")
    assert md.lookup(table, "p_mass") is None
    assert md.label("p_mass", table) == "p_mass"


def test_a_factorys_own_entries_come_first():
    from bondgraph_models import demo
    msd, motor, shared = md.declared(demo, "msd"), md.declared(demo, "dc_motor"), \
        md.declared(demo)
    assert msd["k"] == md.Meaning("spring stiffness", "N/m")
    assert motor["k"] == md.Meaning("motor constant", "N m/A")
    assert "k" not in shared and shared["H"] == md.Meaning("stored energy", "J")
    assert md.for_spec("bondgraph_models.demo:dc_motor")["k"].unit == "N m/A"
    assert md.for_spec("model.json") == {}


def test_describe_takes_the_description_and_the_unit_from_the_first_that_has_each():
    mine = md.parse_table({"x": "stretch"})
    model = md.parse_table({"x": ("spring extension", "m"), "y": ("other", "s")})
    assert md.describe(["x", "y", "z"], mine, model) == {
        "x": md.Meaning("stretch", "m"), "y": md.Meaning("other", "s")}


def test_a_graph_without_a_table_says_what_its_elements_are():
    bg = BondGraph("g")
    bg.add(Se("F", 1.0), One("v"), I("m", 2.0), C("k", 0.5), R("b", 0.1))
    for a, b in (("F", "v"), ("v", "m"), ("v", "k"), ("v", "b")):
        bg.connect(a, b)
    bg.output("x", bg["k"].state)
    assert md.from_graph(bg) == {
        "e_F": md.Meaning("effort of Se:F"), "I_m": md.Meaning("inertance of I:m"),
        "p_m": md.Meaning("momentum of I:m"), "C_k": md.Meaning("compliance of C:k"),
        "q_k": md.Meaning("displacement of C:k"), "R_b": md.Meaning("resistance of R:b"),
        "x": md.Meaning("output: q_k"), "H": md.Meaning("stored energy")}
