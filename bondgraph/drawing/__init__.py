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
  (:func:`bondgraph.drawing.layout.layered_layout`; pure Python, no system
  binary);
* ``"dot"``: Graphviz's ``dot`` (left to right, sub-models as clusters) when
  that program is installed, else the layered layout;
* ``"auto"`` (default): ``"dot"`` when Graphviz is installed, else
  ``"layered"``;
* ``"kamada_kawai"``, ``"spring"``: force-directed layouts from networkx.

In the layered and dot layouts a link whose straight route would pass
through a box it does not connect is routed around it
(:mod:`bondgraph.drawing.routing`).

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

from .output import draw, render, to_svg
from .scene import LAYOUTS, Scene, scene

__all__ = ["to_svg", "draw", "render", "scene", "Scene", "LAYOUTS"]
