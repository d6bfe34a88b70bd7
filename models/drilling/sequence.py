"""The response of a drilling run to its operating sequence (note D8 of
docs/physics.md): the events (tagging bottom, the first weight on the bit, the
stall and the break-free of the bit), the response over each phase of the
schedule, and the figure of the schedule above the response."""

from __future__ import annotations

import math

import numpy as np

from .schedule import CHANNELS, breakpoints, value_at
from .statistics import bit_speed_statistics

__all__ = ["sequence_summary", "startup", "plot_sequence", "BREAK_FREE"]

#: The bit has broken free when its speed first reaches this share of the
#: set-point after it stalled.
BREAK_FREE = 0.5

_RPM = 60.0 / (2.0 * math.pi)


def _stuck_speed(band):
    """The speed [rad/s] below which the bit counts as stuck: that of
    :func:`~bondgraph_models.drilling.statistics.bit_speed_statistics`."""
    return max(10 * band, 1e-2)


def _crossing(t, x, i):
    """The time where ``x`` crosses 0 between samples ``i - 1`` and ``i``."""
    if i == 0 or x[i] == x[i - 1]:
        return float(t[i])
    return float(t[i - 1] + (t[i] - t[i - 1]) * (-x[i - 1]) / (x[i] - x[i - 1]))


def startup(t, omega_bit, setpoint, first_wob, band=1e-3, fraction=BREAK_FREE):
    """The bit's start-up under weight: when it stalled after the first weight
    on bit and when it broke free.

    Parameters
    ----------
    t, omega_bit : array_like
        Times [s] and the bit's speed [rad/s].
    setpoint : array_like
        The top drive's set-point [rad/s] at ``t``.
    first_wob : float or None
        When the bit first carried weight [s] (None: never; nothing to find).
    band : float
        The stick-slip band [rad/s] (the stuck speed is ``max(10 band, 0.01)``).
    fraction : float
        The share of the set-point the bit's speed must reach to have broken free.

    Returns
    -------
    dict
        ``stalled_at`` [s] (the first time at or after ``first_wob`` that the
        bit is stuck; None: it kept turning), ``broke_free_at`` [s] (the first
        time after that its speed reached ``fraction`` of the set-point; None:
        never), ``stuck_time`` [s] (their difference, 0 if it never stalled,
        None if it never broke free), ``stuck_until_end`` [s] (for a bit that
        never broke free: how long it was stuck at the end of the run),
        ``never_broke_free`` and ``break_free_fraction``.
    """
    t, w, sp = (np.asarray(a, dtype=float) for a in (t, omega_bit, setpoint))
    out = dict(stalled_at=None, broke_free_at=None, stuck_time=None, stuck_until_end=None,
               never_broke_free=False, break_free_fraction=float(fraction))
    if first_wob is None:
        return out
    after = t >= first_wob
    stuck = after & (np.abs(w) <= _stuck_speed(band))
    if not stuck.any():
        out["stuck_time"] = 0.0
        return out
    i = int(np.argmax(stuck))
    out["stalled_at"] = float(t[i])
    free = (t > t[i]) & (sp > 0) & (w >= fraction * sp)
    if not free.any():
        out["never_broke_free"] = True
        out["stuck_until_end"] = float(t[-1] - t[i])
        return out
    j = int(np.argmax(free))
    out["broke_free_at"] = _crossing(t, w - fraction * sp, j)
    out["stuck_time"] = out["broke_free_at"] - out["stalled_at"]
    return out


def _phases(schedule, t_end):
    """The schedule's phases up to ``t_end``: ``(start, end, kind, changing)``
    between its distinct row times (and the hold after the last)."""
    times = [b for b in breakpoints(schedule) if b < t_end]
    edges = sorted(set([0.0] + times + [t_end]))
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        mid = 0.5 * (a + b)
        changing = [k for k in CHANNELS if k in schedule
                    and abs(value_at(schedule, k, b - 1e-9 * (b - a))
                            - value_at(schedule, k, a)) > 1e-12 * (1 + abs(value_at(
                                schedule, k, mid)))]
        out.append((a, b, "ramp" if changing else "hold", changing))
    return out


def _last_change(schedule, key, end):
    """The end [s] of the last change of channel ``key`` before ``end`` (0 if
    it does not change, or is not in the schedule)."""
    if key not in schedule:
        return 0.0
    t, v = schedule["t"], schedule[key]
    ends = [t[k + 1] for k in range(len(t) - 1) if v[k + 1] != v[k] and t[k] < end]
    return max([0.0] + ends)


def _mean(x):
    return float(np.mean(x)) if np.size(x) else None


