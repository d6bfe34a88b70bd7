"""Running the drilling case: simulate from the equilibrium, the static part
of the summary, ``summary.json`` and the figures, and ``python -m
bondgraph_models.drilling``."""

from __future__ import annotations

import json
import math
import os
import sys
import time

import numpy as np

from bondgraph_components.bit_laws import BIT_LAWS
from bondgraph_components.units import rad_s_to_rpm

from .summary_text import format_summary
from .case import initial_state, load, parameters
from .options import DEFAULTS, axial_bit_stiffness, check_run
from .schedule import UNITS as SCHEDULE_UNITS, value_at
from .statistics import bit_speed_statistics, breakaway_time, verdict, whirl

def simulate_drilling(t_end=None, rtol=1e-6, atol=1e-8, backend="auto", points_per_s=50,
                      max_step=None, well=None, **options):
    """Load (cached) or build, find the equilibrium, simulate; ``(result, info)``.

    ``well`` (a well file or a :class:`~bondgraph_components.wells.wellfile.Well`)
    gives the options, ``options`` win over its (:func:`.well.well_options`);
    ``info["well"]`` is then the well."""
    from bondgraph.simulate import simulate
    if well is not None:
        from .well import well_errors, well_options
        overrides = dict(options)
        well, options = well_options(well, **overrides)
        with well_errors(well, overrides):
            result, info = simulate_drilling(t_end, rtol, atol, backend, points_per_s,
                                             max_step, **options)
        info["well"] = well
        return result, info
    check_run(options.get("t_end", DEFAULTS["t_end"]) if t_end is None else t_end,
              points_per_s, rtol, atol)            # before the build, not after it
    t0 = time.perf_counter()
    case, eqs, num = load(backend=backend, **options)
    t_build = time.perf_counter() - t0
    o = case.options
    t_end = float(o["t_end"] if t_end is None else t_end)
    params = parameters(case)
    x0 = initial_state(case, eqs, num, params)
    t_eval = np.linspace(0.0, t_end, int(round(t_end * points_per_s)) + 1)
    inputs = case.inputs()
    if max_step is None and inputs and o["bit"] == "rgd":
        # Off bottom nothing else limits the step, which must stay below the
        # blade passage (the delay of the cutting law) at the fastest turn.
        max_step = rgd_max_step(case, params)
    kw = {} if max_step is None else {"max_step": max_step}
    if inputs:
        kw["inputs"] = inputs
    t1 = time.perf_counter()
    result = simulate(num, (0.0, t_end), x0=x0, params=params, method="RK45", rtol=rtol,
                      atol=atol, t_eval=t_eval, **kw)
    t_run = time.perf_counter() - t1
    info = dict(case=case, equations=eqs, numeric=num, build_time=t_build, run_time=t_run,
                t_rt=t_run / t_end, t_end=t_end, params=params, x0=x0, inputs=inputs,
                backend=getattr(num, "backend", backend), load=dict(load.last))
    return result, info


def rgd_max_step(case, params):
    """The largest step [s] of a scheduled run with the RGD bit: a quarter of
    the law's delay (one blade passage) at twice the highest set-point (the
    bit's speed overshoots the set-point up to about twice in stick-slip); off
    bottom nothing else keeps the steps below the delay. None without a
    set-point above 0.

    Parameters
    ----------
    case : DrillingCase
        Its options' schedule.
    params : dict
        The run's parameters (:func:`parameters`), for a set-point not scheduled.
    """
    from bondgraph_components.bit_laws import RGD
    s = case.options["schedule"]
    top = max(s["rpm"]) * (2 * math.pi / 60) if "rpm" in s else params["c_drive.setpoint"]
    if top <= 0:
        return None
    return 0.25 * (2 * math.pi / RGD["blades"]) / (2 * top)


