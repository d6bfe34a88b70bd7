"""Hertzian wall contact (paper eq. 25, physics note 8).

At each contact depth ``z_i`` the centre-line point ``(X, Y)`` of the string
(inertial frame) meets the borehole wall at clearance ``l_c``; the force is
Hertzian, ``k_c δ^{3/2}`` for a penetration ``δ``, and *restoring* (the
printed eq. 25 points away from the wall). Two clearance shapes:

* ``"axis"`` (default, eq. 25 as printed per axis — a square hole)::

      F_x = −k_c max(0, X − l_c)^{3/2} + k_c max(0, −X − l_c)^{3/2},  same for y;

* ``"radial"`` (a round hole), with ``r = √(X² + Y²)``::

      F = −k_c max(0, r − l_c)^{3/2} · (X, Y)/r.

The forces act at the centre line through ``Γ(z_i, q)`` (eqs. 26, 29) — no
``2π`` factor. Defaults (paper): 8 points evenly from 300 m to L,
``l_c = 0.1 m``, ``k_c = 2.5e6 N/m^{3/2}``.
"""

from __future__ import annotations

import numpy as np
import sympy

from bondgraph import MSe
from bondgraph.exceptions import ParameterError

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Sequence
    from components.drillstring import DrillString

__all__ = ["WallContact", "add_wall_contact", "default_contact_depths"]


def default_contact_depths(L: float, first: float = 300.0, count: int = 8) -> tuple:
    """``count`` depths evenly from ``first`` to ``L`` (the paper's 8 points).

    Parameters
    ----------
    L : float
        String length [m].
    first : float
        The first depth [m].
    count : int
        How many points.
    """
    return tuple(float(z) for z in np.linspace(first, L, count))


class WallContact(MSe):
    """The contact force on one axis at one point: a modulated effort source
    whose effort is the wall's force on the string, an expression of the
    string's states.

    Parameters
    ----------
    name : str
    force : sympy.Expr
        The force [N], in the string's state symbols.
    """
    kind = "MSe"

    def __init__(self, name, force):
        super().__init__(name, force)


def add_wall_contact(string: DrillString, depths: Sequence[float] | None = None,
                     clearance: float = 0.1, stiffness: float = 2.5e6,
                     shape: str = "axis") -> tuple:
    """Add Hertzian contact at ``depths`` [m] to a DrillString; returns the depths.

    Each point gets a 2-axis transformer ``contact<i>`` and two
    :class:`WallContact` sources ``wall<i>_x``, ``wall<i>_y``.

    Parameters
    ----------
    string : DrillString
    depths : sequence of float, optional
        Contact depths [m]; default :func:`default_contact_depths`.
    clearance : float
        Radial clearance ``l_c`` to the wall [m].
    stiffness : float
        Hertzian stiffness ``k_c`` [N/m^1.5].
    shape : {"axis", "radial"}
        Contact law per axis, or on the radial distance.
    """
    L = string.section.L
    depths = default_contact_depths(L) if depths is None else tuple(depths)
    for pname, value in (("clearance", clearance), ("stiffness", stiffness)):
        if not isinstance(value, (int, float)) or not np.isfinite(value) or value < 0:
            raise ParameterError(f"wall contact: {pname}={value!r}; expected a number >= 0")
    if shape not in ("axis", "radial"):
        raise ParameterError(f"wall contact: shape={shape!r}; expected 'axis' or 'radial'")
    for i, z in enumerate(depths):
        if not isinstance(z, (int, float)) or not 0 <= z <= L:
            raise ParameterError(f"wall contact: point {i} at z={z!r} m is outside the "
                                 f"string; expected 0 <= z <= L = {L} m")
    k, lc = sympy.Float(stiffness), sympy.Float(clearance)
    for i, z in enumerate(depths):
        X, Y, _ = string.position(z)
        if shape == "axis":
            fx = -k * sympy.Max(0, X - lc) ** 1.5 + k * sympy.Max(0, -X - lc) ** 1.5
            fy = -k * sympy.Max(0, Y - lc) ** 1.5 + k * sympy.Max(0, -Y - lc) ** 1.5
        else:
            r = sympy.sqrt(X ** 2 + Y ** 2 + sympy.Float(1e-300))
            mag = -k * sympy.Max(0, r - lc) ** 1.5 / r
            fx, fy = mag * X, mag * Y
        ports = string.add_point(f"contact{i}", z, axes=("x", "y"))
        for axis, force, port in zip(("x", "y"), (fx, fy), ports):
            string.add(WallContact(f"wall{i}_{axis}", force))
            string.connect(f"wall{i}_{axis}", port)
    return depths
