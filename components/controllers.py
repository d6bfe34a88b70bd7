"""Top-drive controllers for torsional stick-slip, built from signal blocks, and
the tuning rules that set their gains from the string (note D7 of
docs/physics.md).

A top drive (:class:`bondgraph_components.top_drive.ControlledTopDrive`) is a motor whose
torque ``T_m`` is a signal, on the drive's inertia, geared to the string. Its
controller reads the drive speed ``omega`` (a tachometer, 20-sim's ``Df``) and
its own motor torque, and sets ``T_m``. Three controllers:

* :class:`StiffPI` — the paper's speed controller (eq. 38): a PI on the speed
  error with the derivative acting on the measured speed,
  ``T_m = K (w_sp - w) + K_i int (w_sp - w) dt - K_d dw/dt``, with
  ``K = 10 zeta``, ``K_i = 5 I_td``, ``K_d = K t_d``, ``t_d = 0.1 s``. The
  derivative of the measured speed times ``K_d`` is an inertia ``K_d`` added to
  the drive's (no filter, no acceleration input), as in
  :class:`bondgraph_components.top_drive.TopDrive`, whose numbers it reproduces. Stiff:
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
(:func:`bondgraph_components.drillstring.reference.torsional_frequencies`); the
stick-slip period is close to its period (Kyllingstad & Halsey 1988).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from bondgraph import (PID, BondGraph, Constant, Derivative, Gain, SecondOrder, Sum)
from bondgraph.exceptions import ParameterError

from .top_drive import characteristic_impedance

from typing import TYPE_CHECKING
from bondgraph.checks import is_finite_number

if TYPE_CHECKING:
    from collections.abc import Sequence
    from bondgraph_components.drillstring import PipeSection, StringLayout

__all__ = ["StiffPI", "SoftTorque", "ImpedanceMatching", "CONTROLLERS", "tune",
           "characteristic_impedance", "fundamental_frequency"]


def fundamental_frequency(layout: StringLayout | PipeSection | Sequence[PipeSection]) -> float:
    """The string's fundamental torsional frequency [rad/s], clamped at the top,
    free at the bit with the BHA's polar inertia.

    Parameters
    ----------
    layout : StringLayout, PipeSection or sequence of PipeSection
        The string, top section first (as
        :func:`bondgraph_components.drillstring.layout.as_layout` takes it).

    Returns
    -------
    float
        ``w0`` [rad/s], the first root of
        :func:`bondgraph_components.drillstring.reference.torsional_frequencies`.
    """
    from bondgraph_components.drillstring.layout import as_layout
    from bondgraph_components.drillstring.reference import torsional_frequencies
    return float(torsional_frequencies(as_layout(layout), 1)[0])


def _check(owner, values):
    for name, v in values.items():
        if not is_finite_number(v) \
                or v < 0:
            raise ParameterError(f"{owner}: {name}={v!r}; expected a number >= 0")
    return {k: float(v) for k, v in values.items()}


class _Controller:
    """A controller: gains, and the blocks it adds to a top drive."""
    name = "?"

    def gains(self) -> dict[str, float]:
        """The gains by name (a new dict), for reports and the drive's ``gains``."""
        raise NotImplementedError

    def derivative_inertia(self) -> float:
        """An inertia [kg m^2] to add to the drive for a derivative on the
        measured speed (0: none)."""
        return 0.0

    def build(self, drive: BondGraph, setpoint: float) -> None:
        """Add the controller's blocks to ``drive`` and link them.

        Parameters
        ----------
        drive, setpoint
            As for :meth:`StiffPI.build`.
        """
        raise NotImplementedError

    def _speed_error(self, drive, setpoint, reference=None):
        drive.add(Constant("setpoint", setpoint), Sum("error", "+-"))
        drive.link(reference or "setpoint", "error.in1")
        drive.link("tach", "error.in2")


