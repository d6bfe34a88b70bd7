"""The expanded drawings can be followed: no link runs through a box it does
not connect, and no two labels overlap -- checked on the scene's geometry
(boxes, drawn polylines, text extents) with a segment-rectangle test written
here, not the router's own."""

import shutil

import pytest

from bondgraph import BondGraph, C, I, One, R, Se
from bondgraph.drawing import routing, scene
from bondgraph.drawing.geometry import _path, _primitives
from bondgraph.drawing.style import _CHAR_PX, _FONT_PX


@pytest.fixture
def no_graphviz(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: None)


def _crosses(p, q, box):
    """Whether the segment p-q meets the open rectangle ``box``: it does iff an
    end is inside, or it crosses one of the rectangle's four sides (proper
    crossings by orientation signs)."""
    x0, y0, x1, y1 = box

    def inside(r):
        return x0 < r[0] < x1 and y0 < r[1] < y1
    if inside(p) or inside(q):
        return True

    def orient(a, b, c):
        v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        return (v > 0) - (v < 0)
    corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    for a, b in zip(corners, corners[1:] + corners[:1]):
        if orient(p, q, a) * orient(p, q, b) < 0 and orient(a, b, p) * orient(a, b, q) < 0:
            return True
    # Through two opposite corners (the diagonal): the midpoint is inside.
    return inside(((p[0] + q[0]) / 2, (p[1] + q[1]) / 2))


def _boxes(sc):
    out = {}
    for n, node in sc.nodes.items():
        w, h = node.size
        out[n] = (node.x - w / 2, node.y - h / 2, node.x + w / 2, node.y + h / 2)
    return out


def _links_through_boxes(sc):
    boxes = _boxes(sc)
    bad = []
    for kind, links in (("bond", [(b.tail, b.head, b.route) for b in sc.bonds]),
                        ("signal", [(s.source, s.target, s.route) for s in sc.signals])):
        for a, b, route in links:
            pts = _path(sc, a, b, route)
            for n, box in boxes.items():
                if n in (a, b):
                    continue
                if any(_crosses(p, q, box) for p, q in zip(pts, pts[1:])):
                    bad.append((kind, a, b, n))
    return bad


def _text_boxes(sc):
    """Extent of every text of the drawing: its length in average glyphs at
    its font size (13 px labels, 11 px the rest), from the anchor."""
    out = []
    for kind, a in _primitives(sc):
        if kind != "text":
            continue
        size = _FONT_PX if a["cls"] == "label" else 11
        w = len(a["text"]) * _CHAR_PX * size / _FONT_PX
        x0 = a["x"] - w / 2 if a["anchor"] == "middle" else a["x"]
        # The baseline is at y; the glyphs reach about 0.8 of the size above it.
        out.append((a["text"], (x0, a["y"] - 0.8 * size, x0 + w, a["y"] + 0.25 * size)))
    return out


def _overlapping_texts(sc):
    texts = _text_boxes(sc)
    bad = []
    for i, (ta, a) in enumerate(texts):
        for tb, b in texts[i + 1:]:
            if a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]:
                bad.append((ta, tb))
    return bad


def test_the_check_itself_sees_a_segment_through_a_box():
    box = (0.0, 0.0, 10.0, 4.0)
    assert _crosses((-5, 2), (15, 2), box)              # straight through
    assert _crosses((-5, -5), (15, 9), box)             # corner to corner, slanted
    assert not _crosses((-5, -1), (15, -1), box)        # above it
    assert not _crosses((0, -3), (0, 8), box)           # along its left side
    assert _crosses((5, 2), (50, 50), box)              # starts inside


def test_expanded_case1_bonds_miss_every_other_box_and_labels_do_not_overlap(no_graphviz):
    from bondgraph_models.case1 import build
    sc = scene(build(), expand=True, layout="layered")
    assert sc.layout == "layered"
    assert len(sc.nodes) == 76 and len(sc.bonds) == 157 and len(sc.signals) == 16
    assert _links_through_boxes(sc) == []
    assert _overlapping_texts(sc) == []
    # Every bond is drawn (a route never collapses to nothing at a box).
    drawn = [p for p in _primitives(sc) if p[0] == "line" and p[1]["cls"] == "bond"]
    assert len(drawn) == 157


def test_a_leaf_stacked_behind_another_is_routed_beside_it(no_graphviz, monkeypatch):
    # Four one-ports on one junction: the mass continues the chain (it is kept
    # in the layers), the other three are stacked above, below, above: the
    # damper d's straight bond would run through the spring k.
    bg = BondGraph("stack")
    bg.add(Se("F", 1.0), One("v"), I("m", 1.0), C("k", 1.0), R("b", 1.0), R("d", 2.0))
    bg.connect("F", "v")
    for n in ("m", "k", "b", "d"):
        bg.connect("v", n)
    monkeypatch.setattr(routing, "route_around_boxes", lambda sc: 0)
    straight = scene(bg, layout="layered")
    crossing = _links_through_boxes(straight)
    assert crossing == [("bond", "v", "d", "k")]
    monkeypatch.undo()
    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: None)
    routed = scene(bg, layout="layered")
    assert _links_through_boxes(routed) == []
    # The boxes stay where the layout put them; only that bond bends.
    assert {n: (v.x, v.y) for n, v in routed.nodes.items()} == \
        {n: (v.x, v.y) for n, v in straight.nodes.items()}
    bent = {(b.tail, b.head) for b in routed.bonds if b.route}
    assert bent == {("v", "d")}
