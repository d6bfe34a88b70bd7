"""Tuning the stick-slip controllers for the largest stability margin of
steady drilling over a range of set-points (note D7 of docs/physics.md).

The margin of a controller at a set-point is the damping ratio
``-Re(lambda)/|lambda|`` of the least-damped torsional eigenvalue of the
drilling model linearised about steady drilling there (the exact
linearisation of :func:`bondgraph_models.stick_slip.torsional_modes`; below
zero steady drilling is unstable); over a range of set-points, the smallest
of those. The velocity-weakening bit's negative damping grows as the speed
falls, so the margin is usually set at the lowest set-point.

:func:`tune_for_margin` starts from the tuning rule
(:func:`bondgraph_components.controllers.tune`) and moves the controller's
free gains (SoftTorque: ``k_T`` and ``zeta_f``, its band-pass staying centred
at the string's first torsional frequency as published; impedance matching:
``K``, ``K_i``) by Nelder-Mead in their logarithms, each within a factor
``spread`` of the rule's value, on one built model whose gains are
parameters (no rebuild per trial).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bondgraph.exceptions import BondGraphError, ParameterError

from . import drilling, stick_slip

__all__ = ["FREE_GAINS", "stability_margin", "tune_for_margin", "TuningResult"]

#: The gains tuned, per controller: field of the controller -> model parameter.
FREE_GAINS = {
    "softtorque": {"k_T": "K_drive.torque_gain", "zeta_f": "zeta_drive.torque_filter"},
    "impedance": {"K": "Kp_drive.pid", "K_i": "Ki_drive.pid"},
}


def stability_margin(case, eqs, num, rpms, params: dict | None = None) -> dict:
    """The stability margin of steady drilling over the set-points ``rpms``.

    Parameters
    ----------
    case, eqs, num : DrillingCase, StateEquations, NumericModel
        A drilling model (:func:`bondgraph_models.drilling.load`).
    rpms : sequence of float
        Set-points [rev/min].
    params : dict, optional
        Parameter values over the case's (the controller's gains by their
        parameter names, :data:`FREE_GAINS`).

    Returns
    -------
    dict
        ``margin`` (the smallest damping ratio), ``rpm`` (where it is),
        ``eigenvalue`` (the least-damped torsional eigenvalue there [1/s])
        and ``per_rpm`` (the damping ratio at each set-point).
    """
    rpms = [float(r) for r in np.atleast_1d(rpms)]
    if not rpms or not all(math.isfinite(r) and r > 0 for r in rpms):
        raise ParameterError(f"stability_margin: rpms={rpms!r}; expected set-points > 0 "
                             f"rev/min")
    per, worst = [], (math.inf, None, None)
    for rpm in rpms:
        lam = stick_slip.torsional_modes(case, eqs, num, rpm, params=params)
        ratio = -lam.real / np.abs(lam)
        k = int(np.argmin(ratio))
        per.append(float(ratio[k]))
        if ratio[k] < worst[0]:
            worst = (float(ratio[k]), rpm, complex(lam[k]))
    return dict(margin=worst[0], rpm=worst[1], eigenvalue=worst[2], per_rpm=per)


@dataclass(frozen=True)
class TuningResult:
    """What :func:`tune_for_margin` found.

    Attributes
    ----------
    controller : SoftTorque or ImpedanceMatching
        The tuned controller (the rule's with the tuned gains).
    gains : dict
        The tuned gains, by field name.
    margin : float
        Its stability margin over ``rpms`` (damping ratio).
    default_margin : float
        The tuning rule's margin.
    rpm : float
        The set-point [rev/min] where the tuned margin is set.
    eigenvalue : complex
        The least-damped torsional eigenvalue there [1/s].
    rpms : tuple of float
        The set-points the margin was taken over.
    evaluations : int
        Margins computed.
    """
    controller: object
    gains: dict
    margin: float
    default_margin: float
    rpm: float
    eigenvalue: complex
    rpms: tuple
    evaluations: int


def tune_for_margin(kind: str, rpm_range=(35.0, 100.0), points: int = 4, options=None,
                    spread: float = 4.0, maxiter: int = 80, model=None) -> TuningResult:
    """SoftTorque or impedance matching tuned for the largest stability margin
    of steady drilling over ``rpm_range``.

    Parameters
    ----------
    kind : {"softtorque", "impedance"}
    rpm_range : (float, float)
        The lowest and highest set-point [rev/min], ``0 < lo <= hi``.
    points : int
        Set-points in the range (evenly spaced, ends included), >= 1.
    options : dict, optional
        Drilling options (:data:`bondgraph_models.drilling.DEFAULTS`): the
        string layout, the bit, the drive's ``I_td``. Default: the default
        well with its lateral modes left out (``n_x = n_y = 0``: in the
        centred vertical string torsion does not couple to them).
    spread : float
        Each gain stays within a factor ``spread`` of the rule's, > 1.
    maxiter : int
        Nelder-Mead iterations, >= 1.
    model : tuple, optional
        ``(case, equations, numeric)`` already loaded for ``kind`` and
        ``options`` (the rule's controller), to save the load.

    Returns
    -------
    TuningResult
    """
    from scipy.optimize import minimize

    from bondgraph_components.controllers import tune
    if kind not in FREE_GAINS:
        raise ParameterError(f"tune_for_margin: kind={kind!r}; expected one of "
                             f"{sorted(FREE_GAINS)}")
    try:
        lo, hi = (float(v) for v in rpm_range)
    except (TypeError, ValueError):
        raise ParameterError(f"tune_for_margin: rpm_range={rpm_range!r}; expected (lo, hi) "
                             f"in rev/min") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
        raise ParameterError(f"tune_for_margin: rpm_range={rpm_range!r}; expected "
                             f"0 < lo <= hi rev/min")
    if not (isinstance(points, int) and points >= 1):
        raise ParameterError(f"tune_for_margin: points={points!r}; expected a whole number "
                             f">= 1")
    if not (math.isfinite(spread) and spread > 1):
        raise ParameterError(f"tune_for_margin: spread={spread!r}; expected a factor > 1")
    if not (isinstance(maxiter, int) and maxiter >= 1):
        raise ParameterError(f"tune_for_margin: maxiter={maxiter!r}; expected a whole "
                             f"number >= 1")
    o = dict(n_x=0, n_y=0) if options is None else dict(options)
    o["controller"] = kind
    case, eqs, num = model if model is not None else drilling.load(**o)
    rule = tune(kind, case.layout, I_td=case.options["I_td"])
    free = FREE_GAINS[kind]
    names = list(free)
    x_rule = np.array([getattr(rule, n) for n in names], dtype=float)
    if np.any(x_rule <= 0):
        raise ParameterError(f"tune_for_margin: the rule's gains {dict(zip(names, x_rule))} "
                             f"must be > 0 to be tuned in their logarithms")
    rpms = tuple(np.linspace(lo, hi, points)) if points > 1 else (lo,)
    bound = math.log(spread)
    count = [0]
    seen = {}

    def gains_of(y):
        return dict(zip(names, x_rule * np.exp(np.clip(y, -bound, bound))))

    def cost(y):
        key = tuple(np.round(np.clip(y, -bound, bound), 12))
        if key not in seen:
            count[0] += 1
            p = {free[n]: v for n, v in gains_of(y).items()}
            try:
                seen[key] = -stability_margin(case, eqs, num, rpms, p)["margin"]
            except BondGraphError:
                # No steady drilling found with these gains: the worst there is.
                seen[key] = math.inf
        # Outside the box: the box's edge, and a slope back into it.
        return seen[key] + float(np.sum(np.maximum(np.abs(y) - bound, 0.0)))

    y0 = np.zeros(len(names))
    default = -cost(y0)
    best = minimize(cost, y0, method="Nelder-Mead",
                    options=dict(maxiter=maxiter, xatol=1e-3, fatol=1e-5,
                                 initial_simplex=np.vstack([y0, 0.3 * np.eye(len(names))])))
    y = best.x if best.fun <= cost(y0) else y0
    gains = {n: float(v) for n, v in gains_of(y).items()}
    found = stability_margin(case, eqs, num, rpms, {free[n]: v for n, v in gains.items()})
    controller = tune(kind, case.layout, I_td=case.options["I_td"], **gains)
    return TuningResult(controller=controller, gains=gains, margin=found["margin"],
                        default_margin=default, rpm=found["rpm"],
                        eigenvalue=found["eigenvalue"], rpms=rpms, evaluations=count[0])
