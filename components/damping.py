"""Damping: modal damping of the elastic coordinates (eq. 27, physics note 10)
and viscous damping of the bottom's absolute spin (physics note 9).

Modal damping: on every elastic coordinate ``i`` a resistor
``R_i = 2 ξ_i √(k_i m_i)``, with ``k_i`` and ``m_i`` the modal stiffness and
mass (the diagonals of K and of M(q = 0)). It acts on the elastic coordinates,
that is in the rotating frame {1}: rotating damping destabilises lateral modes
above the first lateral critical speed, which for a 1200 m string without
tension stiffening is very low (physics notes 10, 16). Defaults (paper):
``ξ_x = ξ_y = 0.01``, ``ξ_z = 0.1``, ``ξ_ψ = (0.1, 0.2)``.

Bottom damping: ``T_f = R_f (θ̇ + ψ̇(L))`` on the *absolute* speed at the bit
(R_f = 65 N·m·s/rad). The paper's ``T_f = R_f ψ̇`` on the twist rate alone would
give no steady torque and no steady twist, contradicting its Fig. 6.
"""

from __future__ import annotations

import numpy as np

from bondgraph import R
from bondgraph.exceptions import ParameterError

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from components.drillstring import DrillString

__all__ = ["add_modal_damping", "add_bottom_damping", "PAPER_RATIOS"]

#: Damping ratios of the paper's simulations.
PAPER_RATIOS = {"x": 0.01, "y": 0.01, "z": 0.1, "psi": (0.1, 0.2)}


def _ratios(string, ratios):
    e = string.energy
    groups = (("x", e.n_x), ("y", e.n_y), ("z", e.n_z), ("psi", e.n_r))
    out = []
    for key, n in groups:
        value = ratios.get(key, 0.0)
        arr = np.atleast_1d(np.asarray(value, dtype=float))
        if arr.size == 1:
            arr = np.full(n, arr[0])
        elif arr.size < n:
            # The last ratio given applies to the higher modes.
            arr = np.concatenate([arr, np.full(n - arr.size, arr[-1])])
        out.append(arr[:n])
    xi = np.concatenate(out) if out else np.empty(0)
    if np.any(~np.isfinite(xi)) or np.any(xi < 0):
        raise ParameterError(f"modal damping: ratios {ratios!r}; expected finite numbers >= 0")
    return xi


def add_modal_damping(string: DrillString, ratios: dict | None = None) -> np.ndarray:
    """Add ``R_i`` on every elastic coordinate of ``string`` (named ``zeta_<coord>``).

    Parameters
    ----------
    string : DrillString
    ratios : dict, optional
        Maps ``"x"``, ``"y"``, ``"z"``, ``"psi"`` to a damping ratio [-] or a
        sequence of ratios per mode; default :data:`PAPER_RATIOS`.

    Returns
    -------
    numpy.ndarray
        The damping coefficients of the elastic coordinates, in their order.
    """
    ratios = dict(PAPER_RATIOS if ratios is None else ratios)
    unknown = set(ratios) - {"x", "y", "z", "psi"}
    if unknown:
        raise ParameterError(f"modal damping: unknown groups {sorted(unknown)}; expected "
                             f"'x', 'y', 'z', 'psi'")
    xi = _ratios(string, ratios)
    coeffs = string.energy.modal_damping(xi)
    for coord, r in zip(string.coords[4:], coeffs):
        if r > 0:
            string.add(R(f"zeta_{coord}", float(r)))
            string.connect(f"j_{coord}", f"zeta_{coord}")
    return coeffs


def add_bottom_damping(string: DrillString, R_f: float = 65.0, z: float | None = None) -> str:
    """Viscous torque ``−R_f (θ̇ + ψ̇(z))`` at the bit (``z = L`` by default).

    Parameters
    ----------
    string : DrillString
    R_f : float
        Damping coefficient [N·m·s/rad].
    z : float, optional
        Depth [m] (default the bit, ``L``).

    Returns
    -------
    str
        The spin port the damper is bonded to.
    """
    if not isinstance(R_f, (int, float)) or not np.isfinite(R_f) or R_f < 0:
        raise ParameterError(f"bottom damping: R_f={R_f!r}; expected a number >= 0 "
                             f"[N·m·s/rad]")
    z = string.section.L if z is None else z
    port = string.add_spin("bit", z)
    string.add(R("bottom_damping", float(R_f)))
    string.connect(port, "bottom_damping")
    return port
