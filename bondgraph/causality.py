"""Sequential causality assignment (SCAP) and its report.

Order, following Karnopp, Margolis & Rosenberg (System Dynamics, ch. 5):

1. fixed-causality elements (sources, rectangular transformers), each
   followed by propagation through junctions, transformers and gyrators;
2. storage one element at a time, preferring integral causality, each
   followed by propagation, in this order:

   a. multiport fields (they cannot be eliminated);
   b. one-port storage with a nonlinear law;
   c. linear one-port storage;

   within each class in the order the elements were added. When storage
   elements compete (two capacitors in parallel, two inertias geared
   rigidly) the one offered integral causality last takes derivative
   causality: linear storage whenever there is one -- eliminated explicitly,
   where a nonlinear one needs an implicit solve -- whatever the order of
   the elements. Between elements of one class, both choices give the same
   dynamics, and the order lets a model say which keeps the state (the top
   drive's inertia, not its derivative action: ``components/top_drive.py``);
3. resistors not yet decided (resistance causality: the resistor sets the
   effort), each followed by propagation;
4. any bond still open (between junctions and two-ports), arbitrarily.

A storage element left with the other causality is in *derivative causality*;
the equation step eliminates it. A zero-order causal cycle between bond
variables is an *algebraic loop*; both are reported by name. Two fixed
constraints that disagree are a *causal conflict*: an error naming the
elements that imposed them. Nothing here imports numpy or SymPy.

Propagation is linear in the number of bonds: each junction keeps its open
ports and the ports that impose its common variable up to date as bonds are
decided, so that a visit costs O(1) plus the bonds it decides, and every
bond is decided once (``benchmarks/causality_scaling.py``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import networkx as nx

from .elements.base import ExactlyOne, Fixed, Free, Gyrate, Preferred, Transfer
from .elements.twoports import MultiportTF
from .exceptions import CausalityConflictError

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .elements.base import Port
    from .graph import BondGraph, FlatGraph

__all__ = ["assign_causality", "CausalityResult"]


@dataclass(frozen=True)
class CausalityResult:
    """The causality of a bond graph, by element name.

    Attributes
    ----------
    graph : FlatGraph
        The snapshot the causality was assigned on.
    effort_out : dict
        ``{element name: {port name: True when the element sets the effort}}``.
    bonds : tuple
        ``(tail, head, setter)`` per bond, each ``"element.port"``; ``setter`` is
        the end that sets the effort (the causal stroke is at the other end).
    integral, derivative : tuple of str
        Storage elements in integral / derivative causality.
    states : tuple of str
        State names of the integral-causality storage, in order.
    loops : tuple of tuple of str
        Algebraic loops: the non-junction elements on each.
    """
    graph: object
    effort_out: dict
    bonds: tuple
    integral: tuple
    derivative: tuple
    states: tuple
    loops: tuple
    _setter: dict = field(repr=False, default=None)

    @property
    def version(self):
        """The graph version this result was derived from."""
        return self.graph.version

    def port_effort_out(self, port: Port) -> bool:
        """True when ``port``'s element sets the effort on its bond.

        Parameters
        ----------
        port : Port
        """
        return self.effort_out[port.element.name][port.name]

    def report(self) -> str:
        """A readable summary: states, derivative causality, loops, bonds."""
        lines = [f"causality of '{self.graph.name}':",
                 f"  states ({len(self.states)}): {', '.join(self.states) or 'none'}",
                 f"  derivative causality: {', '.join(self.derivative) or 'none'}",
                 "  algebraic loops: " + ("; ".join("{" + ", ".join(l) + "}"
                                                     for l in self.loops) or "none"),
                 "  conflicts: none",
                 f"  bonds ({len(self.bonds)}), effort set by the end marked *:"]
        for tail, head, setter in self.bonds:
            lines.append(f"    {'*' if setter == tail else ' '}{tail} → "
                         f"{head}{'*' if setter == head else ''}")
        return "\n".join(lines)

    def __str__(self):
        return self.report()


def assign_causality(graph: BondGraph | FlatGraph) -> CausalityResult:
    """Assign causality to every bond of ``graph`` (a BondGraph or FlatGraph).

    Parameters
    ----------
    graph : BondGraph or FlatGraph

    Returns
    -------
    CausalityResult

    Raises
    ------
    ValidationError
        If the graph is structurally invalid (every problem listed).
    CausalityConflictError
        If fixed constraints conflict; names the elements that imposed them.
    """
    flat = graph.flatten() if hasattr(graph, "flatten") else graph
    return _Assigner(flat).run()


class _Assigner:
    def __init__(self, flat):
        self.flat = flat
        self.bonds = list(flat.bonds)
        self.bond_of = {}
        for k, b in enumerate(self.bonds):
            self.bond_of[b.tail] = k
            self.bond_of[b.head] = k
        self.setter = [None] * len(self.bonds)   # the Port that sets each bond's effort
        self.origin = [None] * len(self.bonds)   # the element whose decision set it
        self.rules = {name: el.causal_rule() for name, el in flat.elements.items()}
        self.conflicts = []
        # Per junction, kept up to date as bonds are decided, so that visiting a
        # junction costs O(1) plus the bonds it decides: its open ports (in port
        # order) and its "strong" ports (those with effort_out == rule.value).
        self.open = {}
        self.strong = {}
        for name, el in flat.elements.items():
            if isinstance(self.rules[name], ExactlyOne):
                self.open[name] = dict.fromkeys(el._ports.values())
                self.strong[name] = []

    # -- primitives -------------------------------------------------------------
    def other_end(self, port):
        b = self.bonds[self.bond_of[port]]
        return b.head if b.tail == port else b.tail

    def eo(self, port):
        """Whether port's element sets the effort: True/False, or None if open."""
        s = self.setter[self.bond_of[port]]
        return None if s is None else s == port

    def set(self, port, effort_out, origin, queue):
        k = self.bond_of[port]
        want = port if effort_out else self.other_end(port)
        if self.setter[k] is None:
            self.setter[k] = want
            self.origin[k] = origin
            for end in (self.bonds[k].tail, self.bonds[k].head):
                name = end.element.name
                if name in self.open:
                    del self.open[name][end]
                    if (end == want) == self.rules[name].value:
                        self.strong[name].append(end)
                queue.append(end.element)
            return
        if self.setter[k] != want:
            through = [p.element for p in (self.bonds[k].tail, self.bonds[k].head)
                       if p.element.name not in (origin, self.origin[k])]
            via = f" (through {through[0].kind}-junction '{through[0].name}')" \
                if through and through[0].kind in ("0", "1") else ""
            what = "effort" if (through and through[0].kind == "0") else "causality"
            self.conflict(self.bonds[k], [self.origin[k], origin],
                          f"'{self.origin[k]}' and '{origin}' both impose the {what} on "
                          f"bond {self.bonds[k]}{via}: '{self.origin[k]}' makes "
                          f"'{self.setter[k]}' set the effort, '{origin}' requires "
                          f"'{want}' to")

    def conflict(self, where, names, text):
        names = list(dict.fromkeys(n for n in names if n))
        self.conflicts.append((str(where), names, text))

    def propagate(self, queue):
        """Apply the junction and two-port rules until nothing changes.

        Every visit is O(1) apart from the bonds it decides, and each bond is
        decided once, so a propagation costs O(bonds it decides) and the whole
        assignment O(bonds)."""
        while queue:
            el = queue.pop()
            rule = self.rules[el.name]
            if isinstance(rule, Transfer) or isinstance(rule, Gyrate):
                self._two_port(el, rule, queue)
            elif isinstance(rule, ExactlyOne):
                self._junction(el, rule, queue)

    def _two_port(self, el, rule, queue):
        a, b = (el._ports[p] for p in rule.ports)
        same = isinstance(rule, Gyrate)
        for x, y in ((a, b), (b, a)):
            vx = self.eo(x)
            if vx is not None and self.eo(y) is None:
                self.set(y, vx if same else not vx, self.origin[self.bond_of[x]], queue)
        va, vb = self.eo(a), self.eo(b)
        if va is not None and vb is not None and (va == vb) != same:
            self.conflict(el.name, [self.origin[self.bond_of[a]],
                                    self.origin[self.bond_of[b]]],
                          f"{el.kind} '{el.name}': its two ports cannot both "
                          f"{'set' if va else 'receive'} the effort"
                          if not same else
                          f"GY '{el.name}': one port sets the effort, the other not")

    def _junction(self, el, rule, queue):
        v = rule.value
        strong, open_ = self.strong[el.name], self.open[el.name]
        what = "effort" if el.kind == "0" else "flow"
        if len(strong) > 1:
            order = {p: i for i, p in enumerate(el._ports.values())}
            strong = sorted(strong, key=order.__getitem__)
            self.conflict(el.name, [self.origin[self.bond_of[p]] for p in strong],
                          f"{el.kind}-junction '{el.name}': "
                          + " and ".join(f"'{self.origin[self.bond_of[p]]}'" for p in strong)
                          + f" both impose its {what}")
        elif len(strong) == 1:
            origin = self.origin[self.bond_of[strong[0]]]
            for p in list(open_):
                self.set(p, not v, origin, queue)
        elif len(open_) == 1:
            last = next(iter(open_))
            # The origin named is that of the first decided port, in port order.
            known = next((p for p in el._ports.values() if p != last), None)
            self.set(last, v, self.origin[self.bond_of[known]] if known is not None
                     else el.name, queue)
        elif not open_:
            self.conflict(el.name, [self.origin[self.bond_of[p]]
                                    for p in el._ports.values()],
                          f"{el.kind}-junction '{el.name}': no bond imposes its "
                          f"{what} (every neighbour "
                          f"{'takes' if v is False else 'sets'} it)")

    def decide(self, el, effort_out):
        queue = []
        for pname, value in effort_out.items():
            port = el._ports[pname]
            if self.eo(port) is None:
                self.set(port, value, el.name, queue)
        self.propagate(queue)

    # -- the procedure -----------------------------------------------------------
    def run(self):
        elements = list(self.flat.elements.values())
        for el in elements:
            rule = self.rules[el.name]
            if isinstance(rule, Fixed):
                queue = []
                for pname, value in rule.effort_out.items():
                    self.set(el._ports[pname], value, el.name, queue)
                self.propagate(queue)
        storage = sorted((el for el in elements if isinstance(self.rules[el.name], Preferred)),
                         key=self.storage_rank)
        for el in storage:
            self.decide(el, self.rules[el.name].effort_out)
        for el in elements:
            if isinstance(self.rules[el.name], Free):
                self.decide(el, {p: True for p in el._ports})
        for k, b in enumerate(self.bonds):
            if self.setter[k] is None:
                queue = []
                self.set(b.tail, True, b.tail.element.name, queue)
                self.propagate(queue)
        # Final check of every junction and two-port rule.
        for el in elements:
            self.propagate([el])
        if self.conflicts:
            # A rule broken once is seen again on every later visit: report it once.
            self.conflicts = list({(w, text): (w, ns, text)
                                   for w, ns, text in self.conflicts}.values())
            lines = [text for _, _, text in self.conflicts]
            names = sorted({n for _, ns, _ in self.conflicts for n in ns})
            raise CausalityConflictError(
                f"causal conflict in '{self.flat.name}' (elements involved: "
                f"{', '.join(names)}):\n" + "\n".join(f"  - {l}" for l in lines),
                conflicts=[(w, ns) for w, ns, _ in self.conflicts])
        return self.result(elements, storage)

    def storage_rank(self, el):
        """The class of storage in the order it is given integral causality (see
        the module docstring): multiport fields, nonlinear one-ports, linear
        one-ports; the sort is stable, so each class keeps the graph's order."""
        if len(el._ports) > 1:
            return 0
        return 2 if self.rules[el.name].linear else 1

    def result(self, elements, storage):
        effort_out = {el.name: {p: self.eo(port) for p, port in el._ports.items()}
                      for el in elements}
        integral, derivative, states = [], [], []
        storage = set(storage)
        for el in [e for e in elements if e in storage]:
            pref = self.rules[el.name].effort_out
            if all(effort_out[el.name][p] == v for p, v in pref.items()):
                integral.append(el.name)
                states.extend(s.name for s in el.state_symbols())
            else:
                derivative.append(el.name)
        bonds = tuple((str(b.tail), str(b.head), str(self.setter[k]))
                      for k, b in enumerate(self.bonds))
        loops = self.loops(elements, effort_out, set(derivative))
        return CausalityResult(self.flat, effort_out, bonds, tuple(integral),
                               tuple(derivative), tuple(states), loops,
                               _setter=dict(enumerate(self.setter)))

    def _signal_edges(self, g, el, outs, ins, owner):
        """Signals in the causal graph: a block's outputs depend on the inputs it
        feeds through; a sensor's output on the variable it reads; an element's
        power outputs on the signals that modulate it."""
        feed = el.feedthrough() if hasattr(el, "feedthrough") else None
        for o in el.signal_outputs:
            node = ("sig", el.name, o)
            owner[node] = el
            g.add_node(node)
            if feed is not None:
                for i in feed.get(o, ()):
                    g.add_edge(("sig-in", el.name, i), node)
            else:                           # a sensor reads what comes into its port
                for i, _ in ins:
                    g.add_edge(i, node)
        if feed is None:
            for i in el.signal_inputs:
                for o, _ in outs:
                    g.add_edge(("sig-in", el.name, i), o)
        for i in el.signal_inputs:
            owner[("sig-in", el.name, i)] = el

    def loops(self, elements, effort_out, derivative):
        """Zero-order cycles of the causal signal graph between bond variables."""
        g = nx.DiGraph()

        def v(port, kind):
            return (self.bond_of[port], kind)

        owner = {}
        for el in elements:
            rule = self.rules[el.name]
            eo = effort_out[el.name]
            ports = el._ports
            outs, ins = [], []
            for p, port in ports.items():
                # An element outputs the effort at effort-out ports, else the flow.
                outs.append((v(port, "e" if eo[p] else "f"), p))
                ins.append((v(port, "f" if eo[p] else "e"), p))
            for o, _ in outs:
                owner[o] = el
            self._signal_edges(g, el, outs, ins, owner)
            if isinstance(rule, Preferred) or (isinstance(rule, Fixed)
                                               and not isinstance(el, MultiportTF)):
                continue  # outputs depend on states or time (or signals) only
            if isinstance(rule, ExactlyOne):
                strong = next(p for p in ports if eo[p] == rule.value)
                for o, p in outs:
                    if p == strong:
                        for i, q in ins:
                            if q != strong:
                                g.add_edge(i, o)
                    else:
                        g.add_edge(next(i for i, q in ins if q == strong), o)
            elif isinstance(rule, Transfer):
                a, b = rule.ports
                for o, p in outs:
                    other = b if p == a else a
                    kind = o[1]
                    g.add_edge(v(ports[other], kind), o)
            elif isinstance(rule, Gyrate):
                a, b = rule.ports
                for o, p in outs:
                    other = b if p == a else a
                    g.add_edge(v(ports[other], "f" if o[1] == "e" else "e"), o)
            elif isinstance(rule, Free):
                # A resistor's effort depends on its flow; an R-field's on every
                # port's flow.
                for o, _ in outs:
                    for i, _ in ins:
                        g.add_edge(i, o)
            elif isinstance(rule, Fixed):  # multiport transformer
                for o, p in outs:
                    for i, q in ins:
                        if i[1] == o[1] and q != p:
                            g.add_edge(i, o)
        for lk in getattr(self.flat, "links", ()):
            # A link makes the input's value the output's.
            g.add_edge(("sig",) + tuple(lk.source), ("sig-in",) + tuple(lk.target))
        loops = []
        order = {name: i for i, name in enumerate(self.flat.elements)}
        for comp in nx.strongly_connected_components(g):
            if len(comp) < 2 and not any(g.has_edge(n, n) for n in comp):
                continue
            names = []
            for node in comp:
                el = owner.get(node)
                if el is not None and el.kind not in ("0", "1") and el.name not in names:
                    names.append(el.name)
            loops.append(tuple(sorted(names, key=order.__getitem__)))
        return tuple(sorted(loops))
