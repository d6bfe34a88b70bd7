"""The top drive as the string sees it: its mechanical impedance and the
reflection coefficient of torsional waves at the top, from the linearised
drive and controller (note D7 of docs/physics.md).

The drive (:class:`bondgraph_components.top_drive.ControlledTopDrive` with any
controller of :mod:`bondgraph_components.controllers`) is closed at its shaft
by a torque source ``tau`` (an ``Se`` pushing the shaft, power into the
drive) and linearised about its steady state at the set-point (the library's
exact linearisation, :func:`bondgraph.linearize`, at the equilibrium
:func:`bondgraph.analysis.linearize.equilibrium` finds). The mobility
``Y(i w) = omega_shaft / tau`` is its frequency response, and the impedance
``Z = 1/Y`` the torque the string must apply at the top joint per unit speed
there: a damper ``c`` is ``Z = c``, a free inertia ``I i w``.

A torsional wave travelling up a pipe of characteristic impedance
``zeta = I_p sqrt(G rho)`` meets that end and is reflected by
``r = (zeta - Z)/(zeta + Z)`` (speed wave; the torque wave's is ``-r``):
``r = -1`` for a held top, ``+1`` for a free one, ``0`` for a matched top,
which absorbs the wave.
"""

from __future__ import annotations

import math

import numpy as np

from bondgraph.exceptions import ParameterError

from .top_drive import characteristic_impedance

__all__ = ["drive_linearisation", "drive_impedance", "reflection_coefficient",
           "plot_reflection"]

_CACHE: dict = {}


