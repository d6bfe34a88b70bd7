"""What the names of the drill-string models mean, with their units
(:mod:`bondgraph.metadata`): the cases declare these as ``VARIABLES``, so a
parameter study's plots read "top-drive set-point [rad/s]" rather than
``c_drive.setpoint`` and an FMU's variables carry units and descriptions.

The string's coordinates (paper eqs. 4-9, ``bondgraph_components.drillstring.modes``):
the mode shapes are dimensionless, so a lateral or axial modal coordinate is
a length [m] and a torsional one an angle [rad]; a generalised momentum is
then in N s or N m s, a generalised force in N or N m.

:data:`DRILLSTRING` covers Case 1 to 3 (the paper's top drive and string);
:data:`DRILLING` adds the drilling case's bit, rock, wall friction, PID
drive and its options (``rpm``, ``wob``, ...), whose units are those of its
``summary.json``.
"""

from __future__ import annotations

__all__ = ["DRILLSTRING", "DRILLING"]

#: Case 1 to 3: the top drive (paper eq. 38) and the string.
DRILLSTRING = {
    "c_drive.setpoint": ("top-drive set-point", "rad/s"),
    "R_drive.proportional": ("top-drive proportional gain K", "N m s/rad"),
    "C_drive.integral": ("top-drive integral compliance 1/K_i", "rad/(N m)"),
    "I_drive.derivative": ("top-drive derivative gain K t_d", "kg m^2"),
    "I_drive.inertia": ("top-drive inertia I_td", "kg m^2"),
    "R_drive.damping": ("top-drive damping R_d", "N m s/rad"),
    "n_drive.gear": ("gear ratio 1/k_g", "-"),
    "q_drive.integral": ("integral of the top-drive speed error", "rad"),
    "R_string.bottom_damping": ("bottom damping R_f", "N m s/rad"),
    "C_string.support_k?": ("top-support compliance ({name})", "m/N"),
    "R_string.support_c?": ("top-support damping ({name})", "N s/m"),
    "q_string.support_k?": ("top-support spring deflection ({name})", "m"),
    "e_string.hook": ("hook load", "N"),
    "R_string.zeta_qpsi*": ("torsional modal damping ({name})", "N m s/rad"),
    "R_string.zeta_q[xyz]*": ("modal damping ({name})", "N s/m"),
    "q_string.ds.x": ("lateral position x of the top", "m"),
    "q_string.ds.y": ("lateral position y of the top", "m"),
    "q_string.ds.z": ("axial position z of the top", "m"),
    "q_string.ds.theta": ("rotation angle of the top", "rad"),
    "q_string.ds.qx*": ("lateral modal coordinate {name} (x)", "m"),
    "q_string.ds.qy*": ("lateral modal coordinate {name} (y)", "m"),
    "q_string.ds.qz*": ("axial modal coordinate {name}", "m"),
    "q_string.ds.qpsi*": ("torsional modal coordinate {name} (its twist at the bit)",
                            "rad"),
    "p_string.ds.theta": ("angular momentum of the string", "N m s"),
    "p_string.ds.qpsi*": ("torsional modal momentum of {name}", "N m s"),
    "p_string.ds.*": ("generalised momentum of {name}", "N s"),
    "f_string.ds.theta": ("rotary speed of the top", "rad/s"),
    "f_string.ds.qpsi*": ("torsional modal velocity of {name}", "rad/s"),
    "f_string.ds.*": ("generalised velocity of {name}", "m/s"),
    "e_string.ds.theta": ("torque on the string's rotation", "N m"),
    "e_string.ds.qpsi*": ("torsional modal torque on {name}", "N m"),
    "e_string.ds.*": ("generalised force on {name}", "N"),
    "H": ("stored energy", "J"),
}

#: The drilling case: :data:`DRILLSTRING` and its own parameters and options.
DRILLING = {
    **DRILLSTRING,
    "Kp_drive.pid": ("top-drive proportional gain", "N m s/rad"),
    "Ki_drive.pid": ("top-drive integral gain", "N m/rad"),
    "W_ob": ("weight on bit", "N"),
    "mu_wall": ("wall friction coefficient", "-"),
    "veps_wall": ("wall friction regularisation speed", "m/s"),
    "mu_s_bit": ("static bit friction coefficient", "-"),
    "mu_c_bit": ("Coulomb bit friction coefficient", "-"),
    "gamma_bit": ("bit velocity-weakening rate", "-"),
    "vf_bit": ("bit velocity-weakening speed", "rad/s"),
    "r_bit": ("bit radius", "m"),
    "a_bit": ("bit radius", "m"),
    "eps_bit": ("intrinsic specific energy of the rock", "Pa"),
    "sigma_bit": ("contact strength of the rock", "Pa"),
    "l_bit": ("wear-flat length", "m"),
    "D_string.bit_friction": ("stick band of the bit", "rad/s"),
    "rock_k": ("rock stiffness under the bit", "N/m"),
    "rock_c": ("rock damping under the bit", "N s/m"),
    "q_string.rock": ("rock compression under the bit", "m"),
    "bit_x": ("lateral position x of the bit", "m"),
    "bit_y": ("lateral position y of the bit", "m"),
    "bit_axial": ("axial displacement of the bit", "m"),
    "bit_angle": ("rotation angle of the bit", "rad"),
    "e_string.bit_friction": ("torque on bit", "N m"),
    "f_string.bit_friction": ("bit rotary speed", "rad/s"),
    "e_drive.motor": ("top-drive motor torque", "N m"),
    # Options (``--set``, sweeps of tuned options): the units of summary.json.
    "rpm": ("top-drive set-point", "rpm"),
    "omega": ("top-drive set-point", "rad/s"),
    "wob": ("weight on bit", "N"),
    "contact_friction": ("wall friction coefficient", "-"),
    "mu_static": ("static bit friction coefficient", "-"),
    "mu_coulomb": ("Coulomb bit friction coefficient", "-"),
    "gamma": ("bit velocity-weakening rate", "-"),
    "mud_density": ("mud density", "kg/m^3"),
    "hole_diameter": ("hole diameter", "m"),
    "bit_diameter": ("bit diameter", "m"),
    "stick_slip_severity": ("stick-slip severity (max - min)/(2 mean)", "-"),
    "stick_time_fraction": ("fraction of the time stuck", "-"),
}
