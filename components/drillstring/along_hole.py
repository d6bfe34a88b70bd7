"""The drill string along a deviated hole: the static soft-string state the
dynamics move about (docs/physics.md, note W6).

The string's axial coordinate ``z`` is read as the measured depth (MD) along
the well path from the string's top (0) to the bit (``L``). What the path
gives the dynamics is sampled along MD in :class:`AlongHole`:

* ``inclination`` ``i(z)`` [rad] (0 vertical, pi/2 horizontal): gravity's
  component along the path, ``w(z) cos i(z)``, acts on the axial motion and
  sets the effective tension ``T(z) = int_z^L w cos i + W_bha cos i(L) - WOB``
  that stiffens the lateral modes;
* ``side_force`` ``N(z)`` [N/m]: the wall's static normal force per length
  of the soft-string solution (gravity across the path plus tension times
  curvature) for the operation simulated; it carries the Coulomb friction of
  :mod:`bondgraph_components.hole_friction`;
* ``friction`` ``mu(z)`` [-]: the hole's friction factor (cased, open hole);
* ``hole_diameter`` ``D_h(z)`` [m], optional: with it, a string pressed on the
  wall by ``N`` is held there laterally by ``N / r_c`` per length,
  ``r_c = (D_h - OD) / 2`` the radial clearance (the lateral stiffness of the
  static side force about the contact line; Dawson and Paslay's support).

Every array is piecewise linear in MD between its samples; two samples at the
same MD make a step (a section boundary, a casing shoe). The integrals the
model needs are exact for that interpolation: ``int cos i`` in closed form on
each piece (``i`` linear), ``int mu N`` by Simpson's rule on each piece (a
product of two linear functions is quadratic).

The transverse part of gravity and the tension in the bends do not enter the
lateral equations as forces: at the reference they are balanced by the wall's
static reaction ``N``; to second order they leave the support ``N / r_c``
(note W6 says why, and what that leaves out).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .section import ParameterError
from bondgraph.checks import is_finite_number, is_integer

__all__ = ["AlongHole", "FrictionCells", "as_along_hole", "straight_hole", "from_torque_drag",
           "FIELDS", "OPTIONAL_FIELDS"]

#: The fields of :class:`AlongHole`, as an option's dict gives them.
FIELDS = ("md", "inclination", "side_force", "friction")
#: Fields that may be left out (None).
OPTIONAL_FIELDS = ("hole_diameter",)


class FrictionCells(NamedTuple):
    """The string cut into cells for the distributed friction.

    Attributes
    ----------
    z : ndarray
        Cell midpoints [m MD], where the cell's velocity is sampled.
    length : ndarray
        Cell lengths [m]; they tile ``[0, L]`` and no cell crosses a section
        boundary. A last cell of length 0 at the bit carries the lumped BHA
        body's point load, when it has one.
    side : ndarray
        ``int N dz`` over each cell [N].
    load : ndarray
        ``int mu N dz`` over each cell [N]: the cell's Coulomb friction force
        when it slides.
    radius : ndarray
        The pipe body's outer radius in each cell [m]: the lever of the
        friction torque and the surface speed ``r Omega``.
    """
    z: np.ndarray
    length: np.ndarray
    side: np.ndarray
    load: np.ndarray
    radius: np.ndarray


def _array(name, value, n=None):
    if is_finite_number(value) and n is not None:
        return np.full(n, float(value))
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"along_hole: {name}={value!r:.80}; expected an array of "
                             f"numbers over measured depth") from None
    if arr.ndim != 1 or (n is not None and arr.size != n):
        raise ParameterError(f"along_hole: {name} has shape {arr.shape}; expected one value "
                             f"per md sample ({n if n is not None else 'a 1-D array'})")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"along_hole: {name} holds NaN or infinity at sample "
                             f"{int(np.flatnonzero(~np.isfinite(arr))[0])}; expected "
                             f"finite numbers")
    return arr


@dataclass(frozen=True, eq=False)
class AlongHole:
    """The well path and its static soft-string state, sampled over MD.

    Parameters
    ----------
    md : array_like
        Measured depth [m] from the string's top: starts at 0, non-decreasing
        (a repeated value is a step of the other arrays), at least two samples;
        it must reach the bit (:meth:`check_covers`).
    inclination : array_like
        Inclination [rad] at each sample, in ``[0, pi]``.
    side_force : array_like or float
        Static wall normal force per length [N/m], ``>= 0``.
    friction : array_like or float
        Friction factor [-], ``>= 0``.
    hole_diameter : array_like or float, optional
        Hole (or casing bore) diameter [m], ``> 0``: the string's lateral
        support ``N / r_c`` (:meth:`support_per_length`). None (default): no
        support.
    """

    md: np.ndarray
    inclination: np.ndarray
    side_force: np.ndarray
    friction: np.ndarray
    hole_diameter: np.ndarray | None = None

    def __post_init__(self):
        md = _array("md", self.md)
        if md.size < 2:
            raise ParameterError(f"along_hole: md has {md.size} sample(s); expected at least "
                                 f"two (the top and the bit)")
        if md[0] != 0.0:
            raise ParameterError(f"along_hole: md starts at {float(md[0])!r} m; expected 0 "
                                 f"(the measured depth from the string's top)")
        bad = np.flatnonzero(np.diff(md) < 0)
        if bad.size:
            k = int(bad[0])
            raise ParameterError(f"along_hole: md decreases from {float(md[k])!r} to "
                                 f"{float(md[k + 1])!r} m at sample {k + 1}; expected "
                                 f"non-decreasing depths")
        if np.any((md[2:] == md[1:-1]) & (md[1:-1] == md[:-2])):
            raise ParameterError("along_hole: md repeats a depth three times; expected at "
                                 "most two samples per depth (a step)")
        inc = _array("inclination", self.inclination, md.size)
        if np.any(inc < 0) or np.any(inc > math.pi):
            k = int(np.flatnonzero((inc < 0) | (inc > math.pi))[0])
            raise ParameterError(f"along_hole: inclination {float(inc[k])!r} rad at md "
                                 f"{float(md[k])!r} m; expected 0 <= inclination <= pi "
                                 f"(radians)")
        arrays = {"md": md, "inclination": inc}
        for name in ("side_force", "friction"):
            arr = _array(name, getattr(self, name), md.size)
            if np.any(arr < 0):
                k = int(np.flatnonzero(arr < 0)[0])
                raise ParameterError(f"along_hole: {name} {float(arr[k])!r} at md "
                                     f"{float(md[k])!r} m; expected values >= 0")
            arrays[name] = arr
        if self.hole_diameter is not None:
            arr = _array("hole_diameter", self.hole_diameter, md.size)
            if np.any(arr <= 0):
                k = int(np.flatnonzero(arr <= 0)[0])
                raise ParameterError(f"along_hole: hole_diameter {float(arr[k])!r} m at md "
                                     f"{float(md[k])!r} m; expected diameters > 0")
            arrays["hole_diameter"] = arr
        for name, arr in arrays.items():
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        # int_0^md cos i at every sample (exact for the linear pieces).
        object.__setattr__(self, "_cos_integral", np.concatenate(
            [[0.0], np.cumsum(_cos_piece(md[:-1], md[1:], inc[:-1], inc[1:]))]))

    # -- conversions ------------------------------------------------------------------
    def as_option(self) -> dict:
        """The plain form an option (and a cache key) holds: tuples of floats."""
        return {name: tuple(float(v) for v in getattr(self, name)) for name in
                FIELDS + OPTIONAL_FIELDS if getattr(self, name) is not None}

    def check_covers(self, L: float) -> None:
        """Refuse a sampling that ends above the bit at ``L`` [m]."""
        if self.md[-1] < L * (1 - 1e-12):
            raise ParameterError(f"along_hole: md ends at {float(self.md[-1])!r} m, above the "
                                 f"bit at {L!r} m; expected samples down to the string's "
                                 f"length")

    # -- point values -----------------------------------------------------------------
    def _locate(self, z):
        """Piece index and the position on it (right-continuous at a step)."""
        md = self.md
        z = np.clip(np.asarray(z, dtype=float), md[0], md[-1])
        j = np.clip(np.searchsorted(md, z, side="right") - 1, 0, md.size - 2)
        h = md[j + 1] - md[j]
        t = np.where(h > 0, (z - md[j]) / np.where(h > 0, h, 1.0), 1.0)
        return j, t

    def value(self, name: str, z) -> np.ndarray:
        """The field ``name`` (one of :data:`FIELDS` but md) at depths ``z`` [m]."""
        arr = getattr(self, name)
        j, t = self._locate(z)
        return arr[j] + t * (arr[j + 1] - arr[j])

    def cos_inclination(self, z) -> np.ndarray:
        """``cos i(z)``: the share of gravity along the path."""
        return np.cos(self.value("inclination", z))

    # -- integrals --------------------------------------------------------------------
    def cos_integral(self, z) -> np.ndarray:
        """``int_0^z cos i dz'`` [m] (the true vertical depth below the top)."""
        md, inc = self.md, self.inclination
        j, _ = self._locate(z)
        z = np.clip(np.asarray(z, dtype=float), md[0], md[-1])
        return self._cos_integral[j] + _cos_piece(md[j], z, inc[j], self.value(
            "inclination", z))

    def axial_weight_per_length(self, layout, z) -> np.ndarray:
        """``w(z) cos i(z)`` [N/m]: the buoyed weight's component along the path."""
        z = np.asarray(z, dtype=float)
        k = np.clip(np.searchsorted(layout.depths[1:-1], z, side="left"), 0,
                    len(layout.sections) - 1)
        return layout.buoyed_weight_per_length[k] * self.cos_inclination(z)

    def axial_weight_below(self, layout, z) -> np.ndarray:
        """``int_z^L w cos i + W_bha cos i(L)`` [N]: the axial component of the
        buoyed weight below depth ``z`` (the BHA body at the bit)."""
        z = np.atleast_1d(np.asarray(z, dtype=float))
        out = np.full(z.shape, layout.bha_buoyed_weight * float(
            self.cos_inclination(layout.L)))
        for w, a, b in zip(layout.buoyed_weight_per_length, layout.depths[:-1],
                           layout.depths[1:]):
            out += w * (self.cos_integral(b) - self.cos_integral(np.clip(z, a, b)))
        return out

    def support_per_length(self, layout, z) -> np.ndarray:
        """``k_w(z) = N(z) / r_c(z)`` [N/m^2]: the lateral stiffness per length
        with which the static side force holds the string on its contact line
        (zero without a ``hole_diameter``).

        A string pressed on the wall of a hole of radial clearance ``r_c`` by
        ``N`` per length and moved round the wall by the angle ``phi`` does the
        work ``N r_c (1 - cos phi)`` against it: ``1/2 (N / r_c) u^2`` for the
        displacement ``u = r_c phi``, the support behind Dawson and Paslay's
        (1984) sinusoidal buckling load ``2 sqrt(EI N / r_c)``.

        Raises
        ------
        ParameterError
            A section not narrower than the hole where the string presses on it.
        """
        z = np.asarray(z, dtype=float)
        if self.hole_diameter is None:
            return np.zeros(z.shape)
        k = np.clip(np.searchsorted(layout.depths[1:-1], z, side="left"), 0,
                    len(layout.sections) - 1)
        od = np.array([sec.OD for sec in layout.sections])[k]
        r_c = (self.value("hole_diameter", z) - od) / 2
        N = self.value("side_force", z)
        bad = (r_c <= 0) & (N > 0)
        if np.any(bad):
            i = int(np.flatnonzero(bad.ravel())[0])
            zi = float(z.ravel()[i])
            raise ParameterError(f"along_hole: hole_diameter "
                                 f"{float(self.value('hole_diameter', zi)):.6g} m at md "
                                 f"{zi:.6g} m is not wider than the string's OD "
                                 f"{float(od.ravel()[i]):.6g} m; expected a hole the string "
                                 f"fits in")
        return np.where(N > 0, N / np.where(r_c > 0, r_c, 1.0), 0.0)

    @property
    def supports(self) -> bool:
        """Whether the hole holds the string laterally (a hole diameter given
        and a side force somewhere)."""
        return self.hole_diameter is not None and bool(np.any(self.side_force > 0))

    def axial_buoyed_weight(self, layout) -> float:
        """What the hook carries off bottom, friction-free [N]."""
        return float(self.axial_weight_below(layout, 0.0)[0])

    def integral(self, a: float, b: float, name: str, other: str | None = None) -> float:
        """``int_a^b f`` or ``int_a^b f g`` of the fields ``name`` (and ``other``),
        exact for the piecewise-linear interpolation (Simpson on each piece)."""
        md = self.md
        x = np.unique(np.concatenate([[a, b], md[(md > a) & (md < b)]]))
        x0, x1 = x[:-1], x[1:]
        j, _ = self._locate((x0 + x1) / 2)
        h = md[j + 1] - md[j]

        def on_piece(arr, s):
            # The piece's own line, evaluated at s (also at its ends: a step
            # at either end belongs to the neighbouring piece).
            return arr[j] + (s - md[j]) / np.where(h > 0, h, 1.0) * (arr[j + 1] - arr[j])

        def f(s):
            v = on_piece(getattr(self, name), s)
            return v * on_piece(getattr(self, other), s) if other else v
        return float(np.sum((x1 - x0) / 6 * (f(x0) + 4 * f((x0 + x1) / 2) + f(x1))))

    def friction_cells(self, layout, cells: int = 40) -> FrictionCells:
        """Cut ``[0, L]`` into about ``cells`` cells, each within one section
        (at least one per section, the rest in proportion to the lengths).

        The lumped BHA body at the bit is a point: its buoyed weight across the
        path, ``W_bha sin i(L)``, presses it on the wall with the friction
        factor there (as soft-string torque and drag takes it), a cell of
        length 0 with the bottom section's radius.
        """
        if not is_integer(cells) or cells < 1:
            raise ParameterError(f"along_hole: cells={cells!r}; expected a whole number "
                                 f">= 1 of friction cells")
        self.check_covers(layout.L)
        z, length, side, load, radius = [], [], [], [], []
        for sec, a, b in zip(layout.sections, layout.depths[:-1], layout.depths[1:]):
            n = max(1, int(round(cells * (b - a) / layout.L)))
            edges = np.linspace(a, b, n + 1)
            for x0, x1 in zip(edges[:-1], edges[1:]):
                z.append(0.5 * (x0 + x1))
                length.append(x1 - x0)
                side.append(self.integral(x0, x1, "side_force"))
                load.append(self.integral(x0, x1, "friction", "side_force"))
                radius.append(sec.OD / 2)
        point = layout.bha_buoyed_weight * math.sin(float(self.value("inclination", layout.L)))
        if point > 0:
            z.append(layout.L)
            length.append(0.0)
            side.append(point)
            load.append(float(self.value("friction", layout.L)) * point)
            radius.append(layout.sections[-1].OD / 2)
        return FrictionCells(*(np.array(v) for v in (z, length, side, load, radius)))