@dataclass(frozen=True)
class StiffPI(_Controller):
    """The paper's stiff PI (module docstring); gains [N m s/rad], [N m/rad], [s].

    Blocks: ``setpoint`` (Constant), ``error`` (Sum), ``pid`` (PID, parameters
    ``Kp_pid``, ``Ki_pid``). The derivative term is no block: it is the
    inertia ``K t_d`` added to the drive (:meth:`derivative_inertia`).

    Parameters
    ----------
    K : float
        Proportional gain [N m s/rad], >= 0; :func:`tune` sets ``10 zeta``.
    K_i : float
        Integral gain [N m/rad], >= 0; :func:`tune` sets ``5 I_td`` (the
        paper's rule, ``I_td`` in kg m^2).
    t_d : float
        Derivative time [s], >= 0, so that ``K_d = K t_d``; default 0.1 s.

    Raises
    ------
    ParameterError
        A gain that is not a finite number >= 0.
    """
    K: float
    K_i: float
    t_d: float = 0.1
    name: str = field(default="pi", init=False)

    def __post_init__(self):
        _check("stiff PI", dict(K=self.K, K_i=self.K_i, t_d=self.t_d))

    def gains(self) -> dict[str, float]:
        """``K``, ``K_i``, ``t_d`` and ``K_d = K t_d`` [N m s^2/rad]."""
        return dict(K=self.K, K_i=self.K_i, K_d=self.K * self.t_d, t_d=self.t_d)

    def derivative_inertia(self) -> float:
        """``K_d = K t_d`` [kg m^2]: the derivative on the measured speed,
        ``-K_d dw/dt``, is this inertia on the drive."""
        return self.K * self.t_d

    def build(self, drive: BondGraph, setpoint: float) -> None:
        """Add ``setpoint``, ``error`` and ``pid`` to ``drive``; ``pid`` drives
        ``motor.torque``.

        Parameters
        ----------
        drive : BondGraph
            The top drive being built
            (:class:`~bondgraph_components.top_drive.ControlledTopDrive`): it holds the
            tachometer ``tach`` (signal output ``tach.out``) and the motor
            ``motor`` (signal input ``motor.torque``).
        setpoint : float or SymPy expression
            The drive speed set-point [rad/s]: the block ``setpoint``, whose
            parameter is ``c_setpoint`` for a number (an expression of time
            and inputs, an operating sequence, is taken as it is).
        """
        self._speed_error(drive, setpoint)
        drive.add(PID("pid", K_p=self.K, K_i=self.K_i))
        drive.link("error", "pid.in")
        drive.link("pid", "motor.torque")


