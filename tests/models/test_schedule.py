"""Operating sequences of the drilling model (the option ``schedule``, note D8
of docs/physics.md): the schedule's checks and builders, and runs checked
against what can be derived by hand: a constant schedule is the run without
one, a rigid spin-up off bottom takes the torque of its inertia and the
motor's work is the string's energy plus what the dampers took, the bit
tags bottom when the quasi-static fall of the elastic string says, the rock
then carries the scheduled weight, and an RGD bit fed at a fixed rate
settles at the weight and torque its cutting law gives for that feed."""

import json
import math
import os

import numpy as np
import pytest

from bondgraph import simulate
from bondgraph.exceptions import ParameterError
from bondgraph_components.bit_laws import RGD
from bondgraph_components.drillstring.equilibrium import BucklingError
from bondgraph_models import drilling
from bondgraph_models.drilling.case import schedule_inputs
from bondgraph_models.drilling.options import _options
from bondgraph_models.drilling.run import rgd_max_step
from bondgraph_models.drilling.schedule import Schedule, check_schedule, structure, value_at
from bondgraph_models.drilling.sequence import sequence_summary, startup

WOB = 97347.0


# -- the schedule itself (no build) -------------------------------------------------
def test_canonical_form_is_floats_in_tuples_and_its_own_form():
    s = check_schedule({"wob": [0, 5e4], "t": [0, 10], "rpm": [0, 60]})
    assert s == {"t": (0.0, 10.0), "rpm": (0.0, 60.0), "wob": (0.0, 50000.0),
                 "off_bottom": 0.0}
    assert list(s) == ["t", "rpm", "wob", "off_bottom"]
    assert check_schedule(s) == s
    assert check_schedule(None) is None
    assert structure(s) == {"rpm": True, "feed": "force"}
    assert structure(check_schedule({"t": [0], "rop": [0.01]})) == {"rpm": False,
                                                                     "feed": "rop"}
    assert structure(check_schedule({"t": [0], "rpm": [60]})) == {"rpm": True, "feed": None}


@pytest.mark.parametrize("value,match", [
    ([0, 1], r"schedule=\[0, 1\]; expected a dict of lists"),
    ({"t": [0], "rmp": [60]}, r"schedule key 'rmp' is unknown \(did you mean 'rpm'\?\)"),
    ({"rpm": [60]}, r"has no 't'; expected the times"),
    ({"t": [], "rpm": []}, r"schedule\['t'\] = \[\]; expected at least one time"),
    ({"t": [0, 5, 3], "rpm": [0, 1, 2]},
     r"schedule\['t'\]\[2\] = 3; expected a time >= 5 s \(row 1\)"),
    ({"t": [0, 5, 5, 5], "rpm": [0, 1, 2, 3]},
     r"schedule\['t'\]\[3\] = 5; expected at most two rows at one time"),
    ({"t": [0, 5], "rpm": [0, 1, 2]}, r"schedule\['rpm'\] = \[0, 1, 2\]; expected 2 "
                                      r"set-points \[rev/min\], one per row of 't' \(got 3\)"),
    ({"t": [0, 5], "wob": [0, -1.0]}, r"schedule\['wob'\]\[1\] = -1.0; expected a number >= 0"),
    ({"t": [0, float("nan")], "rpm": [0, 1]}, r"schedule\['t'\]\[1\] = nan; expected a finite"),
    ({"t": [0, 5], "rpm": [0, float("inf")]}, r"schedule\['rpm'\]\[1\] = inf; expected a finite"),
    ({"t": [0, 5], "rpm": [0, True]}, r"schedule\['rpm'\]\[1\] = True; expected a finite"),
    ({"t": [0], "rpm": 60}, r"schedule\['rpm'\] = 60; expected a list of 1 set-points"),
    ({"t": [0], "wob": [1.0], "hook_load": [2.0]},
     r"both 'wob' and 'hook_load'; expected one of \['wob', 'hook_load', 'rop'\] \(the "
     r"weight on bit is the buoyed weight less the hook load"),
    ({"t": [0], "wob": [1.0], "rop": [0.01]}, r"both 'wob' and 'rop'.*kinematic feed"),
    ({"t": [0], "rpm": [60], "off_bottom": -0.1},
     r"schedule\['off_bottom'\] = -0.1; expected a clearance >= 0 in m"),
    ({"t": [0], "off_bottom": 0.1}, r"expected at least one of \['rpm', 'wob'"),
])
def test_bad_schedules_are_refused_by_key_row_and_value(value, match):
    with pytest.raises(ParameterError, match=match):
        check_schedule(value)
    with pytest.raises(ParameterError, match=match):
        _options(dict(schedule=value))


