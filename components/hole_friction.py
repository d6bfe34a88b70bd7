"""Coulomb friction of the hole's wall along the whole string (docs/physics.md,
note W6).

A string lying on the wall of a deviated hole presses on it with the static
side force ``N(z)`` per length of the soft-string solution
(:class:`~bondgraph_components.drillstring.along_hole.AlongHole`). Where it
slides, the wall's friction opposes the contact point's slip velocity, whose
components are the axial velocity ``u_dot(z)`` and the surface speed of the
spin ``r_o(z) Omega(z)``, ``Omega = theta_dot + psi_dot(z)``::

    f(z) = -mu(z) N(z) v / sqrt(|v|^2 + v_eps^2),   v = (u_dot, r_o Omega),

per length: an axial drag ``f_a`` and a torque ``r_o f_t``. A rotating string
therefore drags little axially (the slip is almost all tangential) and a
sliding one turns a torque into drag, as soft-string torque and drag
(Johancsik et al. 1984) has it. ``v_eps`` regularises the sign at rest as the
wall contact's friction does (``contact_regularisation``, note D6): the law is
smooth and compiles into the C loop.

The string is cut into cells (:meth:`AlongHole.friction_cells`), no cell
crossing a section boundary; each cell's force is ``int mu N dz`` over it,
exact for the sampled ``N`` and ``mu``, and acts at its midpoint ``z_k``.
Its generalised forces follow from virtual work through the same rows that
give the cell's velocities, ``u_dot(z_k) = z_dot + Z(z_k) q_z_dot`` and
``Omega(z_k) = theta_dot + Y(z_k) q_psi_dot``, so the field is a pure
dissipator: it absorbs ``sum_k mu N_k |v_k|^2 / sqrt(|v_k|^2 + v_eps^2) >= 0``.

The foreshortening's share of the axial velocity (second order in the lateral
deflection) and the lateral velocity of the centre line are not in ``v``: the
lateral motion's wall friction is that of the contact stations (note D6), whose
force is the dynamic one beyond the static ``N`` (no load is counted twice).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import sympy

from bondgraph import RField
from bondgraph.checks import is_finite_number
from bondgraph.exceptions import ParameterError
from bondgraph_components.drillstring.along_hole import FrictionCells, as_along_hole

if TYPE_CHECKING:
    from numpy.typing import ArrayLike
    from bondgraph_components.drillstring import DrillString

__all__ = ["add_hole_friction", "hole_friction_field", "REGULARISATION_SYMBOL"]

#: The parameter name of ``v_eps`` [m/s] (one for every cell).
REGULARISATION_SYMBOL = "veps_hole"


def hole_friction_field(name: str, axial_rows: ArrayLike, spin_rows: ArrayLike,
                        loads: ArrayLike, radii: ArrayLike,
                        regularisation: float = 0.01) -> RField:
    """The R-field of the distributed wall friction on the ports ``z``,
    ``theta``, ``qz1 ...`` and ``qpsi1 ...`` (the coordinates' rates).

    Parameters
    ----------
    name : str
        The R-field's name.
    axial_rows : array_like (n_z, K)
        The axial shapes ``Z_j(z_k)`` at the cells' midpoints.
    spin_rows : array_like (n_r, K)
        The torsional shapes ``Y_j(z_k)`` there.
    loads : array_like (K,)
        ``int mu N dz`` of each cell [N].
    radii : array_like (K,)
        Each cell's contact radius ``r_o`` [m].
    regularisation : float
        ``v_eps`` [m/s], the parameter :data:`REGULARISATION_SYMBOL`.

    Returns
    -------
    RField
        Bonds point into it: its efforts are the reactions to the friction on
        the string, and the power it absorbs is ``>= 0``.
    """
    Z = np.atleast_2d(np.asarray(axial_rows, dtype=float))
    Y = np.atleast_2d(np.asarray(spin_rows, dtype=float))
    loads = np.asarray(loads, dtype=float)
    radii = np.asarray(radii, dtype=float)
    K = loads.size
    Z = Z.reshape(-1, K) if Z.size else np.zeros((0, K))
    Y = Y.reshape(-1, K) if Y.size else np.zeros((0, K))
    if radii.shape != (K,) or np.any(loads < 0) or np.any(radii <= 0) \
            or not np.all(np.isfinite(np.concatenate([Z.ravel(), Y.ravel(), loads, radii]))):
        raise ParameterError(f"hole friction '{name}': {K} cells with loads {loads!r:.60} and "
                             f"radii {radii!r:.60}; expected finite loads >= 0 and radii > 0, "
                             f"one each")
    if not is_finite_number(regularisation) or regularisation <= 0:
        raise ParameterError(f"hole friction '{name}': regularisation={regularisation!r}; "
                             f"expected a speed > 0 in m/s")
    n_z, n_r = Z.shape[0], Y.shape[0]
    ports = ["z", "theta"] + [f"qz{j + 1}" for j in range(n_z)] \
        + [f"qpsi{j + 1}" for j in range(n_r)]
    veps = sympy.Symbol(REGULARISATION_SYMBOL)

    def law(f):
        fz, fth, fqz, fqp = f[0], f[1], f[2:2 + n_z], f[2 + n_z:]
        e = [sympy.S.Zero] * len(ports)
        for k in range(K):
            v_a = fz + sympy.Add(*[sympy.Float(Z[j, k]) * fqz[j] for j in range(n_z)])
            spin = fth + sympy.Add(*[sympy.Float(Y[j, k]) * fqp[j] for j in range(n_r)])
            r = sympy.Float(radii[k])
            v_t = r * spin
            # The cell's friction per unit slip speed: mu N / |v|_reg.
            c = sympy.Float(loads[k]) / sympy.sqrt(v_a ** 2 + v_t ** 2 + veps ** 2)
            axial, torque = c * v_a, r * c * v_t
            e[0] += axial
            e[1] += torque
            for j in range(n_z):
                e[2 + j] += sympy.Float(Z[j, k]) * axial
            for j in range(n_r):
                e[2 + n_z + j] += sympy.Float(Y[j, k]) * torque
        return e

    field = RField(name, ports, law=law)
    field.defaults[veps] = float(regularisation)
    return field


def add_hole_friction(string: DrillString, cells: int = 40, regularisation: float = 0.01,
                      along_hole: object = None,
                      name: str = "hole_friction") -> FrictionCells | None:
    """Add the distributed wall friction to a DrillString that follows a hole.

    Parameters
    ----------
    string : DrillString
        Built with ``along_hole`` (or give it here).
    cells : int
        About this many friction cells along the string (at least one per
        section); 40 by default.
    regularisation : float
        ``v_eps`` [m/s] of the friction law.
    along_hole : AlongHole or dict, optional
        The hole's side force and friction factors; by default the string's.
    name : str
        The R-field's name inside the string.

    Returns
    -------
    FrictionCells or None
        The cells (their midpoints, lengths, side forces and friction loads),
        also kept as ``string.hole_cells``; None when no cell carries a
        friction load (nothing is added).
    """
    ah = as_along_hole(along_hole) if along_hole is not None else string.along_hole
    if ah is None:
        raise ParameterError(f"hole friction: drill string '{string.name}' follows no hole; "
                             f"expected a string built with along_hole= or along_hole given "
                             f"here")
    layout, energy = string.layout, string.energy
    cells_ = ah.friction_cells(layout, cells)
    string.hole_cells = cells_
    live = cells_.load > 0
    if not np.any(live):
        return None
    shapes = energy.shape_values(cells_.z[live] / layout.L)
    field = hole_friction_field(name, shapes["Z"][:energy.n_z], shapes["Y"][:energy.n_r],
                                cells_.load[live], cells_.radius[live], regularisation)
    string.add(field)
    for port in field.port_names:
        string.connect(f"j_{port}", f"{name}.{port}")
    return cells_