def sequence_summary(t, cols, schedule, setpoint, band, gap=None, scheduled_wob=None,
                     bit_velocity=None):
    """What ``summary.json`` says of a scheduled run under ``"sequence"``.

    Parameters
    ----------
    t : array_like
        Times [s].
    cols : dict
        The run's columns (``timeseries.csv``): ``bit_speed``,
        ``surface_speed`` [rpm], ``torque_on_bit``, ``surface_torque``
        [kN m], ``wob``, ``hook_load`` [kN].
    schedule : dict
        The canonical schedule.
    setpoint : array_like
        The set-point [rad/s] at ``t``.
    band : float
        The stick-slip band [rad/s].
    gap : array_like, optional
        The rock's penetration [m] (negative: the bit's height above the
        bottom), to time the tagging between samples; else the first sample
        with weight on the bit.
    scheduled_wob : array_like, optional
        The weight on bit [N] the auto-driller holds at ``t`` (force control):
        each phase reports the largest deviation of the measured WOB from it
        over its settled window.
    bit_velocity : array_like, optional
        The bit's axial velocity [m/s] (down): the tagging speed is its
        extrapolation to the tag from the two samples before it (off bottom);
        without it, the bit depth's slope over the sample before the tag.

    Returns
    -------
    dict
        ``events`` (``tagged_at`` [s], ``tag_speed`` [m/s], ``first_wob_at``
        [s], ``peak_wob_after_tag`` [kN] within 5 s, the start-up of
        :func:`startup`), ``off_bottom`` (the response over the second half
        of the off-bottom rotation before the tag: speeds [rpm], torque
        [kN m]; None for a start on bottom), ``phases`` (per phase: times,
        kind, ``scheduled``: the channels at its ends in the schedule's units,
        the share of it on bottom, ``response``: the means of the columns over
        its settled window, its second half, in their units, the largest
        ``wob_deviation`` [N] there, and the bit-speed ``statistics`` there
        [rad/s]) and ``verdict``: how the run ended, over the last
        phase's settled window (``"steady"``, ``"stick-slip limit cycle"``: the
        bit stops in it, ``"torsional oscillation"``: a period and a severity
        above 0.05 without stopping, ``"stuck"``: stuck throughout after
        having broken free, ``"never broke free"``, ``"off bottom"``).
    """
    t = np.asarray(t, dtype=float)
    wob = np.asarray(cols["wob"], dtype=float)
    omega = np.asarray(cols["bit_speed"], dtype=float) / _RPM
    sp = np.asarray(setpoint, dtype=float)
    on = wob > 0
    tagged = tag_speed = None
    if schedule["off_bottom"] > 0 and on.any():
        if gap is not None and np.any(np.asarray(gap) > 0):
            g = np.asarray(gap, dtype=float)
            i = int(np.argmax(g > 0))
            tagged = _crossing(t, g, i)
        else:
            i = int(np.argmax(on))
            tagged = float(t[i])
        # From the samples before the tag: the contact brakes the bit within
        # the sample interval that holds the tag.
        if bit_velocity is not None and i >= 2:
            v = np.asarray(bit_velocity, dtype=float)
            tag_speed = float(v[i - 1] + (v[i - 1] - v[i - 2]) / (t[i - 1] - t[i - 2])
                              * (tagged - t[i - 1]))
        elif i >= 2 and "bit_depth" in cols:
            d = np.asarray(cols["bit_depth"], dtype=float)
            tag_speed = float((d[i - 1] - d[i - 2]) / (t[i - 1] - t[i - 2]))
    first_wob = 0.0 if schedule["off_bottom"] == 0 else tagged
    peak = None
    if tagged is not None:
        near = (t >= tagged) & (t <= tagged + 5.0)
        peak = float(np.max(wob[near])) if near.any() else None
    events = dict(tagged_at=tagged, tag_speed=tag_speed, first_wob_at=first_wob,
                  peak_wob_after_tag=peak,
                  **startup(t, omega, sp, first_wob, band=band))
    off = None
    if schedule["off_bottom"] > 0:
        end = tagged if tagged is not None else float(t[-1])
        # The second half of the rotation off bottom after the set-point's
        # last change: the settled off-bottom torque.
        a = 0.5 * (min(_last_change(schedule, "rpm", end), end) + end)
        m = (t >= a) & (t <= end)
        off = dict(window=[a, end], surface_speed=_mean(cols["surface_speed"][m]),
                   bit_speed=_mean(cols["bit_speed"][m]),
                   surface_torque=_mean(cols["surface_torque"][m]),
                   torque_on_bit=_mean(cols["torque_on_bit"][m]),
                   setpoint=_mean(sp[m] * _RPM))
    phases = []
    for a, b, kind, changing in _phases(schedule, float(t[-1])):
        inside = (t >= a) & (t <= b)
        settled = (t >= 0.5 * (a + b)) & (t <= b)
        ph = dict(start=a, end=b, kind=kind, changing=changing,
                  scheduled={k: [value_at(schedule, k, a), value_at(schedule, k, b)]
                             for k in CHANNELS if k in schedule},
                  on_bottom=float(np.mean(on[inside])) if inside.any() else 0.0,
                  window=[0.5 * (a + b), b],
                  response={k: _mean(cols[k][settled]) for k in (
                      "surface_speed", "bit_speed", "surface_torque", "torque_on_bit", "wob",
                      "hook_load")})
        if scheduled_wob is not None and settled.any():
            dev = np.abs(wob[settled] * 1e3 - np.asarray(scheduled_wob)[settled])
            ph["wob_deviation"] = float(np.max(dev))
        ph["statistics"] = bit_speed_statistics(t[settled], omega[settled], band=band,
                                                window=1.0) if settled.sum() >= 2 else None
        phases.append(ph)
    return dict(events=events, off_bottom=off, phases=phases,
                verdict=_verdict(events, phases, on))


