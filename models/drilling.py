"""Drilling: a vertical string on bottom with bit–rock interaction, several
sections, tension stiffening, drilling fluid and wall friction.

Assembled the way the paper assembles Case 1::

    top drive (stiff PI, paper eq. 38) ──⇀ string.theta
    string: IC-field of the sections + top support (x, y) + hook load on z
            + modal damping + fluid damping + Hertzian wall contact with
            Coulomb friction at the stations + bit–rock law at the bit

The defaults are a realistic vertical well (``SECTIONS["vertical"]``, each
number's source in :data:`PRESET_SOURCES`): 12 1/4 in hole, 2300 m of 5 in
drill pipe, 140 m of heavy-weight pipe, 180 m of 8 in drill collars with two
stabilisers, a 10 ppg water-based mud, and the velocity-weakening bit of
Navarro-López & Cortés (2007) with their weight on bit. ``sections="paper"``
is the paper's uniform 1200 m pipe (Table 1).

Options (:data:`DEFAULTS`; ``bondgraph run drilling --set NAME=VALUE``):
``rpm`` (top-drive set-point [rev/min]; or ``omega`` [rad/s]), ``wob`` [N],
``bit`` (``"velocity_weakening"`` or ``"rgd"``), ``sections`` (a preset name
or a list of sections), ``mud_density`` [kg/m^3], ``contact_friction`` (-),
and the rest of :data:`DEFAULTS`. The set-point, weight on bit and the bit
and wall friction coefficients are parameters of the built model
(:data:`TUNABLE`): a parameter study changes them without a rebuild.

``run`` writes ``summary.json`` (static equilibrium, natural frequencies by
direction, bit-speed statistics with the stick-slip severity, the whirl
rate of the bit) and figures of bit speed, torque on bit, weight on bit and
the bit's lateral orbit.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time

import numpy as np

from bondgraph.cached import Deferred
from bondgraph.exceptions import ParameterError
from components.bit_laws import BIT_LAWS, RGD, VELOCITY_WEAKENING
from components.drillstring.layout import Mud, StringLayout
from components.drillstring.section import PipeSection

# What assembles the graph (SymPy, the element library, the components) is
# imported by build(): a warm load() runs the cached model without it.

__all__ = ["build", "load", "run", "main", "DEFAULTS", "SECTIONS", "TUNABLE",
           "initial_state", "loads_at", "stick_slip_severity", "bit_speed_statistics",
           "layout_for"]

IN = 0.0254

#: Section presets, top to bottom: (name, length [m], OD [m], ID [m]); steel
#: (rho 7850 kg/m^3, E 200 GPa, G 79.3 GPa as in the paper's Table 1).
SECTIONS = {
    "vertical": (("drill pipe", 2300.0, 5.0 * IN, 4.276 * IN),
                 ("heavy-weight pipe", 140.0, 5.0 * IN, 3.0 * IN),
                 ("drill collars", 180.0, 8.0 * IN, 2.8125 * IN)),
    "paper": (("pipe", 1200.0, 0.125, 0.107),),
}

#: Where the defaults come from.
PRESET_SOURCES = {
    "drill pipe": "API 5DP 5 in 19.50 lb/ft: OD 5.000 in, ID 4.276 in",
    "heavy-weight pipe": "5 in heavy-weight drill pipe, 3 in bore (about 15 joints)",
    "drill collars": "8 in x 2 13/16 in drill collars (API spec 7-1 size), 180 m: buoyed "
                     "weight 334 kN, so the neutral point stays in the collars",
    "hole": "12 1/4 in (0.31115 m) hole; the bit radius of the velocity-weakening law",
    "mud": "10 ppg (1200 kg/m^3) water-based mud",
    "bit": "Navarro-López & Cortés (2007), JSV 307: W_ob 97 347 N, R_b 0.155575 m, "
           "mu_s 0.8, mu_c 0.5, gamma 0.9, v_f 1 rad/s",
    "stabilisers": "near-bit and two string stabilisers 18 m and 36 m above the bit, "
                   "1/8 in under gauge",
    "paper": "the paper's Table 1 pipe (1200 m, OD 0.125 m, ID 0.107 m)",
    "top drive": "the paper's stiff PI: K = 10 zeta_d (drill pipe), K_i = 5 I_td, "
                 "t_d = 0.1 s, I_td = 90 kg m^2",
}

#: Options and defaults (see the module docstring).
DEFAULTS = dict(
    rpm=60.0, omega=None, wob=VELOCITY_WEAKENING["wob"], bit="velocity_weakening",
    sections="vertical", mud_density=1200.0, hole_diameter=12.25 * IN,
    contact_friction=0.3, contact_regularisation=0.01, contact_stiffness=2.5e6,
    stabilisers=(18.0, 36.0), stabiliser_clearance=IN / 16, pipe_stations=None,
    bha_mass=500.0, bha_inertia=6.0, imbalance=0.0,
    torsional_fluid_damping=0.0, lateral_fluid_damping=0.0,
    damping_ratios=(0.01, 0.01, 0.1, (0.1, 0.2)),
    n_x=4, n_y=4, n_z=4, n_r=2, I_td=90.0, K_factor=1.0, controller="pi",
    rock_stiffness=1e8, rock_damping=1e6, band=1e-3, t_end=60.0,
)

#: Options that are parameters of the built model: option -> (parameter, conversion).
TUNABLE = {
    "rpm": ("c_drive.setpoint", lambda v: float(v) * 2 * math.pi / 60),
    "omega": ("c_drive.setpoint", float),
    "wob": ("W_ob", float),
    "contact_friction": ("mu_wall", float),
    "mu_static": ("mu_s_bit", float),
    "mu_coulomb": ("mu_c_bit", float),
    "gamma": ("gamma_bit", float),
}


def _options(options):
    unknown = set(options) - set(DEFAULTS) - {"mu_static", "mu_coulomb", "gamma"}
    if unknown:
        import difflib
        hints = {u: difflib.get_close_matches(u, list(DEFAULTS), 1) for u in unknown}
        raise ParameterError(
            f"drilling: unknown option(s) {sorted(unknown)}"
            + "".join(f" ({u!r}: did you mean {h[0]!r}?)" for u, h in hints.items() if h)
            + f"; the options are {sorted(DEFAULTS)}")
    o = {**DEFAULTS, **options}
    if o["bit"] not in BIT_LAWS:
        raise ParameterError(f"drilling: bit={o['bit']!r}; expected one of {list(BIT_LAWS)}")
    for name in ("rpm", "wob", "mud_density", "contact_friction", "bha_mass", "bha_inertia",
                 "imbalance", "torsional_fluid_damping", "lateral_fluid_damping"):
        v = o[name]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                or v < 0:
            raise ParameterError(f"drilling: {name}={v!r}; expected a number >= 0")
    if o["omega"] is not None:
        if isinstance(o["omega"], bool) or not isinstance(o["omega"], (int, float)) \
                or o["omega"] < 0:
            raise ParameterError(f"drilling: omega={o['omega']!r}; expected a speed >= 0 "
                                 f"in rad/s")
    return o


def _section(entry, i):
    if isinstance(entry, PipeSection):
        return entry
    if isinstance(entry, dict):
        entry = dict(entry)
        name = entry.pop("name", f"section {i}")
        length = entry.pop("length", entry.pop("L", None))
        try:
            return PipeSection(L=length, name=name, cross_section="tube", **entry)
        except TypeError as exc:
            raise ParameterError(f"drilling: sections[{i}] = {entry!r}: {exc}; expected the "
                                 f"keys name, length, OD, ID and optionally rho, E, G") from None
    try:
        name, length, od, idd = entry
    except (TypeError, ValueError):
        raise ParameterError(f"drilling: sections[{i}] = {entry!r}; expected (name, length, "
                             f"OD, ID), a dict or a PipeSection") from None
    for label, v in (("length", length), ("OD", od), ("ID", idd)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                or v < 0 or (label != "ID" and v == 0):
            raise ParameterError(f"drilling: section {i} ('{name}'): {label}={v!r}; expected "
                                 f"a {'positive ' if label != 'ID' else ''}length in m")
    if idd >= od:
        raise ParameterError(f"drilling: section {i} ('{name}'): ID={idd!r} m with "
                             f"OD={od!r} m; expected ID < OD")
    return PipeSection(L=float(length), OD=float(od), ID=float(idd), cross_section="tube",
                       name=str(name))


def layout_for(o) -> StringLayout:
    """The string layout of the options ``o`` (sections, BHA body, mud)."""
    spec = o["sections"]
    if isinstance(spec, str):
        if spec not in SECTIONS:
            raise ParameterError(f"drilling: sections={spec!r}; expected one of "
                                 f"{sorted(SECTIONS)} or a list of sections")
        spec = SECTIONS[spec]
    sections = tuple(_section(e, i) for i, e in enumerate(spec))
    if not sections:
        raise ParameterError("drilling: sections is empty; expected at least one section")
    mud = Mud(density=float(o["mud_density"]), hole_diameter=o["hole_diameter"],
              torsional_damping=float(o["torsional_fluid_damping"]),
              lateral_damping=float(o["lateral_fluid_damping"]))
    inertia = max(float(o["bha_inertia"]), o["bha_mass"] * o["imbalance"] ** 2)
    return StringLayout(sections, bha_mass=float(o["bha_mass"]), bha_inertia=inertia,
                        bha_eccentricity=float(o["imbalance"]), mud=mud)


def _stations(o, layout):
    """Contact stations: the bit, the stabilisers and the pipe-body stations."""
    L, dh = layout.L, o["hole_diameter"]
    depths, clearances = [L], [o["stabiliser_clearance"]]
    for h in o["stabilisers"]:
        z = L - float(h)
        if not 0 < z < L:
            raise ParameterError(f"drilling: stabiliser {h!r} m above the bit is outside the "
                                 f"string (length {L:.1f} m); expected 0 < height < L")
        depths.append(z)
        clearances.append(o["stabiliser_clearance"])
    pipe = o["pipe_stations"]
    if pipe is None:                  # a third and two thirds down the string
        pipe = (round(L / 3, 1), round(2 * L / 3, 1))
    for z in pipe:
        if not 0 < float(z) < L:
            raise ParameterError(f"drilling: pipe station at z={z!r} m is outside the string;"
                                 f" expected 0 < z < L = {L:.1f} m")
        depths.append(float(z))
        clearances.append((dh - layout.section_at(z).OD) / 2)
    return depths, clearances


def build(**options):
    """Assemble the drilling model; see :data:`DEFAULTS` for the options."""
    import sympy

    from bondgraph import BondGraph, Se
    from components.bit_rock import add_rgd_bit, add_rock_contact, add_velocity_weakening_bit
    from components.controllers import CONTROLLERS, tune
    from components.damping import add_fluid_damping, add_modal_damping
    from components.drillstring import DrillString
    from components.drillstring.equilibrium import axial_loads, check_buckling
    from components.top_drive import ControlledTopDrive
    from components.top_support import add_top_support
    from components.wall_contact import add_wall_contact
    o = _options(options)
    if isinstance(o["controller"], str) and o["controller"] not in CONTROLLERS:
        raise ParameterError(f"drilling: controller={o['controller']!r}; expected one of "
                             f"{list(CONTROLLERS)} or a controller object")
    layout = layout_for(o)
    loads = axial_loads(layout, float(o["wob"]))
    model = BondGraph("drilling")
    string = DrillString("string", layout, n_x=o["n_x"], n_y=o["n_y"], n_z=o["n_z"],
                         n_r=o["n_r"], foreshortening=True)
    # The top is held laterally; the hook carries the buoyed weight less the
    # weight on bit (a perfect auto-driller holding the hook load).
    add_top_support(string, hook_load=False, axes=("x", "y"))
    W_ob = sympy.Symbol("W_ob")
    hook = Se("hook", -(sympy.Float(layout.buoyed_weight) - W_ob))
    hook.defaults[W_ob] = float(o["wob"])
    string.add(hook)
    string.connect("hook", "j_z")
    xi = o["damping_ratios"]
    add_modal_damping(string, dict(x=xi[0], y=xi[1], z=xi[2], psi=xi[3]))
    add_fluid_damping(string)
    depths, clearances = _stations(o, layout)
    add_wall_contact(string, depths=depths, clearance=clearances, shape="radial",
                     stiffness=float(o["contact_stiffness"]),
                     friction=float(o["contact_friction"]),
                     regularisation=float(o["contact_regularisation"]))
    extra = {k: o[k] for k in ("mu_static", "mu_coulomb", "gamma") if k in o}
    if o["bit"] == "velocity_weakening":
        add_velocity_weakening_bit(string, wob=float(o["wob"]), band=o["band"], **extra)
        add_rock_contact(string, stiffness=o["rock_stiffness"], damping=o["rock_damping"],
                         preload=float(o["wob"]) / o["rock_stiffness"])
    else:
        if extra:
            raise ParameterError(f"drilling: {sorted(extra)} are velocity-weakening "
                                 f"coefficients; bit='rgd' takes the RGD parameters")
        add_rgd_bit(string, wob=float(o["wob"]), band=o["band"])
    model.add(string, name="string")
    # The equilibrium check before anything is simulated (note D2).
    model.buckling = check_buckling(string.energy, loads, stabilisers=depths[1:1 + len(
        o["stabilisers"])])
    omega = o["omega"] if o["omega"] is not None else o["rpm"] * 2 * math.pi / 60
    controller = o["controller"]
    if isinstance(controller, str):
        overrides = {}
        if controller in ("pi", "softtorque") and o["K_factor"] != 1.0:
            from components.controllers import characteristic_impedance
            overrides["K"] = 10.0 * characteristic_impedance(layout) * o["K_factor"]
        controller = tune(controller, layout, I_td=o["I_td"], **overrides)
    drive = ControlledTopDrive("drive", controller, setpoint=float(omega), I_td=o["I_td"])
    model.add(drive, name="drive")
    model.connect("drive.shaft", "string.theta")
    # Outputs: the bit centre line's lateral position.
    rename = {s: sympy.Symbol("q_string." + s.name[2:]) for s in string.field.q}
    X, Y, U = (e.xreplace(rename) for e in string.position(layout.L))
    model.output("bit_x", X)
    model.output("bit_y", Y)
    model.output("bit_axial", U)
    model.string, model.drive, model.layout, model.loads = string, drive, layout, loads
    model.options = o
    return model


class DrillingCase:
    """What post-processing needs from the built graph (stored with the
    equations in the cache): options, layout, loads, the bit law's numbers,
    the drive's gains and the string's energy for the static checks."""

    def __init__(self, graph, options):
        self.options = dict(options)
        self.layout = graph.layout
        self.loads = graph.loads
        self._energy = Deferred(graph.string.energy)     # SymPy inside: loaded when used
        self.drive_gains = dict(graph.drive.gains)
        self.rgd_depth = getattr(graph.string, "rgd_depth", None)
        self.rock_preload = getattr(graph.string, "rock_preload", None)
        self.stations = _stations(self.options, self.layout)
        self.buckling = dict(graph.buckling)

    #: Options that are parameters of the built model (the protocol of
    #: bondgraph.sweep: swept without a rebuild).
    tunable = property(lambda self: dict(TUNABLE))

    @property
    def energy(self):
        """The string's energy (:func:`components.drillstring.string_energy`)."""
        return self._energy.value

    def parameter_values(self, **overrides):
        """The model's parameters that the tunable options set (:func:`parameters`)."""
        return parameters(self, **overrides)

    def initial_state(self, numeric, params=None):
        """The drilling equilibrium for these parameter values (:func:`initial_state`)."""
        return initial_state(self, numeric.equations, numeric, params)