def test_piecewise_linear_with_steps_and_holds():
    s = check_schedule({"t": [2, 4, 4, 8], "rpm": [10, 30, 50, 90]})
    t = np.array([0.0, 2.0, 3.0, 3.999, 4.0, 6.0, 8.0, 100.0])
    # Before the first row: its value; 3.0 is half-way up the first ramp; at a
    # step the later row (right-continuous, as the C loop's input tables).
    expected = [10, 10, 20, 10 + 20 * 1.999 / 2, 50, 70, 90, 90]
    np.testing.assert_allclose(value_at(s, "rpm", t), expected, rtol=0, atol=1e-12)
    assert value_at(s, "rpm", 3.0) == 20.0
    with pytest.raises(ParameterError, match=r"key='wob'; expected one of the schedule's "
                                             r"channels \['rpm'\]"):
        value_at(s, "wob", 1.0)


def test_builders_write_the_rows_a_driller_means():
    s = Schedule.spin_up_then_tag(rpm=60, wob=80e3, t_spin=20, ramp=20, off_bottom=0.5)
    assert s.as_dict() == {"t": (0.0, 10.0, 20.0, 40.0), "rpm": (0.0, 60.0, 60.0, 60.0),
                           "wob": (0.0, 0.0, 0.0, 80e3), "off_bottom": 0.5}
    # A step of weight (ramp 0) after a hold: two rows at t_spin, not three.
    s = Schedule.spin_up_then_tag(rpm=60, wob=80e3, t_spin=20, ramp=0, spin_ramp=0)
    assert s.as_dict()["t"] == (0.0, 20.0, 20.0)
    assert s.as_dict()["wob"] == (0.0, 0.0, 80e3)
    assert s("wob", 19.999) == 0.0 and s("wob", 20.0) == 80e3
    s = Schedule(t=[0], rpm=[0], wob=[0]).ramp_to(10, rpm=60).step(30, wob=5e4).hold(50)
    assert s.as_dict()["t"] == (0.0, 10.0, 30.0, 30.0, 50.0)
    assert s.as_dict()["rpm"] == (0.0, 60.0, 60.0, 60.0, 60.0)
    assert s.end == 50.0
    assert Schedule.constant(rpm=60, wob=WOB).as_dict() == {
        "t": (0.0,), "rpm": (60.0,), "wob": (WOB,), "off_bottom": 0.0}
    assert _options(dict(schedule=s))["schedule"] == s.as_dict()
    with pytest.raises(ParameterError, match=r"'rop' is not a channel of this schedule"):
        s.ramp_to(60, rop=0.01)
    with pytest.raises(ParameterError, match=r"schedule\['t'\]\[5\] = 40; expected a time "
                                             r">= 50.0"):
        s.ramp_to(40, rpm=80)
    with pytest.raises(ParameterError, match=r"spin_up_then_tag: t_spin=0; expected a "
                                             r"finite number > 0"):
        Schedule.spin_up_then_tag(rpm=60, wob=1e4, t_spin=0, ramp=10)


