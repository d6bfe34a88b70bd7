"""Stick-slip of the drilling model as a stability question: steady drilling, the
linearised torsional mode around it, and where stick-slip sets in.

Steady drilling at a set-point ``Omega`` is a relative equilibrium: the whole
string turns at ``Omega`` (``theta`` grows, every other rate is zero), twisted
by the bit's torque ``T_b(Omega)`` and held by the drive's integral action.
:func:`steady_drilling` finds it (Newton on the model's own equations with the
bit sliding, :func:`bondgraph.analysis.sliding.sliding_equations`);
:func:`torsional_mode` linearises there (exact derivatives,
:func:`bondgraph.linearize`) and picks the eigenvalue of the string's
fundamental torsional mode. The velocity-weakening bit adds a negative damping
``dT_b/dw = -W r (mu_s - mu_c) (gamma / v_f) exp(-gamma Omega / v_f)`` that
fades with speed: below the set-point :func:`linear_onset` finds, the
torsional mode is in the right half-plane.

In a simulation, stick-slip sets in where a small perturbation of steady
drilling grows into the limit cycle (:func:`grows`, :func:`simulated_onset`).
From rest the bit starts stuck, a large perturbation: it can stick-slip above
the linear onset too (the limit cycle coexists with stable steady drilling).
"""

import math

import numpy as np

from bondgraph import simulate
from bondgraph.analysis.linearize import equilibrium, linearize
from bondgraph.analysis.sliding import sliding_equations

from . import drilling

__all__ = ["steady_drilling", "torsional_mode", "linear_onset", "grows", "simulated_onset"]

THETA = "q_string.ds.theta"


def _sliding(eqs):
    if not hasattr(_sliding, "cache"):
        _sliding.cache = {}
    key = id(eqs)
    if key not in _sliding.cache:
        _sliding.cache[key] = (eqs, sliding_equations(eqs))
    return _sliding.cache[key][1]


def steady_drilling(case, eqs, num, rpm):
    """The relative equilibrium of steady drilling at ``rpm`` (an OperatingPoint of
    the sliding equations): from the static drilling equilibrium, the string's
    momenta for a rigid spin at ``Omega``, then Newton on the twist, the drive's
    controller states and everything else, with ``theta`` turning at ``Omega``."""
    params = drilling.parameters(case, rpm=rpm)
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


def torsional_mode(case, eqs, num, rpm, op=None):
    """The eigenvalue [1/s] of the fundamental torsional mode, linearised about
    steady drilling at ``rpm``: of the modes between half and twice the string's
    fundamental torsional frequency, the one with most of its weight in the
    torsional coordinates (twist, spin momenta, the drive's states)."""
    op = op or steady_drilling(case, eqs, num, rpm)
    lin = linearize(_sliding(eqs), x0=op, outputs=())
    vals, vecs = np.linalg.eig(lin.A)
    from components.controllers import fundamental_frequency
    w0 = fundamental_frequency(case.layout)
    best, score = None, -1.0
    for k, lam in enumerate(vals):
        if 0.5 * w0 <= abs(lam.imag) <= 2.0 * w0 and lam.imag > 0:
            share = _torsional_share(vecs[:, k], eqs.state_names)
            if share > score:
                best, score = lam, share
    return complex(best)


def linear_onset(case, eqs, num, lo, hi, tol=0.25):
    """The set-point [rpm] where the torsional mode crosses the imaginary axis,
    by bisection between ``lo`` (unstable) and ``hi`` (stable)."""
    f_lo, f_hi = (torsional_mode(case, eqs, num, r).real for r in (lo, hi))
    if not (f_lo > 0 > f_hi):
        raise ValueError(f"no crossing between {lo} and {hi} rpm (Re = {f_lo:.3g}, "
                         f"{f_hi:.3g})")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if torsional_mode(case, eqs, num, mid).real > 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def grows(case, eqs, num, rpm, t_end=80.0, kick=0.2):
    """Whether a small perturbation of steady drilling at ``rpm`` grows into
    stick-slip: the bit's spin is kicked by ``kick`` [rad/s] (its modal momentum),
    and the run's severity over its last half is compared to the first tenth."""
    op = steady_drilling(case, eqs, num, rpm)
    x0 = op.x.copy()
    names = eqs.state_names
    # A kick of the first torsional mode's momentum.
    x0[names.index("p_string.ds.qpsi1")] += kick * float(
        num.mass_matrix(0.0, op.x, np.zeros(0), num.parameter_vector(op.params))[
            *([[v.name for v in eqs.velocities].index("v_string.ds.qpsi1")] * 2)])
    te = np.linspace(0.0, t_end, int(t_end * 50) + 1)
    res = simulate(num, (0.0, t_end), x0=x0, params=drilling.parameters(case, rpm=rpm),
                   rtol=1e-8, atol=1e-10, t_eval=te)
    w = res["f_string.bit_friction"]
    early = np.ptp(w[te <= 0.1 * t_end])
    late = np.ptp(w[te >= 0.5 * t_end])
    return late > early, drilling.bit_speed_statistics(te, w)


def simulated_onset(case, eqs, num, lo, hi, tol=0.25, t_end=80.0):
    """The set-point [rpm] below which a small perturbation of steady drilling
    grows, by bisection between ``lo`` (grows) and ``hi`` (decays)."""
    if not grows(case, eqs, num, lo, t_end)[0] or grows(case, eqs, num, hi, t_end)[0]:
        raise ValueError(f"the perturbation does not grow at {lo} rpm and decay at {hi} rpm")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if grows(case, eqs, num, mid, t_end)[0]:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)