def load(backend="auto", use_cache=True, cache_root=None, jacobian="fd1", **options):
    """Build (or load from the cache) the drilling model of ``options``.

    Returns ``(case, equations, numeric model)`` like
    :func:`models.drillstring.load`; tunable options (:data:`TUNABLE`) do not
    enter the cache key: set them as parameters (:func:`parameters`).
    """
    from bondgraph.cached import cached_build
    from .drillstring import SOURCES, _key_options, _resolve_backend
    o = _options(options)
    structural = {k: v for k, v in o.items() if k not in TUNABLE and k != "t_end"}
    if not isinstance(structural["controller"], str):
        # A controller object: its class and gains identify the equations.
        structural["controller"] = repr(structural["controller"])
    backend = _resolve_backend(backend)
    got = cached_build(build, o, name=f"{__name__}.build", sources=SOURCES,
                       backend=backend, payload=lambda graph: DrillingCase(graph, o),
                       key_options=_key_options(structural), use_cache=use_cache,
                       cache_root=cache_root,
                       numeric_options=dict(jacobian=jacobian) if backend == "compiled"
                       else None)
    case = got.payload
    case.options = dict(o)
    if float(o["wob"]) != case.loads.wob:
        # The weight on bit is a parameter, not in the cache key: a model
        # built (or cached) at another WOB gets this one's equilibrium and the
        # refusals the build makes (above the buoyed weight, buckling; note D2).
        case.loads = loads_at(case, float(o["wob"]))
    load.last = dict(from_cache=got.from_cache, seconds=dict(got.seconds), total=got.total,
                     backend=got.backend, library_from_cache=got.library_from_cache)
    return case, got.equations, got.numeric


