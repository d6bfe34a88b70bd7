"""Stick-slip of the drilling model as a stability question: steady drilling, the
linearised torsional modes around it, and where stick-slip sets in.

Steady drilling at a set-point ``Omega`` is a relative equilibrium: the whole
string turns at ``Omega`` (``theta`` grows, every other rate is zero), twisted
by the bit's torque ``T_b(Omega)`` and held by the drive's integral action.
:func:`steady_drilling` finds it (Newton on the model's own equations with the
bit sliding, :func:`bondgraph.analysis.sliding_equations`);
:func:`torsional_modes` linearises there (exact derivatives,
:func:`bondgraph.linearize`). The velocity-weakening bit adds a negative
damping ``dT_b/dw = -W r (mu_s - mu_c) (gamma / v_f) exp(-gamma Omega / v_f)``
that fades with speed: below the set-point :func:`linear_onset` finds, the
rightmost torsional eigenvalue is in the right half-plane.

In a simulation, stick-slip sets in where a small perturbation of steady
drilling grows into the limit cycle (:func:`grows`, :func:`simulated_onset`).
From rest the bit starts stuck, a large perturbation: it can stick-slip above
the linear onset too (the limit cycle coexists with stable steady drilling;
note D7 of docs/physics.md).
"""

from __future__ import annotations

import weakref

import numpy as np

from bondgraph import simulate
from bondgraph.exceptions import ParameterError
from bondgraph.analysis.linearize import equilibrium, linearize
from bondgraph.analysis.sliding import sliding_equations

from . import drilling

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from bondgraph.analysis.linearize import OperatingPoint
    from bondgraph.equations import StateEquations
    from bondgraph.numeric.model import NumericModel
    from .drilling import DrillingCase

__all__ = ["steady_drilling", "torsional_modes", "torsional_stability", "linear_onset", "grows",
           "simulated_onset"]

THETA = "q_string.ds.theta"


def _sliding(eqs):
    """The sliding equations of ``eqs`` (derived once per equations object)."""
    hit = _SLIDING.get(id(eqs))
    if hit is None or hit[0]() is not eqs:
        hit = (weakref.ref(eqs), sliding_equations(eqs))
        for k in [k for k, (ref, _) in _SLIDING.items() if ref() is None]:
            del _SLIDING[k]
        _SLIDING[id(eqs)] = hit
    return hit[1]


_SLIDING = {}


def steady_drilling(case: DrillingCase, eqs: StateEquations, num: NumericModel,
                    rpm: float, params: dict | None = None) -> OperatingPoint:
    """The relative equilibrium of steady drilling at ``rpm`` (an OperatingPoint of
    the sliding equations): from the static drilling equilibrium, the string's
    momenta for a rigid spin at ``Omega``, then Newton on the twist, the drive's
    controller states and everything else, with ``theta`` turning at ``Omega``.

    Parameters
    ----------
    case, eqs, num : DrillingCase, StateEquations, NumericModel
        The drilling case, its equations and numeric model
        (:func:`bondgraph_models.drilling.load`).
    rpm : float
        The top-drive set-point [rev/min]; ``Omega = rpm 2 pi / 60`` [rad/s].
        A case whose options give ``omega`` keeps that speed instead
        (:func:`bondgraph_models.drilling.parameters`).
    params : dict, optional
        Parameter values over the case's (a controller's gains, by their
        parameter names: ``Kp_drive.pid``, ...).

    Returns
    -------
    OperatingPoint
        Of the sliding equations (:func:`~bondgraph.analysis.sliding_equations`),
        with ``theta`` held and ``rates = {theta: Omega}``; its ``params``
        hold every parameter's value (the case's at ``rpm``).

    Raises
    ------
    OperatingPointError
        Newton did not converge.
    """
    params = {**drilling.parameters(case, rpm=rpm), **(params or {})}
    omega = params["c_drive.setpoint"]
    x0 = drilling.initial_state(case, eqs, num, params)
    names = eqs.state_names
    u = np.zeros(len(eqs.inputs))
    M = num.mass_matrix(0.0, x0, u, num.parameter_vector(params))
    vel = [v.name for v in eqs.velocities]
    v = np.zeros(len(vel))
    v[vel.index("v_string.ds.theta")] = omega
    p = M @ v
    for name, value in zip(vel, p):
        x0[names.index("p" + name[1:])] = value
    return equilibrium(_sliding(eqs), x0=x0, params=params, hold=[THETA],
                       rates={THETA: omega})