def _verdict(events, phases, on):
    if not on[-1]:
        return "off bottom"
    if events["never_broke_free"]:
        return "never broke free"
    st = phases[-1]["statistics"] if phases else None
    if st is None:
        return "steady"
    if st["stick_time_fraction"] >= 0.999:
        return "stuck"
    if st["stick_time_fraction"] > 0:
        return "stick-slip limit cycle"
    if st["dominant_period"] is not None and st["stick_slip_severity"] > 0.05:
        return "torsional oscillation"
    return "steady"


def plot_sequence(path, t, cols, schedule, setpoint, scheduled, tagged=None, title=""):
    """The schedule above the response: set-point and the scheduled weight on
    bit, hook load or block speed; top-drive and bit speed; weight on bit;
    torques. Vertical lines at the schedule's rows, a marker at the tag.

    Parameters
    ----------
    path : str
        The PNG to write.
    t, cols, schedule, setpoint
        As for :func:`sequence_summary` (``setpoint`` [rad/s]).
    scheduled : tuple or None
        ``(label, values, unit_scale)`` of the axial channel to draw on the
        schedule's right axis (e.g. ``("WOB [kN]", wob_N, 1e-3)``).
    tagged : float, optional
        When the bit tagged bottom [s].
    title : str
        The figure's title.
    """
    import matplotlib.pyplot as plt

    from ..report import save_figure
    # Fixed margins: the constrained layout of four panels and a twin axis
    # cost a second per figure.
    fig, axes = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    fig.subplots_adjust(left=0.1, right=0.9, top=0.96, bottom=0.06, hspace=0.12)
    ax = axes[0]
    ax.plot(t, np.asarray(setpoint) * _RPM, color="C0", label="set-point")
    ax.set_ylabel("set-point [rpm]", color="C0")
    ax.set_title(title or "Operating sequence (schedule) and response")
    if scheduled is not None:
        label, values, scale = scheduled
        right = ax.twinx()
        right.plot(t, np.asarray(values) * scale, color="C3", label=label)
        right.set_ylabel(label, color="C3")
    axes[1].plot(t, cols["surface_speed"], label="top drive")
    axes[1].plot(t, cols["bit_speed"], label="bit")
    axes[1].plot(t, np.asarray(setpoint) * _RPM, "k--", lw=0.8, label="set-point")
    axes[1].set_ylabel("rotary speed [rpm]")
    axes[1].legend(loc="lower right", fontsize=8)
    axes[2].plot(t, cols["wob"], label="measured (rock)")
    if scheduled is not None and scheduled[0].startswith("WOB"):
        axes[2].plot(t, np.asarray(scheduled[1]) * 1e-3, "k--", lw=0.8, label="scheduled")
    axes[2].set_ylabel("weight on bit [kN]")
    axes[2].legend(loc="upper left", fontsize=8)
    axes[3].plot(t, cols["surface_torque"], label="top drive (motor)")
    axes[3].plot(t, cols["torque_on_bit"], label="on bit")
    axes[3].set_ylabel("torque [kN m]")
    axes[3].legend(loc="upper left", fontsize=8)
    axes[3].set_xlabel("time t [s]")
    for a in axes:
        for b in breakpoints(schedule):
            if b <= t[-1]:
                a.axvline(b, color="0.7", lw=0.6, ls=":")
        if tagged is not None:
            a.axvline(tagged, color="C2", lw=0.8, ls="-.")
    if tagged is not None:
        axes[2].annotate(f"tagged bottom, t = {tagged:.2f} s", (tagged, 0.0),
                         xytext=(5, 5), textcoords="offset points", fontsize=8, color="C2")
    save_figure(fig, path)