load.last = {}


def parameters(case, **options):
    """Parameter values of the tunable options (:data:`TUNABLE`): the set-point,
    the weight on bit and friction coefficients, from ``options`` over the
    case's own (a set-point given here, as ``rpm`` or ``omega``, wins over
    either of the case's)."""
    o = {**case.options, **options}
    if "rpm" in options and options.get("omega") is None:
        o["omega"] = None              # a speed asked for in rpm wins over the case's omega
    out = {}
    for name, (param, conv) in TUNABLE.items():
        if name in ("rpm", "omega"):
            continue
        if name in o and o[name] is not None:
            out[param] = conv(o[name])
    omega = o.get("omega")
    out["c_drive.setpoint"] = float(omega) if omega is not None else \
        float(o["rpm"]) * 2 * math.pi / 60
    return out


def loads_at(case, wob):
    """The axial loads of ``case``'s string at the weight on bit ``wob`` [N],
    refused as the build refuses them (note D2): ``wob`` above the string's
    buoyed weight (ParameterError) or above its critical bit loads
    (:class:`~components.drillstring.equilibrium.BucklingError`, checked against
    the critical loads the build found: no eigenproblem)."""
    from components.drillstring.equilibrium import axial_loads, refuse_buckled
    loads = axial_loads(case.layout, float(wob))
    refuse_buckled(loads, case.buckling, n_x=case.options["n_x"])
    return loads