def _torsional_share(vec, names):
    w = np.abs(vec) ** 2
    tors = [i for i, n in enumerate(names)
            if "qpsi" in n or n.endswith("ds.theta") or n.startswith(("x_drive", "p_drive"))]
    return float(w[tors].sum() / w.sum()) if w.sum() else 0.0


def torsional_modes(case: DrillingCase, eqs: StateEquations, num: NumericModel, rpm: float,
                    op: OperatingPoint | None = None, params: dict | None = None
                    ) -> np.ndarray:
    """The eigenvalues [1/s] of the torsional modes, linearised about steady
    drilling at ``rpm``, rightmost first: the modes with most of their weight
    in the torsional coordinates (twist, spin momenta, the drive's and the
    controller's states), one of each conjugate pair, without the spin's own
    zero (the angle turned is cyclic).

    Parameters
    ----------
    case, eqs, num : DrillingCase, StateEquations, NumericModel
        The drilling case, its equations and numeric model
        (:func:`bondgraph_models.drilling.load`).
    rpm : float
        The top-drive set-point [rev/min].
    op : OperatingPoint, optional
        Steady drilling (:func:`steady_drilling`) to linearise about; found
        at ``rpm`` when not given (``rpm`` is not used when it is).
    params : dict, optional
        Parameter values over the case's, for :func:`steady_drilling` (not
        used with ``op``, which holds its own).

    Returns
    -------
    ndarray of complex
        The eigenvalues [1/s] with imaginary part >= 0, by decreasing real part.
    """
    op = op or steady_drilling(case, eqs, num, rpm, params)
    lin = linearize(_sliding(eqs), x0=op, outputs=())
    vals, vecs = np.linalg.eig(lin.A)
    scale = np.max(np.abs(vals))
    keep = [vals[k] for k in range(len(vals))
            if vals[k].imag >= 0 and abs(vals[k]) > 1e-12 * scale
            and _torsional_share(vecs[:, k], eqs.state_names) > 0.5]
    return np.array(sorted(keep, key=lambda lam: -lam.real))


def torsional_stability(case: DrillingCase, eqs: StateEquations, num: NumericModel,
                        rpm: float, op: OperatingPoint | None = None,
                        params: dict | None = None) -> complex:
    """The rightmost torsional eigenvalue (:func:`torsional_modes`): steady
    drilling at ``rpm`` is linearly stable when its real part is negative.

    Parameters
    ----------
    case, eqs, num, rpm, op, params
        As for :func:`torsional_modes`.

    Returns
    -------
    complex
        The eigenvalue [1/s].
    """
    return complex(torsional_modes(case, eqs, num, rpm, op, params)[0])


