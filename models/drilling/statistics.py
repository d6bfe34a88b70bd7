"""Statistics of a drilling run: bit-speed statistics with the stick-slip
severity and period, and the bit's whirl."""

from __future__ import annotations

import math

import numpy as np

from bondgraph.exceptions import ParameterError


def bit_speed_statistics(t, omega, band=1e-3, window=0.5, steady=1e-3):
    """Statistics of the bit speed over the whole cycles in the last ``window``
    of the run.

    The cycles are counted at the upward crossings of the window's mean speed,
    each one on a passage from below ``mean - (mean - min) / 4`` to above
    ``mean + (max - mean) / 4`` (a ripple inside that band does not start a
    cycle); the crossing times are interpolated linearly between the samples.
    The statistics are taken from the first crossing to the last, so that a
    window cutting a cycle does not bias the mean (a stick phase cut off, or
    counted twice, moves it by a fraction of a cycle's).

    Parameters
    ----------
    t, omega : array_like
        Times [s] (increasing) and the bit speed [rad/s] there.
    band : float, optional
        The stick-slip band [rad/s]: speeds within ``max(10 band, 0.01)`` of
        zero count as stuck.
    window : float, optional
        The share of the run at its end that is looked at, in (0, 1].
    steady : float, optional
        A speed varying by less than ``steady`` relative to its mean,
        ``(max - min) / (2 |mean|) < steady``, is steady: no period.

    Returns
    -------
    dict
        ``mean``, ``min``, ``max`` [rad/s]; ``stick_slip_severity =
        (max - min) / (2 mean)`` (>= 1: the bit stops; inf for a mean <= 0);
        ``stick_time_fraction`` (the share of the time stuck); ``cycles`` (the
        number of whole cycles measured over, 0 if none); ``dominant_period``
        [s]: the mean length of those cycles, ``(last - first crossing) /
        cycles``, None for a steady speed or one with fewer than two crossings
        in the window (a period is then not measured: the statistics are over
        the whole window).
    """
    t, omega = np.asarray(t, dtype=float), np.asarray(omega, dtype=float)
    if t.ndim != 1 or t.shape != omega.shape or t.size < 2:
        raise ParameterError(f"bit_speed_statistics: t and omega of shapes {t.shape} and "
                             f"{omega.shape}; expected two 1-D arrays of the same length >= 2")
    if not 0.0 < window <= 1.0:
        raise ParameterError(f"bit_speed_statistics: window={window!r}; expected a share "
                             f"of the run in (0, 1]")
    if not steady >= 0.0:
        raise ParameterError(f"bit_speed_statistics: steady={steady!r}; expected a "
                             f"relative variation >= 0")
    tail = t >= t[0] + (1 - window) * (t[-1] - t[0])
    w, tt = omega[tail], t[tail]
    level = float(np.mean(w))
    spread = float(np.ptp(w))
    starts = []
    if spread > 2 * steady * abs(level):
        starts = _cycle_starts(tt, w - level, (w.min() - level) / 4, (w.max() - level) / 4)
    period = None
    if len(starts) >= 2:
        t0, t1 = starts[0], starts[-1]
        cycles = len(starts) - 1
        period = float(t1 - t0) / cycles
        inside = (tt >= t0) & (tt <= t1)
        # The window's ends are the crossings, where the speed is the level:
        # the trapezoid rule over [t0, t1] with them, exact for a linear speed
        # between samples.
        ts = np.concatenate(([t0], tt[inside], [t1]))
        ws = np.concatenate(([level], w[inside], [level]))
        mean = float(np.sum(0.5 * (ws[1:] + ws[:-1]) * np.diff(ts)) / (t1 - t0))
        w = w[inside]
    else:
        cycles = 0
        mean = float(np.mean(w))
    sev = float((w.max() - w.min()) / (2 * mean)) if mean > 0 else math.inf
    stuck = float(np.mean(np.abs(w) <= max(10 * band, 1e-2)))
    return dict(mean=mean, min=float(w.min()), max=float(w.max()), stick_slip_severity=sev,
                stick_time_fraction=stuck, cycles=cycles, dominant_period=period)