def initial_state(case, eqs, num, params=None):
    """The drilling equilibrium at rest: the axial modal deflection under
    gravity, hook load and the bit's reaction (``dp/dt = 0`` for the axial
    coordinates, solved by Newton on the model's own rates), the rock's
    penetration for the velocity-weakening law, everything else at rest.

    A weight on bit (``params["W_ob"]``) the string cannot carry or that
    buckles it is refused by name (:func:`loads_at`): a parameter study that
    sets it per point records such points as failed instead of simulating a
    string that would have buckled."""
    names = eqs.state_names
    x0 = np.zeros(len(names))
    wob = (params or {}).get("W_ob", case.options["wob"])
    if float(wob) != case.loads.wob:
        loads_at(case, wob)
    if case.rock_preload is not None:
        x0[names.index("q_string.rock")] = wob / case.options["rock_stiffness"]
    qz = [i for i, n in enumerate(names) if n.startswith("q_string.ds.qz")]
    pz = [names.index("p" + names[i][1:]) for i in qz]
    p = num.parameter_vector(params)
    u = np.zeros(len(eqs.input_names))
    for _ in range(3):
        f0 = num.rhs(0.0, x0, u, p)[pz]
        J = np.empty((len(pz), len(qz)))
        for j, i in enumerate(qz):
            h = 1e-6
            x1 = x0.copy()
            x1[i] += h
            J[:, j] = (num.rhs(0.0, x1, u, p)[pz] - f0) / h
        x0[qz] -= np.linalg.solve(J, f0)
    return x0