def static_summary(case, num, x0, params):
    """Equilibrium, buckling check and natural frequencies (the part of the
    summary that needs no simulation)."""
    from bondgraph_components.drillstring.equilibrium import frequencies_by_direction
    o = case.options
    loads = case.loads
    buck = case.buckling
    M = _mass_at(case, num, x0, params)
    axial_k = axial_bit_stiffness(o)
    freqs = frequencies_by_direction(case.energy, M, wob=loads.wob, axial_stiffness=axial_k)
    eq = loads.as_dict()
    eq.update(buck)
    return eq, freqs


def _mass_at(case, num, x0, params):
    """The string's mass matrix M(q) at ``x0`` (numbers), from the model."""
    eqs = num.equations
    u = np.zeros(len(eqs.inputs))
    M = num.mass_matrix(0.0, x0, u, num.parameter_vector(params))
    names = [v.name for v in eqs.velocities]
    idx = [names.index(f"v_string.ds.{c}") for c in case.energy.names]
    return M[np.ix_(idx, idx)]


#: rad/s -> rpm, for arrays.
_RPM = 60.0 / (2.0 * math.pi)

#: The columns of ``timeseries.csv``: (column, unit, what).
TIMESERIES = (
    ("time", "s", "time t"),
    ("bit_speed", "rpm", "bit rotary speed"),
    ("surface_speed", "rpm", "string's top (top-drive) rotary speed"),
    ("torque_on_bit", "kN m", "torque on bit"),
    ("surface_torque", "kN m", "top-drive motor torque (the torque into the string plus "
                               "the drive's inertia times its acceleration)"),
    ("wob", "kN", "weight on bit"),
    ("hook_load", "kN", "hook load (buoyed weight less WOB: the auto-driller holds it)"),
    ("bit_depth", "m", "bit depth below the string's top (length plus the bit's axial "
                       "displacement)"),
)

