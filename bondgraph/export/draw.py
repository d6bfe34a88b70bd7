"""Drawings of causal bond graphs: SVG written directly, PNG/PDF through matplotlib.

Each element is drawn as its label ``kind:name`` (``I:mass``, ``1:v``); each
bond as a line with a half-arrow at its head (the direction of positive
power) and, when causality can be assigned, a causal stroke across the end
that *receives* the effort (the other end sets it)::

    Se:F ────⇀| 1:v         F sets the effort; the stroke is at the junction

A stroke at a storage element in derivative causality is drawn in its own
colour (class ``causal-stroke derivative``). Signal links — the graph's own
(:meth:`~bondgraph.BondGraph.link`: sensors, blocks, modulated elements), an
element's state modulating a source (``MSe``, ``MSf``), and any link the
caller passes as ``signals=`` — are dashed lines with an arrow in the
signal's direction (class ``signal``)::

    I:J - - - -> MSe:V           the source's law reads J's state

A sub-model is drawn collapsed (one box, labelled with its instance and model
names, its exposed ports written where the bonds meet it) or, with
``expand=True``, flattened with a labelled dashed frame (a cluster) around
each instance's elements.

Layouts (``layout=``):

* ``"layered"``: the junction structure from left to right, the one-port
  elements stacked above and below their junctions, sub-models as clusters
  (:func:`bondgraph.export.layout.layered_layout`; pure Python, no system
  binary);
* ``"dot"``: Graphviz's ``dot`` (left to right, sub-models as clusters) when
  that program is installed, else the layered layout;
* ``"auto"`` (default): ``"dot"`` when Graphviz is installed, else
  ``"layered"``;
* ``"kamada_kawai"``, ``"spring"``: force-directed layouts from networkx.

Strokes, half-arrows and labels carry SVG classes (``causal-stroke``,
``half-arrow``, ``signal``, ``label``, ...) so tools and tests can find them.

Examples
--------
>>> from bondgraph import BondGraph, Se, One, I
>>> bg = BondGraph("push")
>>> bg.add(Se("F", 1.0), One("v"), I("m", 2.0))
(Se('F'), One('v'), I('m'))
>>> _ = bg.connect("F", "v"); _ = bg.connect("v", "m")
>>> svg = to_svg(bg)
>>> svg.count('class="causal-stroke"')
2
"""

from __future__ import annotations

import math
import os
import shlex
import shutil
import subprocess
import textwrap
from dataclasses import dataclass, field
from xml.sax.saxutils import escape, quoteattr

import networkx as nx

from ..exceptions import BondGraphError, ParameterError

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Sequence
    from ..graph import BondGraph

__all__ = ["to_svg", "draw", "render", "scene", "Scene", "LAYOUTS"]

#: Layout names accepted by :func:`scene`, :func:`to_svg` and :func:`draw`.
LAYOUTS = ("auto", "layered", "dot", "kamada_kawai", "spring")

_FONT_PX = 13
_CHAR_PX = 7.6        # average glyph width at _FONT_PX, for box sizes
_EDGE_PX = 120        # target bond length of the force-directed layouts
_MARGIN = 40
#: Element kinds drawn stacked on their junction when bonded to it alone.
_LEAF_KINDS = ("I", "C", "R")
#: Element kinds whose law may read other elements' states (drawn as signals).
_MODULATED_KINDS = ("MSe", "MSf")


@dataclass
class _Node:
    id: str
    label: str
    kind: str                       # element kind, or "submodel"
    sublabel: str = ""
    group: str = ""                 # sub-model instance path ('' at the top)
    x: float = 0.0
    y: float = 0.0

    @property
    def lines(self):
        """The sub-label (a sub-model's port list) wrapped to a readable width."""
        return textwrap.wrap(self.sublabel, 40) if self.sublabel else []

    @property
    def size(self):
        lines = self.lines
        chars = max([len(self.label)] + [len(x) * 0.85 for x in lines])
        w = chars * _CHAR_PX + (24 if self.kind == "submodel" else 12)
        h = _FONT_PX + 10 + (len(lines) * (_FONT_PX + 1) + 6 if lines else 0)
        return w, h


@dataclass
class _Bond:
    tail: str
    head: str
    #: True if the tail sets the effort, False if the head does, None if unknown
    tail_sets: object = None
    tail_port: str = ""             # port labels shown at sub-model boxes
    head_port: str = ""
    #: an end is a storage element in derivative causality
    derivative: bool = False
    route: tuple = ()               # bend points between the ends


