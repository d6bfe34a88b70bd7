"""Synthetic well profiles: vertical, build-and-hold, S-shape, horizontal.

Every profile is planar (one azimuth) and made of straight holds and circular
arcs of constant build (or drop) rate. The minimum-curvature method reproduces a
circular arc exactly from the stations at its two ends, since it *is* the arc
tangent to both; the inclination along a planar arc is linear in MD, so the
intermediate stations (every ``station_spacing`` metres, for tools that only read
stations) are exact too. Rates are in degrees per 30 m.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from bondgraph.checks import is_finite_number
from bondgraph.exceptions import ParameterError

from .trajectory import Trajectory

__all__ = ["vertical", "build_and_hold", "s_shape", "horizontal", "profile_from_segments"]


def _number(owner, name, value, low=None, strict=False, high=None, unit=""):
    ok = is_finite_number(value)
    if ok and low is not None:
        ok = value > low if strict else value >= low
    if ok and high is not None:
        ok = value <= high
    if not ok:
        bound = []
        if low is not None:
            bound.append(f"{'>' if strict else '>='} {low:g}")
        if high is not None:
            bound.append(f"<= {high:g}")
        raise ParameterError(f"{owner}: {name}={value!r}; expected a finite number "
                             f"{' and '.join(bound)}{' ' + unit if unit else ''}".rstrip())
    return float(value)


def profile_from_segments(md_total: float, segments: Sequence[tuple[float, float]], *,
                          azimuth: float = 0.0,
                          station_spacing: float | None = 30.0, name: str = "profile",
                          owner: str = "profile") -> Trajectory:
    """A planar trajectory from a vertical start and segments of constant rate.

    Parameters
    ----------
    md_total : float
        Total measured depth [m]; the last segment is followed by a hold to it.
    segments : sequence of (float, float)
        ``(length [m], final inclination [deg])`` in order from the top: a hold when the
        inclination does not change, else an arc whose rate is the change over the
        length.
    azimuth : float
        The plane's azimuth [deg].
    station_spacing : float or None
        Extra stations at most this far apart [m]; None: only the segment ends.
    name, owner : str
        The trajectory's label, and who is asking (for the messages).

    Returns
    -------
    Trajectory
    """
    md_total = _number(owner, "md_total", md_total, 0, strict=True, unit="m")
    azimuth = _number(owner, "azimuth", azimuth, unit="deg")
    if station_spacing is not None:
        station_spacing = _number(owner, "station_spacing", station_spacing, 0, strict=True,
                                  unit="m")
    md, inc = [0.0], [0.0]
    for length, final in segments:
        md.append(md[-1] + length)
        inc.append(final)
    if md[-1] > md_total * (1 + 1e-12):
        raise ParameterError(f"{owner}: the profile's segments end at MD {md[-1]:.6g} m; "
                             f"expected them to fit within md_total={md_total!r} m")
    if md[-1] < md_total:
        md.append(md_total)
        inc.append(inc[-1])
    md, inc = np.asarray(md), np.asarray(inc)
    keep = np.concatenate([[True], np.diff(md) > 0])   # zero-length segments
    md, inc = md[keep], inc[keep]
    if station_spacing is not None:
        pieces = [md[:1]]
        for a, b in zip(md[:-1], md[1:]):
            n = max(1, math.ceil((b - a) / station_spacing - 1e-9))
            pieces.append(np.linspace(a, b, n + 1)[1:])
        dense = np.concatenate(pieces)
        # Inclination is linear in MD along a planar arc of constant rate.
        inc = np.interp(dense, md, inc)
        md = dense
    return Trajectory(md, inc, np.full(md.shape, azimuth), name=name)


def vertical(md_total: float, *, station_spacing: float | None = 30.0,
             name: str = "vertical") -> Trajectory:
    """A vertical well.

    Parameters
    ----------
    md_total : float
        [m].
    station_spacing : float or None
        See :func:`profile_from_segments`.
    name : str
        Label.

    Returns
    -------
    Trajectory
    """
    return profile_from_segments(md_total, [], station_spacing=station_spacing, name=name,
                                 owner="vertical")


def _arc(rate, delta_deg):
    """Length [m] of an arc turning ``delta_deg`` at ``rate`` deg/30 m."""
    return abs(delta_deg) / rate * 30.0


def build_and_hold(md_total: float, kick_off: float, build_rate: float, inclination: float,
                   azimuth: float = 0.0, *, station_spacing: float | None = 30.0,
                   name: str = "build-and-hold") -> Trajectory:
    """Vertical to ``kick_off``, a build at ``build_rate`` to ``inclination``, then a hold.

    Parameters
    ----------
    md_total : float
        [m].
    kick_off : float
        MD of the kick-off point [m], >= 0.
    build_rate : float
        [deg/30 m], > 0.
    inclination : float
        Hold inclination [deg], 0 < inclination < 180.
    azimuth : float
        [deg].
    station_spacing : float or None
        See :func:`profile_from_segments`.
    name : str
        Label.

    Returns
    -------
    Trajectory
    """
    return _build_and_hold("build_and_hold", md_total, kick_off, build_rate, inclination,
                           azimuth, station_spacing, name)


def _build_and_hold(owner, md_total, kick_off, build_rate, inclination, azimuth,
                    station_spacing, name):
    kick_off = _number(owner, "kick_off", kick_off, 0, unit="m")
    build_rate = _number(owner, "build_rate", build_rate, 0, strict=True, unit="deg/30 m")
    inclination = _number(owner, "inclination", inclination, 0, strict=True, high=180,
                          unit="deg")
    segs = [(kick_off, 0.0), (_arc(build_rate, inclination), inclination)]
    return profile_from_segments(md_total, segs, azimuth=azimuth,
                                 station_spacing=station_spacing, name=name, owner=owner)


def s_shape(md_total: float, kick_off: float, build_rate: float, inclination: float,
            hold_length: float, drop_rate: float, final_inclination: float = 0.0,
            azimuth: float = 0.0, *, station_spacing: float | None = 30.0,
            name: str = "S-shape") -> Trajectory:
    """Build to ``inclination``, hold ``hold_length``, drop to ``final_inclination``, hold.

    Parameters
    ----------
    md_total, kick_off : float
        [m].
    build_rate, drop_rate : float
        [deg/30 m], > 0.
    inclination : float
        Tangent inclination [deg], 0 < inclination < 180.
    hold_length : float
        Length of the tangent section [m], >= 0.
    final_inclination : float
        [deg], 0 <= final_inclination < inclination.
    azimuth : float
        [deg].
    station_spacing : float or None
        See :func:`profile_from_segments`.
    name : str
        Label.

    Returns
    -------
    Trajectory
    """
    owner = "s_shape"
    kick_off = _number(owner, "kick_off", kick_off, 0, unit="m")
    build_rate = _number(owner, "build_rate", build_rate, 0, strict=True, unit="deg/30 m")
    drop_rate = _number(owner, "drop_rate", drop_rate, 0, strict=True, unit="deg/30 m")
    inclination = _number(owner, "inclination", inclination, 0, strict=True, high=180,
                          unit="deg")
    hold_length = _number(owner, "hold_length", hold_length, 0, unit="m")
    final = _number(owner, "final_inclination", final_inclination, 0, unit="deg")
    if final >= inclination:
        raise ParameterError(f"s_shape: final_inclination={final_inclination!r} deg; "
                             f"expected it below inclination={inclination!r} deg (a drop)")
    segs = [(kick_off, 0.0), (_arc(build_rate, inclination), inclination),
            (hold_length, inclination),
            (_arc(drop_rate, inclination - final), final)]
    return profile_from_segments(md_total, segs, azimuth=azimuth,
                                 station_spacing=station_spacing, name=name, owner=owner)


def horizontal(md_total: float, kick_off: float, build_rate: float, azimuth: float = 0.0, *,
               station_spacing: float | None = 30.0, name: str = "horizontal") -> Trajectory:
    """Vertical to ``kick_off``, a build at ``build_rate`` to 90 degrees, then horizontal.

    Parameters
    ----------
    md_total, kick_off : float
        [m].
    build_rate : float
        [deg/30 m], > 0.
    azimuth : float
        [deg].
    station_spacing : float or None
        See :func:`profile_from_segments`.
    name : str
        Label.

    Returns
    -------
    Trajectory
    """
    return _build_and_hold("horizontal", md_total, kick_off, build_rate, 90.0, azimuth,
                           station_spacing, name)