#: Units of the summary's numbers, by dotted key (``[]``: each item of a list).
UNITS = {
    "options.rpm": "rpm", "options.omega": "rad/s", "options.wob": "N",
    "options.mud_density": "kg/m^3", "options.hole_diameter": "m",
    "options.bit_diameter": "m", "options.contact_friction": "-",
    "options.contact_regularisation": "m/s", "options.contact_stiffness": "N/m^1.5",
    "options.stabilisers": "m above the bit", "options.stabiliser_clearance": "m",
    "options.pipe_stations": "m (depth z)", "options.bha_mass": "kg",
    "options.bha_inertia": "kg m^2", "options.imbalance": "m",
    "options.torsional_fluid_damping": "N m s/m^2", "options.lateral_fluid_damping":
    "N s/m^2", "options.damping_ratios": "-", "options.basis_wob": "N",
    "options.I_td": "kg m^2", "options.K_factor": "-", "options.rock_stiffness": "N/m",
    "options.rock_damping": "N s/m", "options.band": "rad/s", "options.t_end": "s",
    "options.mu_static": "-", "options.mu_coulomb": "-", "options.gamma": "-",
    "options.along_hole": "md [m], inclination [rad], side_force [N/m], friction [-], "
                          "hole_diameter [m]",
    "options.along_hole_cells": "-",
    "controller.gains.K": "N m s/rad", "controller.gains.K_i": "N m/rad",
    "controller.gains.K_d": "N m s^2/rad", "controller.gains.t_d": "s",
    "controller.gains.I_td": "kg m^2", "controller.gains.k_g": "-",
    "controller.gains.R_d": "N m s/rad", "controller.gains.omega0": "rad/s",
    "controller.gains.k_T": "rad/(N m s)", "controller.gains.zeta_f": "-",
    "controller.gains.T_f": "s", "controller.gains.I_c": "kg m^2",
    "controller.gains.K_s": "N m/rad", "controller.gains.window": "-",
    "controller.gains.release": "-", "controller.gains.limit": "-",
    "layout[].top": "m", "layout[].bottom": "m", "layout[].length": "m", "layout[].OD": "m",
    "layout[].ID": "m", "layout[].mass_per_length": "kg/m",
    "layout[].buoyed_weight_per_length": "N/m",
    "equilibrium.wob": "N", "equilibrium.buoyed_weight": "N", "equilibrium.hook_load": "N",
    "equilibrium.neutral_point": "m (depth z)", "equilibrium.compressed_length": "m",
    "equilibrium.critical_bit_load": "N", "equilibrium.critical_bit_load_model": "N",
    "equilibrium.supports": "m (depth z)",
    "equilibrium.vertical_buoyed_weight": "N", "equilibrium.side_force_total": "N",
    "equilibrium.friction_capacity": "N", "equilibrium.bit_inclination": "rad",
    "along_hole.friction_torque": "N m", "along_hole.axial_drag": "N",
    "frequencies.axial": "rad/s", "frequencies.lateral": "rad/s",
    "frequencies.torsional": "rad/s",
    "bit_speed.mean": "rad/s", "bit_speed.min": "rad/s", "bit_speed.max": "rad/s",
    "bit_speed.stick_slip_severity": "-", "bit_speed.stick_time_fraction": "-",
    "bit_speed.dominant_period": "s", "bit_speed.breakaway_time": "s",
    "torque_on_bit.mean": "N m", "torque_on_bit.max": "N m",
    "weight_on_bit.mean": "N", "weight_on_bit.min": "N", "weight_on_bit.max": "N",
    "whirl.rate": "rad/s", "whirl.orbit_radius": "m", "whirl_rate": "rad/s",
    "drilling.window": "s", "drilling.bit_speed": "rpm", "drilling.surface_speed": "rpm",
    "drilling.torque_on_bit": "kN m", "drilling.surface_torque": "kN m",
    "drilling.wob": "kN", "drilling.hook_load": "kN", "drilling.bit_area": "m^2",
    "drilling.rop": "m/h", "drilling.mse": "MPa",
    "run.t_end": "s", "run.t_rt": "-", "run.run_time": "s", "run.build_time": "s",
    "options.schedule": "a dict of lists: t [s], rpm [rev/min], wob [N], hook_load [N], "
                        "rop [m/s]; off_bottom [m] (null: no schedule)",
    **{f"{where}.{k}": u for where in ("schedule", "options.schedule")
       for k, u in SCHEDULE_UNITS.items()},
    "sequence.events.tagged_at": "s", "sequence.events.tag_speed": "m/s",
    "sequence.events.first_wob_at": "s", "sequence.events.peak_wob_after_tag": "kN",
    "sequence.events.stalled_at": "s", "sequence.events.broke_free_at": "s",
    "sequence.events.stuck_time": "s", "sequence.events.stuck_until_end": "s",
    "sequence.events.break_free_fraction": "- (of the set-point)",
    "sequence.events.max_wob": "kN", "sequence.events.critical_bit_load": "kN",
    "sequence.off_bottom.window": "s", "sequence.off_bottom.surface_speed": "rpm",
    "sequence.off_bottom.bit_speed": "rpm", "sequence.off_bottom.setpoint": "rpm",
    "sequence.off_bottom.surface_torque": "kN m", "sequence.off_bottom.torque_on_bit": "kN m",
    "sequence.phases[].start": "s", "sequence.phases[].end": "s",
    "sequence.phases[].window": "s", "sequence.phases[].on_bottom": "- (share of the phase)",
    **{f"sequence.phases[].scheduled.{k}": SCHEDULE_UNITS[k]
       for k in ("rpm", "wob", "hook_load", "rop")},
    **{f"sequence.phases[].response.{c}": u for c, u, _ in TIMESERIES if c not in
       ("time", "bit_depth")},
    "sequence.phases[].wob_deviation": "N",
    **{f"sequence.phases[].statistics.{k}": u for k, u in (
        ("mean", "rad/s"), ("min", "rad/s"), ("max", "rad/s"),
        ("stick_slip_severity", "-"), ("stick_time_fraction", "-"),
        ("dominant_period", "s"))},
}


