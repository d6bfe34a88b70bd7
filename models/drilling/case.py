"""The drilling case as post-processing sees it (stored with the cached
equations), its cached load, the tunable parameters and the equilibrium at rest."""

from __future__ import annotations


import numpy as np

from bondgraph.cache.build import Deferred

from bondgraph.exceptions import ParameterError

from .assembly import FEED_INPUT, HOOK_INPUT, RGD_SURFACE, SETPOINT_INPUT, build
from .options import TUNABLE, _options, _stations, rpm_to_rad_s
from .schedule import LINE_STIFFNESS, structure, table_value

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

    @property
    def tunable(self):
        """Options that are parameters of the built model (the protocol of
        bondgraph.sweep: swept without a rebuild); a scheduled set-point or
        weight on bit is an input instead (:func:`schedule_inputs`)."""
        return {k: v for k, v in TUNABLE.items() if k not in _scheduled(self.options)}

    def inputs(self):
        """The inputs of a scheduled model as tables (:func:`schedule_inputs`;
        empty without a schedule): the protocol of bondgraph.sweep."""
        return schedule_inputs(self)

    @property
    def energy(self):
        """The string's energy (:func:`bondgraph_components.drillstring.string_energy`)."""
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
    :func:`bondgraph_models.drillstring.load`; tunable options (:data:`TUNABLE`) do not
    enter the cache key: set them as parameters (:func:`parameters`).
    """
    from bondgraph.cache.build import cached_build
    from ..drillstring import SOURCES, _key_options, _resolve_backend
    o = _options(options)
    structural = {k: v for k, v in o.items() if k not in TUNABLE and k != "t_end"}
    # A schedule's numbers are the inputs' tables: only which channels it has
    # shapes the equations.
    structural["schedule"] = structure(o["schedule"])
    if not isinstance(structural["controller"], str):
        # A controller object: its class and gains identify the equations.
        structural["controller"] = repr(structural["controller"])
    backend = _resolve_backend(backend)
    got = cached_build(build, o, name="bondgraph_models.drilling.build",
                       sources=SOURCES + ("bondgraph_models.drilling",),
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
    scheduled = _scheduled(o)
    for name, (param, conv) in TUNABLE.items():
        if name in ("rpm", "omega") or name in scheduled:
            continue
        if name in o and o[name] is not None:
            out[param] = conv(o[name])
    omega = o.get("omega")
    if "rpm" not in scheduled:
        out["c_drive.setpoint"] = float(omega) if omega is not None else \
            rpm_to_rad_s(o["rpm"])
    if o.get("schedule") is not None and o["bit"] == "rgd":
        out[RGD_SURFACE] = _rgd_surface(case, o)
    return out


def _scheduled(o):
    """The options a schedule's inputs replace: ``rpm`` and ``omega`` (a
    scheduled set-point), ``wob`` (a scheduled hook, or a velocity-weakening
    bit loaded by the rock's reaction)."""
    plan = structure(o.get("schedule"))
    if plan is None:
        return ()
    out = ("rpm", "omega") if plan["rpm"] else ()
    return out + (("wob",) if plan["feed"] is not None else ())


def start_wob(case, o=None):
    """The weight on bit [N] at t = 0 of ``case``'s options: 0 off bottom, the
    scheduled one (``wob``, or the buoyed weight less ``hook_load``) at t = 0,
    else the option ``wob``."""
    o = case.options if o is None else o
    s = o.get("schedule")
    if s is None:
        return float(o["wob"])
    if s["off_bottom"] > 0:
        return 0.0
    if "wob" in s:
        return float(s["wob"][0])
    if "hook_load" in s:
        return float(case.loads.buoyed_weight - s["hook_load"][0])
    return float(o["wob"])


def _rgd_surface(case, o):
    """The RGD law's rock surface before the start [m below the bit]: the
    depth of cut that carries the starting WOB (on bottom) or the clearance."""
    from bondgraph_components.bit_laws import RGD, rgd_equilibrium_depth
    from .options import bit_radius
    c = o["schedule"]["off_bottom"]
    if c > 0:
        return float(c)
    d0 = rgd_equilibrium_depth(max(start_wob(case, o), 0.0), bit_radius(o), RGD["epsilon"],
                               RGD["zeta"], RGD["sigma"], RGD["wear_flat"],
                               RGD["contact_depth"])
    return -d0 / RGD["blades"]


def schedule_inputs(case, o=None):
    """The inputs of ``case``'s scheduled model as tables ``(t_k, u_k)`` (for
    the C loop), from its options' schedule (empty without one): the set-point
    ``omega_sp`` [rad/s], the hook force ``hook_load`` [N] (from ``wob``: the
    buoyed weight less it; without either: the option ``wob``'s) and the
    block's speed ``block_speed`` [m/s].

    A weight on bit above the buoyed weight, or one that buckles the string,
    and a hook load above the buoyed weight (it would lift the string with
    nothing to stop it: the hook is a force) are refused by name.
    """
    import numpy as np
    o = case.options if o is None else o
    s = o.get("schedule")
    plan = structure(s)
    if plan is None:
        return {}
    t = np.asarray(s["t"], dtype=float)
    out = {}
    if plan["rpm"]:
        out[SETPOINT_INPUT] = (t, np.asarray(s["rpm"], dtype=float) * (2 * np.pi / 60))
    W = case.loads.buoyed_weight
    if plan["feed"] == "force":
        if "wob" in s:
            wob = np.asarray(s["wob"], dtype=float)
            k = int(np.argmax(wob))
            try:
                loads_at(case, float(wob[k]))
            except ParameterError as exc:
                raise type(exc)(f"drilling: schedule['wob'][{k}] = {float(wob[k])!r}: {exc}") \
                    from None
            out[HOOK_INPUT] = (t, W - wob)
        else:
            hook = np.asarray(s["hook_load"], dtype=float)
            k = int(np.argmax(hook))
            if hook[k] > W:
                raise ParameterError(
                    f"drilling: schedule['hook_load'][{k}] = {float(hook[k])!r} N is above the "
                    f"string's buoyed weight {W:.6g} N; expected 0 <= hook_load <= "
                    f"{W:.6g} N (the hook is a force: more would lift the string with "
                    f"nothing to stop it; pull out with 'rop')")
            k = int(np.argmin(hook))
            try:
                loads_at(case, float(W - hook[k]))
            except ParameterError as exc:
                raise type(exc)(f"drilling: schedule['hook_load'][{k}] = {float(hook[k])!r} N "
                                f"(WOB {W - hook[k]:.6g} N): {exc}") from None
            out[HOOK_INPUT] = (t, hook)
    elif plan["feed"] == "rop":
        out[FEED_INPUT] = (t, np.asarray(s["rop"], dtype=float))
    return out


def loads_at(case, wob):
    """The axial loads of ``case``'s string at the weight on bit ``wob`` [N],
    refused as the build refuses them (note D2): ``wob`` above the string's
    buoyed weight (ParameterError) or above its critical bit loads
    (:class:`~bondgraph_components.drillstring.equilibrium.BucklingError`, checked against
    the critical loads the build found: no eigenproblem)."""
    from bondgraph_components.drillstring.equilibrium import axial_loads, refuse_buckled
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
    o = case.options
    wob = (params or {}).get("W_ob", o["wob"])
    if float(wob) != case.loads.wob:
        loads_at(case, wob)
    tables = schedule_inputs(case)
    if tables:
        # The start of a sequence: its WOB at t = 0, none off bottom, where the
        # rock's penetration is the bit's height above the bottom, negative.
        wob = start_wob(case)
    if case.rock_preload is not None:
        c = o["schedule"]["off_bottom"] if o.get("schedule") else 0.0
        x0[names.index("q_string.rock")] = -c if c > 0 else wob / o["rock_stiffness"]
    if "q_string.line_spring" in names:
        # The drill line stretched by the hook load it carries.
        x0[names.index("q_string.line_spring")] = -(case.loads.buoyed_weight - wob) \
            / LINE_STIFFNESS
    qz = [i for i, n in enumerate(names) if n.startswith("q_string.ds.qz")]
    pz = [names.index("p" + names[i][1:]) for i in qz]
    p = num.parameter_vector(params)
    u = np.array([table_value(*tables[n], 0.0) if n in tables else 0.0
                  for n in eqs.input_names])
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


