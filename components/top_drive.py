"""Top drive: drive inertia, gear, drive damping and a PID speed controller
(paper eq. 38, physics note 11).

Eq. 38, ``I_td ω̇ = T_m − T_0/k_g − R_d ω``, with the pipe turning at
``θ̇ = ω/k_g`` (so that the pipe torque ``T_0`` reflects as ``T_0/k_g``), and the
PID torque on the *measured* drive speed::

    T_m = K (ω_sp − ω) + K_i ∫(ω_sp − ω) dt − K_d ω̇,     K_d = K t_d.

As a bond graph, the PI part is a spring (compliance 1/K_i) and a damper (K)
between a set-point flow source and the drive; the derivative acts on the
measured speed only, which is an inertia ``K_d`` on the drive's 1-junction, so
no ω̇ input is ever needed::

    Sf:ω_sp ──⇀ 0 ──⇀ 1_err {C: 1/K_i, R: K}
                │
                ⇀ 1_drive {I: I_td, I: K_d, R: R_d} ──⇀ TF: 1/k_g ──⇀ shaft

With the rigid coupling (default) the drive inertias and the pipe's θ are one
rigid body: the drive is in derivative causality and the core adds
``k_g² (I_td + K_d)`` to the string's θ entry of M(q). With ``coupling=k`` a
torsional spring of stiffness ``k`` [N·m/rad] joins them instead, and every
element keeps integral causality; as ``k`` grows it tends to the rigid model.

Defaults (paper, Table 1 pipe): ``K = 10 ζ_d`` with the characteristic
impedance ``ζ_d = I_p √(Gρ)`` [N·m·s/rad], ``K_i = 5 I_td``, ``t_d = 0.1 s``,
``I_td = 90 kg·m²``, ``k_g = 1`` (not given in the paper), and ``R_d = 0``
(not given in the paper; stated here as a default).
"""

from __future__ import annotations

import math

import sympy

from bondgraph import C, I, R, TF, BondGraph, One, Sf, Zero
from bondgraph.exceptions import ParameterError
from bondgraph.symbols import Input, t

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from bondgraph_components.drillstring import PipeSection

from .units import rad_s_to_rpm, rpm_to_rad_s
from bondgraph.checks import is_finite_number

__all__ = ["TopDrive", "ControlledTopDrive", "characteristic_impedance", "SETPOINT",
           "rpm_to_rad_s", "rad_s_to_rpm"]


def characteristic_impedance(section: PipeSection) -> float:
    """``ζ_d = I_p √(G ρ)`` [N·m·s/rad] of a pipe section (paper, after eq. 38); of
    the top section for a layout of several (the pipe the top drive sees).

    Parameters
    ----------
    section : PipeSection
        Gives ``I_p`` [m⁴], ``G`` [Pa] and ``ρ`` [kg/m³]; for a string layout of
        several sections, its top section is used.
    """
    section = getattr(section, "sections", (section,))[0]
    return section.I_p * math.sqrt(section.G * section.rho)


#: The set-point parameter of every top drive: ``c_setpoint`` in the drive's own
#: graph, ``c_<instance>.setpoint`` in a parent (``c_drive.setpoint``).
SETPOINT = "c_setpoint"


