"""The drilling case as post-processing sees it (stored with the cached
equations), its cached load, the tunable parameters and the equilibrium at rest."""

from __future__ import annotations


import numpy as np

from bondgraph.cache.build import Deferred

from .assembly import build
from .options import TUNABLE, _options, _stations, rpm_to_rad_s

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
    for name, (param, conv) in TUNABLE.items():
        if name in ("rpm", "omega"):
            continue
        if name in o and o[name] is not None:
            out[param] = conv(o[name])
    omega = o.get("omega")
    out["c_drive.setpoint"] = float(omega) if omega is not None else \
        rpm_to_rad_s(o["rpm"])
    return out


def loads_at(case, wob):
    """The axial loads of ``case``'s string at the weight on bit ``wob`` [N],
    refused as the build refuses them (note D2): ``wob`` above the string's
    buoyed weight (ParameterError) or above its critical bit loads
    (:class:`~bondgraph_components.drillstring.equilibrium.BucklingError`, checked against
    the critical loads the build found: no eigenproblem)."""
    from bondgraph_components.drillstring.equilibrium import axial_loads, refuse_buckled
    loads = axial_loads(case.layout, float(wob),
                        along_hole=getattr(case.loads, "along_hole", None))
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


