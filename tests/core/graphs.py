"""Shared helper of the core tests: a graph from elements and (tail, head) bonds."""

from bondgraph import BondGraph


def graph_of(name, elements, bonds):
    bg = BondGraph(name)
    bg.add(*elements)
    for tail, head in bonds:
        bg.connect(tail, head)
    return bg