@dataclass
class _Signal:
    """A signal link: ``source``'s output is read by ``target`` (no power)."""
    source: str
    target: str
    route: tuple = ()
    #: read from a modulated source's law (drawn, not laid out)
    implicit: bool = False


@dataclass
class Scene:
    """What a drawing shows, laid out, in pixels.

    Attributes
    ----------
    name : str
        The graph's name.
    nodes : dict
        Node id -> node (``label``, ``kind``, ``group``, centre ``x``, ``y``, ``size``).
    bonds : list
        Bonds (``tail``, ``head``, ``tail_sets``, ``derivative``, ``route``).
    groups : dict
        Sub-model instance path -> model name (the clusters).
    note : str
        Why causality is not drawn, if it is not.
    width, height : float
        Size of the drawing [px].
    signals : list
        Signal links (``source``, ``target``, ``route``, ``implicit``).
    layout : str
        The layout that was used.
    """
    name: str
    nodes: dict
    bonds: list
    groups: dict = field(default_factory=dict)   # path -> model name
    note: str = ""
    width: float = 0.0
    height: float = 0.0
    signals: list = field(default_factory=list)
    layout: str = ""                             # the layout that was used


# -- what to draw --------------------------------------------------------------------
def scene(graph: BondGraph, expand: bool = False, causality: bool = True, layout: str = "auto",
          signals: Sequence | None = None) -> Scene:
    """The laid-out :class:`Scene` of ``graph``.

    Parameters
    ----------
    graph, expand, causality, layout, signals
        As for :func:`to_svg`.
    """
    if layout not in LAYOUTS:
        raise ParameterError(f"layout {layout!r}; expected one of {', '.join(LAYOUTS)}")
    sc = _expanded(graph, causality) if expand else _collapsed(graph, causality)
    sc.signals = _signals(graph, sc, expand, signals)
    _layout(sc, layout)
    return sc


def _label(el):
    return f"{el.kind}:{el.name}"


def _setters(flat, causality):
    """Per flat bond: True when its tail sets the effort; the elements in
    derivative causality; or a note why causality is unknown."""
    if not causality:
        return None, (), ""
    from ..causality import assign_causality
    try:
        cz = assign_causality(flat)
    except BondGraphError as exc:
        first = str(exc).splitlines()[0]
        return None, (), f"causality not assigned: {first}"
    return [setter == tail for tail, head, setter in cz.bonds], set(cz.derivative), ""


def _collapsed(graph, causality):
    nodes = {}
    for el in graph.elements.values():
        nodes[el.name] = _Node(el.name, _label(el), el.kind)
    for inst, sub in graph.submodels.items():
        ports = ", ".join(sub.exposed)
        nodes[inst] = _Node(inst, f"{inst}: {sub.name}", "submodel",
                            sublabel=f"[{ports}]" if ports else "")
    bonds, skipped = [], 0
    for b in graph.bonds:
        ends = []
        for p in (b.tail, b.head):
            if hasattr(p, "element"):
                ends.append((p.element.name, ""))
            elif hasattr(p, "instance"):
                ends.append((p.instance, p.name))
            else:
                ends.append(None)
        if None in ends:
            skipped += 1
            continue
        bonds.append(_Bond(ends[0][0], ends[1][0], None, ends[0][1], ends[1][1]))
    note = ""
    if skipped:
        note = f"{skipped} bond(s) with an unknown end not drawn"
    elif causality:
        try:
            flat = graph.flatten()
        except BondGraphError as exc:
            note = f"causality not assigned: {str(exc).splitlines()[0]}"
        else:
            setters, derivative, note = _setters(flat, causality)
            if setters is not None:
                # The graph's own bonds come last in the flattened snapshot, in order.
                own = setters[len(setters) - len(bonds):]
                for bond, tail_sets in zip(bonds, own):
                    bond.tail_sets = tail_sets
                    bond.derivative = bond.tail in derivative or bond.head in derivative
    return Scene(graph.name, nodes, bonds, note=note)


def _expanded(graph, causality):
    flat = graph.flatten() if hasattr(graph, "flatten") else graph
    # Inside its sub-model's frame an element is labelled by its own name.
    nodes = {}
    for name, el in flat.elements.items():
        group = flat.origin.get(name, "")
        short = name[len(group) + 1:] if group and name.startswith(group + ".") else name
        nodes[name] = _Node(name, f"{el.kind}:{short}", el.kind, group=group)
    setters, derivative, note = _setters(flat, causality)
    bonds = []
    for k, b in enumerate(flat.bonds):
        tail, head = b.tail.element.name, b.head.element.name
        bonds.append(_Bond(tail, head, None if setters is None else setters[k],
                           derivative=tail in derivative or head in derivative))
    groups = {}
    if hasattr(graph, "submodels"):
        def walk(g, prefix):
            for inst, sub in g.submodels.items():
                groups[prefix + inst] = sub.name
                walk(sub, prefix + inst + ".")
        walk(graph, "")
    return Scene(flat.name, nodes, bonds, groups=groups, note=note)


