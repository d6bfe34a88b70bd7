"""The drilling model's bond graph, assembled from the components the
options name (what assembles it, SymPy and the element library, is imported
inside: a warm load runs the cached model without it)."""

from __future__ import annotations


from bondgraph.exceptions import ParameterError

from .options import (_options, _stations, axial_bit_stiffness, bit_radius, lateral_supports,
                      layout_for, rpm_to_rad_s)
from .schedule import LINE_DAMPING, LINE_STIFFNESS, structure

#: The inputs of a scheduled model (note D8): the set-point [rad/s], the hook
#: force [N] (up) and the block's speed [m/s] (down); and the parameter of the
#: RGD law's rock surface before the start [m below the bit].
SETPOINT_INPUT, HOOK_INPUT, FEED_INPUT = "omega_sp", "hook_load", "block_speed"
RGD_SURFACE = "S0_bit"


def build(**options):
    """Assemble the drilling model; see :data:`DEFAULTS` for the options."""
    import sympy

    from bondgraph import BondGraph, Se
    from bondgraph.symbols import Input
    from bondgraph_components.bit_rock import add_rgd_bit, add_rock_contact, add_velocity_weakening_bit
    from bondgraph_components.controllers import CONTROLLERS, tune
    from bondgraph_components.damping import add_fluid_damping, add_modal_damping
    from bondgraph_components.drillstring import DrillString
    from bondgraph_components.drillstring.along_hole import as_along_hole
    from bondgraph_components.drillstring.equilibrium import axial_loads, check_buckling
    from bondgraph_components.hole_friction import add_hole_friction
    from bondgraph_components.top_drive import ControlledTopDrive
    from bondgraph_components.top_support import add_top_support
    from bondgraph_components.wall_contact import add_wall_contact
    o = _options(options)
    if isinstance(o["controller"], str) and o["controller"] not in CONTROLLERS:
        raise ParameterError(f"drilling: controller={o['controller']!r}; expected one of "
                             f"{list(CONTROLLERS)} or a controller object")
    layout = layout_for(o)
    # Along a deviated hole (note W6) z is the measured depth and the hook
    # carries the weight's component along the path less the weight on bit.
    along = as_along_hole(o["along_hole"])
    if along is not None:
        along.check_covers(layout.L)
    loads = axial_loads(layout, float(o["wob"]), along_hole=along)
    model = BondGraph("drilling")
    # The shapes are the layout's own modes at the static tension of basis_wob,
    # held laterally where the check holds it, axially with the hook's free top
    # and the rock under the bit (note D2, D3).
    supports = lateral_supports(o, layout)
    axial = dict(axial_top="free", bit_stiffness=axial_bit_stiffness(o)) \
        if o["shapes"] == "layout" else {}
    string = DrillString("string", layout, n_x=o["n_x"], n_y=o["n_y"], n_z=o["n_z"],
                         n_r=o["n_r"], foreshortening=True, shapes=o["shapes"],
                         lateral_supports=supports, bit_load=o["basis_wob"],
                         along_hole=along, **axial)
    # The top is held laterally; the hook carries the buoyed weight (along
    # the path) less the weight on bit (a perfect auto-driller holding the
    # hook load).
    add_top_support(string, hook_load=False, axes=("x", "y"))
    plan = structure(o["schedule"])
    feed = plan["feed"] if plan else None
    if feed is None:
        W_ob = sympy.Symbol("W_ob")
        hook = Se("hook", -(sympy.Float(string.axial_buoyed_weight) - W_ob))
        hook.defaults[W_ob] = float(o["wob"])
        string.add(hook)
        string.connect("hook", "j_z")
    elif feed == "force":
        # The scheduled hook load (or the buoyed weight less the scheduled WOB).
        string.add(Se("hook", -Input(HOOK_INPUT)))
        string.connect("hook", "j_z")
    else:
        _add_kinematic_feed(string)
    # The equilibrium check before anything is simulated (note D2), and before
    # the modal damping, whose ratios need a string that is stiff there.
    model.buckling = check_buckling(string.energy, loads)
    xi = o["damping_ratios"]
    add_modal_damping(string, dict(x=xi[0], y=xi[1], z=xi[2], psi=xi[3]))
    add_fluid_damping(string)
    depths, clearances, radii = _stations(o, layout)
    add_wall_contact(string, depths=depths, clearance=clearances, radius=radii, shape="radial",
                     stiffness=float(o["contact_stiffness"]),
                     friction=float(o["contact_friction"]),
                     regularisation=float(o["contact_regularisation"]))
    if along is not None:
        add_hole_friction(string, cells=o["along_hole_cells"],
                          regularisation=float(o["contact_regularisation"]))
    extra = {k: o[k] for k in ("mu_static", "mu_coulomb", "gamma") if k in o}
    if o["bit"] == "velocity_weakening" and plan is None:
        add_velocity_weakening_bit(string, wob=float(o["wob"]), radius=bit_radius(o),
                                   band=o["band"], **extra)
        add_rock_contact(string, stiffness=o["rock_stiffness"], damping=o["rock_damping"],
                         preload=float(o["wob"]) / o["rock_stiffness"])
    elif o["bit"] == "velocity_weakening":
        # A sequence lifts the bit off and puts it down: the rock never pulls,
        # and the cutters' load is the rock's reaction, not a fixed WOB.
        rock = add_rock_contact(string, stiffness=o["rock_stiffness"],
                                damping=o["rock_damping"],
                                preload=float(o["wob"]) / o["rock_stiffness"],
                                unilateral=True)
        add_velocity_weakening_bit(string, radius=bit_radius(o), band=o["band"],
                                   normal_force=rock["normal_force"], **extra)
    else:
        if extra:
            raise ParameterError(f"drilling: {sorted(extra)} are velocity-weakening "
                                 f"coefficients; bit='rgd' takes the RGD parameters")
        add_rgd_bit(string, wob=float(o["wob"]), radius=bit_radius(o), band=o["band"],
                    surface=RGD_SURFACE if plan is not None else None)
    model.add(string, name="string")
    omega = o["omega"] if o["omega"] is not None else rpm_to_rad_s(o["rpm"])
    controller = o["controller"]
    if isinstance(controller, str):
        overrides = {}
        if controller in ("pi", "softtorque") and o["K_factor"] != 1.0:
            from bondgraph_components.controllers import characteristic_impedance
            overrides["K"] = 10.0 * characteristic_impedance(layout) * o["K_factor"]
        controller = tune(controller, layout, I_td=o["I_td"], **overrides)
    setpoint = Input(SETPOINT_INPUT) if plan and plan["rpm"] else float(omega)
    drive = ControlledTopDrive("drive", controller, setpoint=setpoint, I_td=o["I_td"])
    model.add(drive, name="drive")
    model.connect("drive.shaft", "string.theta")
    # Outputs: the bit centre line's position and the bit's angle (theta + psi(L),
    # the angle a bit law's history runs along).
    rename = {s: sympy.Symbol("q_string." + s.name[2:]) for s in string.field.q}
    X, Y, U = (e.xreplace(rename) for e in string.position(layout.L))
    model.output("bit_x", X)
    model.output("bit_y", Y)
    model.output("bit_axial", U)
    model.output("bit_angle", (string.state("theta") + string.twist(layout.L)).xreplace(rename))
    model.string, model.drive, model.layout, model.loads = string, drive, layout, loads
    model.options = o
    return model




def _add_kinematic_feed(string):
    """The block moving down at the scheduled speed, holding the string's top
    through the drill line (a spring and a damper, :data:`LINE_STIFFNESS`)::

        Sf: block speed ──⇀ 0_feed ──⇀ j_z (the top's axial velocity)
                              └──⇀ 1_line {C: line_spring, R: line_damping}

    The line's flow is the block's speed less the top's; its force, negative
    (up), is the hook load. Its state is the line's stretch (negative: the
    line stretched by the hook load)."""
    from bondgraph import C, R, Sf, Zero, One
    from bondgraph.symbols import Input
    string.add(Sf("block", Input(FEED_INPUT)), Zero("feed"), One("line"),
               C("line_spring", 1.0 / LINE_STIFFNESS), R("line_damping", LINE_DAMPING))
    string.connect("block", "feed")
    string.connect("feed", "line")
    string.connect("feed", "j_z")
    string.connect("line", "line_spring")
    string.connect("line", "line_damping")
