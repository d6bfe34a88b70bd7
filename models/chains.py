"""Torsional chain: the case study shared by the core tests and the benchmark.

A fixed-free chain of ``N`` identical segments; segment ``i`` is a shaft of
stiffness ``k`` (compliance ``1/k``) followed by an inertia ``J``. The first
shaft is fixed to the ground, the last inertia is free::

    ground ─/\\/\\─ J1 ─/\\/\\─ J2 ─ ... ─/\\/\\─ JN        (free end)
             k1         k2                kN

Bond graph: a 1-junction per inertia (its angular velocity ``w<i>``) with the
inertia ``J<i>`` on it; the first shaft ``s1`` sits on ``w1`` (its other end
is the ground, at rest); shaft ``s<i>`` (i > 1) sits on a 0-junction ``t<i>``
between ``w<i-1>`` and ``w<i>`` (it twists by their relative velocity)::

    C:s1 ↼ 1:w1 ↼ 0:t2 ↼ 1:w2 ↼ 0:t3 ↼ ... ↼ 1:wN
             ↓       ↓       ↓
            I:J1    C:s2    I:J2   ...

The ``2N`` states are ``p_J<i>`` (momentum) and ``q_s<i>`` (shaft twist,
``θ_i − θ_{i−1}`` with ``θ_0 = 0`` the ground), so that ``q̇_s<i> = ω_i − ω_{i−1}``
and the shaft's torque ``q_s<i>/c`` acts as ``−`` on ``J<i>``, ``+`` on ``J<i−1>``.
The undamped natural frequencies are (fixed-free spring-mass chain)::

    ω_j = 2 √(k/J) · sin((2j − 1) π / (2 (2N + 1))),   j = 1 … N

Examples
--------
>>> from bondgraph import derive_equations
>>> len(derive_equations(torsional_chain(3)).states)
6
"""

from __future__ import annotations

from bondgraph import C, I, BondGraph, One, Zero
from bondgraph.exceptions import ParameterError

__all__ = ["torsional_chain"]


def torsional_chain(N: int, k: float = 1.0, J: float = 1.0) -> BondGraph:
    """A fixed-free torsional chain of ``N`` segments (stiffness ``k``, inertia ``J``).

    Parameters
    ----------
    N : int
        Number of segments (at least 1).
    k, J : float or sympy expression
        Shaft stiffness and segment inertia; numbers become per-element
        parameters (``C_s<i>`` = 1/k, ``I_J<i>`` = J) with those defaults.

    Returns
    -------
    BondGraph
    """
    if not isinstance(N, int) or N < 1:
        raise ParameterError(f"torsional_chain: N = {N!r}; expected a positive integer")
    bg = BondGraph(f"torsional_chain_{N}")
    for i in range(1, N + 1):
        bg.add(One(f"w{i}"), I(f"J{i}", J), C(f"s{i}", 1 / k))
        bg.connect(f"w{i}", f"J{i}")
        if i == 1:
            bg.connect("w1", "s1")
        else:
            bg.add(Zero(f"t{i}"))
            # Bonds point from w<i> towards w<i-1>, so the twist is θ_i − θ_{i-1}
            # for every shaft, as for s1 (bonded from w1).
            bg.connect(f"w{i}", f"t{i}")
            bg.connect(f"t{i}", f"w{i - 1}")
            bg.connect(f"t{i}", f"s{i}")
    return bg
