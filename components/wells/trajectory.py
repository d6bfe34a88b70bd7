"""A well path from survey stations by the minimum-curvature method, evaluated
exactly on its circular arcs at any measured depth.

Between two stations ``(MD_1, I_1, A_1)`` and ``(MD_2, I_2, A_2)`` the minimum-
curvature method takes the path to be the circular arc of length
``Delta = MD_2 - MD_1`` that is tangent to both station directions ``t_1``,
``t_2`` (unit vectors, north-east-down). Its dogleg ``beta`` is the angle between
them::

    cos(beta) = cos(I_2 - I_1) - sin I_1 sin I_2 (1 - cos(A_2 - A_1)),

(computed here as ``2 atan2(|t_2 - t_1|, |t_2 + t_1|)``, which keeps its digits
at small and large angles alike), the curvature ``kappa = beta / Delta``, and the
station positions follow from the ratio factor ``RF = (2/beta) tan(beta/2)``::

    Delta p = Delta / 2 (t_1 + t_2) RF

(Sawaryn & Thorogood 2005, SPE-84246, give this vector form; componentwise it is
``Delta N = Delta/2 (sin I_1 cos A_1 + sin I_2 cos A_2) RF`` and likewise for east and
TVD). Inside an arc, at the fraction
``s`` of its length (angle ``phi = s beta`` turned), the tangent is the
spherical interpolation ``t = [sin(beta - phi) t_1 + sin(phi) t_2] / sin(beta)``
and the position its integral::

    p(s) = p_1 + Delta / (beta sin beta) [(cos(beta - phi) - cos beta) t_1
                                          + (1 - cos phi) t_2],

written below with ``sinc`` factors so that a straight interval (``beta -> 0``)
needs no special case. ``s = 1`` gives the station formula back.

Parallel-transport (Bishop) frame: on a circular arc the frame that turns without
twist is rotated about the arc's binormal by the angle turned, which is the
smallest rotation taking ``t_1`` into ``t``. The frame at the first station is
``normal = dt/dI`` (the high side; for a vertical start, the horizontal unit
vector toward the first station's given azimuth), ``binormal = t x normal``;
each later station's frame is the previous one rotated by the interval's
smallest rotation (composed by a prefix product, vectorised).

Coordinates: north, east, true vertical depth (down), metres, relative to the
first station. Angles inside are radians; the survey is given in degrees.
"""

from __future__ import annotations

import math
from collections import namedtuple
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from bondgraph.exceptions import ParameterError

__all__ = ["SurveyError", "Trajectory", "TrajectoryPoint", "validate_survey"]

#: The largest dogleg between two stations [rad]: at 180 degrees the arc
#: tangent to both directions is not unique, and close to it no survey is sane.
MAX_DOGLEG = math.pi - 1e-3

#: Below this horizontal component the tangent is vertical and its azimuth is
#: undefined: the station's given azimuth is reported instead.
_VERTICAL = 1e-12


class SurveyError(ParameterError):
    """A survey station (or a survey file's cell) that is not acceptable.

    Parameters
    ----------
    message : str
        The full message (it names the station, the value and what was expected).
    station : int or None
        Index of the station (0-based) in the survey as given.
    field : str or None
        ``"md"``, ``"inclination"`` or ``"azimuth"`` (or a file's column name).
    value : object
        The value given.
    expected : str or None
        What was expected.
    """

    def __init__(self, message: str, *, station: int | None = None, field: str | None = None,
                 value: object = None, expected: str | None = None):
        super().__init__(message)
        self.station, self.field, self.value, self.expected = station, field, value, expected


#: What :meth:`Trajectory.at` returns: arrays whose leading shape is the query's.
TrajectoryPoint = namedtuple("TrajectoryPoint", [
    "md", "position", "tangent", "inclination", "azimuth", "curvature", "dogleg_severity",
    "normal", "binormal"])
TrajectoryPoint.__doc__ = """Interpolated state of a trajectory at measured depths.

Attributes
----------
md : ndarray
    The measured depths asked for [m].
position : ndarray (..., 3)
    North, east, TVD [m].
tangent : ndarray (..., 3)
    Unit tangent (down the hole).
inclination, azimuth : ndarray
    [rad]; the azimuth in [0, 2 pi), the station's given one where the path is vertical.
curvature : ndarray
    [1/m], constant on each arc (at a station: the arc below it).
dogleg_severity : ndarray
    [deg/30 m].
normal, binormal : ndarray (..., 3)
    The parallel-transport frame (unit vectors, ``binormal = tangent x normal``).
"""