class TopDrive(BondGraph):
    """Top drive with PID speed control, exposing the port ``shaft``.

    Parameters
    ----------
    name : str
    setpoint : number, SymPy expression of ``t``, callable or None
        Drive speed set-point ω_sp [rad/s]: a constant (a step at t = 0; the
        parameter :data:`SETPOINT`, ``c_<instance>.setpoint`` in a parent graph,
        as for :class:`ControlledTopDrive`), an expression of time, or a Python
        function of time (then it becomes the input ``omega_sp``, supplied at
        simulation time; see :meth:`inputs`).
    K, K_i, t_d : float
        Proportional gain [N·m·s/rad], integral gain [N·m/rad], derivative time [s].
    I_td : float
        Drive inertia [kg·m²].
    k_g : float
        Gear ratio, drive speed / pipe speed.
    R_d : float
        Drive damping [N·m·s/rad].
    coupling : None or float
        None: rigid coupling; a stiffness [N·m/rad]: a torsional spring.
    """

    def __init__(self, name="drive", setpoint=5.0, K=2769.0, K_i=None, t_d=0.1, I_td=90.0,
                 k_g=1.0, R_d=0.0, coupling=None):
        super().__init__(name)
        for pname, value, positive in (("K", K, False), ("t_d", t_d, False),
                                       ("I_td", I_td, True), ("k_g", k_g, True),
                                       ("R_d", R_d, False)):
            _check_number(name, pname, value, positive)
        K_i = 5.0 * I_td if K_i is None else K_i
        _check_number(name, "K_i", K_i, True)
        self.setpoint_function = None
        value = self._setpoint(name, setpoint)
        self.gains = dict(K=float(K), K_i=float(K_i), K_d=float(K) * float(t_d), I_td=float(I_td),
                          k_g=float(k_g), R_d=float(R_d))
        source = Sf("setpoint", value)
        if value is self._parameter:
            source.defaults[value] = float(setpoint)
        self.add(source, Zero("pid"), One("err"), C("integral", 1.0 / K_i),
                 R("proportional", K), One("speed"), I("inertia", I_td), R("damping", R_d),
                 TF("gear", 1.0 / k_g))
        self.connect("setpoint", "pid")
        self.connect("pid", "err")
        self.connect("err", "integral")
        self.connect("err", "proportional")
        self.connect("pid", "speed")
        self.connect("speed", "inertia")
        self.connect("speed", "damping")
        if K * t_d > 0:
            self.add(I("derivative", K * t_d))
            self.connect("speed", "derivative")
        self.connect("speed", "gear.p1")
        _expose_shaft(self, name, coupling)

    def _setpoint(self, name, setpoint):
        if callable(setpoint) and not isinstance(setpoint, sympy.Basic):
            for probe in (0.0, 1.0, 10.0):
                try:
                    value = float(setpoint(probe))
                except Exception as exc:  # the user's function
                    raise ParameterError(
                        f"top drive '{name}': the set-point function failed at t = {probe}: "
                        f"{exc!r}; expected a function of time returning rad/s") from exc
                if not math.isfinite(value):
                    raise ParameterError(
                        f"top drive '{name}': the set-point function returned {value!r} at "
                        f"t = {probe}; expected a finite speed in rad/s")
            self.setpoint_function = setpoint
            return Input("omega_sp")
        if isinstance(setpoint, sympy.Basic):
            extra = setpoint.free_symbols - {t}
            if extra:
                raise ParameterError(
                    f"top drive '{name}': the set-point expression has symbols "
                    f"{sorted(map(str, extra))}; expected an expression of t only")
            return setpoint
        _check_number(name, "setpoint", setpoint, False)
        # A constant set-point is the parameter both drives name alike
        # (SETPOINT): a parameter study changes it without a rebuild.
        return self._parameter

    _parameter = sympy.Symbol(SETPOINT)

    def inputs(self) -> dict:
        """Input values for :func:`bondgraph.simulate` (the set-point function, if any)."""
        return {"omega_sp": self.setpoint_function} if self.setpoint_function else {}


def _check_number(name, pname, value, positive):
    if not is_finite_number(value) or (positive and value <= 0) or value < 0:
        want = "a positive number" if positive else "a number >= 0"
        raise ParameterError(f"top drive '{name}': {pname}={value!r}; expected {want}")


def _expose_shaft(drive, name, coupling):
    """Expose the gear's output as the port ``shaft``: directly (a rigid
    connection), or through a torsional spring of stiffness ``coupling``."""
    if coupling is None:
        drive.expose("shaft", "gear.p2")
        return
    _check_number(name, "coupling", coupling, True)
    drive.add(Zero("coupling"), C("spring", 1.0 / coupling), One("shaft_speed"))
    drive.connect("gear.p2", "coupling")
    drive.connect("coupling", "spring")
    drive.connect("coupling", "shaft_speed")
    drive.expose("shaft", "shaft_speed")


