"""Bond-graph modelling: build a graph, assign causality, derive symbolic
Hamiltonian state equations, generate numeric code, simulate.

The pipeline, one module per stage::

    graph.BondGraph ─► causality.assign_causality ─► equations.derive_equations
        (builder)          (CausalityResult)             (StateEquations, SymPy)
                                         ─► numeric.numeric_model ─► simulate.simulate
                                              (numpy / compiled code)   (SimulationResult)
"""

import os as _os

from . import _interrupt

# Ctrl-C while the command line imports NumPy and SymPy: one line, status 130.
_interrupt.install()

# SymPy memoises expression construction in an LRU cache of 1000 entries by
# default. Graphs with hundreds of states overflow it, and the derivation then
# grows faster than linearly (400-state chain, graph to numeric RHS: 0.42 s with
# the default, 0.25 s with 1e5 entries). SymPy reads the size when it is first
# imported, so this default only applies when bondgraph is imported before
# sympy; a SYMPY_CACHE_SIZE set by the user always wins.
_os.environ.setdefault("SYMPY_CACHE_SIZE", "100000")

from .cached import CachedBuild, cached_build
from .causality import CausalityResult, assign_causality
from .elements import (GY, MGY, MTF, TF, C, CField, Element, I, ICField, IField, MSe, MSf,
                       MultiportTF, One, Port, R, RField, Se, Sf, StickSlip, Zero)
from .equations import StateEquations, derive_equations
from .exceptions import (BondGraphError, CacheError, CausalityConflictError, InvalidPortError,
                         MissingSymbolError, ParameterError, SimulationError,
                         UnresolvableError, ValidationError)
from .delay import Delayed
from .graph import Bond, BondGraph
from .simulate import SimulationResult, simulate
from .symbols import Input, inputs, t

__version__ = "0.1.0"

#: Imported on first use (PEP 562): the analysis package costs ~30 ms of import
#: time that a simulation-only start need not pay.
_LAZY = {"linearize": "analysis", "equilibrium": "analysis"}


def __getattr__(name):
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module 'bondgraph' has no attribute {name!r}")

__all__ = [
    "BondGraph", "Bond", "Port", "Element", "Se", "Sf", "MSe", "MSf", "R", "RField", "StickSlip",
    "C", "I", "CField", "IField", "ICField", "TF", "GY", "MTF", "MGY", "MultiportTF", "Zero", "One",
    "assign_causality", "CausalityResult", "derive_equations", "StateEquations",
    "Input", "inputs", "t", "Delayed", "simulate", "SimulationResult", "linearize",
    "equilibrium", "cached_build", "CachedBuild",
    "BondGraphError", "ValidationError", "InvalidPortError", "ParameterError",
    "CausalityConflictError", "UnresolvableError", "MissingSymbolError", "SimulationError",
    "CacheError",
]