# -- post-processing --------------------------------------------------------------------
def bit_speed_statistics(t, omega, band=1e-3, window=0.5):
    """Statistics of the bit speed over the last ``window`` of the run.

    ``stick_slip_severity = (max - min) / (2 mean)`` (>= 1: the bit stops),
    ``stick_time_fraction`` (the share of the window with |omega| below
    ``max(10 band, 0.01 rad/s)``), and the dominant period [s] of the speed
    (the peak of its spectrum, None if the speed is steady).
    """
    t, omega = np.asarray(t, dtype=float), np.asarray(omega, dtype=float)
    tail = t >= t[0] + (1 - window) * (t[-1] - t[0])
    w, tt = omega[tail], t[tail]
    mean = float(np.mean(w))
    sev = float((w.max() - w.min()) / (2 * mean)) if mean > 0 else math.inf
    stuck = float(np.mean(np.abs(w) <= max(10 * band, 1e-2)))
    period = None
    if w.size > 8 and np.ptp(w) > 1e-6 * max(1.0, abs(mean)):
        dt = float(np.mean(np.diff(tt)))
        spec = np.abs(np.fft.rfft(w - mean))
        freq = np.fft.rfftfreq(w.size, dt)
        k = int(np.argmax(spec[1:])) + 1
        period = float(1.0 / freq[k])
    return dict(mean=mean, min=float(w.min()), max=float(w.max()), stick_slip_severity=sev,
                stick_time_fraction=stuck, dominant_period=period)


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


