"""The assembled drill-string model of the paper's case studies.

One factory, :func:`build`, used by the three cases, the examples, the tests
and the benchmarks::

    top drive (PID) ──⇀ string.theta
    string: IC-field + top support (x, y, z) + modal damping + bottom damping
            + Hertzian wall contact at 8 points

and :func:`simulate_case`, which builds, derives, makes the numeric model and
integrates from rest (PHYSICS item 13).
"""

import time

import numpy as np

from bondgraph import BondGraph, derive_equations
from bondgraph.exceptions import ParameterError
from components.damping import add_bottom_damping, add_modal_damping
from components.drillstring import DrillString, PipeSection
from components.top_drive import TopDrive, characteristic_impedance
from components.top_support import add_top_support
from components.wall_contact import add_wall_contact

__all__ = ["build", "section_for", "derive", "simulate_case", "DEFAULTS"]

#: Options of :func:`build` and their defaults (the paper's Case 1 set-up).
DEFAULTS = dict(
    n_x=4, n_y=4, n_z=4, n_r=2, cross_section="ring", rotation="exact", parameters="geometry",
    gravity=True, contact=True, contact_shape="axis", damping=True, bottom_damping=65.0,
    setpoint=5.0, K_factor=1.0, I_td=90.0, coupling=None, quad_nodes=None, drive=True,
    support=True,
)


def section_for(cross_section="ring", parameters="geometry"):
    """The pipe section: wall from the diameters (``"geometry"``, default) or the
    printed Table 1 wall (``"paper_table1"``, PHYSICS item 3)."""
    if parameters == "geometry":
        return PipeSection(cross_section=cross_section)
    if parameters == "paper_table1":
        return PipeSection.paper_table1(cross_section=cross_section)
    raise ParameterError(f"parameters={parameters!r}; expected 'geometry' or 'paper_table1'")


def build(**options):
    """Assemble the drill-string model.

    Options (see :data:`DEFAULTS`): mode counts ``n_x, n_y, n_z, n_r``;
    ``cross_section`` ("ring", "paper" or an eccentricity in m); ``rotation``
    ("exact", "taylor"); ``parameters`` ("geometry", "paper_table1");
    ``gravity``, ``contact``, ``damping`` (bool); ``contact_shape`` ("axis",
    "radial"); ``bottom_damping`` R_f [N·m·s/rad] (0 for none); ``setpoint``
    [rad/s] (number, expression of t, or function of t); ``K_factor`` (scales
    the proportional gain K = 10 ζ_d); ``I_td`` [kg·m²]; ``coupling`` (None:
    rigid; else a stiffness [N·m/rad]); ``quad_nodes``; ``drive`` and
    ``support`` (bool) leave out the top drive or the top support, for studies
    of the free string.
    """
    unknown = set(options) - set(DEFAULTS)
    if unknown:
        raise ParameterError(f"unknown model option(s) {sorted(unknown)}; expected some of "
                             f"{sorted(DEFAULTS)}")
    o = {**DEFAULTS, **options}
    section = section_for(o["cross_section"], o["parameters"])
    model = BondGraph("drillstring")
    string = DrillString("string", section, n_x=o["n_x"], n_y=o["n_y"], n_z=o["n_z"],
                         n_r=o["n_r"], rotation=o["rotation"], quad_nodes=o["quad_nodes"],
                         gravity=o["gravity"])
    if o["support"]:
        add_top_support(string, hook_load=o["gravity"])
    if o["damping"]:
        add_modal_damping(string)
    if o["bottom_damping"]:
        add_bottom_damping(string, o["bottom_damping"])
    if o["contact"]:
        add_wall_contact(string, shape=o["contact_shape"])
    model.add(string, name="string")
    model.string, model.drive = string, None
    if o["drive"]:
        K = 10.0 * characteristic_impedance(section) * o["K_factor"]
        model.drive = TopDrive("drive", setpoint=o["setpoint"], K=K, I_td=o["I_td"],
                               coupling=o["coupling"])
        model.add(model.drive, name="drive")
        model.connect("drive.shaft", "string.theta")
    return model


def derive(model):
    """State equations of a built model, with the time it took."""
    t0 = time.perf_counter()
    eqs = derive_equations(model)
    return eqs, time.perf_counter() - t0


def simulate_case(t_end=20.0, method="RK45", rtol=1e-6, atol=1e-8, t_eval=None,
                  backend="numpy", params=None, **options):
    """Build, derive and simulate from rest; returns ``(result, info)``.

    ``info`` holds the model, equations, build and run wall times and the
    real-time ratio ``t_rt = wall time / simulated time`` (PHYSICS item 14).
    """
    from bondgraph.numeric import numeric_model
    from bondgraph.simulate import simulate
    t0 = time.perf_counter()
    model = build(**options)
    eqs = derive_equations(model)
    num = numeric_model(eqs, backend=backend)
    t_build = time.perf_counter() - t0
    if t_eval is None:
        t_eval = np.linspace(0.0, t_end, int(round(t_end * 50)) + 1)
    t1 = time.perf_counter()
    inputs = model.drive.inputs() if model.drive is not None else {}
    result = simulate(num, (0.0, t_end), inputs=inputs, params=params,
                      method=method, rtol=rtol, atol=atol, t_eval=t_eval)
    t_run = time.perf_counter() - t1
    info = dict(model=model, equations=eqs, numeric=num, build_time=t_build, run_time=t_run,
                t_rt=t_run / t_end, t_end=t_end, options={**DEFAULTS, **options})
    return result, info