def drive_linearisation(controller, I_td: float = 90.0, k_g: float = 1.0,
                        setpoint: float = 1.0):
    """The drive with ``controller``, linearised at its steady state at
    ``setpoint``; input ``e_load`` (the torque on the shaft), output
    ``f_load`` (minus the shaft's speed: ``e_load f_load`` is the power into
    the source).

    Parameters
    ----------
    controller : StiffPI, SoftTorque or ImpedanceMatching
    I_td : float
        The drive's inertia [kg m^2], > 0.
    k_g : float
        Gear ratio, drive speed / shaft speed, > 0.
    setpoint : float
        The drive's speed set-point [rad/s], > 0: the operating point (a
        controller that is linear about every speed does not depend on it).

    Returns
    -------
    Linearization
    """
    from bondgraph import BondGraph, Se, derive_equations
    from bondgraph.analysis.linearize import equilibrium, linearize
    from .top_drive import ControlledTopDrive
    for name, v in (("I_td", I_td), ("k_g", k_g), ("setpoint", setpoint)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ParameterError(f"drive impedance: {name}={v!r}; expected a number > 0")
    key = (repr(controller), float(I_td), float(k_g), float(setpoint))
    hit = _CACHE.get(key)
    if hit is not None:
        return hit
    g = BondGraph("top")
    g.add(ControlledTopDrive("drive", controller, setpoint=float(setpoint), I_td=float(I_td),
                             k_g=float(k_g)), name="drive")
    g.add(Se("load", 0.0))
    g.connect("load", "drive.shaft")
    eqs = derive_equations(g)
    names = eqs.state_names
    # The drive turning at the set-point with its filters settled: the
    # inertias' momenta, the derivative filter's state at that speed, every
    # other state zero (no error to integrate, no torque to filter).
    x0 = {}
    for n in names:
        if n.startswith("p_drive."):
            inertia = I_td if n == "p_drive.inertia" else controller.derivative_inertia()
            x0[n] = inertia * setpoint
        elif n == "x_drive.acceleration":
            x0[n] = setpoint
    lin = linearize(eqs, x0=x0, outputs=["f_load"], param_inputs=["e_load"])
    if not lin.is_equilibrium:
        # A controller whose states settle elsewhere: Newton finds where.
        lin = linearize(eqs, x0=equilibrium(eqs, x0=x0), outputs=["f_load"],
                        param_inputs=["e_load"])
    if len(_CACHE) > 32:
        _CACHE.clear()
    _CACHE[key] = lin
    return lin


def drive_impedance(controller, omega, I_td: float = 90.0, k_g: float = 1.0,
                    setpoint: float = 1.0) -> np.ndarray:
    """``Z(i w)`` [N m s/rad] of the drive with ``controller`` at its shaft.

    Parameters
    ----------
    controller, I_td, k_g, setpoint
        As for :func:`drive_linearisation`.
    omega : float or array_like
        Frequencies [rad/s], > 0.

    Returns
    -------
    ndarray of complex
        One value per frequency.
    """
    w = _frequencies(omega)
    lin = drive_linearisation(controller, I_td, k_g, setpoint)
    # A port's e f is the power into its element: into the source here, so
    # the shaft, pushed by tau = e_load, turns at -f_load.
    return -1.0 / lin.frequency_response("e_load", "f_load", w)


def reflection_coefficient(controller, layout, omega, I_td: float = 90.0, k_g: float = 1.0,
                           setpoint: float = 1.0) -> np.ndarray:
    """The reflection coefficient ``r(w) = (zeta - Z(i w)) / (zeta + Z(i w))``
    of the top drive with ``controller`` for torsional waves coming up the
    string's top pipe (``zeta`` its characteristic impedance).

    Parameters
    ----------
    controller : StiffPI, SoftTorque or ImpedanceMatching
    layout : StringLayout or PipeSection
        The string; its top section's ``zeta``
        (:func:`~bondgraph_components.top_drive.characteristic_impedance`).
    omega : float or array_like
        Frequencies [rad/s], > 0.
    I_td, k_g, setpoint
        As for :func:`drive_linearisation`.

    Returns
    -------
    ndarray of complex
        ``r``, one value per frequency (``|r| <= 1`` for a passive drive).
    """
    zeta = characteristic_impedance(layout)
    Z = drive_impedance(controller, omega, I_td, k_g, setpoint)
    return (zeta - Z) / (zeta + Z)


def plot_reflection(controllers: dict, layout, path: str | None = None, I_td: float = 90.0,
                    omega=None):
    """``|r|`` against frequency for several controllers, the string's first
    torsional frequency ``w0`` marked.

    Parameters
    ----------
    controllers : dict
        Label -> controller.
    layout : StringLayout
    path : str, optional
        Where to save the figure (PNG, SVG, PDF by the suffix).
    I_td : float
        The drive's inertia [kg m^2].
    omega : array_like, optional
        Frequencies [rad/s]; default 200 log-spaced from ``w0/30`` to ``30 w0``.

    Returns
    -------
    (Figure, dict)
        The figure and, per label, ``|r(w0)|``.
    """
    import matplotlib
    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    # The first torsional root (what controllers.fundamental_frequency gives;
    # read here from the reference, which the controllers build on).
    from .drillstring.layout import as_layout
    from .drillstring.reference import torsional_frequencies
    w0 = float(torsional_frequencies(as_layout(layout), 1)[0])
    w = np.logspace(math.log10(w0 / 30), math.log10(30 * w0), 200) if omega is None \
        else _frequencies(omega)
    fig, ax = plt.subplots(figsize=(6.5, 4), layout="constrained")
    at, top = {}, 1.0
    for label, c in controllers.items():
        r = np.abs(reflection_coefficient(c, layout, w, I_td=I_td))
        at[label] = float(np.abs(reflection_coefficient(c, layout, w0, I_td=I_td))[0])
        top = max(top, float(r.max()))
        ax.semilogx(w, r, label=f"{label}: |r(ω0)| = {at[label]:.2f}")
    ax.axvline(w0, color="k", lw=0.7, ls="--")
    # Above 1 the drive gives energy to the wave (an active top).
    ax.axhline(1.0, color="gray", lw=0.6, ls=":")
    ax.text(w0 * 1.05, 0.02, f"ω0 = {w0:.3g} rad/s", fontsize=8)
    ax.set_ylim(0, 1.03 * top)
    ax.set_xlabel("frequency ω [rad/s]")
    ax.set_ylabel("|r(ω)| at the top drive")
    ax.set_title("Reflection of torsional waves by the top drive")
    ax.legend(fontsize=8, loc="lower left")
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig, at


def _frequencies(omega):
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if w.ndim != 1 or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ParameterError(f"drive impedance: omega={omega!r}; expected frequencies > 0 "
                             f"rad/s")
    return w