# -- signal links ---------------------------------------------------------------------
def _signal_ends(item):
    """``(source, target)`` names of a signal link given as a pair or as an
    object with ``source`` and ``target``; each end an element, a port, or a
    name ``"element"`` / ``"element.port"``.

    This is the one place that reads a signal link: the core's
    :class:`~bondgraph.graph.Link` (ends :class:`~bondgraph.graph.SignalEnd`, or
    ``(element name, port)`` in a flat graph) and a caller's pairs alike.
    """
    if isinstance(item, (tuple, list)) and len(item) == 2:
        ends = item
    elif hasattr(item, "source") and hasattr(item, "target"):
        ends = (item.source, item.target)
    else:
        raise ParameterError(f"signal link {item!r}: expected a (source, target) pair or an "
                             f"object with .source and .target")
    out = []
    for end in ends:
        if isinstance(end, tuple):             # a flat graph's (element name, port)
            end = end[0]
        if hasattr(end, "element"):            # a Port or a SignalEnd
            end = end.element
        if hasattr(end, "name") and not isinstance(end, str):
            end = end.name
        out.append(str(end))
    return tuple(out)


def _node_of(name, sc):
    """The drawn node of an element name (a sub-model's box when collapsed)."""
    if name in sc.nodes:
        return name
    parts = name.split(".")
    for k in range(len(parts) - 1, 0, -1):
        if ".".join(parts[:k]) in sc.nodes:
            return ".".join(parts[:k])
    return None


def _signals(graph, sc, expand, extra):
    """The signal links to draw: the graph's own links (:meth:`BondGraph.link`),
    modulated sources reading other elements' states, ``graph.signals`` if the
    graph has them, and ``extra``."""
    links = []
    try:
        flat = graph.flatten() if hasattr(graph, "flatten") else graph
    except BondGraphError:
        flat = None
    if flat is not None:
        owner = {}
        for name, el in flat.elements.items():
            for sym in el.state_symbols():
                owner[sym] = name
        for name, el in flat.elements.items():
            if el.kind not in _MODULATED_KINDS:
                continue
            free = set()
            for expr in el.expressions():
                free |= getattr(expr, "free_symbols", set())
            for src in sorted({owner[s] for s in free if s in owner and owner[s] != name}):
                links.append((src, name))
    items = [_signal_ends(i) for i in list(getattr(graph, "signals", None) or ())
             + list(extra or ())]
    # The graph's own links follow the bonds in the layout like the implicit
    # ones: a controller closes loops around the power structure, and layered
    # with the bonds it would turn the power flow back on itself.
    stored = list(getattr(flat, "links", None) or ()) if flat is not None else []
    links = [_signal_ends(i) for i in stored] + links
    bonded = {b.tail for b in sc.bonds} | {b.head for b in sc.bonds}
    out, seen = [], set()
    for k, (src, dst) in enumerate(items + links):
        a, b = _node_of(src, sc), _node_of(dst, sc)
        if a is None or b is None:
            raise ParameterError(f"signal link {src!r} -> {dst!r}: no such element in "
                                 f"'{sc.name}'")
        if a != b and (a, b) not in seen:
            seen.add((a, b))
            # A link between blocks (nodes without bonds) shapes the layout: a
            # controller becomes a piece of its own, laid out in the direction
            # of its signals; its links to sensors and modulated elements are
            # drawn straight across.
            between_blocks = a not in bonded and b not in bonded
            out.append(_Signal(a, b, implicit=k >= len(items) and not between_blocks))
    # Listed links are laid out with the bonds; the implicit ones follow them.
    return [s for s in out if not s.implicit] + [s for s in out if s.implicit]


# -- layout ----------------------------------------------------------------------------
def _layout(sc, layout):
    sc.layout = layout
    if not sc.nodes:
        sc.width, sc.height = 200, 80
        return
    pos = None
    if layout in ("auto", "dot") and shutil.which("dot"):
        pos = _dot_positions(sc)
        sc.layout = "dot" if pos is not None else "layered"
    elif layout == "auto" or layout == "dot":
        sc.layout = "layered"
    if sc.layout == "layered":
        _layered(sc)
        return
    if pos is None:
        pos = _nx_positions(sc, layout)
    _place_scaled(sc, pos)