def test_startup_times_a_stall_and_a_break_free():
    t = np.linspace(0.0, 20.0, 2001)
    sp = np.full(t.shape, 6.0)
    # Turning at the set-point, stuck from 2 s to 7 s, then up to the set-point
    # linearly in 1 s: it crosses 50 % of it at 7.5 s.
    w = np.where(t < 2, 6.0, np.where(t < 7, 0.0, np.minimum(6.0 * (t - 7), 6.0)))
    got = startup(t, w, sp, first_wob=1.0)
    assert got["stalled_at"] == pytest.approx(2.0, abs=0.01)
    assert got["broke_free_at"] == pytest.approx(7.5, abs=1e-9)
    assert got["stuck_time"] == pytest.approx(5.5, abs=0.01)
    assert not got["never_broke_free"]
    never = startup(t, np.where(t < 2, 6.0, 0.0), sp, first_wob=1.0)
    assert never["never_broke_free"] and never["stuck_time"] is None
    assert never["stuck_until_end"] == pytest.approx(18.0, abs=0.01)
    assert startup(t, np.full(t.shape, 6.0), sp, first_wob=1.0)["stuck_time"] == 0.0


def test_the_summary_tells_a_limit_cycle_from_a_bit_that_never_broke_free():
    t = np.linspace(0.0, 60.0, 6001)
    sched = check_schedule({"t": [0], "rpm": [60]})
    sp = np.full(t.shape, 2 * math.pi)
    cycle = 2 * math.pi * np.maximum(0.0, 2.0 * np.sin(2 * math.pi * t / 6.0))
    cols = lambda w: dict(bit_speed=w * 60 / (2 * math.pi), surface_speed=w * 0 + 60,  # noqa: E731
                          torque_on_bit=w * 0 + 5, surface_torque=w * 0 + 5,
                          wob=w * 0 + 97.3, hook_load=w * 0 + 800)
    limit = sequence_summary(t, cols(cycle), sched, sp, 1e-3)
    assert limit["verdict"] == "stick-slip limit cycle"
    assert limit["phases"][-1]["statistics"]["dominant_period"] == pytest.approx(6.0, 1e-3)
    # Creeping to 30 % of the set-point, then stuck: it never broke free; up
    # to 100 %, then stuck: it broke free, and stuck again.
    creep = np.where(t < 1, 0.3 * 2 * math.pi * t, 0.0)
    never = sequence_summary(t, cols(creep), sched, sp, 1e-3)
    assert never["verdict"] == "never broke free"
    assert never["events"]["never_broke_free"] and never["events"]["stalled_at"] == 0.0
    again = sequence_summary(t, cols(creep / 0.3), sched, sp, 1e-3)
    assert again["verdict"] == "stuck"
    assert again["events"]["broke_free_at"] == pytest.approx(0.5, abs=1e-9)


# -- runs (models built once per module, in the session's cache) ------------------------
@pytest.fixture(scope="module")
def plain():
    return drilling.load()


@pytest.fixture(scope="module")
def scheduled():
    """The model whose set-point and hook are inputs (any rpm + wob schedule),
    with the Python sources that evaluate its efforts made (the build's last
    step, here rather than in the first test that reads an effort)."""
    model = drilling.load(schedule=Schedule.constant(rpm=60, wob=WOB))
    _run(model, 0.1)[0]["e_string.rock"]
    return model


@pytest.fixture(scope="module")
def rgd_fed():
    return drilling.load(bit="rgd", schedule={"t": [0], "rop": [0.0]})


def _run(model, t_end, schedule=None, points=50, rtol=1e-6, atol=1e-8, **options):
    case, eqs, num = model
    if schedule is not None:
        case.options = _options(dict(case.options, schedule=schedule, **options))
    elif options:
        case.options = _options(dict(case.options, **options))
    params = drilling.parameters(case)
    x0 = drilling.initial_state(case, eqs, num, params)
    te = np.linspace(0.0, t_end, int(t_end * points) + 1)
    kw = {}
    if case.options["bit"] == "rgd" and case.options["schedule"] is not None:
        kw["max_step"] = rgd_max_step(case, params)        # as simulate_drilling sets it
    return simulate(num, (0.0, t_end), x0=x0, params=params, rtol=rtol, atol=atol,
                    t_eval=te, inputs=case.inputs() or None, **kw), case


