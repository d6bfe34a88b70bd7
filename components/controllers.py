"""Top-drive controllers for torsional stick-slip, built from signal blocks, and
the tuning rules that set their gains from the string (note D7 of
docs/physics.md).

A top drive (:class:`components.top_drive.ControlledTopDrive`) is a motor whose
torque ``T_m`` is a signal, on the drive's inertia, geared to the string. Its
controller reads the drive speed ``omega`` (a tachometer, 20-sim's ``Df``) and
its own motor torque, and sets ``T_m``. Three controllers:

* :class:`StiffPI` — the paper's speed controller (eq. 38): a PI on the speed
  error with the derivative acting on the measured speed,
  ``T_m = K (w_sp - w) + K_i int (w_sp - w) dt - K_d dw/dt``, with
  ``K = 10 zeta``, ``K_i = 5 I_td``, ``K_d = K t_d``, ``t_d = 0.1 s``. The
  derivative of the measured speed times ``K_d`` is an inertia ``K_d`` added to
  the drive's (no filter, no acceleration input), as in
  :class:`components.top_drive.TopDrive`, whose numbers it reproduces. Stiff:
  the top reflects torsional waves (reflection coefficient
  ``(zeta - K)/(zeta + K) = -0.82`` for the proportional part).
* :class:`SoftTorque` — torque feedback after Kyllingstad & Nessjøen (2009,
  SPE/IADC 118792): the same stiff PI, with the speed reference lowered by the
  band-pass filtered motor torque, ``w_ref = w_sp - k_T BP(T_m)``,
  ``BP = 2 z w0 s/(s^2 + 2 z w0 s + w0^2)`` (unit gain at ``w0``). At the
  string's fundamental torsional frequency ``w0`` the stiff loop then follows
  ``w = w_sp - k_T T``: the drive is a damper of impedance ``1/k_T``; with
  ``k_T = 1/zeta`` it absorbs the wave coming up the string there, and stays
  stiff at low frequency (the mean speed) and high frequency.
* :class:`ImpedanceMatching` — a Z-Torque-type controller (Dwars 2015,
  SPE-173045): ``T_m = zeta (w_sp - w) + K_i int (w_sp - w) dt + I_c dw_f/dt``,
  a proportional gain equal to the pipe's characteristic impedance and the
  drive's inertia compensated (``I_c = I_td``, through a filtered derivative
  of the speed with time constant ``T_f``), so that the string sees a damper
  of impedance ``zeta``: a matched end, no reflection. ``K_i`` is small
  (``zeta w0 / 10``), only to hold the mean speed.

Characteristic impedance of the top pipe: ``zeta = I_p sqrt(G rho)``
[N m s/rad]; a top end of impedance ``Z`` reflects a torsional wave by
``(zeta - Z)/(zeta + Z)``. The fundamental frequency ``w0`` is that of the
stepped string clamped at the top with the BHA's inertia at the bit
(:func:`components.drillstring.reference.torsional_frequencies`); the
stick-slip period is close to its period (Kyllingstad & Halsey 1988).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from bondgraph import (PID, BondGraph, Constant, Derivative, Gain, SecondOrder, Sum)
from bondgraph.exceptions import ParameterError

from .top_drive import characteristic_impedance

__all__ = ["StiffPI", "SoftTorque", "ImpedanceMatching", "CONTROLLERS", "tune",
           "characteristic_impedance", "fundamental_frequency"]


def fundamental_frequency(layout):
    """The string's fundamental torsional frequency [rad/s], clamped at the top,
    free at the bit with the BHA's polar inertia."""
    from components.drillstring.layout import as_layout
    from components.drillstring.reference import torsional_frequencies
    return float(torsional_frequencies(as_layout(layout), 1)[0])


def _check(owner, values):
    for name, v in values.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                or v < 0:
            raise ParameterError(f"{owner}: {name}={v!r}; expected a number >= 0")
    return {k: float(v) for k, v in values.items()}


class _Controller:
    """A controller: gains, and the blocks it adds to a top drive."""
    name = "?"

    def gains(self) -> dict:
        raise NotImplementedError

    def derivative_inertia(self) -> float:
        """An inertia to add to the drive for a derivative on the measured speed."""
        return 0.0

    def build(self, drive: BondGraph, setpoint):
        """Add the controller's blocks to ``drive``, which holds the tachometer
        ``tach`` (signal output ``tach.out``) and the motor ``motor`` (signal input
        ``motor.torque``)."""
        raise NotImplementedError

    def _speed_error(self, drive, setpoint, reference=None):
        drive.add(Constant("setpoint", setpoint), Sum("error", "+-"))
        drive.link(reference or "setpoint", "error.in1")
        drive.link("tach", "error.in2")


@dataclass(frozen=True)
class StiffPI(_Controller):
    """The paper's stiff PI (module docstring); gains [N m s/rad], [N m/rad], [s]."""
    K: float
    K_i: float
    t_d: float = 0.1
    name: str = field(default="pi", init=False)

    def __post_init__(self):
        _check("stiff PI", dict(K=self.K, K_i=self.K_i, t_d=self.t_d))

    def gains(self):
        return dict(K=self.K, K_i=self.K_i, K_d=self.K * self.t_d, t_d=self.t_d)

    def derivative_inertia(self):
        return self.K * self.t_d

    def build(self, drive, setpoint):
        self._speed_error(drive, setpoint)
        drive.add(PID("pid", K_p=self.K, K_i=self.K_i))
        drive.link("error", "pid.in")
        drive.link("pid", "motor.torque")


