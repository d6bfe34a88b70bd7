"""Operating sequences of the drilling model: the option ``schedule``, its
checks and canonical form, the :class:`Schedule` builder with the usual
sequences, and the input tables a scheduled model runs on (note D8 of
docs/physics.md).

A schedule is a dict (what ``--set schedule=JSON`` and a well file give)::

    {"t":          [s, ...],          # non-decreasing; a step is two rows at one time
     "rpm":        [rev/min, ...],    # top-drive set-point
     "wob":        [N, ...],          # weight on bit the auto-driller holds, or
     "hook_load":  [N, ...],          #   the hook force itself, or
     "rop":        [m/s, ...],        #   the block's speed down (a kinematic feed)
     "off_bottom": m}                 # the bit's clearance above the hole bottom at t = 0

Every channel is a list as long as ``"t"``, piecewise linear between the rows,
held at its first value before the first row and at its last after the last
row. At most one of ``wob``, ``hook_load`` and ``rop`` (they set the same
thing: the force or the motion of the block); a channel not given keeps the
drilling option (``rpm``, ``wob``) constant. No SymPy here: a warm start
reads it.
"""

from __future__ import annotations


import numpy as np

from bondgraph.checks import is_finite_number, is_number
from bondgraph.exceptions import ParameterError

__all__ = ["Schedule", "check_schedule", "structure", "value_at", "table_value", "breakpoints",
           "CHANNELS", "FEEDS", "UNITS", "LINE_STIFFNESS", "LINE_DAMPING"]

#: The schedule's channels, in the order they are reported.
CHANNELS = ("rpm", "wob", "hook_load", "rop")
#: The axial channels: each sets the block (one at most).
FEEDS = ("wob", "hook_load", "rop")
#: Units of the schedule's keys.
UNITS = {"t": "s", "rpm": "rev/min", "wob": "N", "hook_load": "N", "rop": "m/s",
         "off_bottom": "m"}
_WHAT = {"t": "times [s]", "rpm": "set-points [rev/min]", "wob": "weights on bit [N]",
         "hook_load": "hook loads [N]", "rop": "block speeds [m/s] (down)"}

#: The hoisting system between the block and the top of the string under a
#: kinematic feed (``rop``): the drill line and derrick as one spring [N/m]
#: and damper [N s/m]. Ten falls of 1 1/4 in wire rope (EA about 5.5e7 N each)
#: over about 30 m give n EA / l ~ 2e7 N/m; the derrick is softer: 1e7 N/m,
#: the top support's lateral stiffness (bondgraph_components.top_support).
LINE_STIFFNESS = 1.0e7
LINE_DAMPING = 1.0e5


def _fail(key, row, value, expected):
    where = f"schedule[{key!r}]" + (f"[{row}]" if row is not None else "")
    raise ParameterError(f"drilling: {where} = {value!r}; expected {expected}")


def _column(schedule, key, n):
    values = schedule[key]
    if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__len__"):
        if key != "t" and is_number(values):
            _fail(key, None, values, f"a list of {n} {_WHAT[key]}, one per row of 't' "
                                     f"(a constant is a list of one value with t=[0])")
        _fail(key, None, values, f"a list of {_WHAT[key]}")
    values = list(values)
    if n is not None and len(values) != n:
        _fail(key, None, values, f"{n} {_WHAT[key]}, one per row of 't' (got {len(values)})")
    out = []
    for i, v in enumerate(values):
        if not is_finite_number(v):
            _fail(key, i, v, f"a finite number ({_WHAT[key]})")
        if v < 0:
            _fail(key, i, v, f"a number >= 0 ({_WHAT[key]})")
        out.append(float(v))
    return tuple(out)