def simulate_drilling(t_end=None, rtol=1e-6, atol=1e-8, backend="auto", points_per_s=50,
                      max_step=None, **options):
    """Load (cached) or build, find the equilibrium, simulate; ``(result, info)``."""
    from bondgraph.simulate import simulate
    t0 = time.perf_counter()
    case, eqs, num = load(backend=backend, **options)
    t_build = time.perf_counter() - t0
    o = case.options
    t_end = float(o["t_end"] if t_end is None else t_end)
    params = parameters(case)
    x0 = initial_state(case, eqs, num, params)
    t_eval = np.linspace(0.0, t_end, int(round(t_end * points_per_s)) + 1)
    kw = {} if max_step is None else {"max_step": max_step}
    t1 = time.perf_counter()
    result = simulate(num, (0.0, t_end), x0=x0, params=params, method="RK45", rtol=rtol,
                      atol=atol, t_eval=t_eval, **kw)
    t_run = time.perf_counter() - t1
    info = dict(case=case, equations=eqs, numeric=num, build_time=t_build, run_time=t_run,
                t_rt=t_run / t_end, t_end=t_end, params=params, x0=x0,
                backend=getattr(num, "backend", backend), load=dict(load.last))
    return result, info


def static_summary(case, num, x0, params):
    """Equilibrium, buckling check and natural frequencies (the part of the
    summary that needs no simulation)."""
    from components.drillstring.equilibrium import frequencies_by_direction
    o = case.options
    loads = case.loads
    buck = case.buckling
    M = _mass_at(case, num, x0, params)
    axial_k = o["rock_stiffness"] if o["bit"] == "velocity_weakening" else \
        RGD["blades"] * RGD["radius"] * RGD["zeta"] * RGD["epsilon"]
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