def _sinc(x):
    """``sin(x)/x`` (1 at 0). NumPy's sinc is normalised by pi and three times slower."""
    x = np.asarray(x, dtype=float)
    return np.divide(np.sin(x), x, out=np.ones_like(x), where=x != 0)


def _norm(v):
    """Row norms of an (n, 3) array (faster than ``np.linalg.norm(v, axis=1)``)."""
    return np.sqrt(np.einsum("ij,ij->i", v, v))


def _direction(inc, azi):
    s = np.sin(inc)
    return np.stack([s * np.cos(azi), s * np.sin(azi), np.cos(inc)], axis=-1)


def _as_column(name: str, values) -> np.ndarray:
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise SurveyError(f"survey: {name}={values!r}; expected a sequence of numbers",
                          field=name, value=values, expected="a sequence of numbers") from None
    if arr.ndim != 1:
        raise SurveyError(f"survey: {name} has shape {arr.shape}; expected one value per "
                          f"station (a 1-D sequence)", field=name, value=values,
                          expected="a 1-D sequence")
    return arr


def _refuse(station, field, value, expected, name):
    raise SurveyError(f"survey '{name}': station {station}: {field}={value!r}; expected "
                      f"{expected}", station=station, field=field, value=value,
                      expected=expected)


def validate_survey(md: ArrayLike, inclination_deg: ArrayLike, azimuth_deg: ArrayLike,
                    name: str = "survey") -> tuple:
    """Check a survey and return it as float arrays (md, inclination, azimuth in degrees).

    Parameters
    ----------
    md, inclination_deg, azimuth_deg : array_like
        One value per station [m, deg, deg].
    name : str
        The survey's name, for the messages.

    Returns
    -------
    (ndarray, ndarray, ndarray)

    Raises
    ------
    SurveyError
        Naming the station index, the value given and what was expected: fewer than
        two stations, lengths that differ, a non-finite value, a negative first MD, an
        MD not strictly increasing, an inclination outside [0, 180] degrees.
    """
    md = _as_column("md", md)
    inc = _as_column("inclination", inclination_deg)
    azi = _as_column("azimuth", azimuth_deg)
    if not (len(md) == len(inc) == len(azi)):
        raise SurveyError(f"survey '{name}': {len(md)} MD, {len(inc)} inclination and "
                          f"{len(azi)} azimuth values; expected one of each per station",
                          expected="equal lengths")
    if len(md) < 2:
        raise SurveyError(f"survey '{name}': {len(md)} station(s); expected at least 2 (the "
                          f"path between two stations is an arc)", expected=">= 2 stations")
    for field, arr, unit in (("md", md, "m"), ("inclination", inc, "deg"),
                             ("azimuth", azi, "deg")):
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            _refuse(int(bad[0]), field, float(arr[bad[0]]), f"a finite number in {unit}", name)
    if md[0] < 0:
        _refuse(0, "md", float(md[0]), "a measured depth >= 0 m", name)
    step = np.flatnonzero(np.diff(md) <= 0)
    if step.size:
        k = int(step[0]) + 1
        _refuse(k, "md", float(md[k]), f"> {float(md[k - 1])!r} m (MD strictly increasing, the "
                f"previous station's)", name)
    out = np.flatnonzero((inc < 0) | (inc > 180))
    if out.size:
        _refuse(int(out[0]), "inclination", float(inc[out[0]]), "0 <= inclination <= 180 deg",
                name)
    return md, inc, azi