def check_schedule(value):
    """The canonical form of a schedule (module docstring), refused by name.

    Parameters
    ----------
    value : dict, Schedule or None
        The option ``schedule``.

    Returns
    -------
    dict or None
        ``{"t": (...), <channel>: (...), ..., "off_bottom": float}``: floats in
        tuples, the channels in :data:`CHANNELS` order; None for None. A
        canonical schedule is its own canonical form.

    Raises
    ------
    ParameterError
        Not a dict; an unknown key; no ``t`` or no channel; a row that is not
        a finite number >= 0; times that decrease or three rows at one time;
        a channel of another length than ``t``; ``wob``, ``hook_load`` and
        ``rop`` together (two of them).
    """
    if value is None:
        return None
    if isinstance(value, Schedule):
        value = value.as_dict()
    if not isinstance(value, dict):
        raise ParameterError(f"drilling: schedule={value!r:.120}; expected a dict of "
                             f"lists {{'t': [...], 'rpm': [...], 'wob': [...]}} (or "
                             f"'hook_load', 'rop'), a Schedule, or None")
    allowed = ("t",) + CHANNELS + ("off_bottom",)
    unknown = [k for k in value if k not in allowed]
    if unknown:
        import difflib
        k = unknown[0]
        hint = difflib.get_close_matches(str(k), allowed, 1)
        raise ParameterError(f"drilling: schedule key {k!r} is unknown"
                             + (f" (did you mean {hint[0]!r}?)" if hint else "")
                             + f"; expected keys of {list(allowed)}")
    if "t" not in value:
        raise ParameterError(f"drilling: schedule={value!r:.120} has no 't'; expected the "
                             f"times [s] of its rows")
    t = _column(value, "t", None)
    if not t:
        _fail("t", None, list(value["t"]), "at least one time [s]")
    given = list(value["t"])
    for i in range(1, len(t)):
        if t[i] < t[i - 1]:
            _fail("t", i, given[i], f"a time >= {given[i - 1]!r} s (row {i - 1}): times do "
                                    f"not decrease")
        if i >= 2 and t[i] == t[i - 2]:
            _fail("t", i, given[i], f"at most two rows at one time (a step): rows {i - 2} "
                                    f"to {i} are all at {given[i]!r} s")
    channels = [k for k in CHANNELS if k in value]
    if not channels:
        raise ParameterError(f"drilling: schedule has only {sorted(value)}; expected at "
                             f"least one of {list(CHANNELS)}")
    feeds = [k for k in FEEDS if k in value]
    if len(feeds) > 1:
        why = ("the weight on bit is the buoyed weight less the hook load: give one of them"
               if set(feeds[:2]) == {"wob", "hook_load"} else
               "a kinematic feed (rop) moves the block, and the weight on bit is then "
               "its outcome")
        raise ParameterError(f"drilling: schedule has both {feeds[0]!r} and {feeds[1]!r}; "
                             f"expected one of {list(FEEDS)} ({why})")
    out = {"t": t}
    for k in channels:
        out[k] = _column(value, k, len(t))
    c = value.get("off_bottom", 0.0)
    if not is_finite_number(c) or c < 0:
        _fail("off_bottom", None, c, "a clearance >= 0 in m of the bit above the hole "
                                     "bottom at t = 0 (0: on bottom)")
    out["off_bottom"] = float(c)
    return out


def structure(schedule):
    """What of a canonical schedule the built equations depend on (its values
    are the inputs' tables, given at simulation time): ``None`` without a
    schedule, else ``{"rpm": bool, "feed": None | "force" | "rop"}``.

    Parameters
    ----------
    schedule : dict or None
        A canonical schedule (:func:`check_schedule`).
    """
    if schedule is None:
        return None
    feed = "rop" if "rop" in schedule else \
        "force" if ("wob" in schedule or "hook_load" in schedule) else None
    return {"rpm": "rpm" in schedule, "feed": feed}


def value_at(schedule, key, t):
    """A channel of a canonical schedule at times ``t``: linear between rows,
    the later row's value at a step (right-continuous), constant outside.

    Parameters
    ----------
    schedule : dict
        A canonical schedule.
    key : str
        One of its channels.
    t : float or array_like
        Times [s].

    Returns
    -------
    float or numpy.ndarray
    """
    if key not in schedule or key not in CHANNELS:
        raise ParameterError(f"value_at: key={key!r}; expected one of the schedule's "
                             f"channels {[k for k in CHANNELS if k in schedule]}")
    return table_value(schedule["t"], schedule[key], t)


