"""Routes of the layered layout's links around the boxes they do not connect.

The layered layout (:mod:`bondgraph.drawing.layout`) draws a link from centre
to centre through its bend points. In a dense drawing (the expanded drill
string: eight contact transformers bonded to every lateral mode) such a
straight link runs under the leaves stacked on a junction or under boxes of
a column it crosses. A link whose straight route passes through a box it
does not connect is rerouted here, on the layout's own structure:

* every box lies in one *column* (an x-interval holding the boxes of one
  layer with their stacked leaves); between two columns there is no box;
* a link leaves its end's box towards the column's side facing the other
  end, at a height inside the end's *slot* (the free band of the column
  around that box), so that its first piece meets no other box;
* it crosses every column between its ends horizontally, at a height in a
  free band of that column (between two boxes, or above or below all);
* between columns it runs straight through the free gap;
* a link between two boxes of one column (a leaf stacked behind another on
  its junction) runs down the gap beside the column.

Links leaving one side of a box, and links crossing one free band, are
spread apart (at most :data:`SPACING` px) in the order of where they go
next, so that they fan out instead of running on top of each other. Links
whose straight route is clear keep it: a small drawing looks as before.
"""

from __future__ import annotations

__all__ = ["route_around_boxes", "boxes_of", "segment_hits_box", "link_paths"]

#: Clearance kept between a rerouted link and the boxes it passes [px].
MARGIN = 6.0
#: How far a rerouted link runs into a gap before it turns [px].
LEAD = 14.0
#: Width of a gap between columns per rerouted link crossing it, and its
#: largest width [px].
GAP_PER_LINK, MAX_GAP = 2.5, 320.0
#: Largest spacing of links that fan out of one side of a box or share a band [px].
SPACING = 6.0


def boxes_of(sc):
    """Node id -> its box ``(x0, y0, x1, y1)`` [px] in a placed scene."""
    out = {}
    for n, node in sc.nodes.items():
        w, h = node.size
        out[n] = (node.x - w / 2, node.y - h / 2, node.x + w / 2, node.y + h / 2)
    return out


def segment_hits_box(p, q, box, shrink=0.5):
    """Whether the segment ``p``-``q`` passes through the inside of ``box``
    (shrunk by ``shrink`` px, so that touching an edge does not count);
    Liang and Barsky's clipping of the segment's parameter range."""
    x0, y0, x1, y1 = box[0] + shrink, box[1] + shrink, box[2] - shrink, box[3] - shrink
    if x0 >= x1 or y0 >= y1:
        return False
    dx, dy = q[0] - p[0], q[1] - p[1]
    lo, hi = 0.0, 1.0
    for denom, num in ((-dx, p[0] - x0), (dx, x1 - p[0]), (-dy, p[1] - y0), (dy, y1 - p[1])):
        if denom == 0:
            if num <= 0:
                return False
        else:
            r = num / denom
            if denom < 0:
                lo = max(lo, r)
            else:
                hi = min(hi, r)
            if lo >= hi:
                return False
    return hi - lo > 1e-9


def link_paths(sc):
    """``(kind, ends, points)`` of every bond and signal link as drawn
    (clipped at the boxes, through the bends)."""
    from .geometry import _path
    out = []
    for b in sc.bonds:
        out.append(("bond", (b.tail, b.head), _path(sc, b.tail, b.head, b.route)))
    for s in sc.signals:
        out.append(("signal", (s.source, s.target), _path(sc, s.source, s.target, s.route)))
    return out


def _hits(points, ends, boxes, clearance=2.0):
    """Pieces of a path that pass through, or within ``clearance`` px of, a
    box other than its ends' (a link grazing a corner reads as entering it)."""
    return sum(1 for n, box in boxes.items() if n not in ends
               for p, q in zip(points, points[1:])
               if segment_hits_box(p, q, box, shrink=-clearance))


def _columns(sc, boxes):
    """Columns: x-intervals holding boxes, disjoint, left to right; each with
    its members sorted by height."""
    by_x = {}
    for n, node in sc.nodes.items():
        by_x.setdefault(node.x, []).append(n)
    spans = sorted([min(boxes[n][0] for n in ns), max(boxes[n][2] for n in ns), list(ns)]
                   for ns in by_x.values())
    merged = []
    for x0, x1, ns in spans:
        # Columns of separate pieces may overlap: one column then, so that a
        # gap never holds a box.
        if merged and x0 < merged[-1][1] + 1.0:
            merged[-1][1] = max(merged[-1][1], x1)
            merged[-1][2].extend(ns)
        else:
            merged.append([x0, x1, ns])
    return [dict(x0=x0, x1=x1, members=sorted(ns, key=lambda n: boxes[n][1]))
            for x0, x1, ns in merged]