class Trajectory:
    """A well path by the minimum-curvature method (see the module docstring).

    Parameters
    ----------
    md : array_like
        Measured depths of the stations [m], strictly increasing, the first >= 0.
    inclination_deg : array_like
        Inclinations [deg], 0 (vertical, down) to 180.
    azimuth_deg : array_like
        Azimuths [deg] from north toward east; any finite value (wrapped into [0, 360)).
    name : str
        A label for messages and plots.

    Attributes
    ----------
    md : ndarray (n,)
        Station measured depths [m].
    inclination, azimuth : ndarray (n,)
        Station angles [rad] (azimuth wrapped into [0, 2 pi)).
    tangents : ndarray (n, 3)
        Unit tangents at the stations (north, east, down).
    positions : ndarray (n, 3)
        North, east, TVD of the stations [m], the first at the origin.
    dogleg : ndarray (n - 1,)
        Dogleg of each interval [rad].
    interval_curvature : ndarray (n - 1,)
        ``dogleg / Delta MD`` [1/m].

    Raises
    ------
    SurveyError
        See :func:`validate_survey`; also a dogleg within 1e-3 rad of 180 degrees
        between two stations (no unique arc).
    """

    def __init__(self, md: ArrayLike, inclination_deg: ArrayLike, azimuth_deg: ArrayLike, *,
                 name: str = "survey"):
        md, inc_deg, azi_deg = validate_survey(md, inclination_deg, azimuth_deg, name)
        self.name = str(name)
        self.md = md
        self.inclination = np.radians(inc_deg)
        self.azimuth = np.mod(np.radians(azi_deg), 2 * np.pi)
        self.tangents = _direction(self.inclination, self.azimuth)
        t1, t2 = self.tangents[:-1], self.tangents[1:]
        self.dogleg = 2.0 * np.arctan2(np.linalg.norm(t2 - t1, axis=1),
                                       np.linalg.norm(t2 + t1, axis=1))
        big = np.flatnonzero(self.dogleg > MAX_DOGLEG)
        if big.size:
            k = int(big[0])
            raise SurveyError(
                f"survey '{name}': stations {k} and {k + 1} turn by "
                f"{math.degrees(self.dogleg[k]):.4f} deg; expected a dogleg below "
                f"{math.degrees(MAX_DOGLEG):.2f} deg between two stations (the minimum-"
                f"curvature arc is not unique at 180 deg)", station=k + 1, field="dogleg",
                value=float(math.degrees(self.dogleg[k])), expected="< 179.94 deg")
        self._length = np.diff(md)
        self.interval_curvature = self.dogleg / self._length
        # tan(x)/x = sinc(x)/cos(x): no 0/0 on straight intervals.
        half = self.dogleg / 2
        rf = _sinc(half) / np.cos(half)
        steps = (0.5 * self._length * rf)[:, None] * (t1 + t2)
        self.positions = np.vstack([np.zeros((1, 3)), np.cumsum(steps, axis=0)])

    # -- constructors -----------------------------------------------------------------
    @classmethod
    def from_survey(cls, md: ArrayLike, inclination_deg: ArrayLike, azimuth_deg: ArrayLike, *,
                    name: str = "survey") -> "Trajectory":
        """The trajectory of a survey given as three columns.

        Parameters
        ----------
        md : array_like
            Measured depths [m].
        inclination_deg, azimuth_deg : array_like
            Angles [deg].
        name : str
            A label.

        Returns
        -------
        Trajectory
        """
        return cls(md, inclination_deg, azimuth_deg, name=name)

    @classmethod
    def from_stations(cls, rows: ArrayLike, *, name: str = "survey") -> "Trajectory":
        """The trajectory of a survey given as rows ``(md, inclination, azimuth)``.

        Parameters
        ----------
        rows : sequence of (float, float, float)
            One row per station [m, deg, deg].
        name : str
            A label.

        Returns
        -------
        Trajectory
        """
        try:
            rows = list(rows)
        except TypeError:
            raise SurveyError(f"survey '{name}': rows={rows!r}; expected a sequence of "
                              f"(md, inclination, azimuth) rows") from None
        for k, row in enumerate(rows):
            if isinstance(row, (str, bytes)) or not hasattr(row, "__len__") or len(row) != 3:
                _refuse(k, "row", row, "(md [m], inclination [deg], azimuth [deg])", name)
        cols = list(zip(*rows)) if rows else ([], [], [])
        return cls(cols[0], cols[1], cols[2], name=name)

    # -- properties -------------------------------------------------------------------
    @property
    def md_total(self) -> float:
        """MD of the last station [m]."""
        return float(self.md[-1])

    @property
    def stations(self) -> np.ndarray:
        """``(n, 3)``: MD [m], inclination [deg], azimuth [deg] of the stations."""
        return np.column_stack([self.md, np.degrees(self.inclination),
                                np.degrees(self.azimuth)])

    def __len__(self) -> int:
        return len(self.md)

    def __repr__(self) -> str:
        return (f"Trajectory({self.name!r}, {len(self)} stations, MD {self.md[0]:g} to "
                f"{self.md_total:g} m, TVD {self.positions[-1, 2]:.1f} m)")

    @cached_property
    def _frames(self):
        """Parallel-transport normals at the stations, (n, 3)."""
        inc0, azi0 = self.inclination[0], self.azimuth[0]
        n0 = np.array([math.cos(inc0) * math.cos(azi0), math.cos(inc0) * math.sin(azi0),
                       -math.sin(inc0)])
        rot = _smallest_rotation(self.tangents[:-1], self.tangents[1:])
        # Prefix product P_k = R_{k-1} ... R_0 by doubling (Hillis-Steele): 13
        # batched products for 5000 stations instead of a Python loop over them.
        prod = np.concatenate([np.eye(3)[None], rot])
        d = 1
        while d < len(prod):
            nxt = prod.copy()
            nxt[d:] = prod[d:] @ prod[:-d]
            prod, d = nxt, 2 * d
        normals = prod @ n0
        return _orthonormal(normals, self.tangents)

    # -- evaluation -------------------------------------------------------------------
    def _locate(self, md):
        x = np.asarray(md, dtype=float)
        flat = x.ravel()
        if not np.all(np.isfinite(flat)):
            bad = float(flat[~np.isfinite(flat)][0])
            raise ParameterError(f"trajectory '{self.name}': md={bad!r}; expected a finite "
                                 f"measured depth in m")
        lo, hi = self.md[0], self.md[-1]
        tol = 1e-9 * max(1.0, hi)
        out = (flat < lo - tol) | (flat > hi + tol)
        if out.any():
            raise ParameterError(f"trajectory '{self.name}': md={float(flat[out][0])!r} m; "
                                 f"expected {lo:g} <= md <= {hi:g} m (the survey's range)")
        k = np.clip(np.searchsorted(self.md, flat, side="right") - 1, 0, len(self.md) - 2)
        s = np.clip((flat - self.md[k]) / self._length[k], 0.0, 1.0)
        return x.shape, flat, k, s

    def _tangent(self, k, s):
        b = self.dogleg[k]
        sb = _sinc(b)
        c1 = (1 - s) * _sinc(b * (1 - s)) / sb
        c2 = s * _sinc(b * s) / sb
        t = c1[:, None] * self.tangents[k] + c2[:, None] * self.tangents[k + 1]
        return t / _norm(t)[:, None]

    def _position(self, k, s):
        b = self.dogleg[k]
        length = self._length[k]
        sb = _sinc(b)
        half = _sinc(b * s / 2)
        c1 = length * s * (1 - s / 2) * _sinc(b * (1 - s / 2)) * half / sb
        c2 = length * s * s / 2 * half * half / sb
        return (self.positions[k] + c1[:, None] * self.tangents[k]
                + c2[:, None] * self.tangents[k + 1])

    def _angles(self, t, k, s):
        horiz = np.hypot(t[:, 0], t[:, 1])
        inc = np.arctan2(horiz, t[:, 2])
        azi = np.mod(np.arctan2(t[:, 1], t[:, 0]), 2 * np.pi)
        vertical = horiz < _VERTICAL
        if vertical.any():
            given = np.where(s < 0.5, self.azimuth[k], self.azimuth[np.minimum(k + 1,
                                                                        len(self.md) - 1)])
            azi = np.where(vertical, given, azi)
        return inc, azi

    def at(self, md: ArrayLike) -> TrajectoryPoint:
        """Position, tangent, angles, curvature and frame at measured depths.

        Parameters
        ----------
        md : float or array_like
            Measured depths [m], within the survey's range.

        Returns
        -------
        TrajectoryPoint
            Arrays with the query's shape (``(..., 3)`` for vectors). At a station the
            curvature is the arc's below it (the last station: the arc above).

        Raises
        ------
        ParameterError
            A depth outside the survey or not finite.
        """
        shape, flat, k, s = self._locate(md)
        pos = self._position(k, s)
        t1 = self.tangents[k]
        t = self._tangent(k, s)
        inc, azi = self._angles(t, k, s)
        kappa = self.interval_curvature[k]
        # The frame turns with the tangent: the smallest rotation t1 -> t on the arc.
        normal = _orthonormal(_rotate(t1, t, self._frames[k]), t)
        binormal = np.cross(t, normal)

        def shaped(a, vec=False):
            return a.reshape(shape + (3,) if vec else shape)

        return TrajectoryPoint(
            md=shaped(flat), position=shaped(pos, True), tangent=shaped(t, True),
            inclination=shaped(inc), azimuth=shaped(azi), curvature=shaped(kappa),
            dogleg_severity=shaped(np.degrees(kappa) * 30.0), normal=shaped(normal, True),
            binormal=shaped(binormal, True))

    def position_at(self, md: ArrayLike) -> np.ndarray:
        """North, east, TVD [m] at measured depths (the query's shape + (3,)).

        Parameters
        ----------
        md : float or array_like
            [m].

        Returns
        -------
        ndarray
        """
        shape, _, k, s = self._locate(md)
        return self._position(k, s).reshape(shape + (3,))

    def position_and_tangent_at(self, md: ArrayLike) -> tuple:
        """Positions and unit tangents at measured depths, in one look-up.

        Parameters
        ----------
        md : float or array_like
            [m].

        Returns
        -------
        (ndarray, ndarray)
            Each of the query's shape + (3,).
        """
        shape, _, k, s = self._locate(md)
        return (self._position(k, s).reshape(shape + (3,)),
                self._tangent(k, s).reshape(shape + (3,)))

    def tangent_at(self, md: ArrayLike) -> np.ndarray:
        """Unit tangents at measured depths (the query's shape + (3,)).

        Parameters
        ----------
        md : float or array_like
            [m].

        Returns
        -------
        ndarray
        """
        shape, _, k, s = self._locate(md)
        return self._tangent(k, s).reshape(shape + (3,))

    def inclination_at(self, md: ArrayLike) -> np.ndarray:
        """Inclination [rad] at measured depths.

        Parameters
        ----------
        md : float or array_like
            [m].

        Returns
        -------
        ndarray
        """
        shape, _, k, s = self._locate(md)
        return self._angles(self._tangent(k, s), k, s)[0].reshape(shape)

    def curvature_at(self, md: ArrayLike) -> np.ndarray:
        """Curvature [1/m] at measured depths (at a station: the arc below it).

        Parameters
        ----------
        md : float or array_like
            [m].

        Returns
        -------
        ndarray
        """
        shape, _, k, _ = self._locate(md)
        return self.interval_curvature[k].reshape(shape)


