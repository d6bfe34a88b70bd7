"""Drilling: a string on bottom (vertical, or along a deviated hole) with
bit–rock interaction, several sections, tension stiffening, drilling fluid and
wall friction.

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
``bit`` (``"velocity_weakening"`` or ``"rgd"``), ``hole_diameter`` and
``bit_diameter`` [m] (the bit's radius in both bit laws; default the hole's
diameter), ``sections`` (a preset name
or a list of sections: ``(name, length, OD, ID)`` in steel, or dicts with the
keys ``name, length, OD, ID`` and optionally ``rho, E, G``), ``mud_density`` [kg/m^3], ``contact_friction`` (-),
``lateral_supports`` (``"stabilisers"``: the bit and the stabilisers hold the
string laterally, the default; ``"bit"``; ``"none"``: a laterally free bit, whose
critical load is far lower), ``shapes`` (``"layout"``: the string's own modes,
note D3 of docs/physics.md; ``"clamped-free"`` with ``lateral_supports="none"``),
``basis_wob`` (the WOB [N] of the lateral shapes; default ``wob``),
``along_hole`` (None: a vertical well; or the path over measured depth, a dict
of arrays ``md``, ``inclination``, ``side_force``, ``friction`` and optionally
``hole_diameter``, e.g. ``from_torque_drag(...).as_option()``: gravity along the
path, the wall's support and its friction along the string, note W6),
``along_hole_cells`` (the friction cells, 40),
``schedule`` (an operating sequence: the set-point, weight on bit, hook load
or block speed against time and the bit's clearance off bottom at the start,
a dict or a :class:`Schedule`; None: the set-point and WOB constant, the bit
on bottom; :mod:`bondgraph_models.drilling.schedule`, note D8),
and the rest of :data:`DEFAULTS`. The set-point, weight on bit and the bit
and wall friction coefficients are parameters of the built model
(:data:`TUNABLE`): a parameter study changes them without a rebuild.

A well file (docs/wellfile.md; ``examples/wells/``) gives all of these at once:
``bondgraph run drilling --well well.yaml [--set NAME=VALUE ...]``, or
``run(out_dir, well="well.yaml", **overrides)`` from Python
(:func:`well_options` returns the options it gives);
``bondgraph torque-drag well.yaml`` computes the well's soft-string torque and
drag.

``run`` writes ``summary.json`` (static equilibrium, natural frequencies by
direction, bit-speed statistics with the stick-slip severity, the whirl
rate of the bit: zero while the bit is held laterally; the rate of
penetration and mechanical specific energy; the units of its numbers),
``timeseries.csv`` (bit and surface speed [rpm], torques [kN m], WOB and hook
load [kN], bit depth [m]) and figures of the speeds, torques and weight on
bit, and of the bit's lateral orbit when it moves laterally; with a schedule,
also the schedule itself, the response by phase (the tag, the bit's stall
and break-free, the off-bottom torque, the statistics over each phase's
settled half) and ``sequence.png``, the schedule above the response. On the command
line a list is ``a,b,c`` or a JSON value (``sections='[["pipe", 2400, 0.127,
0.1086]]'``).
"""

from .assembly import build
from .case import DrillingCase, initial_state, load, loads_at, parameters
from .options import DEFAULTS, IN, PRESET_SOURCES, SECTIONS, TUNABLE, layout_for
from .run import format_summary, main, run, simulate_drilling, static_summary
from .schedule import Schedule
from .statistics import bit_speed_statistics, breakaway_time, stick_slip_severity, whirl
from .well import well_options
from ..variables import DRILLING as VARIABLES

#: ``bondgraph run drilling`` takes a well file and the time series' format
#: (bondgraph.cases: RUN_ARGUMENTS).
RUN_ARGUMENTS = {"--well": dict(metavar="FILE", default=None,
                                help="a well file (YAML, docs/wellfile.md): its trajectory, hole, "
                                     "string, mud, bit law and operating point as the "
                                     "options; --set wins over the file"),
                 "--format": dict(dest="timeseries_format", choices=["csv", "parquet"],
                                  default=None,
                                  help="the time series as timeseries.csv (default) or "
                                       "timeseries.parquet (units in the column metadata; "
                                       "the 'parquet' extra: pip install -e \".[parquet]\")")}


def _add_torque_drag(subparsers, parents):
    from .torque_drag import add_parser
    return add_parser(subparsers, parents)


def _add_estimate(subparsers, parents):
    from . import estimate
    p = subparsers.add_parser("estimate", parents=parents, help=estimate.DESCRIPTION,
                              description=estimate.DESCRIPTION, epilog=estimate.EPILOG)
    estimate.add_arguments(p)
    p.set_defaults(func=estimate.command)
    return p


#: Commands of the drilling case (bondgraph.cases: COMMANDS): ``bondgraph
#: torque-drag WELL`` and ``bondgraph estimate FILE.csv``
#: (:mod:`bondgraph_models.drilling.estimate`).
COMMANDS = {"torque-drag": _add_torque_drag, "estimate": _add_estimate}

__all__ = ["build", "load", "run", "main", "DEFAULTS", "SECTIONS", "TUNABLE",
           "initial_state", "loads_at", "stick_slip_severity", "bit_speed_statistics",
           "layout_for", "parameters", "simulate_drilling", "static_summary", "whirl",
           "format_summary", "DrillingCase", "PRESET_SOURCES", "IN", "well_options",
           "RUN_ARGUMENTS", "COMMANDS", "Schedule", "breakaway_time", "VARIABLES"]
