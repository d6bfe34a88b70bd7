"""Drawings of causal bond graphs: SVG written directly, PNG/PDF through matplotlib.

Each element is drawn as its label ``kind:name`` (``I:mass``, ``1:v``); each
bond as a line with a half-arrow at its head (the direction of positive
power) and, when causality can be assigned, a causal stroke across the end
that *receives* the effort (the other end sets it)::

    Se:F ────⇀| 1:v         F sets the effort; the stroke is at the junction

A sub-model is drawn collapsed (one box, labelled with its instance and model
names, its exposed ports written where the bonds meet it) or, with
``expand=True``, flattened with a dashed frame around each instance's
elements.

The layout is Graphviz's ``dot`` when that program is installed (and
``layout="auto"`` or ``"dot"``), otherwise a Kamada–Kawai layout from
networkx; no system binary is needed. Strokes, half-arrows and labels carry
SVG classes (``causal-stroke``, ``half-arrow``, ``label``, ...) so tools and
tests can find them.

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

__all__ = ["to_svg", "draw", "scene", "Scene"]

_FONT_PX = 13
_CHAR_PX = 7.6        # average glyph width at _FONT_PX, for box sizes
_EDGE_PX = 120        # target bond length
_MARGIN = 40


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


@dataclass
class Scene:
    """What a drawing shows: nodes with positions, bonds, sub-model groups."""
    name: str
    nodes: dict
    bonds: list
    groups: dict = field(default_factory=dict)   # path -> model name
    note: str = ""
    width: float = 0.0
    height: float = 0.0


# -- what to draw --------------------------------------------------------------------
def scene(graph, expand=False, causality=True, layout="auto"):
    """The laid-out :class:`Scene` of ``graph`` (see :func:`to_svg`)."""
    if layout not in ("auto", "dot", "kamada_kawai", "spring"):
        raise ParameterError(f"layout {layout!r}; expected 'auto', 'dot', 'kamada_kawai' "
                             f"or 'spring'")
    sc = _expanded(graph, causality) if expand else _collapsed(graph, causality)
    _layout(sc, layout)
    return sc


def _label(el):
    return f"{el.kind}:{el.name}"


def _setters(flat, causality):
    """Per flat bond: True when its tail sets the effort; or a note why unknown."""
    if not causality:
        return None, ""
    from ..causality import assign_causality
    try:
        cz = assign_causality(flat)
    except BondGraphError as exc:
        first = str(exc).splitlines()[0]
        return None, f"causality not assigned: {first}"
    return [setter == tail for tail, head, setter in cz.bonds], ""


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
            setters, note = _setters(flat, causality)
            if setters is not None:
                # The graph's own bonds come last in the flattened snapshot, in order.
                own = setters[len(setters) - len(bonds):]
                for bond, tail_sets in zip(bonds, own):
                    bond.tail_sets = tail_sets
    return Scene(graph.name, nodes, bonds, note=note)


def _expanded(graph, causality):
    flat = graph.flatten() if hasattr(graph, "flatten") else graph
    nodes = {name: _Node(name, _label(el), el.kind, group=flat.origin.get(name, ""))
             for name, el in flat.elements.items()}
    setters, note = _setters(flat, causality)
    bonds = []
    for k, b in enumerate(flat.bonds):
        bonds.append(_Bond(b.tail.element.name, b.head.element.name,
                           None if setters is None else setters[k]))
    groups = {}
    if hasattr(graph, "submodels"):
        def walk(g, prefix):
            for inst, sub in g.submodels.items():
                groups[prefix + inst] = sub.name
                walk(sub, prefix + inst + ".")
        walk(graph, "")
    return Scene(flat.name, nodes, bonds, groups=groups, note=note)


# -- layout ----------------------------------------------------------------------------
def _layout(sc, layout):
    if not sc.nodes:
        sc.width, sc.height = 200, 80
        return
    pos = None
    if layout in ("auto", "dot") and shutil.which("dot"):
        pos = _dot_positions(sc)
    if pos is None:
        pos = _nx_positions(sc, layout)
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
    for b in sc.bonds:
        g.add_edge(b.tail, b.head)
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
    """Positions from Graphviz ``dot -Tplain``; None if dot fails."""
    lines = ["graph G {", "  graph [rankdir=LR, nodesep=0.4, ranksep=0.6];",
             "  node [shape=box, fixedsize=true];"]
    ids = {nid: f"n{k}" for k, nid in enumerate(sc.nodes)}
    for nid, node in sc.nodes.items():
        w, h = node.size
        lines.append(f"  {ids[nid]} [width={w / 72:.3f}, height={h / 72:.3f}];")
    for b in sc.bonds:
        lines.append(f"  {ids[b.tail]} -- {ids[b.head]};")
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


def _primitives(sc):
    """The drawing as (kind, attributes) primitives, shared by SVG and matplotlib."""
    prims = []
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
        prims.append(("rect", dict(x=x0, y=y0, w=x1 - x0, h=y1 - y0, cls="submodel-group")))
        prims.append(("text", dict(x=x0 + 6, y=y0 + 13, text=f"{path}: {sc.groups[path]}",
                                   cls="group-label", anchor="start")))
    for b in sc.bonds:
        t, h = sc.nodes[b.tail], sc.nodes[b.head]
        x1, y1 = _clip(t, h.x, h.y)
        x2, y2 = _clip(h, t.x, t.y)
        length = math.hypot(x2 - x1, y2 - y1)
        if length < 1e-9:
            continue
        dx, dy = (x2 - x1) / length, (y2 - y1) / length
        nx_, ny_ = -dy, dx                          # the bond's left-hand normal
        prims.append(("line", dict(x1=x1, y1=y1, x2=x2, y2=y2, cls="bond")))
        barb = min(11.0, length / 3)
        prims.append(("line", dict(x1=x2, y1=y2, x2=x2 - barb * dx + 0.7 * barb * nx_,
                                   y2=y2 - barb * dy + 0.7 * barb * ny_, cls="half-arrow")))
        if b.tail_sets is not None:
            # The stroke sits at the end that receives the effort.
            sx, sy = (x2, y2) if b.tail_sets else (x1, y1)
            prims.append(("line", dict(x1=sx - 7 * nx_, y1=sy - 7 * ny_, x2=sx + 7 * nx_,
                                       y2=sy + 7 * ny_, cls="causal-stroke")))
        for port, (ex, ey), sign in ((b.tail_port, (x1, y1), 1), (b.head_port, (x2, y2), -1)):
            if port:
                prims.append(("text", dict(x=ex + sign * 16 * dx - 10 * nx_,
                                           y=ey + sign * 16 * dy - 10 * ny_ + 4,
                                           text=port, cls="port-label", anchor="middle")))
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
_STYLE = """
  .bond, .half-arrow { stroke: #222; stroke-width: 1.6; fill: none; }
  .causal-stroke { stroke: #c0392b; stroke-width: 2.2; }
  .element { fill: #fff; stroke: #999; stroke-width: 0.8; rx: 3; }
  .junction { fill: #fff; stroke: none; }
  .submodel { fill: #eef3fb; stroke: #3367a8; stroke-width: 1.4; rx: 6; }
  .submodel-group { fill: none; stroke: #3367a8; stroke-width: 1; stroke-dasharray: 5 4; rx: 8; }
  .label { font-size: 13px; fill: #111; }
  .port-list, .port-label, .group-label { font-size: 11px; fill: #3367a8; }
  .note { font-size: 11px; fill: #a33; }
"""

_MPL = {"bond": dict(color="#222", lw=1.6), "half-arrow": dict(color="#222", lw=1.6),
        "causal-stroke": dict(color="#c0392b", lw=2.2),
        "element": dict(fc="#fff", ec="#999", lw=0.8),
        "junction": dict(fc="#fff", ec="none", lw=0),
        "submodel": dict(fc="#eef3fb", ec="#3367a8", lw=1.4),
        "submodel-group": dict(fc="none", ec="#3367a8", lw=1.0, ls="--")}


def to_svg(graph, expand=False, causality=True, layout="auto"):
    """The SVG text of a drawing of ``graph``.

    Parameters
    ----------
    graph : BondGraph
    expand : bool
        Draw sub-models flattened (inside dashed frames) instead of as boxes.
    causality : bool
        Draw causal strokes (when causality can be assigned; otherwise a note
        says why not).
    layout : {"auto", "dot", "kamada_kawai", "spring"}
        ``"auto"`` uses Graphviz ``dot`` if installed, else Kamada–Kawai.
    """
    sc = scene(graph, expand, causality, layout)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{sc.width:g}" '
           f'height="{sc.height:g}" viewBox="0 0 {sc.width:g} {sc.height:g}" '
           f'font-family="DejaVu Sans, Helvetica, Arial, sans-serif">',
           f"<title>{escape(sc.name)}</title>", f"<style>{_STYLE}</style>"]
    for kind, a in _primitives(sc):
        if kind == "line":
            out.append(f'<line class="{a["cls"]}" x1="{a["x1"]:.1f}" y1="{a["y1"]:.1f}" '
                       f'x2="{a["x2"]:.1f}" y2="{a["y2"]:.1f}"/>')
        elif kind == "rect":
            out.append(f'<rect class="{a["cls"]}" x="{a["x"]:.1f}" y="{a["y"]:.1f}" '
                       f'width="{a["w"]:.1f}" height="{a["h"]:.1f}"/>')
        else:
            out.append(f'<text class="{a["cls"]}" x="{a["x"]:.1f}" y="{a["y"]:.1f}" '
                       f'text-anchor={quoteattr(a["anchor"])}>{escape(a["text"])}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def draw(graph, path, expand=False, causality=True, layout="auto", dpi=150):
    """Draw ``graph`` into ``path``: ``.svg`` directly, ``.png`` or ``.pdf``
    through matplotlib. The file is written atomically; returns the path."""
    from ..results import atomic_write
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext == ".svg":
        text = to_svg(graph, expand, causality, layout)
        with atomic_write(path, "w") as fh:
            fh.write(text)
        return path
    if ext not in (".png", ".pdf"):
        raise ParameterError(f"cannot draw into '{path}': expected a .svg, .png or .pdf file")
    fig = _figure(scene(graph, expand, causality, layout), dpi)
    from ..plotting import save_figure
    return save_figure(fig, path, dpi=dpi)


def _figure(sc, dpi):
    from matplotlib.figure import Figure
    from matplotlib.patches import FancyBboxPatch, Rectangle
    fig = Figure(figsize=(max(sc.width, 1) / 100, max(sc.height, 1) / 100), dpi=dpi)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, sc.width)
    ax.set_ylim(sc.height, 0)
    ax.set_axis_off()
    pt = 72 / 100                       # one scene pixel in points
    for kind, a in _primitives(sc):
        style = _MPL.get(a["cls"], {})
        if kind == "line":
            ax.plot([a["x1"], a["x2"]], [a["y1"], a["y2"]], color=style["color"],
                    lw=style["lw"], solid_capstyle="round", zorder=1)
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
