"""The drilling case's options: section presets and their sources, defaults,
the options that are parameters of the built model, and their checks; the
string layout and contact stations an option set describes."""

from __future__ import annotations



from bondgraph.exceptions import ParameterError
from bondgraph_components.bit_laws import BIT_LAWS, RGD, VELOCITY_WEAKENING
from bondgraph_components.drillstring.layout import Mud, StringLayout
from bondgraph_components.drillstring.section import PipeSection
from bondgraph_components.units import rpm_to_rad_s
from bondgraph.checks import is_finite_number, is_integer, is_number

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
    "hole": "12 1/4 in (0.31115 m) hole, drilled by a 12 1/4 in bit (bit_diameter None: the "
            "hole's diameter)",
    "contact": "wall contact k_c = 5e11 N/m^1.5, steel on rock (wall_contact.STEEL_ON_ROCK: "
               "Hertz line contact, Johnson 1985, on 40 GPa rock over 0.4 m; docs/physics.md "
               "note D6)",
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
    sections="vertical", mud_density=1200.0, hole_diameter=12.25 * IN, bit_diameter=None,
    contact_friction=0.3, contact_regularisation=0.01, contact_stiffness=5e11,
    stabilisers=(18.0, 36.0), stabiliser_clearance=IN / 16, pipe_stations=None,
    bha_mass=500.0, bha_inertia=6.0, imbalance=0.0,
    torsional_fluid_damping=0.0, lateral_fluid_damping=0.0,
    damping_ratios=(0.01, 0.01, 0.1, (0.1, 0.2)),
    n_x=4, n_y=4, n_z=4, n_r=2, shapes="layout", lateral_supports="stabilisers",
    basis_wob=None, I_td=90.0, K_factor=1.0, controller="pi",
    rock_stiffness=1e8, rock_damping=1e6, band=1e-3, t_end=60.0, schedule=None,
)

#: Where the string is held laterally (note D2): the bit and the stabilisers,
#: the bit alone, or nowhere (a laterally free bit, as the paper's clamped-free
#: shapes).
LATERAL_SUPPORTS = ("stabilisers", "bit", "none")

