"""The bit speed estimated from surface data (bondgraph_models.downhole and
``bondgraph estimate``): the estimator's torsional model against the
transfer-matrix frequencies of the stepped string, and the estimate against
the bit speed of drilling runs it was not tuned on, from their surface speed
and motor torque with 1 % and 2 % measurement noise.

The noise model's defaults were chosen on the stiff PI at 40 and 60 rpm,
SoftTorque at 60 rpm, impedance matching at 40 rpm and the stiff PI at
100 rpm (seed 1); the runs here are other set-points and another seed.
"""

import functools
import json
import math

import numpy as np
import pytest

from bondgraph.exceptions import ParameterError
from bondgraph_components.drillstring.reference import torsional_frequencies
from bondgraph_models import drilling
from bondgraph_models.downhole import estimate_bit_speed, torsional_model
from bondgraph_models.drilling.run import motor_torque, simulate_drilling

LAYOUT = drilling.layout_for(drilling.options._options({}))


@pytest.fixture(scope="module", autouse=True)
def models():
    """The torsion-only drilling models, loaded once (the runs below reuse them)."""
    return {c: drilling.load(controller=c, n_x=0, n_y=0)
            for c in ("pi", "softtorque", "impedance")}


@functools.lru_cache(maxsize=None)
def surface(controller, rpm, seed=7, t_end=150.0):
    """A run from rest: the true bit speed, and the surface speed and motor
    torque with noise of 1 % and 2 % of their means."""
    res, info = simulate_drilling(t_end=t_end, rpm=rpm, controller=controller, n_x=0, n_y=0)
    w, T = res["f_string.ds.theta"], motor_torque(res, info["case"])
    rng = np.random.default_rng(seed)
    wn = w + 0.01 * np.mean(np.abs(w)) * rng.standard_normal(w.size)
    Tn = T + 0.02 * np.mean(np.abs(T)) * rng.standard_normal(T.size)
    return res.t, wn, Tn, res["f_string.bit_friction"]


def test_the_lumped_model_converges_to_the_stepped_strings_frequencies():
    ref = torsional_frequencies(LAYOUT, 3)
    err30 = torsional_model(LAYOUT, elements=30).frequencies[:3] / ref - 1
    err60 = torsional_model(LAYOUT, elements=60).frequencies[:3] / ref - 1
    assert np.max(np.abs(err60)) < 1e-3
    # Lumped inertias: second order in the element length.
    assert np.all((3.0 < err30 / err60) & (err30 / err60 < 5.0))


def test_the_doubling_algorithm_solves_the_filters_riccati_equation():
    from scipy.linalg import solve_discrete_are
    from bondgraph_models.downhole import stationary_covariance
    rng = np.random.default_rng(3)
    Phi = np.eye(6) + 0.05 * rng.standard_normal((6, 6))
    Phi[0] = np.eye(6)[0]                  # a random walk, as the bit torque
    H = rng.standard_normal((2, 6))
    B = rng.standard_normal((6, 6))
    Q, R = B @ B.T * 1e-2, np.diag([0.3, 0.1])
    ref = solve_discrete_are(Phi.T, H.T, Q, R)
    assert np.max(np.abs(stationary_covariance(Phi, H, Q, R) - ref)) < 1e-10 * np.max(ref)


def test_steady_rotation_is_an_equilibrium_of_the_model():
    """Every node at one speed, each element twisted by T/k, the bit torque T:
    nothing accelerates (the modal damping acts on twist rates only)."""
    m = torsional_model(LAYOUT, elements=12)
    T, w = 7500.0, 4.0
    x = np.concatenate([T / m.stiffness, np.full(m.n + 1, w), [T]])
    assert np.max(np.abs(m.A @ x + m.b * T)) < 1e-9 * T / m.inertia.min()


@pytest.mark.parametrize("controller,rpm,stick", [
    ("pi", 50.0, True), ("pi", 70.0, True), ("softtorque", 80.0, False),
    ("impedance", 60.0, False)])
def test_bit_speed_from_noisy_surface_data(controller, rpm, stick):
    """Over the run's last half: RMS error <= 10 % of the mean bit speed in
    stick-slip, <= 2 % in steady drilling; the severity within 0.1; the
    stick-slip period within 1 % and the stuck share within 0.05."""
    t, w, T, bit = surface(controller, rpm)
    est = estimate_bit_speed(t, w, T, LAYOUT)
    assert np.array_equal(est["t"], t)                    # even data: not resampled
    tail = t >= t[-1] / 2
    rms = np.sqrt(np.mean((est["bit_speed"][tail] - bit[tail]) ** 2))
    mean = np.mean(bit[tail])
    true = drilling.bit_speed_statistics(t, bit)
    got = est["statistics"]
    assert rms <= (0.10 if stick else 0.02) * mean
    assert abs(got["stick_slip_severity"] - true["stick_slip_severity"]) <= 0.1
    if stick:
        assert true["stick_slip_severity"] >= 1.0
        assert got["dominant_period"] == pytest.approx(true["dominant_period"], rel=0.01)
        # Stuck: within twice the estimate's own scatter of zero (measured
        # 0.398 for 0.427 at 50 rpm, 0.252 for 0.279 at 70 rpm).
        assert abs(got["stick_time_fraction"] - true["stick_time_fraction"]) <= 0.05
    else:
        assert got["dominant_period"] is None