def test_a_constant_schedule_is_the_run_without_one(plain, scheduled):
    """Same trajectory to the integrator's tolerance (the equations differ
    only in where the set-point, the hook load and the bit's load come from:
    an input table, a parameter, the rock's spring at its preload). Bounded
    at each tolerance by the global error that tolerance allows over 125 rad
    turned, not by a rate: at 1e-10 the two runs already meet near the
    floor of the accumulated rounding (measured 5.6e-8 and 1.5e-7 rad on one
    machine, 9.4e-6 and 4.3e-8 on another)."""
    diffs = []
    for rtol, atol in ((1e-8, 1e-10), (1e-10, 1e-12)):
        a, _ = _run(plain, 10.0, rtol=rtol, atol=atol, rpm=120.0)
        b, _ = _run(scheduled, 10.0, schedule=Schedule.constant(rpm=120, wob=WOB),
                    rtol=rtol, atol=atol)
        assert a.state_names == b.state_names
        assert b.solver.path == "C RK45"
        diffs.append(np.max(np.abs(a.x - b.x)[a.state_names.index("q_string.ds.theta")]))
    assert diffs[0] < 1e-4               # rad, of 125 rad turned, at rtol 1e-8
    assert diffs[1] < 1e-6               # at rtol 1e-10
    # A hook load of the buoyed weight less the WOB is the same input, exactly.
    case = scheduled[0]
    W = case.loads.buoyed_weight
    c, _ = _run(scheduled, 2.0, schedule={"t": [0], "rpm": [120], "hook_load": [W - WOB]})
    d, _ = _run(scheduled, 2.0, schedule=Schedule.constant(rpm=120, wob=WOB))
    assert np.array_equal(c.x, d.x)


def _string_inertia(layout):
    """Polar mass moment [kg m^2] of the thick tubes, by hand, and the BHA's."""
    return sum(s.rho * math.pi / 32 * (s.OD ** 4 - s.ID ** 4) * s.L
               for s in layout.sections) + layout.bha_inertia


def test_off_bottom_spin_up_is_a_rigid_rotation(scheduled):
    """Off bottom, no fluid damping, the string centred: a set-point ramp of
    alpha = 2 pi / 60 rad/s^2 takes the torque (J_string + J_BHA + I_td + K_d)
    alpha once the PI has caught the ramp (a type-2 loop: no lag), none when
    held; the bit carries no torque and no weight; the motor's work is the
    energy gained, 1/2 J Omega^2, plus what the modal and support dampers
    dissipated (the model's own energy function H)."""
    s = Schedule(t=[0], rpm=[0], wob=[0], off_bottom=0.5).ramp_to(60, rpm=60).hold(120)
    res, case = _run(scheduled, 120.0, schedule=s, points=100)
    g = case.drive_gains
    J = _string_inertia(case.layout) + g["I_td"] + g["K_d"]
    alpha = 2 * math.pi / 60
    names = [n[2:] for n in res.model.parameter_names if n.startswith("R_")]
    v = res.evaluate(["e_drive.motor", "f_string.ds.theta", "f_string.bit_friction",
                      "e_string.bit_friction", "H"]
                     + [f"{x}_{n}" for n in names for x in "ef"])
    T, t = v["e_drive.motor"], res.t
    ramp, held = (t >= 40) & (t <= 60), t >= 100
    np.testing.assert_allclose(T[ramp], J * alpha, rtol=1e-3)
    assert np.max(np.abs(T[held])) < 1e-3 * J * alpha
    np.testing.assert_allclose(v["f_string.bit_friction"][held], 2 * math.pi, rtol=1e-4)
    assert np.all(v["e_string.bit_friction"] == 0.0)
    wob = res["e_string.rock"] + res["e_string.rock_damping"]
    assert np.all(wob == 0.0)
    assert np.max(np.abs(res["q_string.rock"] + 0.5)) < 1e-9       # no axial motion

    def integral(p):
        return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(t)))
    work = integral(T * v["f_string.ds.theta"])
    dissipated = sum(integral(v["e_" + n] * v["f_" + n]) for n in names)
    gained = v["H"][-1] - v["H"][0]
    assert gained == pytest.approx(0.5 * J * (2 * math.pi) ** 2, rel=1e-5)
    assert 0 < dissipated < 1e-3 * work
    assert work == pytest.approx(gained + dissipated, rel=1e-5)


