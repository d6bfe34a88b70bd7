"""Hole sections: casing and open hole along measured depth, each with its
diameter and friction factor.

Sections are listed top down; section ``k`` runs from the previous section's
``bottom_md`` (0 for the first) to its own, and holds the depths
``top < md <= bottom`` (MD 0 belongs to the first): a casing shoe's depth is in
the cased section above it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from bondgraph.checks import is_finite_number
from bondgraph.exceptions import ParameterError

__all__ = ["HoleSection", "HoleSections", "friction_at", "radial_clearance"]


@dataclass(frozen=True)
class HoleSection:
    """One section of the hole: cased (the casing's inner diameter) or open.

    Attributes
    ----------
    name : str
        A label (``"13 3/8 in casing"``, ``"12 1/4 in open hole"``).
    bottom_md : float
        MD of the section's bottom (the shoe, or the hole's bottom) [m], > 0.
    diameter : float
        Casing inner diameter, or the open hole's diameter [m], > 0.
    friction : float
        Coulomb friction factor of the string on this wall, >= 0.
    cased : bool
        Whether the section is cased.
    """

    name: str
    bottom_md: float
    diameter: float
    friction: float
    cased: bool = False

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError(f"hole section: name={self.name!r}; expected a non-empty str")
        who = f"hole section '{self.name}'"
        for field, strict in (("bottom_md", True), ("diameter", True), ("friction", False)):
            value = getattr(self, field)
            if not is_finite_number(value) or (value <= 0 if strict else value < 0):
                raise ParameterError(f"{who}: {field}={value!r}; expected a finite number "
                                     f"{'> 0' if strict else '>= 0'}")
            object.__setattr__(self, field, float(value))
        if not isinstance(self.cased, (bool, np.bool_)):
            raise ParameterError(f"{who}: cased={self.cased!r}; expected True or False")
        object.__setattr__(self, "cased", bool(self.cased))


class HoleSections:
    """An ordered, checked sequence of :class:`HoleSection` with vectorised look-ups.

    Parameters
    ----------
    sections : sequence of HoleSection
        Top down, with strictly increasing ``bottom_md``.

    Raises
    ------
    ParameterError
        An empty sequence, an item that is not a HoleSection, or bottoms that do not
        increase (naming the section and both depths).
    """

    def __init__(self, sections: Sequence[HoleSection] | HoleSections):
        if isinstance(sections, HoleSections):
            sections = sections.sections
        if isinstance(sections, HoleSection):
            sections = (sections,)
        try:
            secs = tuple(sections)
        except TypeError:
            raise ParameterError(f"hole sections: {sections!r}; expected a sequence of "
                                 f"HoleSection") from None
        if not secs:
            raise ParameterError("hole sections: none given; expected at least one HoleSection")
        for k, sec in enumerate(secs):
            if not isinstance(sec, HoleSection):
                raise ParameterError(f"hole sections: item {k} is {sec!r}; expected a "
                                     f"HoleSection")
            if k and sec.bottom_md <= secs[k - 1].bottom_md:
                raise ParameterError(
                    f"hole section {k} '{sec.name}': bottom_md={sec.bottom_md!r} m; expected "
                    f"> {secs[k - 1].bottom_md!r} m, the bottom of '{secs[k - 1].name}' above "
                    f"it (sections top down)")
        self.sections = secs
        self.bottoms = np.array([s.bottom_md for s in secs])
        self.tops = np.concatenate([[0.0], self.bottoms[:-1]])
        self.diameters = np.array([s.diameter for s in secs])
        self.frictions = np.array([s.friction for s in secs])

    def __len__(self) -> int:
        return len(self.sections)

    def __iter__(self):
        return iter(self.sections)

    def __getitem__(self, k):
        return self.sections[k]

    def __repr__(self) -> str:
        return "HoleSections(" + ", ".join(f"{s.name!r} to {s.bottom_md:g} m"
                                            for s in self.sections) + ")"

    @property
    def bottom(self) -> float:
        """MD of the hole's bottom [m]."""
        return float(self.bottoms[-1])

    def index_at(self, md: ArrayLike) -> np.ndarray:
        """Index of the section holding each depth (``top < md <= bottom``).

        Parameters
        ----------
        md : float or array_like
            [m], ``0 <= md <= bottom``.

        Returns
        -------
        ndarray of int

        Raises
        ------
        ParameterError
            A depth outside the hole or not finite.
        """
        x = np.asarray(md, dtype=float)
        bad = ~np.isfinite(x) | (x < 0) | (x > self.bottom * (1 + 1e-12))
        if np.any(bad):
            raise ParameterError(f"hole sections: md={float(x[bad].ravel()[0])!r} m; expected "
                                 f"0 <= md <= {self.bottom:g} m (the hole's bottom)")
        return np.minimum(np.searchsorted(self.bottoms, x, side="left"), len(self) - 1)

    def friction_at(self, md: ArrayLike) -> np.ndarray:
        """Friction factor at each depth.

        Parameters
        ----------
        md : float or array_like
            [m].

        Returns
        -------
        ndarray
        """
        return self.frictions[self.index_at(md)]

    def diameter_at(self, md: ArrayLike) -> np.ndarray:
        """Hole (or casing inner) diameter at each depth [m].

        Parameters
        ----------
        md : float or array_like
            [m].

        Returns
        -------
        ndarray
        """
        return self.diameters[self.index_at(md)]

    def with_friction(self, friction: float | Sequence[float]) -> "HoleSections":
        """A copy with other friction factors: one for every section, or one each.

        Parameters
        ----------
        friction : float or sequence of float
            >= 0.

        Returns
        -------
        HoleSections
        """
        values = [friction] * len(self) if is_finite_number(friction) else list(friction)
        if len(values) != len(self):
            raise ParameterError(f"hole sections: {len(values)} friction factors; expected 1 "
                                 f"or {len(self)} (one per section)")
        return HoleSections([replace(s, friction=f) for s, f in zip(self.sections, values)])


def friction_at(sections: Sequence[HoleSection] | HoleSections,
                md: ArrayLike) -> np.ndarray:
    """Friction factor at measured depths (vectorised).

    Parameters
    ----------
    sections : sequence of HoleSection or HoleSections
        Top down.
    md : float or array_like
        [m].

    Returns
    -------
    ndarray
    """
    return HoleSections(sections).friction_at(md)


def radial_clearance(hole_diameter: ArrayLike, pipe_od: ArrayLike) -> np.ndarray:
    """``(D_hole - OD) / 2`` [m], refused where the pipe does not fit.

    Parameters
    ----------
    hole_diameter, pipe_od : float or array_like
        [m].

    Returns
    -------
    ndarray
    """
    dh, od = np.broadcast_arrays(np.asarray(hole_diameter, dtype=float),
                                 np.asarray(pipe_od, dtype=float))
    r = (dh - od) / 2
    if np.any(r <= 0):
        k = np.flatnonzero(np.ravel(r) <= 0)[0]
        raise ParameterError(f"hole: diameter {float(np.ravel(dh)[k])!r} m is not larger "
                             f"than the pipe OD {float(np.ravel(od)[k])!r} m; expected the "
                             f"string to fit in the hole")
    return r