def _edges(sc):
    """The links that shape a layout: bonds, then listed signal links."""
    return [(b.tail, b.head) for b in sc.bonds] + [(s.source, s.target) for s in sc.signals
                                                    if not s.implicit]


def _leaves(sc):
    """Leaf -> node: I, C and R elements with a single bond, to a node of their
    own sub-model that is not such an element itself; they are drawn stacked
    on that node.

    A node at the end of a chain (at most one other bond) keeps its first leaf
    in the layers when the leaf's bond continues the chain's direction (power
    into the end node, then on into the leaf), so that the chain ends in it,
    as drawn by hand.
    """
    degree, neighbour = {}, {}
    for b in sc.bonds:
        for a, c in ((b.tail, b.head), (b.head, b.tail)):
            degree[a] = degree.get(a, 0) + 1
            neighbour[a] = c

    def one_port(n):
        return sc.nodes[n].kind in _LEAF_KINDS and degree.get(n) == 1
    # A leaf stays in its own sub-model's frame: it is stacked only on a node
    # of the same group.
    leaves = {n: neighbour[n] for n in sc.nodes if one_port(n) and not one_port(neighbour[n])
              and sc.nodes[n].group == sc.nodes[neighbour[n]].group}
    into, out_of = {}, {}
    for b in sc.bonds:
        if b.tail not in leaves and b.head not in leaves:
            out_of[b.tail] = out_of.get(b.tail, 0) + 1
            into[b.head] = into.get(b.head, 0) + 1
    kept = set()
    for b in sc.bonds:
        leaf, anchor = (b.head, b.tail) if b.head in leaves else (b.tail, b.head)
        if leaf not in leaves or anchor in kept:
            continue
        n_in, n_out = into.get(anchor, 0), out_of.get(anchor, 0)
        if n_in + n_out <= 1 and ((leaf == b.head and n_out == 0)
                                  or (leaf == b.tail and n_in == 0)):
            kept.add(anchor)
            del leaves[leaf]
    return leaves


def _layered(sc):
    from .layout import layered_layout
    sizes = {n: node.size for n, node in sc.nodes.items()}
    edges = _edges(sc)
    groups = {n: node.group for n, node in sc.nodes.items()}
    lay = layered_layout(sizes, edges, groups=groups, attached=_leaves(sc))
    pad = _MARGIN + (30 if sc.groups else 0)
    for n, node in sc.nodes.items():
        x, y = lay.position[n]
        node.x, node.y = round(x + pad, 1), round(y + pad, 1)
    routes = [tuple((round(x + pad, 1), round(y + pad, 1)) for x, y in bends)
              for bends in lay.bends]
    for link, route in zip(sc.bonds + sc.signals, routes):
        link.route = route
    sc.width = round(lay.width + 2 * pad, 1)
    sc.height = round(lay.height + 2 * pad + (20 if sc.note else 0), 1)