def _free_bands(col, boxes):
    """The free height intervals of a column (``MARGIN`` from every box)."""
    bands, top = [], float("-inf")
    for n in col["members"]:
        y0, y1 = boxes[n][1] - MARGIN, boxes[n][3] + MARGIN
        if y0 > top:
            bands.append((top, y0))
        top = max(top, y1)
    bands.append((top, float("inf")))
    return bands


def _slot(col, n, boxes):
    """The band of the column around box ``n``: up to its neighbours' margins."""
    y0, y1 = boxes[n][1], boxes[n][3]
    above = [boxes[m][3] for m in col["members"] if m != n and boxes[m][3] <= y0 + 1e-9]
    below = [boxes[m][1] for m in col["members"] if m != n and boxes[m][1] >= y1 - 1e-9]
    lo = max(above) + MARGIN if above else y0 - 4 * SPACING
    hi = min(below) - MARGIN if below else y1 + 4 * SPACING
    return min(lo, y0), max(hi, y1)


def _spread(items, lo, hi, centre):
    """Heights for ``items`` (``(key, wanted height)``): in the order of the
    wanted heights, at most :data:`SPACING` apart, around ``centre`` and
    inside ``(lo, hi)``; returns key -> height."""
    items = sorted(items, key=lambda kv: kv[1])
    k = len(items)
    room = hi - lo
    step = min(SPACING, room / (k + 1)) if room < float("inf") else SPACING
    half = step * (k - 1) / 2
    c = min(max(centre, lo + half + step / 2), hi - half - step / 2) if room > 2 * half \
        else (lo + hi) / 2
    return {key: c - half + i * step for i, (key, _) in enumerate(items)}


