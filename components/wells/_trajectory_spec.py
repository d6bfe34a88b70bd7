"""The ``trajectory:`` section of a well file: a synthetic profile with its
parameters, survey stations given inline, or a survey CSV file; read into a
plain spec (SI lengths, degrees) and built into a
:class:`~bondgraph_components.wells.trajectory.Trajectory`."""

from __future__ import annotations

import inspect
import math

from bondgraph.exceptions import ParameterError

__all__ = ["read_trajectory", "build_trajectory", "PROFILES"]

#: The synthetic profiles (functions of :mod:`bondgraph_components.wells.profiles`).
PROFILES = ("vertical", "build_and_hold", "s_shape", "horizontal")

_KINDS = ("profile", "stations", "survey")


def _profile_function(name):
    from . import profiles
    return getattr(profiles, name)


def _parameter_kind(name):
    """The unit kind of a profile function's parameter, by its name."""
    if "rate" in name:
        return "build_rate"
    if any(w in name for w in ("inclination", "azimuth", "angle", "inc", "azi")):
        return "angle"
    return "length"


def read_trajectory(data, r):
    """``(spec, md)`` of the ``trajectory:`` mapping ``data``; the trajectory
    is built once here, so that what it refuses is refused with the field's
    line.

    Parameters
    ----------
    data : dict
        The ``trajectory:`` section.
    r : Reader
        The field reader of the file.

    Returns
    -------
    spec : dict
    md : float
        The trajectory's measured depth [m].
    """
    p = ("trajectory",)
    if not isinstance(data, dict):
        raise r.error(p, f"{data!r} is not a mapping; expected one of profile: (with its "
                         f"parameters), stations: or survey:")
    given = [k for k in _KINDS if k in data]
    if len(given) != 1:
        raise r.error(p, ("none of " if not given else "more than one of ")
                      + ", ".join(_KINDS) + "; expected exactly one: a synthetic profile, "
                                            "inline stations or a survey file")
    kind = given[0]
    if kind == "profile":
        spec = _profile(data, r, p)
    elif kind == "stations":
        r.mapping(data, p, ("stations",))
        spec = dict(kind="stations", stations=_stations(data["stations"], r, p + ("stations",)))
    else:
        r.mapping(data, p, ("survey", "length_unit"))
        spec = dict(kind="survey", survey=r.file(data, p, "survey"),
                    length_unit=r.text(data, p, "length_unit", None))
    try:
        traj = build_trajectory(spec)
    except ParameterError as exc:
        field = {"profile": p, "stations": p + ("stations",), "survey": p + ("survey",)}[kind]
        station = getattr(exc, "station", None)
        if kind == "stations" and station is not None:
            field = field + (station,)          # the row the trajectory refuses
        elif kind == "profile":
            named = [k for k in data if k != "profile" and f"{k}=" in str(exc)]
            field = field + (named[0],) if named else field
        raise r.error(field, f"the trajectory is refused: {exc}") from None
    md = float(traj.md_total)
    if not (math.isfinite(md) and md > 0):
        raise r.error(p, f"a measured depth of {md!r} m; expected a trajectory deeper than 0")
    return spec, md


def _profile(data, r, p):
    name = r.text(data, p, "profile", choices=PROFILES)
    fn = _profile_function(name)
    params = [q for q in inspect.signature(fn).parameters.values()
              if q.kind in (q.POSITIONAL_OR_KEYWORD, q.KEYWORD_ONLY)
              and q.name != "name"]          # the label: the well's own name
    names = [q.name for q in params]
    # "md" reads as md_total: what a driller writes.
    aliases = {"md": "md_total"} if "md_total" in names else {}
    r.mapping(data, p, ("profile", *names, *aliases))
    values = {}
    for key in data:
        if key == "profile":
            continue
        param = aliases.get(key, key)
        if param in values:
            raise r.error(p + (key,), f"{key} and {param} both given; expected one")
        values[param] = r.quantity(data, p, key, _parameter_kind(param),
                                   sign=None if _parameter_kind(param) == "angle" else ">=0")
    for q in params:
        if q.name not in values and q.default is inspect.Parameter.empty:
            shown = next((a for a, t in aliases.items() if t == q.name), q.name)
            raise r.error(p, f"missing key {shown!r}; the profile {name} takes "
                             f"{', '.join(names)}")
    return dict(kind="profile", profile=name, **values)


def _stations(rows, r, p):
    """``((md, inc, azi), ...)`` in m and degrees."""
    r.sequence(rows, p, "a list of stations [md, inc, azi] or {md, inc, azi}")
    out = []
    for i, row in enumerate(rows):
        q = p + (i,)
        if isinstance(row, dict):
            r.mapping(row, q, ("md", "inc", "azi"), required=("md", "inc", "azi"))
            md, inc, azi = (r.quantity(row, q, k, kind) for k, kind in
                            (("md", "length"), ("inc", "angle"), ("azi", "angle")))
        elif isinstance(row, list) and len(row) == 3:
            md, inc, azi = (r.quantity(row, q, j, kind) for j, kind in
                            enumerate(("length", "angle", "angle")))
        else:
            raise r.error(q, f"{row!r}; expected a station [md, inc, azi] or {{md, inc, azi}}")
        # Decreasing depths, inclinations outside 0..180 deg: the trajectory
        # refuses them, naming the station (read_trajectory gives its line).
        out.append((md, inc, azi))
    return tuple(out)


def build_trajectory(spec):
    """The :class:`~bondgraph_components.wells.trajectory.Trajectory` of a spec
    (:func:`read_trajectory`).

    Parameters
    ----------
    spec : dict

    Returns
    -------
    Trajectory
    """
    kind = spec["kind"]
    if kind == "profile":
        params = {k: v for k, v in spec.items() if k not in ("kind", "profile")}
        return _profile_function(spec["profile"])(**params)
    from .trajectory import Trajectory
    if kind == "stations":
        return Trajectory.from_stations([list(s) for s in spec["stations"]])
    from .survey import read_survey_csv
    return read_survey_csv(spec["survey"], length_unit=spec.get("length_unit"))
