"""Analysis of state equations: linearisation, equilibria, modes, frequency
response and the port-Hamiltonian form.

Numbers appear here (numpy); the derivatives are symbolic and exact, taken on
the staged equations (:mod:`bondgraph.analysis.staged`).
"""

from .linearize import (BodeData, Linearization, Modes, OperatingPoint, equilibrium, linearize,
                        modes)
from .port_hamiltonian import PortHamiltonian, port_hamiltonian

__all__ = ["linearize", "Linearization", "equilibrium", "OperatingPoint", "modes", "Modes",
           "BodeData", "port_hamiltonian", "PortHamiltonian"]
