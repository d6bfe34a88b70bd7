"""Placing a scene: the built-in layered layout, Graphviz's dot, and the
force-directed layouts of networkx."""

from __future__ import annotations

import math
import shlex
import shutil
import subprocess

import networkx as nx


from typing import TYPE_CHECKING

if TYPE_CHECKING:
    pass

from .style import _EDGE_PX, _LEAF_KINDS, _MARGIN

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
    if sc.layout == "dot":
        # dot ranks left to right in columns too (its own splines are not
        # drawn): the same routes around the boxes.
        from .routing import route_around_boxes
        route_around_boxes(sc)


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
    from .routing import route_around_boxes
    route_around_boxes(sc)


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


