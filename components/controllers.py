"""Top-drive controllers for torsional stick-slip, built from signal blocks, and
the tuning rules that set their gains from the string (note D7 of
docs/physics.md).

A top drive (:class:`bondgraph_components.top_drive.ControlledTopDrive`) is a motor whose
torque ``T_m`` is a signal, on the drive's inertia ``I_td``, geared to the
string. Its controller reads what a real drive has: the drive speed ``omega``
(a tachometer, 20-sim's ``Df``), its own motor torque, and the drive's
inertia as a number; it sets ``T_m``. The torque in the string at the top is
not measured: SoftTorque estimates it as ``T_s = T_motor - I_td domega/dt``,
the acceleration from a filtered derivative of the measured speed,
``s / (T_f s + 1)``, and the motor torque through the same filter; impedance
matching compensates ``I_td domega/dt`` with the filtered derivative.

Sign convention. The drive's impedance ``Z(s) = tau(s) / omega(s)`` is the
torque ``tau`` the string must apply at the top joint to move it at
``omega`` (linearised, set-point held): a damper ``c`` is ``Z = c``, a pure
inertia ``I s``, the paper's PI ``I s + K + K_i / s``. A torsional wave
coming up a pipe of characteristic impedance ``zeta = I_p sqrt(G rho)``
[N m s/rad] is reflected by ``r = (zeta - Z)/(zeta + Z)``
(:func:`bondgraph_components.reflection.reflection_coefficient`): ``-1``
for a held top, ``0`` for a matched one.

* :class:`StiffPI` — the paper's speed controller (eq. 38),
  ``T_m = K (w_sp - w) + K_i int (w_sp - w) dt - K_d dw/dt``, ``K = 10 zeta``,
  ``K_i = 5 I_td``, ``K_d = K t_d``, ``t_d = 0.1 s``. The derivative on the
  measured speed is realised as an inertia ``K_d`` on the drive (as in
  :class:`bondgraph_components.top_drive.TopDrive`, whose numbers it
  reproduces). ``Z = (I_td + K_d) s + K + K_i/s``; at ``w0`` ``|r| = 0.82``.
* :class:`SoftTorque` — Kyllingstad & Nessjøen (2009, SPE/IADC 119660,
  "A New Stick-Slip Prevention System"): the stiff PI, with its speed
  reference lowered by the string torque (estimated as above) through a
  band-pass centred at the string's first torsional frequency ``w0``::

      w_ref = w_sp - k_T BP(T_s),   BP = 2 z_f w0 s / (s^2 + 2 z_f w0 s + w0^2)

  With the estimate the drive's impedance is
  ``Z = (I s + C) / (1 + k_T C BP/(T_f s + 1))``, ``C = K + K_i/s``,
  ``I = I_td + K_d``:
  stiff (``I s + C``) away from ``w0``, and at ``w0`` (``BP = 1``) a mobility
  ``1/Z = 1/K + k_T`` when ``K_i = I w0^2`` cancels the inertia there (the
  paper's ``K_i = 5 I_td`` is within 3 % of that for the default drive). The
  tuning rule ``k_T = 1/zeta - 1/K`` (derived here from that expression)
  makes the top match the pipe at ``w0``. Above the band the feedback's
  phase lag turns the drive's inertia into a negative resistance: the top
  reflects waves above about 6 rad/s (default well) by up to 1.2 times their
  amplitude; the string's own damping (``xi = 0.2`` for the second mode)
  outweighs it there. **Start-up**: the correction lowers the reference by at most
  a share ``limit`` of the set-point (our decision; without it the torque
  ramp of a stuck bit, which the band-pass's low side passes, slows the drive
  to a crawl while it twists the string up).
* :class:`ImpedanceMatching` — Z-Torque type (Dwars 2015, SPE/IADC-173037-MS,
  "Recent Advances in Soft Torque Rotary Systems"):
  ``T_m = zeta (w_sp - w) + K_i int (w_sp - w) dt + I_c dw_f/dt + x_s``, the
  proportional gain the pipe's impedance and the drive's inertia compensated
  (``I_c = I_td``), so that ``Z = I_td T_f s^2/(T_f s + 1) + zeta + K_i/s``:
  a damper ``zeta`` over the band where the string's waves are, passive at
  every frequency for ``T_f >= I_c/zeta``. Its small
  ``K_i = zeta w0 / 10`` only holds the mean speed; on its own it would take
  a minute to wind up the torque that breaks a stuck bit free (the bit's
  static torque through a ``zeta`` damper). **Start-up** (our decision, as
  the published controllers hand over between a stiff and a soft mode): a
  second integral ``x_s`` acts only on the part of the speed error outside a
  window ``|w_sp - w| <= window w_sp``, ``dx_s/dt = K_s dz(w_sp - w)``. With
  the bit stuck the drive turns slowly and the error is outside the window:
  ``x_s`` builds the torque (the drive then twists the string at about
  ``(1 - window) w_sp K_s/(K_s + k_s)``, ``k_s`` the string's static
  torsional stiffness), and when the bit breaks free and the top overspeeds
  beyond the window, ``x_s`` gives back the torque it built, slowly (a
  thirtieth of the build rate: faster, the torque falls under the bit's
  sliding torque and the bit sticks again). Inside the window
  (steady drilling, the waves the top absorbs) ``x_s`` is held: the
  linearised drive is the matched damper above.

The fundamental frequency ``w0`` is that of the stepped string clamped at
the top with the BHA's inertia at the bit
(:func:`bondgraph_components.drillstring.reference.torsional_frequencies`);
the stick-slip period is close to its period (Kyllingstad & Halsey 1988).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy

from bondgraph import (PID, BondGraph, Constant, Derivative, Gain, Integrator, SecondOrder,
                       Sum)
from bondgraph.elements.signals import Block
from bondgraph.exceptions import ParameterError

from .top_drive import characteristic_impedance

from typing import TYPE_CHECKING
from bondgraph.checks import is_finite_number

if TYPE_CHECKING:
    from collections.abc import Sequence
    import numpy as np
    from bondgraph_components.drillstring import PipeSection, StringLayout

__all__ = ["StiffPI", "SoftTorque", "ImpedanceMatching", "CONTROLLERS", "tune",
           "characteristic_impedance", "fundamental_frequency", "static_stiffness",
           "reflection_coefficient", "SpeedWindow", "ShareLimit"]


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


def static_stiffness(layout: StringLayout | PipeSection | Sequence[PipeSection]) -> float:
    """The string's static torsional stiffness [N m/rad], top to bit:
    ``1 / sum_i L_i / (G_i I_p,i)`` over the sections (springs in series).

    Parameters
    ----------
    layout : StringLayout, PipeSection or sequence of PipeSection
        The string, top section first.

    Returns
    -------
    float
        The torque per radian of twist between the top and the bit.
    """
    from bondgraph_components.drillstring.layout import as_layout
    layout = as_layout(layout)
    return 1.0 / sum(s.L / (s.G * s.I_p) for s in layout.sections)


def reflection_coefficient(controller: _Controller, layout: StringLayout | PipeSection,
                           omega: float | Sequence[float], I_td: float = 90.0,
                           k_g: float = 1.0, setpoint: float = 1.0) -> np.ndarray:
    """The reflection coefficient ``(zeta - Z(i w))/(zeta + Z(i w))`` of the top
    drive with ``controller``, seen from the string's top pipe
    (:func:`bondgraph_components.reflection.reflection_coefficient`, which
    this calls).

    Parameters
    ----------
    controller : StiffPI, SoftTorque or ImpedanceMatching
    layout : StringLayout or PipeSection
        The string (its top section's characteristic impedance).
    omega : float or array_like
        Frequencies [rad/s], > 0.
    I_td : float
        The drive's inertia [kg m^2].
    k_g : float
        Gear ratio, drive speed / shaft speed.
    setpoint : float
        The speed [rad/s] the drive is linearised at.

    Returns
    -------
    ndarray of complex
        ``r``, one value per frequency.
    """
    from .reflection import reflection_coefficient as _r
    return _r(controller, layout, omega, I_td=I_td, k_g=k_g, setpoint=setpoint)


def _check(owner, values):
    for name, v in values.items():
        if not is_finite_number(v) \
                or v < 0:
            raise ParameterError(f"{owner}: {name}={v!r}; expected a number >= 0")
    return {k: float(v) for k, v in values.items()}


def _positive(owner, **values):
    for name, v in values.items():
        if not v > 0:
            raise ParameterError(f"{owner}: {name}={v!r}; expected a number > 0")


class SpeedWindow(Block):
    """The part of a speed error outside a window around zero, the window a
    share of the set-point, the part below it scaled:
    ``y = max(e - h, 0) + rho min(e + h, 0)``, ``h = w r`` (``e`` on ``in``, the
    set-point ``r >= 0`` on ``ref``; parameters ``w_<name>``, ``rho_<name>``).

    Zero, with zero slope, inside ``|e| <= h``: a linearisation about a speed
    held inside the window does not see it.

    Parameters
    ----------
    name : str
    share : float
        The window's half-width ``w`` as a share of the set-point, >= 0.
    release : float
        ``rho``, the weight of the error below the window (the drive faster
        than the set-point) relative to that above it, >= 0.
    """
    kind = "speed-window"
    inputs = ("in", "ref")

    def __init__(self, name, share, release=1.0):
        super().__init__(name)
        self.share = self._param(share, f"w_{name}", "share")
        self.release = self._param(release, f"rho_{name}", "release")

    def signal_laws(self, u):
        half = self.share * u["ref"]
        e = u["in"]
        return {"out": sympy.Max(e - half, 0) + self.release * sympy.Min(e + half, 0)}, []


class ShareLimit(Block):
    """An upper limit that is a share of a reference: ``y = min(u, w r)``
    (``u`` on ``in``, ``r`` on ``ref``; parameter ``w_<name>``). Inactive, with
    unit slope, below the limit: a linearisation about ``u < w r`` does not
    see it.

    Parameters
    ----------
    name : str
    share : float
        ``w``, >= 0.
    """
    kind = "share-limit"
    inputs = ("in", "ref")

    def __init__(self, name, share):
        super().__init__(name)
        self.share = self._param(share, f"w_{name}", "share")

    def signal_laws(self, u):
        return {"out": sympy.Min(u["in"], self.share * u["ref"])}, []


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

    def _drive_inertia(self, drive):
        """``I_c``, or the drive's own inertia when it is None."""
        if self.I_c is not None:
            return self.I_c
        return float(drive.gains["I_td"])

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



def _string_torque(drive, inertia, T_f):
    """``string_torque = (pid - inertia s omega) / (T_f s + 1)``: the torque in
    the string at the top from the motor torque and the measured speed, both
    through the same first-order filter (the acceleration as a filtered
    derivative), so that the estimate is the true torque delayed by the
    filter, not the torque plus an error of the derivative's lag."""
    from bondgraph import FirstOrder
    drive.add(FirstOrder("motor_filter", T_f), Derivative("acceleration", T_f, K=inertia),
              Sum("string_torque", "+-"))
    drive.link("pid", "motor_filter.in")
    drive.link("tach", "acceleration.in")
    drive.link("motor_filter", "string_torque.in1")
    drive.link("acceleration", "string_torque.in2")


@dataclass(frozen=True)
class SoftTorque(StiffPI):
    """The stiff PI with band-pass feedback of the string torque to the speed
    reference (Kyllingstad & Nessjøen 2009; module docstring).

    Blocks: those of :class:`StiffPI`; ``correction_limit``
    (:class:`ShareLimit`, ``w_correction_limit``; none for ``limit=None``),
    ``motor_filter`` (FirstOrder, ``T_f``,
    on the PID's torque), ``acceleration`` (Derivative of the measured speed,
    same ``T_f``, gain ``I_c + K_d``: the drive's inertia and the inertia its
    derivative term adds), ``string_torque`` (Sum: the filtered torque less
    that, the torque the drive passes on to the string), ``torque_filter``
    (SecondOrder band-pass, parameters ``w_torque_filter``,
    ``zeta_torque_filter``), ``torque_gain`` (Gain, ``K_torque_gain``) and
    ``reference`` (Sum: the set-point less the filtered torque times ``k_T``).

    Parameters
    ----------
    K, K_i, t_d : float
        As for :class:`StiffPI` [N m s/rad], [N m/rad], [s].
    omega0 : float
        The band-pass filter's centre frequency [rad/s], > 0; :func:`tune`
        sets the string's fundamental frequency (:func:`fundamental_frequency`).
        Default 1 rad/s.
    k_T : float
        Torque feedback gain [rad/(N m s)], >= 0; :func:`tune` sets
        ``1/zeta - 1/K`` (the drive matches the pipe at ``omega0``). Default
        0: no feedback, the stiff PI.
    zeta_f : float
        The band-pass filter's damping ratio, > 0; default 2: its half-power
        band ``omega0 (sqrt(1 + zeta_f^2) -+ zeta_f)``, 0.24 to 4.2 ``omega0``,
        reaches down to the stick-slip cycle (whose period is two to three
        times the mode's) and up to the second torsional mode.
    I_c : float or None
        The drive inertia [kg m^2] the string-torque estimate removes (the
        drive's own ``I_td`` when None, the default).
    T_f : float
        The time constant [s] of the filter of the string-torque estimate
        (the motor torque low-passed, the speed's derivative filtered alike),
        > 0; default 0.02 s (1.3 degrees of lag at 1 rad/s).
    limit : float or None
        The speed correction ``k_T BP(T_s)`` lowers the reference by at most
        this share of the set-point (None: no limit); default 0.3. It is the
        start-up logic: the torque ramp of a stuck bit passes the band-pass's
        low-frequency side (``2 zeta_f s/omega0``) and, unlimited, would slow
        the drive to a crawl while it twists the string up (to a tenth of the
        set-point for the default well with ``zeta_f = 2``: the bit breaks
        free after 43 s at 40 rpm, 17 s with the limit). Raising the
        reference (an overspeeding top, after the bit breaks free) is not
        limited, and steady drilling (no correction) does not see it.

    Raises
    ------
    ParameterError
        A gain that is not a finite number >= 0, or ``omega0``, ``zeta_f`` or
        ``T_f`` not > 0.
    """
    omega0: float = 1.0
    k_T: float = 0.0
    zeta_f: float = 2.0
    I_c: float | None = None
    T_f: float = 0.02
    limit: float | None = 0.3
    name: str = field(default="softtorque", init=False)

    def __post_init__(self):
        super().__post_init__()
        _check("SoftTorque", dict(omega0=self.omega0, k_T=self.k_T, zeta_f=self.zeta_f,
                                  T_f=self.T_f, **({} if self.I_c is None else
                                                   dict(I_c=self.I_c)),
                                  **({} if self.limit is None else dict(limit=self.limit))))
        if not self.omega0 > 0 or not self.zeta_f > 0:
            raise ParameterError(f"SoftTorque: omega0={self.omega0!r}, zeta_f="
                                 f"{self.zeta_f!r}; expected a band-pass filter with a "
                                 f"centre > 0 rad/s and a damping > 0")
        _positive("SoftTorque", T_f=self.T_f)

    def gains(self) -> dict[str, float]:
        """Those of :meth:`StiffPI.gains`, and ``omega0``, ``k_T``, ``zeta_f``,
        ``T_f``, ``I_c`` and ``limit`` (when given)."""
        out = dict(super().gains(), omega0=self.omega0, k_T=self.k_T, zeta_f=self.zeta_f,
                   T_f=self.T_f)
        for name in ("I_c", "limit"):
            if getattr(self, name) is not None:
                out[name] = getattr(self, name)
        return out

    def build(self, drive: BondGraph, setpoint: float) -> None:
        """Add the stiff PI's blocks and the torque feedback to ``drive``: the
        estimated string torque, band-pass filtered and times ``k_T``, lowers
        the speed reference.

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
        # The motor torque the PID sets leaves out -K_d dw/dt, which is the
        # inertia K_d on the drive: the string torque is the PID's torque
        # less (I_c + K_d) times the acceleration.
        _string_torque(drive, self._drive_inertia(drive) + self.derivative_inertia(),
                       self.T_f)
        drive.link("setpoint", "reference.in1")
        if self.limit is None:
            drive.link("torque_gain", "reference.in2")
        else:
            drive.add(ShareLimit("correction_limit", self.limit))
            drive.link("torque_gain", "correction_limit.in")
            drive.link("setpoint", "correction_limit.ref")
            drive.link("correction_limit", "reference.in2")
        drive.link("string_torque", "torque_filter.in")
        drive.link("torque_filter", "torque_gain.in")
        drive.link("reference", "error.in1")
        drive.link("tach", "error.in2")
        drive.link("error", "pid.in")
        drive.link("pid", "motor.torque")


@dataclass(frozen=True)
class ImpedanceMatching(_Controller):
    """Z-Torque-type impedance matching (Dwars 2015; module docstring):
    proportional gain ``K`` (= the pipe's ``zeta``), a small integral gain
    ``K_i``, the drive's inertia ``I_c`` compensated through a filtered
    derivative (``T_f`` [s]), and the start-up integral outside the speed
    window.

    Blocks: ``setpoint`` (Constant), ``error`` (Sum), ``pid`` (PID, parameters
    ``Kp_pid``, ``Ki_pid``), ``acceleration`` (Derivative of the measured
    speed, parameters ``T_acceleration``, ``K_acceleration``), ``window``
    (:class:`SpeedWindow`, ``w_window``), ``startup`` (Integrator,
    ``K_startup``) and ``torque`` (Sum of the three torques).

    Parameters
    ----------
    K : float
        Proportional gain [N m s/rad], >= 0; :func:`tune` sets ``zeta``.
    K_i : float
        Integral gain [N m/rad], >= 0; :func:`tune` sets ``zeta w0 / 10``.
    I_c : float or None
        The compensated inertia [kg m^2], >= 0: the gain of the filtered
        derivative of the speed; None (the default) compensates the drive's
        own inertia ``I_td``.
    T_f : float
        The derivative filter's time constant [s], > 0; default 0.3 s.
        ``T_f >= I_c / K`` keeps the drive passive (``Re Z >= 0``, ``|r| <= 1``)
        at every frequency: the compensation ``I_c s/(T_f s + 1)`` tends to a
        negative damping ``-I_c/T_f`` at high frequency, which ``K`` must
        outweigh; :func:`tune` sets ``I_td / zeta`` (0.30 s for the default
        drive and pipe; 0.05 s would make the top reflect waves above 9 rad/s
        by up to 1.8 times their amplitude).
    K_s : float
        The start-up integral gain [N m/rad], >= 0 (0: none); :func:`tune`
        sets twice the string's static stiffness (:func:`static_stiffness`).
    window : float
        The half-width of the speed window as a share of the set-point,
        >= 0; default 0.3.
    release : float
        How fast ``x_s`` gives back torque when the drive runs faster than the
        window, relative to how fast it builds it (:class:`SpeedWindow`'s
        ``rho``), >= 0; default 0.03. Slow on purpose: after the bit breaks
        free the torque must come down to the sliding torque, not below it
        (a release as fast as the build, or a tenth of it, drops the torque
        under the bit's and the bit sticks again; measured at 40 rpm).

    Raises
    ------
    ParameterError
        A gain that is not a finite number >= 0, or ``T_f`` not > 0.
    """
    K: float
    K_i: float
    I_c: float | None = None
    T_f: float = 0.3
    K_s: float = 0.0
    window: float = 0.3
    release: float = 0.03
    name: str = field(default="impedance", init=False)

    def __post_init__(self):
        _check("impedance matching", dict(K=self.K, K_i=self.K_i, T_f=self.T_f, K_s=self.K_s,
                                          window=self.window, release=self.release,
                                          **({} if self.I_c is None else dict(I_c=self.I_c))))
        if not self.T_f > 0:
            raise ParameterError(f"impedance matching: T_f={self.T_f!r}; expected a filter "
                                 f"time constant > 0 s")

    def gains(self) -> dict[str, float]:
        """``K``, ``K_i``, ``T_f``, ``K_s``, ``window``, ``release`` and ``I_c``
        (when given)."""
        out = dict(K=self.K, K_i=self.K_i, T_f=self.T_f, K_s=self.K_s, window=self.window,
                   release=self.release)
        if self.I_c is not None:
            out["I_c"] = self.I_c
        return out

    def build(self, drive: BondGraph, setpoint: float) -> None:
        """Add the speed PI, the filtered derivative of the speed and the
        start-up integral to ``drive``; their sum drives ``motor.torque``.

        Parameters
        ----------
        drive, setpoint
            As for :meth:`StiffPI.build`.
        """
        self._speed_error(drive, setpoint)
        drive.add(PID("pid", K_p=self.K, K_i=self.K_i), Sum("torque", "+++"),
                  Derivative("acceleration", self.T_f, K=self._drive_inertia(drive)),
                  SpeedWindow("window", self.window, self.release), Integrator("startup", self.K_s))
        drive.link("error", "pid.in")
        drive.link("tach", "acceleration.in")
        drive.link("error", "window.in")
        drive.link("setpoint", "window.ref")
        drive.link("window", "startup.in")
        drive.link("pid", "torque.in1")
        drive.link("acceleration", "torque.in2")
        drive.link("startup", "torque.in3")
        drive.link("torque", "motor.torque")


#: The controllers by name (the drilling model's option ``controller``).
CONTROLLERS = ("pi", "softtorque", "impedance")


def tune(kind: str, layout: StringLayout | PipeSection, I_td: float = 90.0,
         **overrides: float) -> StiffPI | SoftTorque | ImpedanceMatching:
    """A controller with its gains set from the string (module docstring).

    The rules, with ``zeta`` the top pipe's characteristic impedance
    (:func:`characteristic_impedance`), ``w0`` the string's fundamental
    frequency (:func:`fundamental_frequency`) and ``k_s`` its static
    stiffness (:func:`static_stiffness`); note D7 of docs/physics.md:

    * ``"pi"``: ``K = 10 zeta``, ``K_i = 5 I_td``, ``t_d = 0.1 s``;
    * ``"softtorque"``: the same, and ``omega0 = w0``,
      ``k_T = 1/zeta - 1/K``, ``zeta_f = 2``, ``T_f = 0.02 s``, ``limit = 0.3``
      (``I_c`` the drive's ``I_td``);
    * ``"impedance"``: ``K = zeta``, ``K_i = zeta w0 / 10``, ``T_f = I_td / zeta``,
      ``K_s = 2 k_s``, ``window = 0.3``, ``release = 0.03`` (``I_c`` the
      drive's ``I_td``).

    :func:`bondgraph_models.tuning.tune_for_margin` tunes SoftTorque and
    impedance matching for the largest stability margin instead.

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
                                  omega0=fundamental_frequency(layout), zeta_f=2.0,
                                  T_f=0.02, I_c=None, limit=0.3)
        K = overrides.get("K", g["K"])
        g["k_T"] = max(1.0 / zeta - 1.0 / K, 0.0) if K > 0 else 1.0 / zeta
    else:
        cls, g = ImpedanceMatching, dict(K=zeta, K_i=zeta * fundamental_frequency(layout)
                                         / 10.0, I_c=None, T_f=I_td / zeta,
                                         K_s=2.0 * static_stiffness(layout), window=0.3,
                                         release=0.03)
    unknown = sorted(set(overrides) - set(g))
    if unknown:
        raise ParameterError(f"tune({kind!r}): {unknown} are not gains of {cls.__name__}; "
                             f"its gains are {sorted(g)}")
    g.update(overrides)
    return cls(**g)