def route_around_boxes(sc):
    """Reroute, in place, the links of a placed layered scene whose route
    passes through a box they do not connect (see the module docstring).

    Parameters
    ----------
    sc : Scene
        Placed by the layered layout.

    Returns
    -------
    int
        How many links were rerouted.
    """
    boxes = boxes_of(sc)
    links = [(b, b.tail, b.head) for b in sc.bonds] + [(s, s.source, s.target)
                                                        for s in sc.signals]
    drawn = link_paths(sc)
    todo = [(link, a, b) for (link, a, b), (_, ends, pts) in zip(links, drawn)
            if a != b and _hits(pts, ends, boxes)]
    if not todo:
        return 0
    cols = _columns(sc, boxes)
    if _widen_gaps(sc, cols, todo):
        boxes = boxes_of(sc)
        drawn = link_paths(sc)
        todo = [(link, a, b) for (link, a, b), (_, ends, pts) in zip(links, drawn)
                if a != b and _hits(pts, ends, boxes)]
        cols = _columns(sc, boxes)
    col_of = {n: k for k, c in enumerate(cols) for n in c["members"]}
    node = sc.nodes

    # 1. the columns each link crosses, and the free band it crosses them in
    plans, bands_used = [], {}
    for j, (link, a, b) in enumerate(todo):
        ca, cb = col_of[a], col_of[b]
        step = 1 if cb >= ca else -1
        crossed = list(range(ca + step, cb, step)) if ca != cb else []
        xa = cols[ca]["x1"] if step > 0 or ca == cb else cols[ca]["x0"]
        xb = cols[cb]["x0"] if step > 0 and ca != cb else cols[cb]["x1"]
        stations = []
        for c in crossed:
            xc = (cols[c]["x0"] + cols[c]["x1"]) / 2
            f = (xc - xa) / (xb - xa) if xb != xa else 0.5
            want = node[a].y + f * (node[b].y - node[a].y)
            lo, hi = min(_free_bands(cols[c], boxes),
                         key=lambda band: 0.0 if band[0] < want < band[1]
                         else min(abs(want - band[0]), abs(want - band[1])))
            stations.append((c, (lo, hi), want))
            bands_used.setdefault((c, lo, hi), []).append((j, want))
        plans.append(dict(a=a, b=b, ca=ca, cb=cb, step=step, stations=stations))
    heights = {}
    for (c, lo, hi), items in bands_used.items():
        centre = sum(w for _, w in items) / len(items)
        for key, y in _spread(items, lo, hi, centre).items():
            heights[(key, c)] = y

    # 2. where each link leaves and meets its boxes: spread along each side
    sides = {}
    for j, p in enumerate(plans):
        ys = [heights[(j, c)] for c, _, _ in p["stations"]]
        same = p["ca"] == p["cb"]
        side_a = "right" if same or p["step"] > 0 else "left"
        side_b = "right" if same or p["step"] < 0 else "left"
        sides.setdefault((p["a"], side_a), []).append(((j, 0), ys[0] if ys else node[p["b"]].y))
        sides.setdefault((p["b"], side_b), []).append(((j, 1), ys[-1] if ys else node[p["a"]].y))
        p["sides"] = (side_a, side_b)
    # Links that keep their straight route and leave a box on a side push the
    # rerouted ones of that side aside (towards where they go), so that the
    # two do not share their first piece.
    rerouted = {id(link) for link, _, _ in todo}
    kept = set()
    for link, a, b in links:
        if id(link) in rerouted or a == b:
            continue
        for n, other in ((a, link.route[0] if link.route else (node[b].x, node[b].y)),
                         (b, link.route[-1] if link.route else (node[a].x, node[a].y))):
            if other[0] != node[n].x:
                kept.add((n, "right" if other[0] > node[n].x else "left"))
    ends = {}
    for (n, side), items in sides.items():
        lo, hi = _slot(cols[col_of[n]], n, boxes)
        centre = node[n].y
        if (n, side) in kept:
            wanted = sum(y for _, y in items) / len(items)
            away = (boxes[n][3] - boxes[n][1]) / 2 + (len(items) + 1) * SPACING / 2
            centre += away if wanted > centre else -away
        ends.update(_spread(items, lo + 1.0, hi - 1.0, centre))

    # 3. the routes; links within one column run down the gap on its right,
    # each on a track of its own
    tracks = {}
    for j, ((link, a, b), p) in enumerate(zip(todo, plans)):
        def edge(c, side):
            return cols[c]["x1"] + LEAD if side == "right" else cols[c]["x0"] - LEAD
        route = [(edge(p["ca"], p["sides"][0]), ends[(j, 0)])]
        if p["ca"] == p["cb"]:
            k = tracks.get(p["ca"], 0)
            tracks[p["ca"]] = k + 1
            x = route[0][0] + SPACING * k
            route = [(x, ends[(j, 0)]), (x, ends[(j, 1)])]
        else:
            for c, _, _ in p["stations"]:
                y = heights[(j, c)]
                first, last = (cols[c]["x0"], cols[c]["x1"]) if p["step"] > 0 \
                    else (cols[c]["x1"], cols[c]["x0"])
                lead = LEAD if p["step"] > 0 else -LEAD
                route += [(first - lead, y), (last + lead, y)]
            route.append((edge(p["cb"], p["sides"][1]), ends[(j, 1)]))
        old = link.route
        before = _hits(_drawn(sc, a, b, old), (a, b), boxes)
        link.route = tuple((round(x, 1), round(y, 1)) for x, y in route)
        if _hits(_drawn(sc, a, b, link.route), (a, b), boxes) > before:
            link.route = old              # never worse than the layout's own route
    return len(todo)


def _widen_gaps(sc, cols, todo):
    """Widen each gap between columns to give the rerouted links that cross
    it :data:`GAP_PER_LINK` px each (at most :data:`MAX_GAP`): a bundle of
    bonds between two columns is then a fan of distinguishable slopes, not a
    black band. Moves the nodes and bend points right of a widened gap;
    returns whether anything moved."""
    col_of = {n: k for k, c in enumerate(cols) for n in c["members"]}
    count = [0] * max(len(cols) - 1, 0)
    for _, a, b in todo:
        lo, hi = sorted((col_of[a], col_of[b]))
        for g in range(lo, hi):
            count[g] += 1
    shifts, total = [], 0.0
    for g, n in enumerate(count):
        gap = cols[g + 1]["x0"] - cols[g]["x1"]
        total += max(0.0, min(MAX_GAP, 2 * LEAD + GAP_PER_LINK * n) - gap)
        shifts.append((cols[g]["x1"], total))
    if not total:
        return False

    def moved(x):
        extra = 0.0
        for edge, s in shifts:
            if x > edge:
                extra = s
        return round(x + extra, 1)
    for node in sc.nodes.values():
        node.x = moved(node.x)
    for link in list(sc.bonds) + list(sc.signals):
        link.route = tuple((moved(x), y) for x, y in link.route)
    sc.width = round(sc.width + total, 1)
    return True


def _drawn(sc, a, b, route):
    from .geometry import _path
    return _path(sc, a, b, route)