def table_value(times, values, t):
    """A table ``(t_k, u_k)`` at times ``t``, as :func:`value_at` reads a
    channel (and the C loop an input table)."""
    tt = np.asarray(times, dtype=float)
    vv = np.asarray(values, dtype=float)
    x = np.asarray(t, dtype=float)
    # The interval of each time: the last row at or before it (so that a step's
    # second row wins at its own time), as the C loop's input tables do.
    k = np.searchsorted(tt, x, side="right") - 1
    inside = (k >= 0) & (k < tt.size - 1)
    kk = np.clip(k, 0, max(tt.size - 2, 0))
    if tt.size > 1:
        dt = tt[kk + 1] - tt[kk]
        frac = np.where(dt > 0, (x - tt[kk]) / np.where(dt > 0, dt, 1.0), 0.0)
        mid = vv[kk] + (vv[kk + 1] - vv[kk]) * frac
    else:
        mid = np.full(x.shape, vv[0])
    out = np.where(k < 0, vv[0], np.where(inside, mid, vv[-1]))
    return float(out) if np.ndim(t) == 0 else out


def breakpoints(schedule):
    """The distinct times [s] of a canonical schedule's rows, increasing."""
    return tuple(sorted(set(schedule["t"])))


class Schedule:
    """An operating sequence built row by row (module docstring), for the
    drilling option ``schedule``.

    Parameters
    ----------
    t : sequence of float
        Times [s] of the rows, non-decreasing.
    rpm, wob, hook_load, rop : sequence of float, optional
        The channels, one value a row (:data:`UNITS`).
    off_bottom : float
        The bit's clearance [m] above the hole bottom at t = 0.

    Examples
    --------
    Spin up to 60 rpm over 10 s off bottom, hold, then tag and ramp the WOB:

    >>> s = Schedule.spin_up_then_tag(rpm=60, wob=80e3, t_spin=20, ramp=20)
    >>> s.as_dict()["t"]
    (0.0, 10.0, 20.0, 40.0)
    >>> Schedule(t=[0], rpm=[0], wob=[0]).ramp_to(10, rpm=60).step(30, wob=50e3).as_dict()["wob"]
    (0.0, 0.0, 0.0, 50000.0)
    """

    def __init__(self, t, rpm=None, wob=None, hook_load=None, rop=None, off_bottom=0.0):
        given = {"t": list(t) if hasattr(t, "__iter__") else t}
        for k, v in (("rpm", rpm), ("wob", wob), ("hook_load", hook_load), ("rop", rop)):
            if v is not None:
                given[k] = list(v) if hasattr(v, "__iter__") and not isinstance(v, str) else v
        given["off_bottom"] = off_bottom
        self._d = check_schedule(given)

    # -- the usual sequences ------------------------------------------------------
    @classmethod
    def constant(cls, off_bottom=0.0, **values):
        """Channels held constant from t = 0 (``rpm=60, wob=97e3``)."""
        return cls(t=[0.0], off_bottom=off_bottom, **{k: [v] for k, v in values.items()})

    @classmethod
    def spin_up_then_tag(cls, rpm, wob, t_spin, ramp, off_bottom=0.01, spin_ramp=None):
        """Rotate off bottom, then lower and apply weight (the standard start-up).

        The set-point ramps from 0 to ``rpm`` over ``spin_ramp`` (default
        ``t_spin / 2``) with the bit ``off_bottom`` above the hole bottom and no
        weight on it; at ``t_spin`` the auto-driller starts to ramp the weight
        on bit from 0 to ``wob`` over ``ramp``, and holds both after. Under the
        auto-driller's force control the string falls under the weight it is
        asked to put on the bit until it tags bottom (note D8: the tagging
        speed grows with the clearance and falls with the ramp's length).

        Parameters
        ----------
        rpm : float
            The set-point [rev/min] to spin up to, >= 0.
        wob : float
            The weight on bit [N] to apply, >= 0.
        t_spin : float
            When the weight starts [s], > 0.
        ramp : float
            The weight's ramp time [s], >= 0 (0: a step).
        off_bottom : float
            The clearance [m] at t = 0, >= 0; default 1 cm.
        spin_ramp : float, optional
            The set-point's ramp time [s], in [0, t_spin].

        Returns
        -------
        Schedule
        """
        for name, v in (("rpm", rpm), ("wob", wob), ("t_spin", t_spin), ("ramp", ramp)):
            if not is_finite_number(v) or v < 0 or (name == "t_spin" and v == 0):
                raise ParameterError(f"Schedule.spin_up_then_tag: {name}={v!r}; expected a "
                                     f"finite number {'> 0' if name == 't_spin' else '>= 0'}")
        spin_ramp = t_spin / 2 if spin_ramp is None else spin_ramp
        if not is_finite_number(spin_ramp) or not 0 <= spin_ramp <= t_spin:
            raise ParameterError(f"Schedule.spin_up_then_tag: spin_ramp={spin_ramp!r}; "
                                 f"expected a ramp time in [0, t_spin = {t_spin!r}] s")
        s = cls(t=[0.0], rpm=[rpm if spin_ramp == 0 else 0.0], wob=[0.0],
                off_bottom=off_bottom)
        if spin_ramp > 0:
            s = s.ramp_to(spin_ramp, rpm=rpm)
        s = s.hold(t_spin)
        return s.step(t_spin, wob=wob) if ramp == 0 else s.ramp_to(t_spin + ramp, wob=wob)

    # -- building on a schedule ------------------------------------------------------
    def _last(self):
        return {k: self._d[k][-1] for k in CHANNELS if k in self._d}

    def _append(self, t, rows, values):
        d = {k: list(v) for k, v in self._d.items() if k != "off_bottom"}
        unknown = [k for k in values if k not in self._d or k not in CHANNELS]
        if unknown:
            raise ParameterError(f"Schedule: {unknown[0]!r} is not a channel of this "
                                 f"schedule; expected one of "
                                 f"{[k for k in CHANNELS if k in self._d]} (start a "
                                 f"schedule with every channel it will set)")
        for row in rows(self._last(), values):
            last = {k: d[k][-1] for k in CHANNELS if k in d}
            if t == d["t"][-1] and row == last:
                continue                # the row is there already (a hold, then a step)
            d["t"].append(t)
            for k in CHANNELS:
                if k in d:
                    d[k].append(row[k])
        return Schedule(off_bottom=self._d["off_bottom"], **d)

    def ramp_to(self, t, **values):
        """A new schedule: from the last row, linear to ``values`` at time ``t``
        (the channels not named held).

        Parameters
        ----------
        t : float
            The ramp's end [s], not before the last row.
        **values
            Channel -> value at ``t``.
        """
        return self._append(t, lambda last, v: [{**last, **v}], values)

    def step(self, t, **values):
        """A new schedule: the channels held to time ``t``, then stepped to
        ``values`` (two rows at ``t``)."""
        return self._append(t, lambda last, v: [last, {**last, **v}], values)

    def hold(self, t):
        """A new schedule: every channel held to time ``t``."""
        return self._append(t, lambda last, v: [last], {})

    # -- reading it ---------------------------------------------------------------
    def as_dict(self):
        """The canonical dict (:func:`check_schedule`)."""
        return {k: v for k, v in self._d.items()}

    def __call__(self, key, t):
        """The channel ``key`` at times ``t`` (:func:`value_at`)."""
        return value_at(self._d, key, t)

    @property
    def end(self):
        """The last row's time [s]: the channels are held after it."""
        return self._d["t"][-1]

    def __repr__(self):
        return "Schedule(" + ", ".join(f"{k}={list(v) if isinstance(v, tuple) else v!r}"
                                       for k, v in self._d.items()) + ")"

    def __eq__(self, other):
        return isinstance(other, Schedule) and other._d == self._d

    __hash__ = None