@dataclass(frozen=True)
class SoftTorque(StiffPI):
    """Stiff PI with band-pass torque feedback to the speed reference (module
    docstring): ``omega0`` [rad/s] the filter's centre, ``k_T`` [rad/(N m s)] the
    feedback gain (``1/zeta`` matches the pipe at ``omega0``), ``zeta_f`` the
    filter's damping."""
    omega0: float = 1.0
    k_T: float = 0.0
    zeta_f: float = 0.5
    name: str = field(default="softtorque", init=False)

    def __post_init__(self):
        super().__post_init__()
        _check("SoftTorque", dict(omega0=self.omega0, k_T=self.k_T, zeta_f=self.zeta_f))
        if not self.omega0 > 0 or not self.zeta_f > 0:
            raise ParameterError(f"SoftTorque: omega0={self.omega0!r}, zeta_f="
                                 f"{self.zeta_f!r}; expected a band-pass filter with a "
                                 f"centre > 0 rad/s and a damping > 0")

    def gains(self):
        return dict(super().gains(), omega0=self.omega0, k_T=self.k_T, zeta_f=self.zeta_f)

    def build(self, drive, setpoint):
        drive.add(Constant("setpoint", setpoint), Sum("reference", "+-"),
                  SecondOrder("torque_filter", self.omega0, zeta=self.zeta_f,
                              filter="bandpass"),
                  Gain("torque_gain", self.k_T), Sum("error", "+-"),
                  PID("pid", K_p=self.K, K_i=self.K_i))
        drive.link("setpoint", "reference.in1")
        drive.link("torque_gain", "reference.in2")
        drive.link("pid", "torque_filter.in")
        drive.link("torque_filter", "torque_gain.in")
        drive.link("reference", "error.in1")
        drive.link("tach", "error.in2")
        drive.link("error", "pid.in")
        drive.link("pid", "motor.torque")


@dataclass(frozen=True)
class ImpedanceMatching(_Controller):
    """Z-Torque-type impedance matching (module docstring): proportional gain
    ``K`` (= the pipe's ``zeta``), a small integral gain ``K_i``, and the drive's
    inertia ``I_c`` compensated through a filtered derivative (``T_f`` [s])."""
    K: float
    K_i: float
    I_c: float = 0.0
    T_f: float = 0.05
    name: str = field(default="impedance", init=False)

    def __post_init__(self):
        _check("impedance matching", dict(K=self.K, K_i=self.K_i, I_c=self.I_c, T_f=self.T_f))
        if not self.T_f > 0:
            raise ParameterError(f"impedance matching: T_f={self.T_f!r}; expected a filter "
                                 f"time constant > 0 s")

    def gains(self):
        return dict(K=self.K, K_i=self.K_i, I_c=self.I_c, T_f=self.T_f)

    def build(self, drive, setpoint):
        self._speed_error(drive, setpoint)
        drive.add(PID("pid", K_p=self.K, K_i=self.K_i), Sum("torque", "++"),
                  Derivative("acceleration", self.T_f, K=self.I_c))
        drive.link("error", "pid.in")
        drive.link("tach", "acceleration.in")
        drive.link("pid", "torque.in1")
        drive.link("acceleration", "torque.in2")
        drive.link("torque", "motor.torque")


#: The controllers by name (the drilling model's option ``controller``).
CONTROLLERS = ("pi", "softtorque", "impedance")


def tune(kind, layout, I_td=90.0, **overrides):
    """A controller with its gains set from the string (module docstring).

    Parameters
    ----------
    kind : {"pi", "softtorque", "impedance"}
    layout : StringLayout or PipeSection
        The string (its top section's impedance, its fundamental frequency).
    I_td : float
        The drive's inertia [kg m^2].
    **overrides
        Gains to set instead of the tuning rule's (``K``, ``K_i``, ``omega0``,
        ``k_T``, ...).

    Returns
    -------
    StiffPI, SoftTorque or ImpedanceMatching
    """
    if kind not in CONTROLLERS:
        raise ParameterError(f"controller={kind!r}; expected one of {list(CONTROLLERS)}")
    zeta = characteristic_impedance(layout)
    if kind == "pi":
        g = dict(K=10.0 * zeta, K_i=5.0 * I_td, t_d=0.1)
        g.update(overrides)
        return StiffPI(**g)
    w0 = fundamental_frequency(layout)
    if kind == "softtorque":
        g = dict(K=10.0 * zeta, K_i=5.0 * I_td, t_d=0.1, omega0=w0, k_T=1.0 / zeta,
                 zeta_f=0.5)
        g.update(overrides)
        return SoftTorque(**g)
    g = dict(K=zeta, K_i=zeta * w0 / 10.0, I_c=I_td, T_f=0.05)
    g.update(overrides)
    return ImpedanceMatching(**g)