def _cos_piece(x0, x1, i0, i1):
    """``int cos i`` over ``[x0, x1]`` with ``i`` linear from ``i0`` to ``i1``:
    ``(x1 - x0) cos(m) sin(h) / h``, ``m`` the mean and ``h`` the half-change
    of ``i`` (the difference quotient of sin, free of cancellation)."""
    m, h = (np.asarray(i0) + i1) / 2, (np.asarray(i1) - i0) / 2
    return (np.asarray(x1) - x0) * np.cos(m) * np.sinc(h / np.pi)


def as_along_hole(value) -> AlongHole | None:
    """An :class:`AlongHole` from one, from a dict (an option: the keys of
    :data:`FIELDS`) or from an object with those attributes; None stays None."""
    if value is None or isinstance(value, AlongHole):
        return value
    if isinstance(value, dict):
        missing = [k for k in FIELDS if k not in value]
        unknown = sorted(set(value) - set(FIELDS) - set(OPTIONAL_FIELDS))
        if missing or unknown:
            raise ParameterError(f"along_hole: keys {sorted(value)}; expected {list(FIELDS)} "
                                 f"and optionally {list(OPTIONAL_FIELDS)} (missing {missing}, "
                                 f"unknown {unknown})")
        return AlongHole(**{k: value[k] for k in FIELDS + OPTIONAL_FIELDS if k in value})
    if all(hasattr(value, k) for k in FIELDS):
        return AlongHole(**{k: getattr(value, k) for k in FIELDS},
                         **{k: getattr(value, k) for k in OPTIONAL_FIELDS
                            if getattr(value, k, None) is not None})
    raise ParameterError(f"along_hole={value!r:.80}; expected None, a dict with the keys "
                         f"{list(FIELDS)} (arrays over md) or an object with those attributes")