def mechanical_specific_energy(wob: float, torque: float, rpm: float, rop: float,
                               bit_diameter: float) -> float:
    """Teale's (1965) mechanical specific energy [MPa]: the work per volume of
    rock drilled, ``MSE = WOB / A + 2 pi N T / (A ROP)``.

    Parameters
    ----------
    wob : float
        Weight on bit [N], >= 0.
    torque : float
        Torque on bit [N m].
    rpm : float
        Rotary speed N [rev/min].
    rop : float
        Rate of penetration [m/h], > 0.
    bit_diameter : float
        Bit diameter [m], > 0; ``A = pi d^2 / 4``.

    Returns
    -------
    float
        MSE [MPa].

    Raises
    ------
    ParameterError
        A value that is not a finite number, a diameter or ROP that is not > 0.
    """
    from bondgraph.checks import is_finite_number
    from bondgraph.exceptions import ParameterError
    for name, v, positive in (("wob", wob, False), ("torque", torque, False),
                              ("rpm", rpm, False), ("rop", rop, True),
                              ("bit_diameter", bit_diameter, True)):
        if not is_finite_number(v) or (positive and v <= 0):
            raise ParameterError(f"mechanical_specific_energy: {name}={v!r}; expected a "
                                 f"finite number{' > 0' if positive else ''}")
    area = math.pi * bit_diameter ** 2 / 4
    # SI throughout: N in rev/s, ROP in m/s, so both terms are in Pa.
    n, r = rpm / 60.0, rop / 3600.0
    return (wob / area + 2 * math.pi * n * torque / (area * r)) / 1e6


def motor_torque(result, case, vals=None):
    """The torque the top-drive motor delivers [N m].

    A controller's derivative on the measured speed, ``-K_d dw/dt``, is
    realised as the inertia ``K_d`` on the drive (:class:`StiffPI`), so the
    signal ``e_drive.motor`` leaves it out; a real drive's motor delivers it.
    It is put back here with ``dw/dt`` from the sampled drive speed (central
    differences, second order in the sampling step), so that the motor torque
    less ``I_td dw/dt`` is the torque passed on to the string, as on a real
    drive.

    Parameters
    ----------
    result : SimulationResult
        A drilling run.
    case : DrillingCase
        Its case (the drive's gains).
    vals : dict, optional
        Outputs already evaluated (``e_drive.motor``, ``f_string.ds.theta``).
    """
    vals = vals or {}
    get = lambda n: vals[n] if n in vals else result[n]          # noqa: E731
    T = get("e_drive.motor")
    K_d = float(case.drive_gains.get("K_d", 0.0))
    if K_d > 0 and result.t.size > 2:
        k_g = float(case.drive_gains.get("k_g", 1.0))
        T = T - K_d * k_g * np.gradient(get("f_string.ds.theta"), result.t)
    return T


def _columns(result, case, vals):
    """The columns of ``timeseries.csv`` (:data:`TIMESERIES`), in their units."""
    o = case.options
    if o["bit"] == "velocity_weakening":
        wob = result["e_string.rock"] + result["e_string.rock_damping"]
    else:
        wob = -result["e_string.bit_force"]
    # The hook's effort is -(buoyed weight - W_ob): the hook load pulls up.
    return dict(
        time=result.t, bit_speed=vals["f_string.bit_friction"] * _RPM,
        surface_speed=vals["f_string.ds.theta"] * _RPM,
        torque_on_bit=vals["e_string.bit_friction"] / 1e3,
        surface_torque=motor_torque(result, case, vals) / 1e3, wob=wob / 1e3,
        hook_load=-sum(vals[k] for k in _hook_efforts(result)) / 1e3,
        bit_depth=case.layout.L + vals["bit_axial"])