class ControlledTopDrive(BondGraph):
    """A top drive whose motor torque is set by a controller built from signal
    blocks (:mod:`bondgraph_components.controllers`), exposing the port ``shaft``::

        MSe:motor(T_m) ──⇀ 1_speed {I: I_td, R: R_d, Df: tach, [I: K_d]} ──⇀ TF: 1/k_g ──⇀ shaft
                 ▲                                          │ omega
                 └──────────── controller blocks ◀──────────┘

    The motor torque ``T_m`` is the signal ``motor.torque`` (the controller's
    output, also read by SoftTorque for its string-torque estimate); the
    tachometer ``tach`` reads the drive speed. With ``coupling=None`` the drive
    is geared rigidly to the pipe (the drive's inertias join the string's
    ``theta`` entry of ``M(q)``); a stiffness gives a torsional spring.

    Parameters
    ----------
    name : str
    controller : StiffPI, SoftTorque or ImpedanceMatching
    setpoint : number or SymPy expression
        Drive speed set-point [rad/s]: a number is the parameter
        ``c_setpoint``; an expression of time and inputs (an
        :class:`~bondgraph.symbols.Input` whose table is given at simulation
        time: an operating sequence) is the set-point block's value as it is.
    I_td, k_g, R_d, coupling
        As for :class:`TopDrive`.
    """

    def __init__(self, name="drive", controller=None, setpoint=5.0, I_td=90.0, k_g=1.0,
                 R_d=0.0, coupling=None):
        super().__init__(name)
        from bondgraph import FlowSensor, MSe, Signal
        scheduled = isinstance(setpoint, sympy.Basic) and not setpoint.is_number
        if scheduled:
            extra = {s for s in setpoint.free_symbols if not isinstance(s, Input)} - {t}
            if extra:
                raise ParameterError(
                    f"top drive '{name}': the set-point expression has symbols "
                    f"{sorted(map(str, extra))}; expected an expression of t and inputs")
        for pname, value, positive in (("I_td", I_td, True), ("k_g", k_g, True),
                                       ("R_d", R_d, False)) + \
                (() if scheduled else (("setpoint", setpoint, False),)):
            _check_number(name, pname, value, positive)
        if not hasattr(controller, "build"):
            raise ParameterError(f"top drive '{name}': controller={controller!r}; expected "
                                 f"a controller of bondgraph_components.controllers (StiffPI, "
                                 f"SoftTorque, ImpedanceMatching)")
        self.controller = controller
        self.gains = dict(controller.gains(), I_td=float(I_td), k_g=float(k_g),
                          R_d=float(R_d), controller=controller.name)
        self.add(MSe("motor", Signal("torque")), One("speed"), I("inertia", I_td),
                 R("damping", R_d), FlowSensor("tach"), TF("gear", 1.0 / k_g))
        self.connect("motor", "speed")
        self.connect("speed", "inertia")
        self.connect("speed", "damping")
        self.connect("speed", "tach")
        K_d = controller.derivative_inertia()
        if K_d > 0:
            # -K_d dw/dt on the measured speed is an inertia K_d on the drive.
            self.add(I("derivative", K_d))
            self.connect("speed", "derivative")
        self.connect("speed", "gear.p1")
        controller.build(self, setpoint if scheduled else float(setpoint))
        _expose_shaft(self, name, coupling)
        self.setpoint_function = None

    def inputs(self) -> dict:
        """Input values for :func:`bondgraph.simulate` (the same call as
        :meth:`TopDrive.inputs`): none; the set-point is the parameter
        ``c_setpoint`` (``c_<instance>.setpoint`` in a parent graph), or an
        expression whose inputs the caller gives."""
        return {}