def test_a_short_gap_is_bridged_and_a_long_one_refused():
    t, w, T, bit = surface("pi", 50.0)
    full = estimate_bit_speed(t, w, T, LAYOUT)["bit_speed"]
    w_gap, T_gap = w.copy(), T.copy()
    w_gap[(t > 100.0) & (t < 100.3)] = np.nan
    T_gap[(t > 120.0) & (t < 120.2)] = np.nan
    est = estimate_bit_speed(t, w_gap, T_gap, LAYOUT)
    assert est["gaps"] == np.count_nonzero((t > 100.0) & (t < 100.3))
    tail = t >= 75.0
    rms = np.sqrt(np.mean((est["bit_speed"][tail] - bit[tail]) ** 2))
    assert rms <= 1.05 * np.sqrt(np.mean((full[tail] - bit[tail]) ** 2)) + 0.01
    w_gap[(t > 60.0) & (t < 62.0)] = np.nan
    with pytest.raises(ParameterError, match=r"the speed has a gap of 2 s from t = 60 s; "
                                             r"expected gaps of at most max_gap=1 s"):
        estimate_bit_speed(t, w_gap, T, LAYOUT)


def test_uneven_samples_are_resampled_to_the_median_step():
    t, w, T, bit = surface("softtorque", 80.0, t_end=40.0)
    keep = np.ones(t.size, bool)
    keep[5:-1:7] = False                     # every seventh sample lost
    est = estimate_bit_speed(t[keep], w[keep], T[keep], LAYOUT)
    assert est["dt"] == pytest.approx(0.02)
    assert est["t"][-1] == pytest.approx(40.0)
    late = est["t"] >= 30.0
    ref = np.interp(est["t"][late], t, bit)
    assert np.sqrt(np.mean((est["bit_speed"][late] - ref) ** 2)) <= 0.02 * np.mean(ref)


def write_csv(path, t, w, T, header="time,surface_speed,surface_torque\ns,rad/s,N m\n"):
    with open(path, "w") as fh:
        fh.write(header)
        for row in zip(t, w, T):
            fh.write(",".join("" if not np.isfinite(v) else f"{v:.10g}" for v in row) + "\n")


def test_command_line_estimate_from_a_csv(tmp_path):
    from bondgraph.cli import main
    t, w, T, bit = surface("pi", 50.0)
    csv = tmp_path / "surface.csv"
    # Inline units, rpm and kN m, another column order: the same numbers.
    with open(csv, "w") as fh:
        fh.write("surface_torque [kN m],time [s],hook_load [kN],surface_speed [rpm]\n")
        for a, b, c in zip(t, w, T):
            fh.write(f"{c / 1e3:.10g},{a:.10g},825.2,{b * 30 / math.pi:.10g}\n")
    out = tmp_path / "out"
    assert main(["estimate", str(csv), "--out", str(out)]) == 0
    doc = json.loads((out / "estimate.json").read_text())
    ref = estimate_bit_speed(t, w, T, LAYOUT)["statistics"]
    assert doc["bit_speed"]["stick_slip_severity"] == pytest.approx(
        ref["stick_slip_severity"], rel=1e-6)
    assert doc["hook_load_mean"] == pytest.approx(825.2e3)
    rows = (out / "estimate.csv").read_text().splitlines()
    assert rows[:2] == ["time,bit_speed,bit_torque,string_torque", "s,rpm,kN m,kN m"]
    assert len(rows) == t.size + 2


@pytest.mark.parametrize("edit,match", [
    (lambda t, w, T: (t, w, T, "time,surface_speed\ns,rad/s\n"),
     r"no column 'surface_torque'.*expected 'time' \[s\], 'surface_speed' \[rpm\|rad/s\]"),
    (lambda t, w, T: (np.r_[t[:5], t[4], t[6:]], w, T, None),
     r"time is not increasing at sample 5"),
    (lambda t, w, T: (t, np.where((t > 3) & (t < 5), np.nan, w), T, None),
     r"the speed has a gap of 2 s from t = 3 s"),
    (lambda t, w, T: (t, w, T, "time,surface_speed,surface_torque\n"),
     r"no units: expected a second header row of units"),
    (lambda t, w, T: (t, w, T, "time,surface_speed,surface_torque\ns,rev/s,N m\n"),
     r"column 'surface_speed' has the unit 'rev/s'; expected one of \['rad/s', 'rpm'\]"),
])
def test_bad_surface_data_is_refused_by_name_and_nothing_is_written(tmp_path, capsys, edit,
                                                                   match):
    from bondgraph.cli import main
    t = np.arange(0.0, 10.0, 0.02)
    w, T = 4.0 + 0.1 * np.sin(t), 8000.0 + 100 * np.cos(t)
    t, w, T, header = edit(t, w, T)
    csv = tmp_path / "bad.csv"
    if header is not None and header.count("\n") == 2 and "surface_torque" not in header:
        with open(csv, "w") as fh:
            fh.write(header)
            for a, b in zip(t, w):
                fh.write(f"{a},{b}\n")
    else:
        write_csv(csv, t, w, T, *(() if header is None else (header,)))
    out = tmp_path / "out"
    assert main(["estimate", str(csv), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("bondgraph estimate: error: surface data")
    import re
    assert re.search(match, err), err
    assert not out.exists()