def straight_hole(layout, inclination: float, friction: float = 0.3,
                  hole_diameter: float | None = None) -> AlongHole:
    """A straight hole at a constant ``inclination`` [rad] with the soft-string
    side force of a straight hole, the weight across the path ``N = w sin i``
    per section (steps at the section boundaries), and one ``friction`` factor.

    Parameters
    ----------
    layout : StringLayout
    inclination : float
        [rad], in ``[0, pi]``.
    friction : float
        Friction factor [-].
    hole_diameter : float, optional
        [m]: the string is held on the low side by ``N / r_c``
        (:meth:`AlongHole.support_per_length`); None: no lateral support.
    """
    if not is_finite_number(inclination):
        raise ParameterError(f"straight_hole: inclination={inclination!r}; expected an "
                             f"angle in rad")
    md, side = [], []
    for w, a, b in zip(layout.buoyed_weight_per_length, layout.depths[:-1],
                       layout.depths[1:]):
        md += [float(a), float(b)]
        side += [float(w * math.sin(inclination))] * 2
    n = len(md)
    return AlongHole(md=md, inclination=[float(inclination)] * n, side_force=side,
                     friction=friction, hole_diameter=hole_diameter)


def from_torque_drag(result, trajectory=None) -> AlongHole:
    """The path of a soft-string solution
    (:func:`bondgraph_components.wells.torque_and_drag`; its MD from the
    string's top) for the operation it solved: the side force, friction
    factor and hole diameter of each element as steps at its nodes, and the
    inclination at the nodes from ``trajectory`` (or, without it, each
    element's mean as steps).

    Parameters
    ----------
    result : TorqueDragResult
        Any object with ``md`` (the ``n + 1`` nodes) and, per element,
        ``side_force``, ``friction``, ``hole_diameter`` and ``inclination``.
    trajectory : Trajectory, optional
        The well path (``at(md).inclination``).
    """
    md = np.asarray(result.md, dtype=float)
    n = md.size - 1
    per = {k: np.asarray(getattr(result, k), dtype=float) for k in
           ("side_force", "friction", "hole_diameter", "inclination")}
    bad = [k for k, v in per.items() if v.shape != (n,)]
    if bad:
        raise ParameterError(f"from_torque_drag: {bad} do not hold one value per element "
                             f"({n} elements between {n + 1} nodes); expected a torque and "
                             f"drag result")
    nodes = np.repeat(md, 2)[1:-1]              # each element's two ends
    steps = {k: np.repeat(v, 2) for k, v in per.items()}
    if trajectory is not None:
        steps["inclination"] = np.asarray(trajectory.at(nodes).inclination, dtype=float)
    return AlongHole(md=nodes, inclination=np.clip(steps["inclination"], 0.0, math.pi),
                     side_force=steps["side_force"], friction=steps["friction"],
                     hole_diameter=steps["hole_diameter"])