def _place_scaled(sc, pos):
    """Positions in bond lengths (force-directed, dot) scaled to pixels."""
    # Scale so that a typical bond is _EDGE_PX long, then grow until labels clear.
    lengths = [math.dist(pos[b.tail], pos[b.head]) for b in sc.bonds
               if b.tail != b.head and math.dist(pos[b.tail], pos[b.head]) > 0]
    typical = sorted(lengths)[len(lengths) // 2] if lengths else 1.0
    scale = _EDGE_PX / typical
    ids = list(sc.nodes)
    for _ in range(12):
        if not _overlapping(sc, pos, ids, scale) and not _short_bond(sc, pos, scale):
            break
        scale *= 1.25
    xs = [pos[i][0] * scale for i in ids]
    ys = [-pos[i][1] * scale for i in ids]       # SVG's y grows downwards
    pad = _MARGIN + (30 if sc.groups else 0)
    x0 = min(x - sc.nodes[i].size[0] / 2 for i, x in zip(ids, xs)) - pad
    y0 = min(y - sc.nodes[i].size[1] / 2 for i, y in zip(ids, ys)) - pad
    for i, x, y in zip(ids, xs, ys):
        sc.nodes[i].x, sc.nodes[i].y = round(x - x0, 1), round(y - y0, 1)
    sc.width = round(max(n.x + n.size[0] / 2 for n in sc.nodes.values()) + pad, 1)
    sc.height = round(max(n.y + n.size[1] / 2 for n in sc.nodes.values()) + pad
                      + (20 if sc.note else 0), 1)


def _overlapping(sc, pos, ids, scale):
    for a in range(len(ids)):
        wa, ha = sc.nodes[ids[a]].size
        xa, ya = pos[ids[a]][0] * scale, pos[ids[a]][1] * scale
        for b in range(a + 1, len(ids)):
            wb, hb = sc.nodes[ids[b]].size
            xb, yb = pos[ids[b]][0] * scale, pos[ids[b]][1] * scale
            if abs(xa - xb) < (wa + wb) / 2 + 12 and abs(ya - yb) < (ha + hb) / 2 + 12:
                return True
    return False


def _short_bond(sc, pos, scale, visible=55.0):
    """Whether some bond would show less than ``visible`` pixels between its boxes."""
    for b in sc.bonds:
        t, h = sc.nodes[b.tail], sc.nodes[b.head]
        dx = (pos[b.head][0] - pos[b.tail][0]) * scale
        dy = (pos[b.head][1] - pos[b.tail][1]) * scale
        d = math.hypot(dx, dy)
        if d == 0:
            continue
        inside = 0.0
        for node in (t, h):
            w, hh = node.size
            sx = (w / 2) / abs(dx) if dx else math.inf
            sy = (hh / 2) / abs(dy) if dy else math.inf
            inside += min(sx, sy) * d
        if d - inside < visible:
            return True
    return False


def _nx_positions(sc, layout):
    g = nx.Graph()
    g.add_nodes_from(sc.nodes)
    for u, v in _edges(sc):
        g.add_edge(u, v)
    pos, offset = {}, 0.0
    components = sorted((sorted(c) for c in nx.connected_components(g)),
                        key=lambda c: (-len(c), c[0]))
    for comp in components:
        sub = g.subgraph(comp)
        if len(comp) == 1:
            part = {comp[0]: (0.0, 0.0)}
        elif layout == "spring" or len(comp) > 150:
            part = nx.spring_layout(sub, seed=1)
        else:
            start = nx.circular_layout(sorted(comp))
            part = nx.kamada_kawai_layout(sub, pos=start)
        # Component coordinates in units of a bond length.
        lengths = [math.dist(part[u], part[v]) for u, v in sub.edges if u != v]
        unit = (sorted(lengths)[len(lengths) // 2] if lengths else 1.0) or 1.0
        xs = [part[n][0] / unit for n in comp]
        ys = [part[n][1] / unit for n in comp]
        left = min(xs)
        for n, x, y in zip(comp, xs, ys):
            pos[n] = (x - left + offset, y)
        offset += max(xs) - left + 2.0
    return pos


def _dot_positions(sc):
    """Positions from Graphviz ``dot -Tplain`` (sub-models as clusters); None
    if dot fails."""
    lines = ["digraph G {", "  graph [rankdir=LR, nodesep=0.4, ranksep=0.6];",
             "  node [shape=box, fixedsize=true];", "  edge [dir=none];"]
    ids = {nid: f"n{k}" for k, nid in enumerate(sc.nodes)}
    clusters = {}
    for nid, node in sc.nodes.items():
        clusters.setdefault(node.group, []).append(nid)

    def emit(path, depth):
        indent = "  " * depth
        for nid in clusters.get(path, []):
            w, h = sc.nodes[nid].size
            lines.append(f"{indent}{ids[nid]} [width={w / 72:.3f}, height={h / 72:.3f}];")
        children = sorted(g for g in set(clusters) | set(sc.groups)
                          if g and g.rsplit(".", 1)[0] == path and g != path
                          and (g.count(".") == (path.count(".") + 1 if path else 0)))
        for k, g in enumerate(children):
            lines.append(f'{indent}subgraph "cluster_{g}" {{ label="{g}";')
            emit(g, depth + 1)
            lines.append(f"{indent}}}")
    emit("", 1)
    for u, v in _edges(sc):
        lines.append(f"  {ids[u]} -> {ids[v]};")
    lines.append("}")
    try:
        out = subprocess.run(["dot", "-Tplain"], input="\n".join(lines), text=True,
                             capture_output=True, timeout=20, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    back = {v: k for k, v in ids.items()}
    pos = {}
    for line in out.splitlines():
        parts = shlex.split(line) if line.startswith("node ") else []
        if len(parts) >= 4 and parts[1] in back:
            try:
                pos[back[parts[1]]] = (float(parts[2]) * 72 / _EDGE_PX * 1.2,
                                       float(parts[3]) * 72 / _EDGE_PX * 1.2)
            except ValueError:
                return None
    return pos if len(pos) == len(sc.nodes) else None


# -- geometry --------------------------------------------------------------------------
def _clip(node, tx, ty, pad=3.0):
    """Where the segment from node's centre towards (tx, ty) leaves its box."""
    w, h = node.size
    dx, dy = tx - node.x, ty - node.y
    if dx == 0 and dy == 0:
        return node.x, node.y
    sx = (w / 2 + pad) / abs(dx) if dx else math.inf
    sy = (h / 2 + pad) / abs(dy) if dy else math.inf
    s = min(sx, sy, 1.0)
    return node.x + s * dx, node.y + s * dy


def _path(sc, tail, head, route):
    """The drawn points of a link: clipped at both boxes, through its bends."""
    t, h = sc.nodes[tail], sc.nodes[head]
    first = route[0] if route else (h.x, h.y)
    last = route[-1] if route else (t.x, t.y)
    return [_clip(t, *first), *route, _clip(h, *last)]


def _unit(p, q):
    length = math.hypot(q[0] - p[0], q[1] - p[1])
    if length < 1e-9:
        return None
    return (q[0] - p[0]) / length, (q[1] - p[1]) / length, length


def _group_frames(sc):
    frames = []
    for path in sorted(sc.groups):
        members = [n for n in sc.nodes.values()
                   if n.group == path or n.group.startswith(path + ".")]
        if not members:
            continue
        depth = path.count(".")
        pad = 22 - 6 * min(depth, 2)
        x0 = min(n.x - n.size[0] / 2 for n in members) - pad
        y0 = min(n.y - n.size[1] / 2 for n in members) - pad - 10
        x1 = max(n.x + n.size[0] / 2 for n in members) + pad
        y1 = max(n.y + n.size[1] / 2 for n in members) + pad
        frames.append((path, x0, y0, x1, y1))
    return frames


def _primitives(sc):
    """The drawing as (kind, attributes) primitives, shared by SVG and matplotlib."""
    prims = []
    for path, x0, y0, x1, y1 in _group_frames(sc):
        prims.append(("rect", dict(x=x0, y=y0, w=x1 - x0, h=y1 - y0, cls="submodel-group")))
        prims.append(("text", dict(x=x0 + 6, y=y0 + 13, text=f"{path}: {sc.groups[path]}",
                                   cls="group-label", anchor="start")))
    for b in sc.bonds:
        pts = _path(sc, b.tail, b.head, b.route)
        start, end = _unit(pts[0], pts[1]), _unit(pts[-2], pts[-1])
        if start is None or end is None:
            continue
        prims.append(("line", dict(points=pts, cls="bond")))
        (x1, y1), (x2, y2) = pts[0], pts[-1]
        dx, dy, length = end
        nx_, ny_ = -dy, dx                          # the last piece's left-hand normal
        barb = min(11.0, length / 3)
        prims.append(("line", dict(points=[(x2, y2), (x2 - barb * dx + 0.7 * barb * nx_,
                                                      y2 - barb * dy + 0.7 * barb * ny_)],
                                   cls="half-arrow")))
        if b.tail_sets is not None:
            # The stroke sits at the end that receives the effort, across the
            # piece of the bond that meets it.
            sx, sy = (x2, y2) if b.tail_sets else (x1, y1)
            ux, uy, _ = end if b.tail_sets else start
            cls = "causal-stroke derivative" if b.derivative else "causal-stroke"
            prims.append(("line", dict(points=[(sx + 7 * uy, sy - 7 * ux),
                                               (sx - 7 * uy, sy + 7 * ux)], cls=cls)))
        # Port names at sub-model boxes: the tail's on the left of the bond, the
        # head's on its right, so that on a short bond they do not overlap.
        for port, (ex, ey), (ux, uy, _), sign in ((b.tail_port, (x1, y1), start, 1),
                                                  (b.head_port, (x2, y2), end, -1)):
            if port:
                prims.append(("text", dict(x=ex + sign * (16 * ux + 10 * uy),
                                           y=ey + sign * (16 * uy - 10 * ux) + 4,
                                           text=port, cls="port-label", anchor="middle")))
    for s in sc.signals:
        pts = _path(sc, s.source, s.target, s.route)
        end = _unit(pts[-2], pts[-1])
        if end is None:
            continue
        prims.append(("line", dict(points=pts, cls="signal")))
        (x2, y2), (dx, dy, length) = pts[-1], end
        a = min(9.0, length / 2)
        prims.append(("polygon", dict(points=[(x2, y2), (x2 - a * dx - 0.45 * a * dy,
                                                         y2 - a * dy + 0.45 * a * dx),
                                              (x2 - a * dx + 0.45 * a * dy,
                                               y2 - a * dy - 0.45 * a * dx)],
                                      cls="signal-arrow")))
    for node in sc.nodes.values():
        w, h = node.size
        cls = "submodel" if node.kind == "submodel" else (
            "junction" if node.kind in ("0", "1") else "element")
        prims.append(("rect", dict(x=node.x - w / 2, y=node.y - h / 2, w=w, h=h, cls=cls)))
        if node.sublabel:
            top = node.y - h / 2
            prims.append(("text", dict(x=node.x, y=top + _FONT_PX + 5, text=node.label,
                                       cls="label", anchor="middle")))
            for i, line in enumerate(node.lines):
                prims.append(("text", dict(x=node.x, y=top + 2 * _FONT_PX + 10
                                           + i * (_FONT_PX + 1), text=line,
                                           cls="port-list", anchor="middle")))
        else:
            prims.append(("text", dict(x=node.x, y=node.y + _FONT_PX / 2 - 1, text=node.label,
                                       cls="label", anchor="middle")))
    if sc.note:
        prims.append(("text", dict(x=10, y=sc.height - 10, text=sc.note, cls="note",
                                   anchor="start")))
    return prims


# -- output ------------------------------------------------------------------------------
_STROKE = "#c0392b"
_DERIVATIVE = "#e67e22"
_SIGNAL = "#1f7a4d"
_STYLE = f"""
  .bond, .half-arrow {{ stroke: #222; stroke-width: 1.6; fill: none; }}
  .causal-stroke {{ stroke: {_STROKE}; stroke-width: 2.2; }}
  .causal-stroke.derivative {{ stroke: {_DERIVATIVE}; stroke-width: 3; }}
  .signal {{ stroke: {_SIGNAL}; stroke-width: 1.3; stroke-dasharray: 6 4; fill: none; }}
  .signal-arrow {{ fill: {_SIGNAL}; stroke: none; }}
  .element {{ fill: #fff; stroke: #999; stroke-width: 0.8; rx: 3; }}
  .junction {{ fill: #fff; stroke: none; }}
  .submodel {{ fill: #eef3fb; stroke: #3367a8; stroke-width: 1.4; rx: 6; }}
  .submodel-group {{ fill: none; stroke: #3367a8; stroke-width: 1; stroke-dasharray: 5 4; rx: 8; }}
  .label {{ font-size: 13px; fill: #111; }}
  .port-list, .port-label, .group-label {{ font-size: 11px; fill: #3367a8; }}
  .note {{ font-size: 11px; fill: #a33; }}
"""

_MPL = {"bond": dict(color="#222", lw=1.6), "half-arrow": dict(color="#222", lw=1.6),
        "causal-stroke": dict(color=_STROKE, lw=2.2),
        "causal-stroke derivative": dict(color=_DERIVATIVE, lw=3.0),
        "signal": dict(color=_SIGNAL, lw=1.3, ls=(0, (6, 4))),
        "signal-arrow": dict(fc=_SIGNAL, ec="none", lw=0),
        "element": dict(fc="#fff", ec="#999", lw=0.8),
        "junction": dict(fc="#fff", ec="none", lw=0),
        "submodel": dict(fc="#eef3fb", ec="#3367a8", lw=1.4),
        "submodel-group": dict(fc="none", ec="#3367a8", lw=1.0, ls="--")}


def _svg_points(points):
    return " ".join(f"{x:.1f},{y:.1f}" for x, y in points)


def to_svg(graph: BondGraph, expand: bool = False, causality: bool = True,
           layout: str = "auto", signals: Sequence | None = None) -> str:
    """The SVG text of a drawing of ``graph``.

    Parameters
    ----------
    graph : BondGraph
    expand : bool
        Draw sub-models flattened (inside labelled dashed frames) instead of as
        boxes.
    causality : bool
        Draw causal strokes (when causality can be assigned; otherwise a note
        says why not).
    layout : {"auto", "layered", "dot", "kamada_kawai", "spring"}
        ``"auto"`` uses Graphviz ``dot`` if installed, else ``"layered"``
        (see the module docstring).
    signals : sequence, optional
        Extra signal links to draw, each a ``(source, target)`` pair of
        element names (or elements, or ports) or an object with ``source`` and
        ``target``.

    Returns
    -------
    str
    """
    return _svg(scene(graph, expand, causality, layout, signals))


def _svg(sc):
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{sc.width:g}" '
           f'height="{sc.height:g}" viewBox="0 0 {sc.width:g} {sc.height:g}" '
           f'font-family="DejaVu Sans, Helvetica, Arial, sans-serif">',
           f"<title>{escape(sc.name)}</title>", f"<style>{_STYLE}</style>"]
    for kind, a in _primitives(sc):
        if kind == "line" and len(a["points"]) == 2:
            (x1, y1), (x2, y2) = a["points"]
            out.append(f'<line class="{a["cls"]}" x1="{x1:.1f}" y1="{y1:.1f}" '
                       f'x2="{x2:.1f}" y2="{y2:.1f}"/>')
        elif kind == "line":
            out.append(f'<polyline class="{a["cls"]}" points="{_svg_points(a["points"])}"/>')
        elif kind == "polygon":
            out.append(f'<polygon class="{a["cls"]}" points="{_svg_points(a["points"])}"/>')
        elif kind == "rect":
            out.append(f'<rect class="{a["cls"]}" x="{a["x"]:.1f}" y="{a["y"]:.1f}" '
                       f'width="{a["w"]:.1f}" height="{a["h"]:.1f}"/>')
        else:
            out.append(f'<text class="{a["cls"]}" x="{a["x"]:.1f}" y="{a["y"]:.1f}" '
                       f'text-anchor={quoteattr(a["anchor"])}>{escape(a["text"])}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def draw(graph: BondGraph, path: str | os.PathLike, expand: bool = False,
         causality: bool = True, layout: str = "auto", dpi: int = 150,
         signals: Sequence | None = None) -> str | os.PathLike:
    """Draw ``graph`` into a file.

    Parameters
    ----------
    graph : BondGraph
    path : str or path-like
        ``.svg`` (written directly), ``.png`` or ``.pdf`` (through
        matplotlib). The file is written atomically.
    expand, causality, layout, signals
        As for :func:`to_svg`.
    dpi : int
        Resolution of a PNG [dots per inch]; the scene's pixel is 1/100 inch.

    Returns
    -------
    path
    """
    _check_extension(path)
    return render(scene(graph, expand, causality, layout, signals), path, dpi)


def _check_extension(path):
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in (".svg", ".png", ".pdf"):
        raise ParameterError(f"cannot draw into '{path}': expected a .svg, .png or .pdf file")
    return ext


def render(sc: Scene, path: str | os.PathLike, dpi: int = 150) -> str | os.PathLike:
    """Write a laid-out :class:`Scene` (from :func:`scene`) into a file.

    Parameters
    ----------
    sc : Scene
    path : str or path-like
        ``.svg``, ``.png`` or ``.pdf``; written atomically.
    dpi : int
        Resolution of a PNG [dots per inch]; the scene's pixel is 1/100 inch.

    Returns
    -------
    path
    """
    from ..results import atomic_write
    ext = _check_extension(path)
    if ext == ".svg":
        text = _svg(sc)
        with atomic_write(path, "w") as fh:
            fh.write(text)
        return path
    fig = _figure(sc, dpi)
    from ..plotting import save_figure
    return save_figure(fig, path, dpi=dpi)


def _figure(sc, dpi):
    from matplotlib.figure import Figure
    from matplotlib.patches import FancyBboxPatch, Polygon, Rectangle
    fig = Figure(figsize=(max(sc.width, 1) / 100, max(sc.height, 1) / 100), dpi=dpi)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, sc.width)
    ax.set_ylim(sc.height, 0)
    ax.set_axis_off()
    pt = 72 / 100                       # one scene pixel in points
    for kind, a in _primitives(sc):
        style = _MPL.get(a["cls"], {})
        if kind == "line":
            xs, ys = zip(*a["points"])
            ax.plot(xs, ys, color=style["color"], lw=style["lw"], ls=style.get("ls", "-"),
                    solid_capstyle="round", zorder=1)
        elif kind == "polygon":
            ax.add_patch(Polygon(a["points"], closed=True, zorder=1, **style))
        elif kind == "rect":
            if a["cls"] in ("element", "submodel", "submodel-group"):
                patch = FancyBboxPatch((a["x"], a["y"]), a["w"], a["h"],
                                       boxstyle="round,pad=0,rounding_size=4", zorder=2,
                                       **style)
            else:
                patch = Rectangle((a["x"], a["y"]), a["w"], a["h"], zorder=2, **style)
            ax.add_patch(patch)
        else:
            size = 13 if a["cls"] == "label" else 11
            color = {"label": "#111", "note": "#a33"}.get(a["cls"], "#3367a8")
            ax.text(a["x"], a["y"], a["text"], fontsize=size * pt, color=color,
                    ha={"middle": "center", "start": "left"}[a["anchor"]],
                    va="baseline", zorder=3)
    return fig