@dataclass(frozen=True)
class SoftTorque(StiffPI):
    """Stiff PI with band-pass torque feedback to the speed reference (module
    docstring): ``omega0`` [rad/s] the filter's centre, ``k_T`` [rad/(N m s)] the
    feedback gain (``1/zeta`` matches the pipe at ``omega0``), ``zeta_f`` the
    filter's damping.

    Blocks: those of :class:`StiffPI`, and ``reference`` (Sum),
    ``torque_filter`` (SecondOrder band-pass), ``torque_gain`` (Gain, parameter
    ``K_torque_gain``).

    Parameters
    ----------
    K, K_i, t_d : float
        As for :class:`StiffPI` [N m s/rad], [N m/rad], [s].
    omega0 : float
        The band-pass filter's centre frequency [rad/s], > 0; :func:`tune`
        sets the string's fundamental frequency (:func:`fundamental_frequency`).
        Default 1 rad/s.
    k_T : float
        Torque feedback gain [rad/(N m s)], >= 0; :func:`tune` sets ``1/zeta``.
        Default 0: no feedback, the stiff PI.
    zeta_f : float
        The band-pass filter's damping ratio, > 0; default 0.5.

    Raises
    ------
    ParameterError
        A gain that is not a finite number >= 0, or ``omega0`` or ``zeta_f``
        not > 0.
    """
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

    def gains(self) -> dict[str, float]:
        """Those of :meth:`StiffPI.gains`, and ``omega0``, ``k_T``, ``zeta_f``."""
        return dict(super().gains(), omega0=self.omega0, k_T=self.k_T, zeta_f=self.zeta_f)

    def build(self, drive: BondGraph, setpoint: float) -> None:
        """Add the stiff PI's blocks and the torque feedback to ``drive``: the
        motor torque, band-pass filtered and times ``k_T``, lowers the speed
        reference.

        Parameters
        ----------
        drive, setpoint
            As for :meth:`StiffPI.build`.
        """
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
    inertia ``I_c`` compensated through a filtered derivative (``T_f`` [s]).

    Blocks: ``setpoint`` (Constant), ``error`` (Sum), ``pid`` (PID, parameters
    ``Kp_pid``, ``Ki_pid``), ``acceleration`` (Derivative of the measured
    speed, parameters ``T_acceleration``, ``K_acceleration``) and ``torque``
    (Sum of the two).

    Parameters
    ----------
    K : float
        Proportional gain [N m s/rad], >= 0; :func:`tune` sets ``zeta``.
    K_i : float
        Integral gain [N m/rad], >= 0; :func:`tune` sets ``zeta w0 / 10``.
    I_c : float
        The compensated inertia [kg m^2], >= 0: the gain of the filtered
        derivative of the speed; :func:`tune` sets ``I_td``. Default 0.
    T_f : float
        The derivative filter's time constant [s], > 0; default 0.05 s.

    Raises
    ------
    ParameterError
        A gain that is not a finite number >= 0, or ``T_f`` not > 0.
    """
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

    def gains(self) -> dict[str, float]:
        """``K``, ``K_i``, ``I_c`` and ``T_f``."""
        return dict(K=self.K, K_i=self.K_i, I_c=self.I_c, T_f=self.T_f)

    def build(self, drive: BondGraph, setpoint: float) -> None:
        """Add the speed PI and the filtered derivative of the speed to
        ``drive``; their sum drives ``motor.torque``.

        Parameters
        ----------
        drive, setpoint
            As for :meth:`StiffPI.build`.
        """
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


def tune(kind: str, layout: StringLayout | PipeSection, I_td: float = 90.0,
         **overrides: float) -> StiffPI | SoftTorque | ImpedanceMatching:
    """A controller with its gains set from the string (module docstring).

    The rules, with ``zeta`` the top pipe's characteristic impedance
    (:func:`characteristic_impedance`) and ``w0`` the string's fundamental
    frequency (:func:`fundamental_frequency`); note D7 of docs/physics.md:

    * ``"pi"``: ``K = 10 zeta``, ``K_i = 5 I_td``, ``t_d = 0.1 s``;
    * ``"softtorque"``: the same, and ``omega0 = w0``, ``k_T = 1/zeta``,
      ``zeta_f = 0.5``;
    * ``"impedance"``: ``K = zeta``, ``K_i = zeta w0 / 10``, ``I_c = I_td``,
      ``T_f = 0.05 s``.

    Parameters
    ----------
    kind : {"pi", "softtorque", "impedance"}
    layout : StringLayout or PipeSection
        The string (its top section's impedance, its fundamental frequency).
    I_td : float
        The drive's inertia [kg m^2].
    **overrides
        Gains to set instead of the tuning rule's (``K``, ``K_i``, ``omega0``,
        ``k_T``, ...): fields of the controller's class.

    Returns
    -------
    StiffPI, SoftTorque or ImpedanceMatching
    """
    if kind not in CONTROLLERS:
        raise ParameterError(f"controller={kind!r}; expected one of {list(CONTROLLERS)}")
    _check("tune", dict(I_td=I_td))
    if not I_td > 0:
        raise ParameterError(f"tune: I_td={I_td!r}; expected the drive's inertia > 0 kg m^2")
    zeta = characteristic_impedance(layout)
    if kind == "pi":
        cls, g = StiffPI, dict(K=10.0 * zeta, K_i=5.0 * I_td, t_d=0.1)
    elif kind == "softtorque":
        cls, g = SoftTorque, dict(K=10.0 * zeta, K_i=5.0 * I_td, t_d=0.1,
                                  omega0=fundamental_frequency(layout), k_T=1.0 / zeta,
                                  zeta_f=0.5)
    else:
        cls, g = ImpedanceMatching, dict(K=zeta, K_i=zeta * fundamental_frequency(layout)
                                         / 10.0, I_c=I_td, T_f=0.05)
    unknown = sorted(set(overrides) - set(g))
    if unknown:
        raise ParameterError(f"tune({kind!r}): {unknown} are not gains of {cls.__name__}; "
                             f"its gains are {sorted(g)}")
    g.update(overrides)
    return cls(**g)