_DRIVES = {"pi": "stiff PI", "softtorque": "SoftTorque", "impedance": "impedance-matching"}


def _hook_efforts(result):
    """The efforts whose sum is the force of the hook on the string's top
    (down positive): the hook's, or the drill line's under a kinematic feed."""
    if "q_string.line_spring" in result.state_names:
        return ("e_string.line_spring", "e_string.line_damping")
    return ("e_string.hook",)


def _setpoint(case, info, t):
    """The top drive's set-point [rad/s] at times ``t``."""
    s = case.options["schedule"]
    if s is not None and "rpm" in s:
        return value_at(s, "rpm", t) * (2 * math.pi / 60)
    return np.full(np.shape(t), float(info["params"]["c_drive.setpoint"]))


def _sequence(case, result, cols, setpoint):
    """The ``"sequence"`` part of the summary and the axial channel to draw:
    ``(summary, (label, values, scale))``."""
    from .sequence import sequence_summary
    o, s, t = case.options, case.options["schedule"], result.t
    W = case.loads.buoyed_weight
    if "wob" in s:
        wob = value_at(s, "wob", t)
    elif "hook_load" in s:
        wob = W - value_at(s, "hook_load", t)
    else:
        wob = None
    if "rop" in s:
        drawn = ("block speed [m/h]", value_at(s, "rop", t), 3600.0)
    elif "hook_load" in s:
        drawn = ("hook load [kN]", value_at(s, "hook_load", t), 1e-3)
    else:
        drawn = ("WOB [kN]", wob if wob is not None else np.full(t.shape, float(o["wob"])),
                 1e-3)
    if "q_string.rock" in result.state_names:
        gap, velocity = result["q_string.rock"], result["f_string.rock"]
    else:
        gap, velocity = None, result["f_string.bit_force"]
    out = sequence_summary(t, cols, s, setpoint, o["band"], gap=gap, scheduled_wob=wob,
                           bit_velocity=velocity)
    # The lateral model holds only below the critical bit load; a kinematic
    # feed on a bit that does not cut (velocity weakening) loads it without end.
    top, critical = float(np.max(cols["wob"])), case.buckling["critical_bit_load"] / 1e3
    out["events"].update(max_wob=top, critical_bit_load=critical,
                         above_critical=bool(top > critical))
    return out, drawn


def _drilling_summary(case, cols):
    """Means over the run's second half, ROP from the bit's depth there, and
    MSE (Teale 1965) when the bit cuts."""
    from .options import bit_radius
    o = case.options
    t = cols["time"]
    tail = t >= t[-1] / 2
    t0, t1 = float(t[tail][0]), float(t[-1])
    mean = {k: float(np.mean(cols[k][tail])) for k in
            ("bit_speed", "surface_speed", "torque_on_bit", "surface_torque", "wob",
             "hook_load")}
    d = 2 * bit_radius(o)
    out = dict(window=[t0, t1], **mean, bit_area=math.pi * d * d / 4)
    if o["bit"] == "velocity_weakening":
        # The law has no cutting: the bit rests on the rock's spring, so its
        # depth only breathes with the axial modes.
        out.update(rop=0.0, mse=None, note="the velocity-weakening bit law does not cut "
                   "(the bit rests on the rock's spring): ROP 0, MSE undefined")
        return out
    depth = cols["bit_depth"][tail]
    rop = (float(depth[-1] - depth[0]) / (t1 - t0)) * 3600.0 if t1 > t0 else 0.0
    out["rop"] = rop
    if rop > 0 and mean["bit_speed"] > 0:
        out["mse"] = mechanical_specific_energy(mean["wob"] * 1e3,
                                                mean["torque_on_bit"] * 1e3,
                                                mean["bit_speed"], rop, d)
    else:
        out.update(mse=None, note="the bit did not advance over the window: MSE undefined")
    return out


