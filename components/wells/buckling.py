"""Buckling of the string in the inclined hole: sinusoidal and helical critical
loads, and a check of a torque-and-drag state against them, grouped by hole
section, string section and depth.

Critical compressive loads (``EI`` bending stiffness, ``w`` buoyed weight per length,
``I`` inclination, ``r = (D_hole - OD)/2`` the radial clearance):

* sinusoidal, inclined hole (Dawson & Paslay 1984, *Drillpipe buckling in inclined
  holes*, JPT 36(10), SPE-11167): ``F_s = 2 sqrt(EI w sin I / r)``;
* helical, inclined hole, two published constants:
  Chen, Lin & Cheatham 1990 (*Tubing and casing buckling in horizontal wells*,
  JPT 42(2), SPE-19176): ``F_h = 2 sqrt(2) sqrt(EI w sin I / r)``
  (``= sqrt(2) F_s``); Wu & Juvkam-Wold 1993 (*Study of helical buckling of pipes in
  horizontal wells*, SPE-25503), for a pipe being loaded:
  ``F_h = 2 (2 sqrt(2) - 1) sqrt(EI w sin I / r)`` (``= (2 sqrt(2) - 1) F_s``, 1.83 F_s).
  Note that the helical constants multiply ``sqrt(EI w sin I / r)``, not ``F_s``.
* vertical hole (``sin I -> 0``, where the forms above vanish): the compressive load at
  the bottom of a long string standing on its weight, ``F_s,v = 2.55 (EI w^2)^(1/3)``
  and ``F_h,v = 5.55 (EI w^2)^(1/3)`` as tabulated by Wu & Juvkam-Wold (1993, above;
  and Wu, Juvkam-Wold & Lu 1993, *Helical buckling of pipes in extended reach and
  horizontal wells*, J. Energy Resour. Technol. 115). These are not Lubinski's 1.94 (pinned bit, a short tension
  zone) nor Airy's 1.0188 (a free bit; docs/physics.md note D2): the boundary
  conditions differ, and they are the engineering convention this check follows.

**Decision:** the critical load used is the larger of the inclined and the vertical
form, element by element: the wall's support of the low side only adds to the
column's own resistance, and without the floor a vertical element would be flagged
at any compression.

**Decision (curvature):** with ``support="contact"`` the wall's support per length is
the soft-string side force ``n`` (gravity and curvature times the axial force)
instead of its gravity part ``w sin I``: ``F = 2 sqrt(EI n / r)``. In a build under
compression ``n = w sin I + F kappa``, and the onset ``F = 2 sqrt(EI (w sin I + F
kappa) / r)`` solves to ``F_s = (2 EI kappa / r) (1 + sqrt(1 + r w sin I / (EI
kappa^2)))``, which tends to Dawson-Paslay as ``kappa -> 0``. This reproduces the effect
Wu & Juvkam-Wold (1995, *The effect of wellbore curvature on tubular buckling and
lockup*, J. Energy Resour. Technol. 117) describe (a curved hole holds the compressed
pipe against its outer side and raises the loads); their own equations were not
available to check against here, so this is our derivation, not theirs, and it is not
the default. In a drop section it lowers the loads (the curvature pulls the pipe
away from the low side).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from bondgraph.exceptions import ParameterError

from .hole import radial_clearance
from .torque_drag import TorqueDragResult

__all__ = ["sinusoidal_critical_load", "helical_critical_load", "vertical_critical_loads",
           "critical_loads", "BucklingInterval", "BucklingReport", "buckling_check",
           "HELICAL_MODELS"]

#: Helical constants multiplying ``sqrt(EI w sin I / r)``.
HELICAL_MODELS = {"chen": 2.0 * math.sqrt(2.0), "wu": 2.0 * (2.0 * math.sqrt(2.0) - 1.0)}
#: Vertical-hole constants multiplying ``(EI w^2)^(1/3)`` (Wu, Juvkam-Wold & Lu 1993).
VERTICAL_SINUSOIDAL, VERTICAL_HELICAL = 2.55, 5.55
STATES = ("none", "sinusoidal", "helical")


def _support(ei, w, inclination, r):
    ei, w, inc, r = (np.asarray(x, dtype=float) for x in (ei, w, inclination, r))
    if np.any(r <= 0):
        raise ParameterError(f"buckling: radial clearance {float(np.min(r))!r} m; expected > 0")
    return np.sqrt(ei * w * np.abs(np.sin(inc)) / r)


def sinusoidal_critical_load(ei: ArrayLike, w: ArrayLike, inclination: ArrayLike,
                             radial_clearance: ArrayLike) -> np.ndarray:
    """Dawson-Paslay ``2 sqrt(EI w sin I / r)`` [N].

    Parameters
    ----------
    ei : array_like
        Bending stiffness [N m^2].
    w : array_like
        Buoyed weight per length [N/m] (or the wall's support per length).
    inclination : array_like
        [rad].
    radial_clearance : array_like
        ``(D_hole - OD) / 2`` [m], > 0.

    Returns
    -------
    ndarray
    """
    return 2.0 * _support(ei, w, inclination, radial_clearance)


def helical_critical_load(ei: ArrayLike, w: ArrayLike, inclination: ArrayLike,
                          radial_clearance: ArrayLike, model: str = "wu") -> np.ndarray:
    """Helical critical load in an inclined hole [N] (module docstring).

    Parameters
    ----------
    ei, w, inclination, radial_clearance : array_like
        As for :func:`sinusoidal_critical_load`.
    model : {"wu", "chen"}
        ``2 (2 sqrt 2 - 1)`` (Wu & Juvkam-Wold 1993, loading) or ``2 sqrt 2`` (Chen,
        Lin & Cheatham 1990) times ``sqrt(EI w sin I / r)``.

    Returns
    -------
    ndarray
    """
    if model not in HELICAL_MODELS:
        raise ParameterError(f"buckling: helical model={model!r}; expected one of "
                             f"{tuple(HELICAL_MODELS)}")
    return HELICAL_MODELS[model] * _support(ei, w, inclination, radial_clearance)


def vertical_critical_loads(ei: ArrayLike, w: ArrayLike) -> tuple:
    """``(2.55, 5.55) (EI w^2)^(1/3)`` [N]: sinusoidal and helical in a vertical hole.

    Parameters
    ----------
    ei : array_like
        [N m^2].
    w : array_like
        Buoyed weight per length [N/m].

    Returns
    -------
    (ndarray, ndarray)
    """
    scale = np.cbrt(np.asarray(ei, dtype=float) * np.asarray(w, dtype=float) ** 2)
    return VERTICAL_SINUSOIDAL * scale, VERTICAL_HELICAL * scale


def critical_loads(ei: ArrayLike, w: ArrayLike, inclination: ArrayLike,
                   radial_clearance: ArrayLike, *, helical: str = "wu",
                   support: ArrayLike | None = None) -> tuple:
    """Sinusoidal and helical critical loads with the vertical floor [N].

    Parameters
    ----------
    ei, w, inclination, radial_clearance : array_like
        As for :func:`sinusoidal_critical_load`; ``w`` the buoyed weight per length.
    helical : {"wu", "chen"}
        The helical constant.
    support : array_like or None
        The wall's support per length [N/m] in place of ``w sin I`` (the soft-string
        side force, for the curved-hole form); None: ``w sin I``.

    Returns
    -------
    (ndarray, ndarray)
        ``max(inclined, vertical)`` for each.
    """
    if support is None:
        f_s = sinusoidal_critical_load(ei, w, inclination, radial_clearance)
        f_h = helical_critical_load(ei, w, inclination, radial_clearance, helical)
    else:
        # sin(pi/2) = 1: the support per length enters in place of w sin I.
        f_s = sinusoidal_critical_load(ei, support, math.pi / 2, radial_clearance)
        f_h = helical_critical_load(ei, support, math.pi / 2, radial_clearance, helical)
    v_s, v_h = vertical_critical_loads(ei, w)
    return np.maximum(f_s, v_s), np.maximum(f_h, v_h)


@dataclass(frozen=True)
class BucklingInterval:
    """A depth range of one buckling state within one hole and one string section.

    Attributes
    ----------
    state : str
        ``"sinusoidal"`` or ``"helical"``.
    top_md, bottom_md : float
        [m].
    hole_section, string_section : str
        Names.
    max_compression : float
        Largest compressive force in the range [N].
    min_critical : float
        Smallest critical load of that state in the range [N].
    """

    state: str
    top_md: float
    bottom_md: float
    hole_section: str
    string_section: str
    max_compression: float
    min_critical: float


@dataclass(frozen=True)
class BucklingReport:
    """Per-element compression, critical loads and state, and the flagged ranges.

    Attributes
    ----------
    md_mid : ndarray (n,)
        Element midpoints [m].
    compression : ndarray (n,)
        Compressive axial force at the element's middle [N] (negative: tension).
    sinusoidal, helical : ndarray (n,)
        Critical loads [N].
    state : ndarray of int (n,)
        0 none, 1 sinusoidal, 2 helical (index into ``STATES``).
    intervals : tuple of BucklingInterval
        The flagged ranges, top down.
    helical_model, support : str
        The options used.
    """

    md_mid: np.ndarray
    compression: np.ndarray
    sinusoidal: np.ndarray
    helical: np.ndarray
    state: np.ndarray
    intervals: tuple
    helical_model: str
    support: str

    @property
    def buckled(self) -> bool:
        """Whether any element exceeds its sinusoidal load."""
        return bool(np.any(self.state > 0))

    def summary(self) -> list:
        """The flagged ranges as plain dicts (for a summary file)."""
        return [dict(state=iv.state, top_md=iv.top_md, bottom_md=iv.bottom_md,
                     hole_section=iv.hole_section, string_section=iv.string_section,
                     max_compression=iv.max_compression, min_critical=iv.min_critical)
                for iv in self.intervals]


def buckling_check(result: TorqueDragResult, *, helical: str = "wu",
                   support: str = "gravity") -> BucklingReport:
    """Flag, element by element, compression above the sinusoidal and helical loads.

    Parameters
    ----------
    result : TorqueDragResult
        A torque-and-drag state (its axial force is the effective one, as buckling
        needs).
    helical : {"wu", "chen"}
        The helical constant (module docstring).
    support : {"gravity", "contact"}
        The wall's support per length: ``w sin I`` (Dawson-Paslay as published), or the
        soft-string side force (curvature included; module docstring).

    Returns
    -------
    BucklingReport
    """
    if not isinstance(result, TorqueDragResult):
        raise ParameterError(f"buckling_check: result={result!r}; expected a TorqueDragResult")
    if support not in ("gravity", "contact"):
        raise ParameterError(f"buckling_check: support={support!r}; expected 'gravity' or "
                             f"'contact'")
    r = radial_clearance(result.hole_diameter, result.pipe_od)
    f = result.axial_force
    compression = -0.5 * (f[:-1] + f[1:])
    f_s, f_h = critical_loads(result.bending_stiffness, result.weight_per_length,
                              result.inclination, r, helical=helical,
                              support=result.side_force if support == "contact" else None)
    state = np.where(compression > f_h, 2, np.where(compression > f_s, 1, 0))
    intervals = []
    key = np.stack([state, result.hole_section, result.string_section])
    edges = np.flatnonzero(np.any(key[:, 1:] != key[:, :-1], axis=0)) + 1
    md = result.md
    for a, b in zip(np.concatenate([[0], edges]), np.concatenate([edges, [len(state)]])):
        s = int(state[a])
        if s == 0:
            continue
        crit = (f_s if s == 1 else f_h)[a:b]
        intervals.append(BucklingInterval(
            state=STATES[s], top_md=float(md[a]), bottom_md=float(md[b]),
            hole_section=result.hole_names[int(result.hole_section[a])],
            string_section=result.string_names[int(result.string_section[a])],
            max_compression=float(np.max(compression[a:b])),
            min_critical=float(np.min(crit))))
    return BucklingReport(md_mid=result.md_mid, compression=compression, sinusoidal=f_s,
                          helical=f_h, state=state, intervals=tuple(intervals),
                          helical_model=helical, support=support)