# Slow: a model of its own (the mud's damping is in the layout): 15 s to build.
@pytest.mark.slow
def test_off_bottom_rotation_takes_the_viscous_torque_of_the_mud():
    """With a torsional fluid damping c_t [N m s/rad per m] the rigid rotation
    at Omega takes c_t L Omega (the absolute spin's damping integrated over the
    string, note D5). (On the ramp the string is not rigid: the damping's
    torque grows with the speed, so does the twist, and the bit lags the top
    by about c_t alpha L^2 / (2 G I_p), 0.08 rad/s here.)"""
    c_t = 0.2
    model = drilling.load(torsional_fluid_damping=c_t,
                          schedule=Schedule.constant(rpm=60, wob=0.0, off_bottom=0.5))
    s = Schedule(t=[0], rpm=[0], wob=[0], off_bottom=0.5).ramp_to(60, rpm=60).hold(240)
    res, case = _run(model, 240.0, schedule=s, points=20)
    g = case.drive_gains
    J = _string_inertia(case.layout) + g["I_td"] + g["K_d"]
    v = res.evaluate(["e_drive.motor", "f_string.ds.theta"])
    T, t, w = v["e_drive.motor"], res.t, v["f_string.ds.theta"]
    L = case.layout.L
    held = t >= 220             # the PI's slow pole (0.16 1/s) has settled
    np.testing.assert_allclose(w[held], 2 * math.pi, rtol=1e-5)
    np.testing.assert_allclose(T[held], c_t * L * 2 * math.pi, rtol=1e-4)
    # On the ramp: more than the rigid string's viscous torque at the top's
    # speed less the lag, less than at the top's speed, plus J alpha.
    ramp = (t >= 40) & (t <= 60)
    rigid = J * 2 * math.pi / 60 + c_t * L * w[ramp]
    assert np.all(T[ramp] < rigid) and np.all(T[ramp] > rigid - c_t * L * 0.08)


def _quasi_static_tag(layout, wob, ramp, clearance):
    """When a hanging string off bottom tags, its hook load falling by
    ``wob tau / ramp`` from the buoyed weight: the centre of mass falls
    ``wob tau^3 / (6 M ramp)``; the acceleration a = F/M unloads the string
    by ``a m_below(z)``, which shortens it by ``a C(z)``, ``C(z) = int_0^z
    m_below / EA``, about its centre of mass: the bit lags it by
    ``a (C(L) - C_mean)``, C_mean the mass-weighted mean of C. Returns the
    time to the tag from the ramp's start [s], the rigid string's, and the
    bit's speed at the tag [m/s]."""
    z = np.linspace(0.0, layout.L, 400001)
    mu, EA = np.empty_like(z), np.empty_like(z)
    top = 0.0
    for s in layout.sections:
        inside = (z >= top) & (z <= top + s.L)
        area = math.pi / 4 * (s.OD ** 2 - s.ID ** 2)
        mu[inside], EA[inside] = s.rho * area, s.E * area
        top += s.L

    def cumulative(f):
        return np.concatenate(([0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(z))))
    m_string = cumulative(mu)[-1]
    M = m_string + layout.bha_mass
    below = layout.bha_mass + m_string - cumulative(mu)
    C = cumulative(below / EA)
    C_mean = (cumulative(mu * C)[-1] + layout.bha_mass * C[-1]) / M
    lag = C[-1] - C_mean
    k = wob / (M * ramp)
    lo, hi = 0.0, ramp                       # bisection of the bit's fall = clearance
    for _ in range(100):
        tau = 0.5 * (lo + hi)
        lo, hi = (tau, hi) if k * (tau ** 3 / 6 - tau * lag) < clearance else (lo, tau)
    tau = 0.5 * (lo + hi)
    return tau, (6 * M * ramp * clearance / wob) ** (1 / 3), k * (tau ** 2 / 2 - lag)