def _smallest_rotation(a, b):
    """Rotation matrices taking unit vectors ``a`` to ``b`` about ``a x b``
    (``I + [w] + [w]^2 / (1 + a.b)``: no division by ``|a x b|``, so a straight
    interval gives the identity to rounding)."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    w = np.cross(a, b)
    c = np.einsum("ij,ij->i", a, b)
    k = np.zeros((len(w), 3, 3))
    k[:, 0, 1], k[:, 0, 2] = -w[:, 2], w[:, 1]
    k[:, 1, 0], k[:, 1, 2] = w[:, 2], -w[:, 0]
    k[:, 2, 0], k[:, 2, 1] = -w[:, 1], w[:, 0]
    return np.eye(3) + k + (k @ k) / (1.0 + c)[:, None, None]


def _rotate(a, b, v):
    """``v`` turned by the smallest rotation taking ``a`` to ``b`` (row by row), the
    vector form of :func:`_smallest_rotation`."""
    w = np.cross(a, b)
    c = np.einsum("ij,ij->i", a, b)
    wv = np.cross(w, v)
    return v + wv + np.cross(w, wv) / (1.0 + c)[:, None]


def _orthonormal(normal, tangent):
    """Remove the rounding that lets ``normal`` drift off the plane normal to the
    tangent, and rescale it."""
    normal = normal - np.einsum("ij,ij->i", normal, tangent)[:, None] * tangent
    return normal / _norm(normal)[:, None]
