"""The static drilling equilibrium of a string on bottom: axial force, neutral
point, hook load, the buckling check and the natural frequencies by direction
(note D2 of docs/physics.md).

With the bit on bottom the hook carries the buoyed weight less the weight on
bit ``WOB``; the effective tension along the string is (Lubinski 1950)::

    T(z) = W_below(z) - WOB,      W_below(z) = int_z^L w dz + W_bha,

``w`` the buoyed weight per length of each section. It vanishes at the
neutral point ``z_n``; for one uniform section ``z_n = L - WOB / w``. Above it
the string is in tension, below it in compression.

Buckling: the compressed part must stay straight. The check solves the
continuous stepped string (graded finite elements,
:func:`bondgraph_components.drillstring.eigenshapes.critical_load`) with the model's own
lateral boundary conditions: clamped at the top and held laterally where the
model's shapes vanish (``StringEnergy.lateral_supports``: the bit in the hole
it cuts and the stabilisers, in the drilling model), or with a free bit when
the model's bit is free. A modal model's own critical load converges to it
from above with the mode count, so a string the modal model would hold
straight may in truth have buckled: a weight on bit above the continuous
critical load is refused by name (:class:`BucklingError`), as is a model
whose own lateral stiffness is not positive at the equilibrium.

Along a deviated hole (note W6) ``W_below`` is the component of the weight
along the path, ``int_z^L w cos i + W_bha cos i(L)``, and the hook carries
``W_a - WOB`` with ``W_a`` that component of the whole string's weight: the
friction-free static state, which a rotating string approaches (its wall
friction turns with the sliding direction, almost all into torque).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .layout import StringLayout
from .section import ParameterError
from bondgraph.checks import is_finite_number

# SciPy (0.3 s to import) only in the checks that solve eigenproblems: a
# cached drilling model's payload holds AxialLoads, and loading it must not
# import SciPy.

__all__ = ["AxialLoads", "axial_loads", "BucklingError", "check_buckling", "refuse_buckled",
           "describe_supports", "frequencies_by_direction"]


class BucklingError(ParameterError):
    """The string buckles under the weight on bit: the message names the load,
    the critical load, the compressed sections and what would help."""


@dataclass(frozen=True)
class AxialLoads:
    """The axial equilibrium of a string on bottom.

    Attributes
    ----------
    wob : float
        Weight on bit [N].
    buoyed_weight : float
        Weight of the string in the fluid [N] (sections and BHA body).
    hook_load : float
        ``buoyed_weight - wob`` [N].
    neutral_point : float
        Depth ``z_n`` [m] where the effective tension vanishes (``L`` for
        ``wob = 0``).
    neutral_section : str
        The section holding the neutral point.
    along_hole : AlongHole or None
        The deviated hole (note W6): ``buoyed_weight`` is then the component
        along the path.
    """
    wob: float
    buoyed_weight: float
    hook_load: float
    neutral_point: float
    neutral_section: str
    layout: StringLayout
    along_hole: object = None

    def weight_below(self, z):
        """The (axial) buoyed weight below depth ``z`` [N]."""
        if self.along_hole is None:
            return self.layout.weight_below(z)
        return self.along_hole.axial_weight_below(self.layout, z)

    def tension(self, z):
        """Effective tension ``T(z)`` [N] (positive in tension)."""
        return self.weight_below(z) - self.wob

    def as_dict(self) -> dict:
        out = dict(wob=self.wob, buoyed_weight=self.buoyed_weight,
                   hook_load=self.hook_load, neutral_point=self.neutral_point,
                   neutral_section=self.neutral_section,
                   compressed_length=self.layout.L - self.neutral_point)
        if self.along_hole is not None:
            ah, L = self.along_hole, self.layout.L
            out.update(vertical_buoyed_weight=self.layout.buoyed_weight,
                       side_force_total=ah.integral(0.0, L, "side_force"),
                       friction_capacity=ah.integral(0.0, L, "friction", "side_force"),
                       bit_inclination=float(ah.value("inclination", L)))
        return out


def axial_loads(layout: StringLayout, wob: float, along_hole=None) -> AxialLoads:
    """Hook load and neutral point of ``layout`` with ``wob`` [N] on the bit,
    in a vertical hole or along ``along_hole`` (note W6: the neutral point is
    then the shallowest depth where the axial tension vanishes).

    Raises
    ------
    ParameterError
        ``wob`` negative, or above the string's buoyed weight (the hook would
        have to push).
    """
    W = layout.buoyed_weight if along_hole is None else along_hole.axial_buoyed_weight(layout)
    if not is_finite_number(wob) \
            or wob < 0:
        raise ParameterError(f"wob={wob!r}; expected a weight on bit >= 0 in N")
    if along_hole is not None:
        return _axial_loads_along(layout, float(wob), W, along_hole)
    if wob > W:
        raise ParameterError(
            f"wob={wob:.6g} N is above the string's buoyed weight {W:.6g} N; expected "
            f"0 <= wob <= {W:.6g} N (the hook cannot push the string down)")
    # T(z) = W_below(z) - wob decreases with depth; find its zero.
    depths = layout.depths
    below = layout.weight_below(depths)
    if wob <= below[-1]:
        z_n = layout.L                     # even the BHA body alone carries it
    else:
        k = int(np.nonzero(below >= wob)[0][-1])      # last boundary still in tension
        w = layout.buoyed_weight_per_length[k]
        z_n = float(depths[k] + (below[k] - wob) / w)
    return AxialLoads(wob=float(wob), buoyed_weight=float(W), hook_load=float(W - wob),
                      neutral_point=float(z_n),
                      neutral_section=layout.section_at(min(z_n, layout.L)).name,
                      layout=layout)


def _axial_loads_along(layout, wob, W, along_hole):
    if wob > W:
        raise ParameterError(
            f"wob={wob:.6g} N is above the axial component {W:.6g} N of the string's buoyed "
            f"weight along the hole; expected 0 <= wob <= {W:.6g} N (the hook cannot push "
            f"the string down)")
    # The axial weight below need not fall monotonically (a hole beyond 90 deg
    # climbs): the first zero of the tension from the top, refined by bisection.
    z = np.unique(np.concatenate([np.linspace(0.0, layout.L, 4001), layout.depths]))
    T = along_hole.axial_weight_below(layout, z) - wob
    below = np.flatnonzero(T <= 0)
    if not below.size:
        z_n = layout.L
    elif below[0] == 0:
        z_n = 0.0
    else:
        a, b = z[below[0] - 1], z[below[0]]
        for _ in range(60):
            m = 0.5 * (a + b)
            a, b = (m, b) if along_hole.axial_weight_below(layout, m)[0] > wob else (a, m)
        z_n = float(0.5 * (a + b))
    return AxialLoads(wob=wob, buoyed_weight=float(W), hook_load=float(W - wob),
                      neutral_point=z_n,
                      neutral_section=layout.section_at(min(z_n, layout.L)).name,
                      layout=layout, along_hole=along_hole)


def check_buckling(energy, loads: AxialLoads, supports=None, elements: int = 1200):
    """Refuse a weight on bit above the buckling load (module docstring).

    Parameters
    ----------
    energy : StringEnergy
        The modal model (with foreshortening): its lateral boundary conditions
        (:attr:`~bondgraph_components.drillstring.kinematics.StringEnergy.lateral_supports`)
        are the check's, and its own lateral stiffness gives the model's
        critical load.
    loads : AxialLoads
    supports : sequence of float, optional
        Depths [m] held laterally; by default the model's own. Other supports
        than the model's are refused: the check and the dynamics must share
        their boundary conditions.
    elements : int
        About this many finite elements of the reference (graded).

    Returns
    -------
    dict
        ``critical_bit_load`` (the continuous string, finite elements) and
        ``critical_bit_load_model`` (the modal model's own: the smallest bit
        load that makes its lateral stiffness singular) [N], and the
        ``supports`` [m].
    """
    from scipy.linalg import eigh

    from .eigenshapes import critical_load
    layout = loads.layout
    own = [float(z) for z in energy.lateral_supports]
    if supports is not None and sorted(map(float, supports)) != sorted(own):
        raise ParameterError(
            f"check_buckling: supports={list(supports)!r} m, but the model holds the string "
            f"laterally at {own!r} m; expected the model's own boundary conditions (give "
            f"the string lateral_supports instead)")
    critical = critical_load(layout, supports=own, elements=elements,
                             along_hole=getattr(energy, "along_hole", None))
    n = energy.n_x
    model_critical = np.inf
    if n:
        g = energy.groups["qx"]
        idx = list(range(g.start, g.stop))
        Kw = (energy.stiffness + energy.geometric_stiffness)[np.ix_(idx, idx)]
        F1 = energy.tip_slope_gram()[:n, :n]
        vals = eigh(Kw, F1, eigvals_only=True)
        model_critical = float(vals[vals > 0].min()) if np.any(vals > 0) else 0.0
    checked = dict(critical_bit_load=float(critical), critical_bit_load_model=model_critical,
                   supports=sorted(own))
    refuse_buckled(loads, checked, n_x=n)
    return checked


def describe_supports(supports, L: float) -> str:
    """The lateral boundary conditions in words, for messages and summaries.

    Parameters
    ----------
    supports : sequence of float
        Depths [m] held laterally.
    L : float
        The string's length [m] (the bit's depth).
    """
    others = [round(float(z), 3) for z in supports if float(z) != float(L)]
    if float(L) in map(float, supports):
        return f"lateral supports at the bit and at {others or 'no stabilisers'}"
    return f"a laterally free bit and lateral supports at {others or 'no stabilisers'}"


def refuse_buckled(loads: AxialLoads, checked: dict, n_x: int | None = None) -> None:
    """Refuse ``loads.wob`` above the critical bit loads found by :func:`check_buckling`.

    Parameters
    ----------
    loads : AxialLoads
        The equilibrium at the weight on bit to check.
    checked : dict
        What :func:`check_buckling` returned for this string (its critical
        loads [N] do not depend on the weight on bit): a cached model checks a
        new weight on bit against it without the eigenproblems.
    n_x : int, optional
        Number of lateral modes, for the message.

    Raises
    ------
    BucklingError
        ``loads.wob`` above either critical load.
    """
    layout = loads.layout
    critical, model_critical = checked["critical_bit_load"], checked["critical_bit_load_model"]
    held = describe_supports(checked["supports"], layout.L)
    compressed = [s.name for s, a, b in zip(layout.sections, layout.depths[:-1],
                                             layout.depths[1:]) if b > loads.neutral_point]
    where = (f"the compressed part runs from the neutral point at z = "
             f"{loads.neutral_point:.1f} m (section '{loads.neutral_section}') to the bit at "
             f"z = {layout.L:.1f} m (sections {compressed})")
    if loads.wob > critical:
        raise BucklingError(
            f"the string buckles under wob = {loads.wob / 1e3:.1f} kN: its critical bit load "
            f"with {held} is {critical / 1e3:.1f} kN; {where}. Lower wob, add stabilisers "
            f"or use stiffer drill collars")
    if loads.wob > model_critical:
        raise BucklingError(
            f"the modal model buckles under wob = {loads.wob / 1e3:.1f} kN: its own critical "
            f"bit load with n_x = {n_x} lateral modes is {model_critical / 1e3:.1f} kN; "
            f"{where}")


def frequencies_by_direction(energy, mass, wob=0.0, axial_stiffness=0.0, count=4):
    """Undamped natural frequencies [rad/s] by direction at the equilibrium.

    Each direction's elastic coordinates, with the string's boundary
    conditions while drilling: laterally (``q_x``) clamped at the top and
    under the effective tension of the weight below less ``wob`` (note D4);
    axially (``z, q_z``) free at the top (a constant hook load) and on an
    axial spring ``axial_stiffness`` [N/m] at the bit (the rock, or the
    cutting law's ``n a zeta eps``); in torsion (``q_psi``) clamped at the
    top (a stiff speed controller) and free at the bit (sliding).

    Parameters
    ----------
    energy : StringEnergy
    mass : ndarray (n_q, n_q)
        ``M(q)`` at the equilibrium (the drive's inertia on ``theta`` does not
        matter: ``theta`` is held).
    """
    from scipy.linalg import eigh
    out = {}
    K = energy.stiffness + energy.geometric_stiffness
    g = energy.groups

    def solve(idx, Kb):
        if not idx:
            return []
        vals = eigh(Kb, mass[np.ix_(idx, idx)], eigvals_only=True)
        return [float(np.sign(v) * np.sqrt(abs(v))) for v in vals[:count]]
    idx = list(range(g["qx"].start, g["qx"].stop))
    Kl = K[np.ix_(idx, idx)] - wob * energy.tip_slope_gram()[:len(idx), :len(idx)]
    out["lateral"] = solve(idx, Kl)
    idx = [2] + list(range(g["qz"].start, g["qz"].stop))
    Ka = K[np.ix_(idx, idx)].copy()
    tip = np.concatenate([[1.0], energy.shape_values(1.0)["Z"]])
    Ka += axial_stiffness * np.outer(tip, tip)
    out["axial"] = solve(idx, Ka) if axial_stiffness > 0 else solve(idx[1:], Ka[1:, 1:])
    idx = list(range(g["qpsi"].start, g["qpsi"].stop))
    out["torsional"] = solve(idx, K[np.ix_(idx, idx)])
    return out