def linear_onset(case: DrillingCase, eqs: StateEquations, num: NumericModel, lo: float,
                 hi: float, tol: float = 0.25) -> float:
    """The set-point [rpm] where the rightmost torsional eigenvalue crosses the
    imaginary axis, by bisection between ``lo`` (unstable) and ``hi`` (stable).

    Parameters
    ----------
    case, eqs, num : DrillingCase, StateEquations, NumericModel
        The drilling case, its equations and numeric model
        (:func:`bondgraph_models.drilling.load`).
    lo, hi : float
        Set-points [rev/min] that bracket the onset: steady drilling unstable
        at ``lo``, stable at ``hi``.
    tol : float
        Bisection stops when the bracket is narrower than this [rev/min].

    Returns
    -------
    float
        The middle of the last bracket [rev/min].

    Raises
    ------
    ParameterError
        ``lo`` is not unstable or ``hi`` is not stable.
    """
    def re(rpm):
        return torsional_stability(case, eqs, num, rpm).real
    f_lo, f_hi = re(lo), re(hi)
    if not (f_lo > 0 > f_hi):
        raise ParameterError(f"linear_onset: no crossing between {lo} and {hi} rpm (the "
                             f"rightmost torsional eigenvalue has real part {f_lo:.3g} "
                             f"and {f_hi:.3g} 1/s); expected unstable at lo, stable at hi")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if re(mid) > 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def grows(case: DrillingCase, eqs: StateEquations, num: NumericModel, rpm: float,
          t_end: float = 80.0, kick: float = 0.2) -> tuple[bool, dict]:
    """Whether a small perturbation of steady drilling at ``rpm`` grows: the
    fundamental torsional mode's speed is kicked by ``kick`` [rad/s] (its modal
    momentum by its modal mass times that), the switching model is simulated,
    and the bit speed's range over the run's last half is compared with that
    over its first tenth. Returns ``(grew, bit speed statistics)``.

    Parameters
    ----------
    case, eqs, num : DrillingCase, StateEquations, NumericModel
        The drilling case, its equations and numeric model
        (:func:`bondgraph_models.drilling.load`).
    rpm : float
        The top-drive set-point [rev/min].
    t_end : float
        Simulated time [s], sampled at 50 points per second.
    kick : float
        The perturbation of the first torsional mode's speed [rad/s].

    Returns
    -------
    grew : bool
        Whether the bit speed's range grew.
    stats : dict
        :func:`bondgraph_models.drilling.bit_speed_statistics` of the bit speed (over
        the run's last half).
    """
    op = steady_drilling(case, eqs, num, rpm)
    x0 = op.x.copy()
    vel = [v.name for v in eqs.velocities]
    k = vel.index("v_string.ds.qpsi1")
    M = num.mass_matrix(0.0, op.x, np.zeros(len(eqs.inputs)),
                        num.parameter_vector(op.params))
    x0[eqs.state_names.index("p_string.ds.qpsi1")] += kick * float(M[k, k])
    te = np.linspace(0.0, t_end, int(t_end * 50) + 1)
    res = simulate(num, (0.0, t_end), x0=x0, params=drilling.parameters(case, rpm=rpm),
                   rtol=1e-8, atol=1e-10, t_eval=te)
    w = res["f_string.bit_friction"]
    early = np.ptp(w[te <= 0.1 * t_end])
    late = np.ptp(w[te >= 0.5 * t_end])
    return bool(late > early), drilling.bit_speed_statistics(te, w)


def simulated_onset(case: DrillingCase, eqs: StateEquations, num: NumericModel, lo: float,
                    hi: float, tol: float = 0.25, t_end: float = 80.0) -> float:
    """The set-point [rpm] below which a small perturbation of steady drilling
    grows, by bisection between ``lo`` (grows) and ``hi`` (decays).

    Each step is a simulation of ``t_end`` seconds (:func:`grows`, with its
    default kick).

    Parameters
    ----------
    case, eqs, num : DrillingCase, StateEquations, NumericModel
        The drilling case, its equations and numeric model
        (:func:`bondgraph_models.drilling.load`).
    lo, hi : float
        Set-points [rev/min] that bracket the onset: a perturbation grows at
        ``lo`` and decays at ``hi``.
    tol : float
        Bisection stops when the bracket is narrower than this [rev/min].
    t_end : float
        Simulated time [s] of each run.

    Returns
    -------
    float
        The middle of the last bracket [rev/min].

    Raises
    ------
    ParameterError
        The perturbation does not grow at ``lo`` or does not decay at ``hi``.
    """
    if not grows(case, eqs, num, lo, t_end)[0] or grows(case, eqs, num, hi, t_end)[0]:
        raise ParameterError(f"simulated_onset: a perturbation of steady drilling must "
                             f"grow at lo={lo} rpm and decay at hi={hi} rpm")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if grows(case, eqs, num, mid, t_end)[0]:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)