def test_tagging_bottom_and_holding_the_scheduled_weight(scheduled):
    """Spin up off bottom, then the auto-driller's WOB ramp: the bit tags
    when the quasi-static fall of the elastic string reaches the clearance
    (the rigid string's estimate is 10 % early), and after the tag the rock
    carries the scheduled WOB (the force balance of the string at rest) up to
    the axial ringing: the ramp's end, a kink of slope W/T in the hook force,
    rings the string on the rock by about (W/T)/omega_z (omega_z its first
    axial frequency, 3.32 rad/s, note D3)."""
    s = Schedule.spin_up_then_tag(rpm=60, wob=WOB, t_spin=20, ramp=20, off_bottom=0.01)
    res, case = _run(scheduled, 70.0, schedule=s, points=200)
    gap = res["q_string.rock"]
    i = int(np.argmax(gap > 0))
    tagged = res.t[i - 1] + (res.t[i] - res.t[i - 1]) * (-gap[i - 1]) / (gap[i] - gap[i - 1])
    tau, rigid, speed = _quasi_static_tag(case.layout, WOB, 20.0, 0.01)
    assert tagged - 20.0 == pytest.approx(tau, rel=5e-3)
    assert abs(rigid - tau) > 0.05 * tau
    v = res["f_string.rock"]
    assert np.interp(tagged, res.t[:i], v[:i]) == pytest.approx(speed, rel=0.03)
    wob = res["e_string.rock"] + res["e_string.rock_damping"]
    assert np.min(wob) >= 0.0                               # the rock never pulls
    dev = np.abs(wob - s("wob", res.t))
    assert np.max(dev[(res.t >= 30.0) & (res.t <= 40.0)]) < 2e-3 * WOB
    assert np.max(dev[res.t >= 40.0]) < 2 * (WOB / 20.0) / 3.32
    assert np.max(dev[res.t >= 60.0]) < 5e-4 * WOB


def test_the_sequence_summary_of_a_tagging_run(scheduled):
    """The events and phases the summary reports, from the run's columns."""
    import importlib
    runner = importlib.import_module("bondgraph_models.drilling.run")   # not run()
    s = Schedule.spin_up_then_tag(rpm=60, wob=WOB, t_spin=10, ramp=10, off_bottom=0.005)
    res, case = _run(scheduled, 40.0, schedule=s)
    vals = res.evaluate(["f_string.bit_friction", "e_string.bit_friction", "bit_axial",
                         "f_string.ds.theta", "e_drive.motor", "e_string.hook"])
    cols = runner._columns(res, case, vals)
    setpoint = s("rpm", res.t) * 2 * math.pi / 60
    q, drawn = runner._sequence(case, res, cols, setpoint)
    ev = q["events"]
    gap = res["q_string.rock"]
    assert ev["tagged_at"] == pytest.approx(res.t[np.argmax(gap > 0)], abs=0.02)
    assert ev["first_wob_at"] == ev["tagged_at"]
    # The bit's speed at the tag, read before the contact brakes it.
    v = res["f_string.rock"]
    i = int(np.argmax(gap > 0))
    assert v[i - 2] < ev["tag_speed"] < 1.1 * v[i - 1]
    assert ev["max_wob"] == pytest.approx(np.max(cols["wob"])) and not ev["above_critical"]
    off = q["off_bottom"]
    # Off bottom: from the midpoint of the set-point's last change (5 s) to the tag.
    assert off["window"] == [pytest.approx(0.5 * (5.0 + ev["tagged_at"])), ev["tagged_at"]]
    assert off["torque_on_bit"] == 0.0 and off["setpoint"] == pytest.approx(60.0)
    assert [p["kind"] for p in q["phases"]] == ["ramp", "hold", "ramp", "hold"]
    assert [p["changing"] for p in q["phases"]] == [["rpm"], [], ["wob"], []]
    assert q["phases"][-1]["scheduled"] == {"rpm": [60.0, 60.0], "wob": [WOB, WOB]}
    assert q["phases"][0]["on_bottom"] == 0.0 and q["phases"][-1]["on_bottom"] == 1.0
    last = q["phases"][-1]
    assert last["response"]["wob"] == pytest.approx(WOB / 1e3, rel=1e-3)
    assert last["wob_deviation"] < 0.02 * WOB
    assert last["statistics"] == drilling.bit_speed_statistics(
        res.t[res.t >= 30.0], res["f_string.bit_friction"][res.t >= 30.0], window=1.0)
    assert ev["never_broke_free"] == (q["verdict"] == "never broke free")
    assert drawn[0] == "WOB [kN]"