#: Options that are parameters of the built model: option -> (parameter, conversion).
TUNABLE = {
    "rpm": ("c_drive.setpoint", rpm_to_rad_s),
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
    _convert(o)
    if o["bit"] not in BIT_LAWS:
        raise ParameterError(f"drilling: bit={o['bit']!r}; expected one of {list(BIT_LAWS)}")
    for name in ("rpm", "wob", "mud_density", "contact_friction", "bha_mass", "bha_inertia",
                 "imbalance", "torsional_fluid_damping", "lateral_fluid_damping"):
        v = o[name]
        if not is_finite_number(v) \
                or v < 0:
            raise ParameterError(f"drilling: {name}={v!r}; expected a number >= 0")
    for name in ("hole_diameter",) + (("bit_diameter",) if o["bit_diameter"] is not None
                                      else ()):
        v = o[name]
        if not is_finite_number(v) or v <= 0:
            raise ParameterError(f"drilling: {name}={v!r}; expected a diameter > 0 in m")
    if o["bit_diameter"] is not None and o["bit_diameter"] > o["hole_diameter"]:
        # The bit cuts the hole: a hole narrower than its bit does not exist.
        raise ParameterError(f"drilling: bit_diameter={o['bit_diameter']!r} m is larger than "
                             f"hole_diameter={o['hole_diameter']!r} m; expected a bit no "
                             f"larger than the hole it drills")
    if o["lateral_supports"] not in LATERAL_SUPPORTS:
        raise ParameterError(f"drilling: lateral_supports={o['lateral_supports']!r}; expected "
                             f"one of {LATERAL_SUPPORTS}")
    if o["shapes"] not in ("layout", "clamped-free"):
        raise ParameterError(f"drilling: shapes={o['shapes']!r}; expected 'layout' or "
                             f"'clamped-free'")
    if o["shapes"] == "clamped-free" and o["lateral_supports"] != "none":
        raise ParameterError(f"drilling: shapes='clamped-free' with lateral_supports="
                             f"{o['lateral_supports']!r}; the clamped-free shapes leave the bit "
                             f"free: expected lateral_supports='none'")
    if o["basis_wob"] is None:
        # The lateral shapes (and the lateral modal damping) belong to the
        # static tension at this weight on bit: part of the cache key.
        o["basis_wob"] = o["wob"]
    v = o["basis_wob"]
    if not is_finite_number(v) or v < 0:
        raise ParameterError(f"drilling: basis_wob={v!r}; expected a weight on bit >= 0 in N")
    o["basis_wob"] = float(v)
    if o["omega"] is not None:
        if not is_number(o["omega"]) \
                or o["omega"] < 0:
            raise ParameterError(f"drilling: omega={o['omega']!r}; expected a speed >= 0 "
                                 f"in rad/s")
    check_run(o["t_end"])
    return o


#: Most output points of one drilling run (t_end * points_per_s + 1): a
#: million rows of the ~40 states and the summary's outputs are ~1 GB.
MAX_OUTPUT_POINTS = 1_000_000


def check_run(t_end, points_per_s=50, rtol=1e-6, atol=1e-8):
    """Refuse, by name, run settings that would fail only after the build: a
    ``t_end`` that is not a finite time > 0 or whose output would not fit
    (:data:`MAX_OUTPUT_POINTS`), ``points_per_s``, and the solver tolerances
    (:func:`bondgraph.numeric.options.validate_tol`, as ``simulate`` checks
    them; an ``atol`` per state is checked for its length there).

    Parameters
    ----------
    t_end : float
        Simulated time [s].
    points_per_s : float
        Output points per simulated second.
    rtol, atol : float
        Relative and absolute tolerances.

    Returns
    -------
    int
        The number of output points.
    """
    import numpy as np

    from bondgraph.numeric.options import validate_tol
    for name, v in (("t_end", t_end), ("points_per_s", points_per_s)):
        if not is_finite_number(v) or v <= 0:
            raise ParameterError(f"drilling: {name}={v!r}; expected a finite number > 0"
                                 f"{' [s]' if name == 't_end' else ' [1/s]'}")
    points = float(t_end) * float(points_per_s) + 1
    if points > MAX_OUTPUT_POINTS:
        raise ParameterError(f"drilling: t_end={t_end!r} s at points_per_s={points_per_s!r} "
                             f"asks for {points:.3g} output points; at most "
                             f"{MAX_OUTPUT_POINTS} (t_end <= "
                             f"{(MAX_OUTPUT_POINTS - 1) / float(points_per_s):g} s at this "
                             f"rate): shorten t_end or lower points_per_s")
    validate_tol(rtol, atol, int(np.size(atol)) if np.ndim(atol) == 1 else 1)
    return int(round(points))


#: Options that are numbers > 0, and numbers >= 0 (besides those ``_options``
#: checks with their own messages). The rock's preload is wob / rock_stiffness;
#: the damping and the band only scale terms, but a NaN in them would reach the
#: solver as a "mass matrix" failure.
_POSITIVE = ("contact_regularisation", "contact_stiffness", "I_td", "K_factor",
             "rock_stiffness", "band", "t_end")
_NON_NEGATIVE = ("stabiliser_clearance", "rock_damping", "mu_static", "mu_coulomb", "gamma")
#: Mode counts (whole numbers >= 0).
_COUNTS = ("n_x", "n_y", "n_z", "n_r")
_RATIO_GROUPS = ("x", "y", "z", "psi")


def _convert(o):
    """Bring the options to the types the build reads, in place, from what a
    caller or the command line gives (lists for tuples, a number for a list of
    one, JSON's lists for sections): one canonical form, so that the cache key
    of a setting does not depend on how it was spelt. Refuses by name what
    has no such form."""
    for name in _POSITIVE + _NON_NEGATIVE:
        if name not in o:
            continue
        v = o[name]
        if not is_finite_number(v) or v < 0 or (name in _POSITIVE and v == 0):
            raise ParameterError(f"drilling: {name}={v!r}; expected a finite number "
                                 f"{'> 0' if name in _POSITIVE else '>= 0'}")
    for name in _COUNTS:
        v = o[name]
        if isinstance(v, float) and v.is_integer():
            v = o[name] = int(v)
        if not is_integer(v) or v < 0:
            raise ParameterError(f"drilling: {name}={v!r}; expected a whole number of "
                                 f"modes >= 0")
        o[name] = int(v)
    o["stabilisers"] = _lengths("stabilisers", o["stabilisers"], "heights [m] above the bit")
    if o["pipe_stations"] is not None:
        o["pipe_stations"] = _lengths("pipe_stations", o["pipe_stations"], "depths z [m]")
    o["damping_ratios"] = _damping_ratios(o["damping_ratios"])
    if o["lateral_supports"] is None:
        o["lateral_supports"] = "none"     # the command line reads "none" as None
    c = o["controller"]
    if c is None or isinstance(c, (bool, int, float, list, tuple, dict)):
        raise ParameterError(f"drilling: controller={c!r}; expected a controller's name "
                             f"('pi', 'softtorque', 'impedance') or a controller object")
    o["sections"] = _sections_spec(o["sections"])
    from .schedule import check_schedule
    o["schedule"] = check_schedule(o["schedule"])


def _lengths(name, value, what):
    """A tuple of floats from a list, a tuple, one number or None (none)."""
    if value is None:
        return ()
    items = (value,) if is_number(value) else value
    if isinstance(items, (str, dict)) or not hasattr(items, "__iter__"):
        raise ParameterError(f"drilling: {name}={value!r}; expected a list of {what}, "
                             f"e.g. {name}=18,36")
    out = tuple(items)
    for v in out:
        if not is_finite_number(v):
            raise ParameterError(f"drilling: {name}={value!r}: item {v!r} is not a number; "
                                 f"expected a list of {what}")
    return tuple(float(v) for v in out)


def _ratio(value, label, given):
    if is_number(value):
        items, one = (value,), True
    elif isinstance(value, (list, tuple)) and value:
        items, one = tuple(value), False
    else:
        items, one = (value,), True
    for v in items:
        if not is_finite_number(v) or v < 0:
            raise ParameterError(f"drilling: damping_ratios={given!r}: {label} ratio {v!r}; "
                                 f"expected a number >= 0 or a list of them (one a mode)")
    return float(items[0]) if one else tuple(float(v) for v in items)


def _damping_ratios(value):
    """``(x, y, z, psi)`` modal damping ratios, each a ratio or one a mode,
    from one ratio for all, four, or a dict of the groups given (the others
    keep their defaults)."""
    default = dict(zip(_RATIO_GROUPS, DEFAULTS["damping_ratios"]))
    if is_number(value):
        groups = dict.fromkeys(_RATIO_GROUPS, value)
    elif isinstance(value, dict):
        unknown = set(value) - set(_RATIO_GROUPS)
        if unknown:
            raise ParameterError(f"drilling: damping_ratios={value!r}: unknown groups "
                                 f"{sorted(unknown)}; expected keys of {list(_RATIO_GROUPS)}")
        groups = {**default, **value}
    elif isinstance(value, (list, tuple)) and len(value) == 4:
        groups = dict(zip(_RATIO_GROUPS, value))
    else:
        raise ParameterError(f"drilling: damping_ratios={value!r}; expected one ratio for "
                             f"all modes, four (x, y, z, psi; each a ratio or a list, one a "
                             f"mode) or a dict of the groups x, y, z, psi")
    return tuple(_ratio(groups[g], g, value) for g in _RATIO_GROUPS)


def _sections_spec(spec):
    """A preset name, or a tuple of sections (tuples or dicts, as given): one
    flat ``name, length, OD, ID`` list is one section."""
    if isinstance(spec, str):
        return spec
    if isinstance(spec, dict) or not hasattr(spec, "__iter__"):
        raise ParameterError(f"drilling: sections={spec!r}; expected a preset name "
                             f"{sorted(SECTIONS)} or a list of (name, length, OD, ID)")
    spec = tuple(spec)
    if len(spec) == 4 and isinstance(spec[0], str) and all(is_number(v) for v in spec[1:]):
        spec = (spec,)
    return tuple(tuple(e) if isinstance(e, list) else e for e in spec)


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
        if not is_finite_number(v) \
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


def bit_radius(o: dict) -> float:
    """The bit's radius [m] of the options ``o``: half ``bit_diameter``, or of
    the hole's diameter when no bit diameter is given (the bit drills the hole).

    Parameters
    ----------
    o : dict
        Drilling options (:data:`DEFAULTS` with the user's).
    """
    d = o.get("bit_diameter")
    return float(o["hole_diameter"] if d is None else d) / 2
def axial_bit_stiffness(o) -> float:
    """The axial stiffness [N/m] under the bit of the options ``o``: the rock
    spring of the velocity-weakening bit, ``n a zeta eps`` of the cutting law
    (the weight on bit per unit bit displacement at a fixed history)."""
    if o["bit"] == "velocity_weakening":
        return float(o["rock_stiffness"])
    return float(RGD["blades"] * bit_radius(o) * RGD["zeta"] * RGD["epsilon"])


def lateral_supports(o, layout) -> tuple:
    """Depths [m] where the options ``o`` hold the string laterally (note D2)."""
    kind = o["lateral_supports"]
    if kind == "none":
        return ()
    depths = _stations(o, layout)[0]
    return tuple(depths[:1 + len(o["stabilisers"])] if kind == "stabilisers" else depths[:1])


def _stations(o, layout):
    """Contact stations: the bit, the stabilisers and the pipe-body stations, as
    ``(depths, clearances, radii)``: the depth [m], the radial clearance [m] of
    the station's centre line and the radius [m] at which it touches the wall
    (the lever of the wall's friction torque and the radius it rolls on).

    A stabiliser's blades are ``stabiliser_clearance`` under the hole's radius
    ``r_h``: they touch at ``r_h - clearance``. The bit's gauge is held to the
    same clearance, or to ``r_h - r_bit`` for a bit smaller than the hole by
    more: it touches at ``r_h - clearance`` too (``r_bit`` for an under-size
    bit), so that rolling without slip whirls at the geometric rate
    ``-Omega r / (r_h - r)``. A pipe-body station touches with the section's
    OD."""
    L, dh = layout.L, o["hole_diameter"]
    r_h, r_b = dh / 2, bit_radius(o)
    bottom = layout.section_at(L)
    if 2 * r_b <= bottom.OD:
        given = o["bit_diameter"] if o.get("bit_diameter") is not None else dh
        raise ParameterError(f"drilling: bit_diameter={given!r} m is not larger than the OD "
                             f"{bottom.OD!r} m of the bottom section ('{bottom.name}'); "
                             f"expected a bit that drills a hole the string fits in")
    stab = float(o["stabiliser_clearance"])
    bit_clearance = max(stab, r_h - r_b)
    depths, clearances, radii = [L], [bit_clearance], [r_h - bit_clearance]
    for h in o["stabilisers"]:
        z = L - float(h)
        if not 0 < z < L:
            raise ParameterError(f"drilling: stabiliser {h!r} m above the bit is outside the "
                                 f"string (length {L:.1f} m); expected 0 < height < L")
        depths.append(z)
        clearances.append(stab)
        radii.append(r_h - stab)
    pipe = o["pipe_stations"]
    if pipe is None:                  # a third and two thirds down the string
        pipe = (round(L / 3, 1), round(2 * L / 3, 1))
    for z in pipe:
        if not 0 < float(z) < L:
            raise ParameterError(f"drilling: pipe station at z={z!r} m is outside the string;"
                                 f" expected 0 < z < L = {L:.1f} m")
        depths.append(float(z))
        od = layout.section_at(z).OD
        clearances.append((dh - od) / 2)
        radii.append(od / 2)
    return depths, clearances, radii