def _write_timeseries(path, cols):
    from bondgraph.results import atomic_write
    names = [c for c, _, _ in TIMESERIES]
    data = np.column_stack([cols[c] for c in names])
    with atomic_write(path) as fh:
        # Row 1: names; row 2: units (what spreadsheets and pandas'
        # header=[0, 1] read as a two-level header).
        fh.write(",".join(names) + "\n")
        fh.write(",".join(u for _, u, _ in TIMESERIES) + "\n")
        for row in data:
            fh.write(",".join(f"{v:.10g}" for v in row) + "\n")


def run(out_dir="out/drilling", t_end=None, backend="auto", well=None,
        timeseries_format="csv", **options):
    """Simulate the drilling model; write ``summary.json``, ``timeseries.csv``
    and figures to ``out_dir``; return the summary.

    ``well`` is a well file (docs/wellfile.md) or a read
    :class:`~bondgraph_components.wells.wellfile.Well`: its options, with
    ``options`` over them (``run(well="examples/wells/vertical.yaml",
    rpm=120)``); the summary then describes the well under ``"well"``. A
    malformed file is refused before anything is written.

    ``timeseries.csv`` holds :data:`TIMESERIES` (a names row, then a units
    row); the summary carries the units of its numbers (``"units"``, by dotted
    key: :data:`UNITS`), the options used (``t_end`` the simulated one), and
    under ``"drilling"`` the means a driller reads, the rate of penetration
    [m/h] and the mechanical specific energy [MPa]. The orbit plot is written
    only when the bit moves laterally (``figures`` says why not).

    ``timeseries_format="parquet"`` (``bondgraph run drilling --format
    parquet``) writes ``timeseries.parquet`` instead, each column's unit and
    description in its field metadata; it needs pyarrow (the ``parquet``
    extra), checked before anything runs.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bondgraph.exceptions import ParameterError
    from bondgraph.results import atomic_write, require_parquet
    from ..report import save_figure

    if timeseries_format not in ("csv", "parquet"):
        raise ParameterError(f"timeseries_format={timeseries_format!r}; expected 'csv' or "
                             f"'parquet'")
    if timeseries_format == "parquet":
        require_parquet("the Parquet time series (--format parquet)")
    series = f"timeseries.{timeseries_format}"
    result, info = simulate_drilling(t_end=t_end, backend=backend, well=well, **options)
    case, num = info["case"], info["numeric"]
    o = dict(case.options, t_end=info["t_end"])
    eq, freqs = static_summary(case, num, info["x0"], info["params"])
    t = result.t
    vals = result.evaluate(["f_string.bit_friction", "e_string.bit_friction", "bit_x",
                            "bit_y", "bit_axial", "f_string.ds.theta", "e_drive.motor"]
                           + list(_hook_efforts(result)))
    omega_b, torque = vals["f_string.bit_friction"], vals["e_string.bit_friction"]
    cols = _columns(result, case, vals)
    wob_t = cols["wob"] * 1e3
    stats = bit_speed_statistics(t, omega_b, band=o["band"])
    stats["breakaway_time"] = breakaway_time(t, omega_b, band=o["band"])
    rate, radius = whirl(t, vals["bit_x"], vals["bit_y"])
    gains = dict(case.drive_gains)
    offset = float(np.max(np.hypot(vals["bit_x"], vals["bit_y"])))
    lateral = offset > 1e-6
    figures = {"bit.png": "bit and top-drive speed [rpm], torques [kN m], WOB [kN]",
               "orbit.png": "the bit's lateral orbit" if lateral else
               f"not written: no lateral motion (largest offset of the bit {offset:.1e} m)"}
    setpoint = _setpoint(case, info, t)
    sequence = None
    stats["verdict"] = verdict(stats)
    if o["schedule"] is not None:
        sequence, scheduled = _sequence(case, result, cols, setpoint)
        stats["verdict"] = sequence["verdict"]
        figures["sequence.png"] = ("the schedule (set-point [rpm], scheduled WOB, hook load "
                                   "or block speed) above the response: speeds [rpm], WOB "
                                   "[kN], torques [kN m]")
    summary = dict(
        case="drilling",
        options={k: _plain(v) for k, v in o.items() if not callable(v)},
        controller=dict(name=gains.pop("controller"), gains=gains),
        layout=case.layout.describe(),
        equilibrium=eq,
        frequencies=freqs,
        bit_speed=stats,
        torque_on_bit=dict(mean=float(np.mean(torque[t >= t[-1] / 2])),
                           max=float(np.max(torque))),
        weight_on_bit=dict(mean=float(np.mean(wob_t[t >= t[-1] / 2])),
                           min=float(np.min(wob_t)), max=float(np.max(wob_t))),
        whirl=dict(rate=rate, orbit_radius=radius),
        whirl_rate=rate,
        drilling=_drilling_summary(case, cols),
        timeseries={c: f"{what} [{u}]" for c, u, what in TIMESERIES},
        timeseries_file=series,
        figures=figures,
        run=dict(t_end=info["t_end"], t_rt=info["t_rt"], run_time=info["run_time"],
                 build_time=info["build_time"], backend=info["backend"],
                 rhs_evaluations=int(result.nfev), states=len(result.state_names)),
        out_dir=out_dir,
        units=dict(UNITS),
    )
    if "well" in info:
        summary["well"] = info["well"].describe()
        # What a drilling engineer asks of the well first, beside its dynamics:
        # torque and drag of each operation (its own files in torque-drag/).
        from .torque_drag import torque_drag
        td = torque_drag(info["well"], os.path.join(out_dir, "torque-drag"),
                         wob=float(o["wob"]))
        summary["torque_drag"] = dict(operations=td["operations"], buckling=td["buckling"],
                                      out_dir=td["out_dir"])
    if o.get("along_hole") is not None:
        # The wall's friction along the string, over the run's second half
        # (note W6): its torque on the rotation, its force on the axial motion.
        # A hole without friction has no such field: nothing to report but 0.
        names = ["e_string.hole_friction.theta", "e_string.hole_friction.z"]
        fr = result.evaluate(names) if eq["friction_capacity"] > 0 else \
            dict.fromkeys(names, np.zeros_like(t))
        tail = t >= t[-1] / 2
        summary["along_hole"] = dict(friction_torque=float(np.mean(fr[names[0]][tail])),
                                     axial_drag=float(np.mean(fr[names[1]][tail])))
    if sequence is not None:
        summary["schedule"] = _plain(o["schedule"])
        summary["sequence"] = sequence
    os.makedirs(out_dir, exist_ok=True)
    if timeseries_format == "parquet":
        from bondgraph.results import write_parquet
        write_parquet(os.path.join(out_dir, series), {c: cols[c] for c, _, _ in TIMESERIES},
                      units={c: u for c, u, _ in TIMESERIES},
                      descriptions={c: what for c, _, what in TIMESERIES})
    else:
        _write_timeseries(os.path.join(out_dir, series), cols)
    with atomic_write(os.path.join(out_dir, "summary.json")) as fh:
        # Strict JSON: a severity of a bit that never turns is null, not Infinity.
        json.dump(_finite(summary), fh, indent=2, default=_json_default, allow_nan=False)
        fh.write("\n")

    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True, layout="constrained")
    axes[0].plot(t, cols["surface_speed"], label="top drive (z = 0)")
    axes[0].plot(t, cols["bit_speed"], label="bit (z = L)")
    axes[0].set_ylabel("rotary speed [rpm]")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"Drilling: {o['bit'].replace('_', '-')} bit, "
                      f"{rad_s_to_rpm(setpoint[-1]):.0f} rpm, "
                      f"WOB {np.mean(wob_t[t >= t[-1] / 2]) / 1e3:.0f} kN"
                      f"{' (scheduled)' if sequence else ''}; severity "
                      f"{stats['stick_slip_severity']:.2f}")
    axes[1].plot(t, cols["surface_torque"], label="top drive (motor)")
    axes[1].plot(t, cols["torque_on_bit"], label="on bit")
    axes[1].set_ylabel("torque [kN m]")
    axes[1].legend(loc="upper right", fontsize=8)
    axes[2].plot(t, cols["wob"])
    axes[2].set_ylabel("weight on bit [kN]")
    # A WOB held to round-off (the axial modes at rest, a velocity-weakening bit)
    # would be drawn as 1e-8 kN of noise around an offset: show it on its scale.
    axes[2].ticklabel_format(axis="y", useOffset=False)
    lo, hi = float(np.min(wob_t)), float(np.max(wob_t))
    if hi - lo < 1e-3 * abs(o["wob"]):
        axes[2].set_ylim((o["wob"] * 0.9) / 1e3, (o["wob"] * 1.1) / 1e3)
    axes[2].set_xlabel("time t [s]")
    save_figure(fig, os.path.join(out_dir, "bit.png"))
    if sequence is not None:
        from .sequence import plot_sequence
        plot_sequence(os.path.join(out_dir, "sequence.png"), t, cols, o["schedule"], setpoint,
                      scheduled, tagged=sequence["events"]["tagged_at"],
                      title=f"Operating sequence: {o['bit'].replace('_', '-')} bit, "
                            f"{_DRIVES.get(summary['controller']['name'], 'controlled')} "
                            f"drive; at the end: {sequence['verdict']}")
    orbit = os.path.join(out_dir, "orbit.png")
    if not lateral:
        plt.close("all")
        if os.path.exists(orbit):
            # An orbit of an earlier run in this folder would pass for this one's.
            os.remove(orbit)
        return summary
    fig, ax = plt.subplots(figsize=(5, 5), layout="constrained")
    ax.plot(vals["bit_x"] * 1e3, vals["bit_y"] * 1e3, lw=0.8)
    c = case.stations[1][0] * 1e3
    ax.add_patch(plt.Circle((0, 0), c, fill=False, ls="--", color="gray"))
    ax.set_aspect("equal")
    ax.set_xlabel("x at the bit [mm]")
    ax.set_ylabel("y at the bit [mm]")
    ax.set_title("lateral orbit of the bit (dashed: clearance)")
    save_figure(fig, orbit)
    return summary


def _plain(v):
    """An option as JSON holds it (tuples as lists, nested too)."""
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    return v


def _finite(obj):
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, (float, np.floating)) and not math.isfinite(obj):
        return None
    return obj


def _json_default(obj):
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if obj == math.inf:
        return None
    return str(obj)


def main(argv=None):
    import argparse
    parser = argparse.ArgumentParser(prog="python -m bondgraph_models.drilling",
                                     description=sys.modules[__package__].__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out/drilling", help="output folder")
    parser.add_argument("--t-end", type=float, default=None, help="simulated time [s]")
    parser.add_argument("--rpm", type=float, default=None,
                        help=f"top-drive set-point [rev/min] (default {DEFAULTS['rpm']:g})")
    parser.add_argument("--bit", default=None, choices=list(BIT_LAWS),
                        help=f"bit-rock law (default {DEFAULTS['bit']})")
    parser.add_argument("--well", metavar="FILE", default=None,
                        help="a well file (docs/wellfile.md); --rpm and --bit win over it "
                             "when given")
    args = parser.parse_args(argv)
    given = {k: v for k, v in (("rpm", args.rpm), ("bit", args.bit)) if v is not None}
    if args.well is None:
        given = {"rpm": DEFAULTS["rpm"], "bit": DEFAULTS["bit"], **given}
    s = run(args.out, t_end=args.t_end, well=args.well, **given)
    sys.stdout.write(format_summary(s) + "\n")
    return 0