# Slow: 6 s, of which the figures take 2 and the numeric model's Python sources 3.
@pytest.mark.slow
def test_the_summary_carries_the_schedule_and_the_response(tmp_path):
    s = Schedule.spin_up_then_tag(rpm=60, wob=WOB, t_spin=4, ramp=4, off_bottom=0.002)
    summ = drilling.run(str(tmp_path), t_end=12.0, schedule=s)
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert on_disk["schedule"] == {k: list(v) if isinstance(v, tuple) else v
                                   for k, v in s.as_dict().items()}
    q = on_disk["sequence"]
    ev = q["events"]
    assert 4.0 < ev["tagged_at"] < 8.0 and ev["first_wob_at"] == ev["tagged_at"]
    assert ev["tag_speed"] > 0 and ev["max_wob"] < ev["critical_bit_load"]
    assert q["off_bottom"]["torque_on_bit"] == 0.0
    assert q["off_bottom"]["window"][1] == ev["tagged_at"]
    assert [p["kind"] for p in q["phases"]] == ["ramp", "hold", "ramp", "hold"]
    assert [p["scheduled"]["wob"] for p in q["phases"]] == [[0, 0], [0, 0], [0, WOB],
                                                            [WOB, WOB]]
    assert q["phases"][0]["on_bottom"] == 0.0 and q["phases"][-1]["on_bottom"] == 1.0
    assert ev["never_broke_free"] == (q["verdict"] == "never broke free")
    assert summ["units"]["sequence.events.tagged_at"] == "s"
    assert summ["units"]["schedule.wob"] == "N"
    assert os.path.getsize(tmp_path / "sequence.png") > 10_000
    assert "sequence.png" in on_disk["figures"]
    assert "tagged bottom at" in drilling.format_summary(summ)


def test_the_rock_never_pulls_a_scheduled_bit(plain, scheduled):
    """At 0.1 mm of penetration with the bit lifting at 1 m/s, the legacy
    contact's damper (c = 1e6 N s/m) pulls with 1e6 N against 1e4 N of the
    spring; the scheduled model's contact lets the bit go (force 0)."""
    forces = []
    for model in (plain, scheduled):
        case, eqs, num = model
        params = drilling.parameters(case)
        x = drilling.initial_state(case, eqs, num, params)
        names = eqs.state_names
        x[names.index("q_string.rock")] = 1e-4
        p = num.parameter_vector(params)
        u = np.zeros(len(eqs.input_names))
        M = num.mass_matrix(0.0, x, u, p)
        # The momenta that move the rigid z up at 1 m/s, everything else still.
        vnames = [v.name for v in eqs.velocities]
        vel = np.zeros(M.shape[0])
        vel[vnames.index("v_string.ds.z")] = -1.0
        for k, n in enumerate(vnames):
            x[names.index("p" + n[1:])] = (M @ vel)[k]
        ev = num.evaluate(["e_string.rock", "e_string.rock_damping", "f_string.rock"],
                          np.array([0.0]), x[:, None], lambda t: u, p)
        forces.append((float(ev["e_string.rock"][0] + ev["e_string.rock_damping"][0]),
                       float(ev["f_string.rock"][0])))
    (legacy, v_legacy), (unilateral, v_new) = forces
    assert v_legacy == pytest.approx(-1.0, rel=1e-9) and v_new == pytest.approx(-1.0, rel=1e-9)
    assert legacy == pytest.approx(1e8 * 1e-4 - 1e6, rel=1e-9)
    assert unilateral == 0.0