def run(out_dir="out/drilling", t_end=None, backend="auto", **options):
    """Simulate the drilling model, write ``summary.json`` and figures to ``out_dir``;
    return the summary."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bondgraph.results import atomic_write
    from .report import save_figure

    result, info = simulate_drilling(t_end=t_end, backend=backend, **options)
    case, num = info["case"], info["numeric"]
    o = case.options
    eq, freqs = static_summary(case, num, info["x0"], info["params"])
    t = result.t
    vals = result.evaluate(["f_string.bit_friction", "e_string.bit_friction", "bit_x",
                            "bit_y", "f_string.ds.theta"])
    omega_b, torque = vals["f_string.bit_friction"], vals["e_string.bit_friction"]
    if o["bit"] == "velocity_weakening":
        wob_t = result["e_string.rock"] + result["e_string.rock_damping"]
    else:
        wob_t = -result["e_string.bit_force"]
    stats = bit_speed_statistics(t, omega_b, band=o["band"])
    rate, radius = whirl(t, vals["bit_x"], vals["bit_y"])
    gains = dict(case.drive_gains)
    summary = dict(
        case="drilling",
        options={k: (list(v) if isinstance(v, tuple) else v) for k, v in o.items()
                 if not callable(v)},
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
        run=dict(t_end=info["t_end"], t_rt=info["t_rt"], run_time=info["run_time"],
                 build_time=info["build_time"], backend=info["backend"],
                 rhs_evaluations=int(result.nfev), states=len(result.state_names)),
        out_dir=out_dir,
    )
    os.makedirs(out_dir, exist_ok=True)
    with atomic_write(os.path.join(out_dir, "summary.json")) as fh:
        # Strict JSON: a severity of a bit that never turns is null, not Infinity.
        json.dump(_finite(summary), fh, indent=2, default=_json_default, allow_nan=False)
        fh.write("\n")

    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True, layout="constrained")
    axes[0].plot(t, vals["f_string.ds.theta"], label="top drive (z = 0)")
    axes[0].plot(t, omega_b, label="bit (z = L)")
    axes[0].set_ylabel("spin rate [rad/s]")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"Drilling: {o['bit'].replace('_', '-')} bit, "
                      f"{info['params']['c_drive.setpoint'] * 60 / (2 * math.pi):.0f} rpm, "
                      f"WOB {o['wob'] / 1e3:.0f} kN; severity {stats['stick_slip_severity']:.2f}")
    axes[1].plot(t, torque / 1e3)
    axes[1].set_ylabel("torque on bit [kN m]")
    axes[2].plot(t, wob_t / 1e3)
    axes[2].set_ylabel("weight on bit [kN]")
    # A WOB held to round-off (the axial modes at rest, a velocity-weakening bit)
    # would be drawn as 1e-8 kN of noise around an offset: show it on its scale.
    axes[2].ticklabel_format(axis="y", useOffset=False)
    lo, hi = float(np.min(wob_t)), float(np.max(wob_t))
    if hi - lo < 1e-3 * abs(o["wob"]):
        axes[2].set_ylim((o["wob"] * 0.9) / 1e3, (o["wob"] * 1.1) / 1e3)
    axes[2].set_xlabel("time t [s]")
    save_figure(fig, os.path.join(out_dir, "bit.png"))
    fig, ax = plt.subplots(figsize=(5, 5), layout="constrained")
    ax.plot(vals["bit_x"] * 1e3, vals["bit_y"] * 1e3, lw=0.8)
    c = case.stations[1][0] * 1e3
    ax.add_patch(plt.Circle((0, 0), c, fill=False, ls="--", color="gray"))
    ax.set_aspect("equal")
    ax.set_xlabel("x at the bit [mm]")
    ax.set_ylabel("y at the bit [mm]")
    ax.set_title("lateral orbit of the bit (dashed: clearance)")
    save_figure(fig, os.path.join(out_dir, "orbit.png"))
    return summary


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


def format_summary(s):
    eq, bs, f = s["equilibrium"], s["bit_speed"], s["frequencies"]
    lines = [
        f"Drilling ({s['options']['bit']} bit, {s['options']['rpm']:g} rpm, "
        f"WOB {eq['wob'] / 1e3:.1f} kN, sections {s['options']['sections']}):",
        f"  hook load {eq['hook_load'] / 1e3:.1f} kN of {eq['buoyed_weight'] / 1e3:.1f} kN "
        f"buoyed weight; neutral point at z = {eq['neutral_point']:.1f} m "
        f"({eq['neutral_section']})",
        f"  critical bit load {eq['critical_bit_load'] / 1e3:.1f} kN (stepped string, "
        f"supports at the bit and stabilisers)",
        "  natural frequencies [rad/s]: " + "; ".join(
            f"{k} {', '.join(f'{v:.3g}' for v in vals[:3]) or 'none'}"
            for k, vals in f.items()),
        f"  top drive: {s['controller']['name']} controller ("
        + ", ".join(f"{k} {v:.4g}" for k, v in s["controller"]["gains"].items()) + ")",
        f"  bit speed mean {bs['mean']:.3f} rad/s, min {bs['min']:.3f}, max {bs['max']:.3f}; "
        f"stick-slip severity {bs['stick_slip_severity']:.3f}, stuck "
        f"{100 * bs['stick_time_fraction']:.1f} % of the time"
        + (f", period {bs['dominant_period']:.2f} s" if bs["dominant_period"] else ""),
        f"  whirl rate of the bit: "
        + ("none (no lateral motion)" if s["whirl_rate"] is None
           else f"{s['whirl_rate']:.3f} rad/s (orbit radius {s['whirl']['orbit_radius']:.2e} m)"),
        f"  {s['run']['states']} states, t_rt = {s['run']['t_rt']:.3g} "
        f"({s['run']['backend']}), build {s['run']['build_time']:.2f} s",
        f"  summary.json and figures in {s['out_dir']}/"]
    return "\n".join(lines)


def main(argv=None):
    import argparse
    parser = argparse.ArgumentParser(prog="python -m models.drilling", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="out/drilling", help="output folder")
    parser.add_argument("--t-end", type=float, default=None, help="simulated time [s]")
    parser.add_argument("--rpm", type=float, default=DEFAULTS["rpm"],
                        help="top-drive set-point [rev/min]")
    parser.add_argument("--bit", default=DEFAULTS["bit"], choices=list(BIT_LAWS),
                        help="bit-rock law")
    args = parser.parse_args(argv)
    s = run(args.out, t_end=args.t_end, rpm=args.rpm, bit=args.bit)
    sys.stdout.write(format_summary(s) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