def _cycle_starts(t, x, lo, hi):
    """Times where ``x`` crosses zero upwards on its way from below ``lo < 0``
    to above ``hi > 0`` (one per such passage: the last zero crossing before it
    first exceeds ``hi``), interpolated linearly."""
    label = np.where(x < lo, -1, np.where(x > hi, 1, 0))
    idx = np.nonzero(label)[0]
    lab = label[idx]
    rise = np.nonzero((lab[:-1] == -1) & (lab[1:] == 1))[0]
    out = []
    for r in rise:
        a, b = idx[r], idx[r + 1]             # x[a] < lo, x[b] > hi, in between inside
        seg = x[a:b + 1]
        up = np.nonzero((seg[:-1] < 0) & (seg[1:] >= 0))[0]
        j = a + int(up[-1])
        out.append(float(t[j] + (t[j + 1] - t[j]) * (-x[j]) / (x[j + 1] - x[j])))
    return out


def breakaway_time(t, omega, band=1e-3):
    """The time [s] the bit first turns: its speed first above ``max(10 band,
    0.01)`` rad/s (the stuck threshold of :func:`bit_speed_statistics`), at
    the sample where it does; None when it never does (a bit that never broke
    free, as against a stick-slip cycle).

    Parameters
    ----------
    t, omega : array_like
        Times [s] (increasing) and the bit speed [rad/s] there.
    band : float, optional
        The stick-slip band [rad/s].

    Returns
    -------
    float or None
    """
    t, omega = np.asarray(t, dtype=float), np.asarray(omega, dtype=float)
    if t.ndim != 1 or t.shape != omega.shape or t.size < 1:
        raise ParameterError(f"breakaway_time: t and omega of shapes {t.shape} and "
                             f"{omega.shape}; expected two 1-D arrays of the same length")
    moving = np.nonzero(np.abs(omega) > max(10 * band, 1e-2))[0]
    return float(t[moving[0]]) if moving.size else None


def verdict(stats: dict) -> str:
    """How a run from rest ended, from its bit-speed statistics with the
    ``breakaway_time``: ``"never broke free"`` (the bit never turned: its
    severity is no stick-slip), ``"stuck"`` (stuck all the window),
    ``"stick-slip limit cycle"`` (the bit stops in the window), ``"torsional
    oscillation"`` (a period, severity above 0.05, no stop) or ``"steady"``,
    as the operating sequences' verdict (note D8 of docs/physics.md).

    Parameters
    ----------
    stats : dict
        :func:`bit_speed_statistics` and ``breakaway_time``
        (:func:`breakaway_time`).

    Returns
    -------
    str
    """
    if stats.get("breakaway_time", 0.0) is None:
        return "never broke free"
    if stats["stick_time_fraction"] >= 0.999:
        return "stuck"
    if stats["stick_time_fraction"] > 0:
        return "stick-slip limit cycle"
    if stats["dominant_period"] is not None and stats["stick_slip_severity"] > 0.05:
        return "torsional oscillation"
    return "steady"


def stick_slip_severity(result, case=None):
    """The stick-slip severity of a drilling run (a metric for parameter studies)."""
    return bit_speed_statistics(result.t, result["f_string.bit_friction"])[
        "stick_slip_severity"]


def whirl(t, X, Y, window=0.5, threshold=1e-6):
    """Whirl rate [rad/s] of the bit centre line over the last ``window``: the
    slope of its unwrapped polar angle (+ forward, with the spin), and the
    orbit's mean radius [m]. None when it does not move laterally."""
    tail = t >= t[0] + (1 - window) * (t[-1] - t[0])
    x, y, tt = X[tail], Y[tail], t[tail]
    radius = float(np.mean(np.hypot(x, y)))
    if radius < threshold:
        return None, radius
    angle = np.unwrap(np.arctan2(y, x))
    slope = float(np.polyfit(tt, angle, 1)[0])
    return slope, radius
