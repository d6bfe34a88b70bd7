"""Bit-speed statistics on synthetic signals whose period, severity and stuck
time are known in closed form: measured over whole cycles, the period to
better than 1 % (not an FFT bin), and no period for a steady speed."""

import math

import numpy as np
import pytest

from bondgraph.exceptions import ParameterError
from bondgraph_models.drilling import bit_speed_statistics

# 150 s at 50 samples/s, as the drilling runs record; the statistics look at the
# last 75 s, which hold 10.27 cycles of P = 7.3 s: the window cuts a cycle, and
# an FFT of it has its bins at 75/k s (7.5, 8.33 s: 2.7 % from P at best).
T = np.linspace(0.0, 150.0, 7501)
P = 7.3


def stick_slip(t, period=P, stuck=0.5, peak=12.0, ripple=0.0, phase=0.3):
    """Stuck (zero speed) for the share ``stuck`` of each period, then a half-sine
    slip of height ``peak``; ``ripple``: a 3 Hz ripple on the slip, as a higher
    torsional mode puts there, of that share of the peak."""
    s = np.mod(t / period + phase, 1.0)
    slip = s > stuck
    u = np.where(slip, (s - stuck) / (1 - stuck), 0.0)
    w = peak * np.sin(np.pi * u) * (1 + ripple * np.sin(2 * np.pi * 3.0 * t))
    return np.where(slip, w, 0.0)


def test_the_period_of_a_sine_to_well_within_1_percent():
    w = 5.0 + 3.0 * np.sin(2 * np.pi * T / P + 0.7)
    s = bit_speed_statistics(T, w)
    # Its upward crossings of the mean: t_k = (k - 0.7 / 2 pi) P.
    k = np.arange(40)
    crossings = (k - 0.7 / (2 * np.pi)) * P
    assert s["cycles"] == np.count_nonzero((crossings >= 75.0) & (crossings <= 150.0)) - 1
    # The crossings of the mean are at the sine's inflexions, where linear
    # interpolation errs by O((2 pi dt / P)^3 P): far below 1e-4 P.
    assert s["dominant_period"] == pytest.approx(P, rel=1e-4)
    assert s["mean"] == pytest.approx(5.0, rel=1e-5)
    assert s["stick_slip_severity"] == pytest.approx(3.0 / 5.0, rel=1e-4)


# stuck 0.85: severity 5.2, the mean a tenth of the peak; the band a cycle
# starts from must lie between the stuck speed and the mean.
@pytest.mark.parametrize("stuck,ripple", [(0.5, 0.0), (0.5, 0.05), (0.85, 0.0)])
def test_stick_slip_severity_and_period_over_whole_cycles(stuck, ripple):
    peak = 12.0
    w = stick_slip(T, stuck=stuck, peak=peak, ripple=ripple)
    s = bit_speed_statistics(T, w)
    # A ripple a twentieth of the peak shifts a crossing by at most about
    # ripple (1 - stuck) P / pi (its height over the slip's slope there), the
    # period by twice that over the 9 or 10 cycles (75 s / P = 10.3): < 0.2 % of P.
    assert s["cycles"] in (9, 10)
    tol = 1e-4 + 2 * ripple * (1 - stuck) / math.pi / s["cycles"]
    assert s["dominant_period"] == pytest.approx(P, rel=tol)
    if ripple == 0.0:
        # Over whole cycles the mean is the cycle's, 2 peak (1 - stuck) / pi
        # (trapezoid rule: O(dt^2)), the severity pi / (4 (1 - stuck)).
        assert s["mean"] == pytest.approx(2 * peak * (1 - stuck) / math.pi, rel=2e-4)
        assert s["stick_slip_severity"] == pytest.approx(math.pi / (4 * (1 - stuck)),
                                                         rel=2e-4)
        # Stuck: the stick phase, plus the slip's ends below 0.01 rad/s
        # (a share 2 asin(0.01 / peak) / pi of the slip); samples: 1 / (50 P).
        below = stuck + (1 - stuck) * 2 * math.asin(0.01 / peak) / math.pi
        assert s["stick_time_fraction"] == pytest.approx(below, abs=2 / (50 * P))
    if stuck == 0.5:
        # The window's own mean is 4.5 % off: it counts the slip of a cut cycle.
        tail = T >= 75.0
        assert abs(np.mean(w[tail]) - s["mean"]) > 3e-2 * s["mean"]


def test_a_steady_speed_has_no_period():
    omega = 200 * 2 * math.pi / 60
    # Settling: the last of a decay from 1e-4 of the speed (below the steady
    # share, 1e-3), as a run at 200 rpm ends.
    settling = omega * (1 - 1e-4 * np.exp(-T / 20.0))
    s = bit_speed_statistics(T, settling)
    assert s["dominant_period"] is None and s["cycles"] == 0
    assert s["stick_slip_severity"] < 1e-5
    # A drift of a per cent (above the steady share) crosses its mean once,
    # downwards: no cycle, no period.
    drift = omega * (1 + 1e-2 * np.exp(-T / 30.0))
    s = bit_speed_statistics(T, drift)
    assert s["dominant_period"] is None and s["cycles"] == 0
    assert s["mean"] == pytest.approx(np.mean(drift[T >= 75.0]))
    # Noise on a steady speed.
    noise = omega + 1e-4 * np.random.default_rng(1).standard_normal(T.size)
    assert bit_speed_statistics(T, noise)["dominant_period"] is None


def test_fewer_than_two_crossings_measure_over_the_window():
    # Half a cycle of a slow oscillation in the window: no period.
    w = 5.0 + np.sin(2 * np.pi * T / 200.0)
    s = bit_speed_statistics(T, w)
    assert s["dominant_period"] is None and s["cycles"] == 0
    assert s["mean"] == pytest.approx(np.mean(w[T >= 75.0]))


@pytest.mark.parametrize("kw,match", [
    (dict(window=0.0), r"window=0.0; expected a share of the run in \(0, 1\]"),
    (dict(window=1.5), r"window=1.5"),
    (dict(steady=-1.0), r"steady=-1.0; expected a relative variation >= 0")])
def test_bad_arguments_are_refused_by_name(kw, match):
    with pytest.raises(ParameterError, match=match):
        bit_speed_statistics(T, np.ones_like(T), **kw)


def test_mismatched_arrays_are_refused():
    with pytest.raises(ParameterError, match=r"shapes \(7501,\) and \(3,\)"):
        bit_speed_statistics(T, np.ones(3))


def test_breakaway_and_verdict_tell_a_stuck_start_from_a_limit_cycle():
    from bondgraph_models.drilling import breakaway_time
    from bondgraph_models.drilling.statistics import verdict

    def judged(w):
        s = bit_speed_statistics(T, w)
        s["breakaway_time"] = breakaway_time(T, w)
        return s["breakaway_time"], verdict(s)

    # Never turning (a Karnopp bit creeps inside its band): no breakaway, and
    # not a stick-slip cycle whatever the severity of the creep says.
    assert judged(np.full(T.size, 5e-4)) == (None, "never broke free")
    # Stuck until 12.35 s, then steady: free at the first sample above 0.01 rad/s.
    w = np.where(T < 12.35, 0.0, 4.0)
    assert judged(w) == (pytest.approx(12.36), "steady")
    assert judged(stick_slip(T))[1] == "stick-slip limit cycle"
    assert judged(4.0 + 0.5 * np.sin(2 * np.pi * T / P))[1] == "torsional oscillation"
