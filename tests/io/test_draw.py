"""Drawings: labels, half-arrows and causal strokes; no Graphviz needed."""

import re
import shutil
import subprocess

import pytest

from bondgraph.export import draw as draw_module
from bondgraph.export.draw import draw, scene, to_svg
from models.demo import conflict, linked, msd


@pytest.fixture
def no_graphviz(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: None)


def _count(svg, cls):
    return len(re.findall(rf'class="{cls}"', svg))


def test_svg_has_every_label_and_a_stroke_per_bond(no_graphviz):
    bg = msd()
    svg = to_svg(bg)
    assert svg.startswith("<svg")
    for el in bg.elements.values():
        assert f">{el.kind}:{el.name}</text>" in svg
    assert _count(svg, "bond") == _count(svg, "causal-stroke") == _count(svg, "half-arrow") == 4


def test_strokes_sit_at_the_end_that_receives_the_effort(no_graphviz):
    sc = scene(msd())
    by_ends = {(b.tail, b.head): b.tail_sets for b in sc.bonds}
    # The source and the junction (towards the mass) set the effort; the spring
    # and the damper set it on their bonds.
    assert by_ends == {("F", "v"): True, ("v", "mass"): True, ("v", "spring"): False,
                       ("v", "damper"): False}


def test_collapsed_and_expanded_hierarchy(no_graphviz):
    collapsed = to_svg(linked())
    assert "first: spring_mass" in collapsed and "[drive, tip]" in collapsed
    assert _count(collapsed, "submodel") == 2
    assert _count(collapsed, "causal-stroke") == _count(collapsed, "bond") == 3
    assert "first.mass" not in collapsed
    expanded = to_svg(linked(), expand=True)
    assert _count(expanded, "submodel-group") == 2
    assert "I:first.mass" in expanded and "C:second.spring" in expanded
    assert _count(expanded, "causal-stroke") == _count(expanded, "bond") == 9


def test_a_conflict_is_drawn_without_strokes_and_with_a_note(no_graphviz):
    svg = to_svg(conflict())
    assert _count(svg, "causal-stroke") == 0
    assert _count(svg, "bond") == 3
    assert "causality not assigned" in svg


def test_png_and_files(no_graphviz, tmp_path):
    assert draw(msd(), tmp_path / "g.svg") == tmp_path / "g.svg"
    assert (tmp_path / "g.svg").read_text().count('class="causal-stroke"') == 4
    draw(linked(), tmp_path / "g.png", expand=True)
    assert (tmp_path / "g.png").read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(ValueError, match=r"expected a \.svg, \.png or \.pdf"):
        draw(msd(), tmp_path / "g.gif")


def test_graphviz_positions_are_used_when_dot_exists(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: "/usr/bin/dot")
    seen = {}

    def fake_run(cmd, input, **kw):
        seen["cmd"] = cmd
        names = re.findall(r"^\s+(n\d+) \[", input, re.M)
        plain = "graph 1 10 10\n" + "".join(f"node {n} {i} {i % 2} 1 0.5 x box solid "
                                             f"black lightgrey\n" for i, n in enumerate(names))
        return subprocess.CompletedProcess(cmd, 0, stdout=plain + "stop\n", stderr="")
    monkeypatch.setattr(draw_module.subprocess, "run", fake_run)
    sc = scene(msd())
    assert seen["cmd"][0] == "dot"
    xs = [n.x for n in sc.nodes.values()]
    assert xs == sorted(xs)          # dot's order along x is kept


def test_repr_svg_for_jupyter(no_graphviz):
    assert msd()._repr_svg_().count('class="causal-stroke"') == 4