def test_rgd_bit_fed_from_off_bottom_cuts_at_the_feed(rgd_fed):
    """The RGD bit 5 cm off bottom at 200 rpm (its rock surface a state of the
    law, flat before the start); the block ramps to 30 m/h from 10 s to 15 s:
    it tags at 12.5 s + c/v, and settles where the cutting law advances at the
    feed: depth per turn d = 2 pi v / Omega, W = a zeta eps d + a sigma l,
    T = a^2 eps d / 2 + a mu gamma (a sigma l) / 2 (Richard et al. 2007)."""
    v = 30.0 / 3600
    s = {"t": [0, 10, 15], "rop": [0, 0, v], "off_bottom": 0.05}
    res, case = _run(rgd_fed, 80.0, schedule=s, rpm=200.0)
    assert res.solver.path == "C RK45"
    W = -res["e_string.bit_force"]
    T = res.evaluate(["e_string.bit_friction"])["e_string.bit_friction"]
    on = W > 0
    tagged = res.t[int(np.argmax(on))]
    assert tagged == pytest.approx(12.5 + 0.05 / v, abs=0.1)
    assert np.all(W[res.t < tagged - 0.5] == 0.0) and np.all(T[res.t < tagged - 0.5] == 0.0)
    Omega = 200 * 2 * math.pi / 60
    a, d = RGD["radius"], 2 * math.pi * v / Omega
    W_law = a * RGD["zeta"] * RGD["epsilon"] * d + a * RGD["sigma"] * RGD["wear_flat"]
    T_law = a * a * RGD["epsilon"] * d / 2 + a * RGD["mu"] * RGD["gamma"] * a * RGD[
        "sigma"] * RGD["wear_flat"] / 2
    late = res.t >= 60.0
    assert np.mean(W[late]) == pytest.approx(W_law, rel=2e-3)
    assert np.mean(T[late]) == pytest.approx(T_law, rel=2e-3)
    U = res.evaluate(["bit_axial"])["bit_axial"]
    rop = (U[-1] - U[res.t >= 60.0][0]) / (res.t[-1] - 60.0)
    assert rop == pytest.approx(v, rel=2e-3)
    # The drill line carries the hook load: the buoyed weight less the WOB.
    line = -(res["q_string.line_spring"] * 1e7)
    assert np.mean(line[late]) == pytest.approx(case.loads.buoyed_weight - W_law, rel=1e-4)


def test_scheduled_loads_are_refused_by_row(scheduled):
    case = scheduled[0]
    W = case.loads.buoyed_weight
    o = dict(case.options)
    with pytest.raises(ParameterError, match=r"schedule\['hook_load'\]\[1\] = .* N is above "
                                             r"the string's buoyed weight"):
        schedule_inputs(case, _options(dict(o, schedule={"t": [0, 1], "hook_load": [
            W, W + 1]})))
    with pytest.raises(ParameterError, match=r"schedule\['wob'\]\[1\] = .*above the "
                                             r"string's buoyed weight"):
        schedule_inputs(case, _options(dict(o, schedule={"t": [0, 1], "wob": [0, W + 1]})))
    with pytest.raises(BucklingError, match=r"schedule\['wob'\]\[2\] = 200000.0"):
        schedule_inputs(case, _options(dict(o, schedule={"t": [0, 1, 2],
                                                         "wob": [0, 1e5, 2e5]})))
