"""The bit's speed from surface data: a Kalman filter and smoother on a lumped
torsional model of the string (note D9 of docs/physics.md).

What a rig records at the surface, the top drive's speed ``w_t(t)`` and its
motor torque ``T_m(t)``, is enough to reconstruct the speed along the string
when the string's torsional dynamics are known: the string is linear, only
its two ends carry unknowns, and at the top both the torque and the speed are
measured. The model (:func:`torsional_model`) is

* the string cut into ``elements`` torsional springs ``k_e = G I_p / h``
  (lengths ``h`` following the sections), the polar inertia ``rho I_p h``
  lumped half to each end node, the BHA's inertia at the bit node, the drive's
  inertia ``I_td`` at the top node; states: the element twists, the node
  speeds and the bit torque ``T_b``;
* modal damping of the twist relative to the top (the string's modes clamped
  at the top, ratios ``damping_ratios``, the last one for the higher modes),
  acting on the twist rates with no net torque, as the drilling model's
  modal damping of its torsional coordinates; the mud's torsional damping;
* the motor torque as the input, the top speed as the measurement, and the
  unknown bit torque a random walk: it steps at every stick and slip.

:func:`estimate_bit_speed` samples the model at the data's step (zero-order
hold of the torque), runs the stationary Kalman filter (the measured torque's
noise entering as process noise on the drive) and the stationary
Rauch-Tung-Striebel smoother over the record: offline, each estimate uses the
data before and after it, as the wave reaching the top after it left the bit
must. The estimated bit speed gives the stick-slip severity and period
(:func:`bondgraph_models.drilling.bit_speed_statistics`, last half of the
record by default).

Data handling (documented, and what :mod:`bondgraph_models.drilling.estimate`
reads from a CSV): times strictly increasing; an uneven step is resampled
linearly to the median step; NaN values are gaps: no speed update there (the
filter predicts across), the torque interpolated linearly; a gap longer than
``max_gap`` seconds, or one at the first or last sample, is refused by name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bondgraph.exceptions import ParameterError

__all__ = ["TorsionalModel", "torsional_model", "estimate_bit_speed", "prepare",
           "stationary_covariance"]

#: Defaults of the noise model, relative to the mean absolute speed and torque of the record.
SPEED_NOISE = 0.01
TORQUE_NOISE = 0.02
#: The bit torque's random walk [share of the mean torque per sqrt(s)].
BIT_TORQUE_WALK = 0.1
#: Torque noise on every node (model error) as a share of the bit torque's walk.
MODEL_NOISE = 0.01


@dataclass(frozen=True)
class TorsionalModel:
    """A lumped torsional model of a string with its drive (:func:`torsional_model`).

    Attributes
    ----------
    A : ndarray
        ``dx/dt = A x + b T_m``, ``x = [twists (N), node speeds (N + 1), T_b]``.
    b : ndarray
        The motor torque's column.
    stiffness : ndarray
        ``k_e`` of the elements [N m/rad], top first.
    inertia : ndarray
        The node inertias [kg m^2], the drive's at node 0, the BHA's at node N.
    depths : ndarray
        The nodes' depths [m].
    frequencies : ndarray
        The string's torsional frequencies clamped at the top [rad/s].
    """
    A: np.ndarray
    b: np.ndarray
    stiffness: np.ndarray
    inertia: np.ndarray
    depths: np.ndarray
    frequencies: np.ndarray

    @property
    def n(self) -> int:
        """The number of elements ``N``."""
        return self.stiffness.size

    def speed_index(self, node: int) -> int:
        """The state index of node ``node``'s speed (0 the top, ``N`` the bit)."""
        return self.n + node


def _elements(layout, elements):
    """Element lengths and their sections: each section gets a share of
    ``elements`` by length, at least one."""
    lengths = np.array([s.L for s in layout.sections])
    counts = np.maximum(1, np.round(elements * lengths / lengths.sum()).astype(int))
    h, secs = [], []
    for sec, c in zip(layout.sections, counts):
        h += [sec.L / c] * c
        secs += [sec] * c
    return np.array(h), secs


def torsional_model(layout, I_td: float = 90.0, elements: int = 30,
                    damping_ratios=(0.1, 0.2)) -> TorsionalModel:
    """The lumped torsional model of ``layout`` driven at the top (module
    docstring).

    Parameters
    ----------
    layout : StringLayout
        The string; its BHA inertia sits at the bit node.
    I_td : float
        The drive's inertia [kg m^2] between the motor torque and the string,
        > 0.
    elements : int
        Torsional elements, >= 2 (shared among the sections by length).
    damping_ratios : float or sequence of float
        Modal damping ratios of the string's modes clamped at the top, the
        last one for the higher modes (the drilling model's ``psi`` group).

    Returns
    -------
    TorsionalModel
    """
    from scipy.linalg import eigh
    if not (isinstance(elements, (int, np.integer)) and elements >= 2):
        raise ParameterError(f"torsional_model: elements={elements!r}; expected a whole "
                             f"number >= 2")
    if not (isinstance(I_td, (int, float)) and math.isfinite(I_td) and I_td > 0):
        raise ParameterError(f"torsional_model: I_td={I_td!r}; expected the drive's inertia "
                             f"> 0 kg m^2")
    xi = np.atleast_1d(np.asarray(damping_ratios, dtype=float))
    if xi.size == 0 or not np.all(np.isfinite(xi)) or np.any(xi < 0):
        raise ParameterError(f"torsional_model: damping_ratios={damping_ratios!r}; expected "
                             f"ratios >= 0")
    h, secs = _elements(layout, elements)
    N = h.size
    k = np.array([s.G * s.I_p / he for s, he in zip(secs, h)])
    J = np.array([s.polar_inertia * he for s, he in zip(secs, h)])
    m = np.zeros(N + 1)
    m[:-1] += J / 2
    m[1:] += J / 2
    m[-1] += layout.bha_inertia
    # S maps element torques to node torques: node e-1 loses k phi_e, node e gains it.
    S = np.zeros((N + 1, N))
    S[np.arange(N), np.arange(N)] = -1.0
    S[np.arange(1, N + 1), np.arange(N)] = 1.0
    K = S @ np.diag(k) @ S.T
    # Modes clamped at the top (nodes 1..N), mass-normalised.
    Kf, Mf = K[1:, 1:], np.diag(m[1:])
    w2, Phi = eigh(Kf, Mf)
    w = np.sqrt(np.maximum(w2, 0.0))
    ratios = np.concatenate([xi, np.full(max(N - xi.size, 0), xi[-1])])[:N]
    Cf = Mf @ Phi @ np.diag(2 * ratios * w) @ Phi.T @ Mf
    one = np.ones(N)
    C = np.zeros((N + 1, N + 1))
    C[1:, 1:] = Cf
    C[1:, 0] = -Cf @ one
    C[0, 1:] = -one @ Cf
    C[0, 0] = one @ Cf @ one
    c_mud = float(layout.mud.torsional_damping)
    if c_mud > 0:
        d = np.zeros(N + 1)
        d[:-1] += c_mud * h / 2
        d[1:] += c_mud * h / 2
        C += np.diag(d)
    M = m.copy()
    M[0] += I_td
    n = 2 * N + 2
    A = np.zeros((n, n))
    A[:N, N:2 * N + 1] = -S.T
    A[N:2 * N + 1, :N] = (S * k) / M[:, None]
    A[N:2 * N + 1, N:2 * N + 1] = -C / M[:, None]
    A[2 * N, n - 1] = -1.0 / M[-1]
    b = np.zeros(n)
    b[N] = 1.0 / M[0]
    depths = np.concatenate([[0.0], np.cumsum(h)])
    return TorsionalModel(A=A, b=b, stiffness=k, inertia=M, depths=depths, frequencies=w)


def _discrete(A, b, dt, q_torque, q_bit, n_bit, q_nodes):
    """``Phi``, ``Gamma`` (zero-order hold of the torque) and the process
    noise covariance ``Q_d`` over one step (Van Loan 1978): the measured
    torque's noise on the drive, the bit torque's random walk, and a model
    error ``q_nodes`` (a vector of torque-noise intensities on the node
    accelerations)."""
    from scipy.linalg import expm
    n = A.shape[0]
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n], aug[:n, n] = A, b
    E = expm(aug * dt)
    Phi, Gamma = E[:n, :n], E[:n, n]
    G = np.zeros((n, 2))
    G[:, 0] = b
    G[n_bit, 1] = 1.0
    Qc = G @ np.diag([q_torque, q_bit]) @ G.T
    Qc[n_bit - q_nodes.size:n_bit, n_bit - q_nodes.size:n_bit] += np.diag(q_nodes)
    V = np.zeros((2 * n, 2 * n))
    V[:n, :n], V[:n, n:], V[n:, n:] = -A, Qc, A.T
    F = expm(V * dt)
    Qd = Phi @ F[:n, n:]
    return Phi, Gamma, 0.5 * (Qd + Qd.T)


def stationary_covariance(Phi, H, Q, R, tol: float = 1e-12, maxiter: int = 200):
    """The predicted covariance ``P`` of the stationary Kalman filter: the
    solution of ``P = Phi P Phi^T - Phi P H^T (H P H^T + R)^-1 H P Phi^T + Q``,
    by the structure-preserving doubling algorithm (Chu, Fan, Lin & Wang 2004,
    J. Phys. A 37), which doubles the horizon of the Riccati recursion each
    step: ``P = Phi P (I + G P)^-1 Phi^T + Q``, ``G = H^T R^-1 H``.

    Parameters
    ----------
    Phi, H, Q, R : ndarray
        Transition (n, n), measurement (m, n), process (n, n) and measurement
        (m, m) noise covariances.
    tol : float
        Relative change of ``P`` at which to stop.
    maxiter : int
        Doubling steps at most.

    Returns
    -------
    ndarray
        ``P`` (n, n), symmetric.
    """
    n = Phi.shape[0]
    eye = np.eye(n)
    A, G, X = Phi.T.copy(), H.T @ np.linalg.solve(R, H), Q.copy()
    for _ in range(maxiter):
        W = np.linalg.solve(eye + G @ X, np.hstack([A, G]))     # (I + G X)^-1 [A, G]
        WA, WG = W[:, :n], W[:, n:]
        X_new = X + A.T @ X @ WA
        G = G + A @ WG @ A.T
        A = A @ WA
        X_new = 0.5 * (X_new + X_new.T)
        if np.max(np.abs(X_new - X)) <= tol * np.max(np.abs(X_new)):
            return X_new
        X = X_new
    raise ParameterError(f"estimate_bit_speed: the Kalman filter's covariance did not "
                         f"converge in {maxiter} doubling steps; expected a model whose "
                         f"states the top speed observes")


def prepare(t, speed, torque, max_gap: float = 1.0):
    """Times, speeds and torques on an even step, and the mask of the steps
    with a speed measurement (module docstring: resampling and gaps).

    Parameters
    ----------
    t, speed, torque : array_like
        Times [s], top speeds [rad/s], motor torques [N m].
    max_gap : float
        The longest gap [s] bridged, >= 0.

    Returns
    -------
    (t, speed, torque, measured)
    """
    t = np.asarray(t, dtype=float)
    speed = np.asarray(speed, dtype=float)
    torque = np.asarray(torque, dtype=float)
    if t.ndim != 1 or speed.shape != t.shape or torque.shape != t.shape or t.size < 10:
        raise ParameterError(f"surface data: time, speed and torque of shapes {t.shape}, "
                             f"{speed.shape}, {torque.shape}; expected three columns of the "
                             f"same length, at least 10 samples")
    if not np.all(np.isfinite(t)):
        bad = int(np.nonzero(~np.isfinite(t))[0][0])
        raise ParameterError(f"surface data: time is {t[bad]!r} at sample {bad}; expected "
                             f"finite times")
    step = np.diff(t)
    if np.any(step <= 0):
        bad = int(np.nonzero(step <= 0)[0][0])
        raise ParameterError(f"surface data: time is not increasing at sample {bad + 1} "
                             f"(t = {t[bad]!r} then {t[bad + 1]!r} s); expected strictly "
                             f"increasing times")
    for name, col in (("speed", speed), ("torque", torque)):
        gap = ~np.isfinite(col)
        if gap[0] or gap[-1]:
            raise ParameterError(f"surface data: the {name} is missing (NaN) at the "
                                 f"{'first' if gap[0] else 'last'} sample; expected a gap "
                                 f"only between measured samples")
        if gap.any():
            edges = np.diff(gap.astype(int))
            starts, ends = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0] + 1
            length = t[ends] - t[starts]
            worst = int(np.argmax(length))
            if length[worst] > max_gap:
                raise ParameterError(
                    f"surface data: the {name} has a gap of {length[worst]:.3g} s from "
                    f"t = {t[starts[worst]]:.6g} s; expected gaps of at most "
                    f"max_gap={max_gap:g} s")
    dt = float(np.median(step))
    if np.max(step) > 1.01 * dt or np.min(step) < 0.99 * dt:
        grid = t[0] + dt * np.arange(int(math.floor((t[-1] - t[0]) / dt + 1e-6)) + 1)
    else:
        grid = t
    ok_s, ok_T = np.isfinite(speed), np.isfinite(torque)
    T = np.interp(grid, t[ok_T], torque[ok_T])
    w = np.interp(grid, t[ok_s], speed[ok_s])
    # A resampled step is measured when both neighbouring samples are.
    idx = np.clip(np.searchsorted(t, grid), 1, t.size - 1)
    measured = ok_s[idx] & ok_s[idx - 1] | np.isin(grid, t[ok_s])
    return grid, w, T, measured


def estimate_bit_speed(t, speed, torque, layout, I_td: float = 90.0, elements: int = 30,
                       damping_ratios=(0.1, 0.2), speed_noise: float | None = None,
                       torque_noise: float | None = None, bit_walk: float | None = None,
                       window: float = 0.5, max_gap: float = 1.0, band: float = 1e-3,
                       steady: float = 0.1) -> dict:
    """The bit speed estimated from the top drive's speed and motor torque.

    Parameters
    ----------
    t : array_like
        Times [s], strictly increasing.
    speed : array_like
        The top drive's (the string's top) speed [rad/s].
    torque : array_like
        The motor torque [N m] (the string's torque plus ``I_td`` times the
        drive's acceleration).
    layout : StringLayout
        The string.
    I_td, elements, damping_ratios
        As for :func:`torsional_model`.
    speed_noise, torque_noise : float, optional
        Standard deviations of the measurement noise [rad/s], [N m]; default
        1 % of the mean absolute speed and 2 % of the mean absolute torque.
    bit_walk : float, optional
        The bit torque's random-walk intensity [N m/sqrt(s)]; default a
        tenth of the mean absolute torque per sqrt(s) (chosen on simulated runs:
        note D9 of docs/physics.md; larger follows the bit's stick-slip steps
        sooner and lets more noise through in steady drilling).
    window : float
        The share of the record at its end the statistics are taken over.
    max_gap : float
        The longest gap [s] of missing (NaN) samples bridged.
    band : float
        The stick-slip band [rad/s] of the statistics.
    steady : float
        An estimated severity below this is taken as steady: no period (the
        estimate's noise gives a steady bit a severity of a few hundredths).

    Returns
    -------
    dict
        ``t`` (the times estimated at, the data's or the resampled even
        ones), ``bit_speed`` [rad/s], ``bit_torque`` [N m], ``string_torque``
        (at the top) [N m], ``statistics``
        (:func:`~bondgraph_models.drilling.bit_speed_statistics` of the
        estimate, with ``breakaway_time`` and ``speed_sigma``, the estimate's
        standard deviation at the bit [rad/s] from the smoother's covariance;
        speeds within twice it of zero count as stuck), ``dt`` [s], ``noise`` (the three
        intensities used) and ``gaps`` (samples without a speed update).
    """
    from .drilling.statistics import bit_speed_statistics, breakaway_time
    grid, w, T, measured = prepare(t, speed, torque, max_gap)
    model = torsional_model(layout, I_td, elements, damping_ratios)
    dt = float(grid[1] - grid[0])
    sw = SPEED_NOISE * max(float(np.mean(np.abs(w))), 1e-3) if speed_noise is None \
        else float(speed_noise)
    sT = TORQUE_NOISE * max(float(np.mean(np.abs(T))), 1.0) if torque_noise is None \
        else float(torque_noise)
    qb = BIT_TORQUE_WALK * max(float(np.mean(np.abs(T))), 1.0) if bit_walk is None \
        else float(bit_walk)
    for name, v in (("speed_noise", sw), ("torque_noise", sT), ("bit_walk", qb)):
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(f"estimate_bit_speed: {name}={v!r}; expected a number > 0")
    N = model.n
    n = model.A.shape[0]
    # The torque's sample noise sT as white noise of intensity sT^2 dt.
    # Model error: a torque noise on every node of MODEL_NOISE times the bit
    # torque's walk, as accelerations (divided by the node inertias).
    q_nodes = (MODEL_NOISE * qb / model.inertia) ** 2
    Phi, Gamma, Q = _discrete(model.A, model.b, dt, sT ** 2 * dt, qb ** 2, n - 1, q_nodes)
    H = np.zeros((1, n))
    H[0, model.speed_index(0)] = 1.0
    R = np.array([[sw ** 2]])
    P = stationary_covariance(Phi, H, Q, R)
    S = float((H @ P @ H.T + R)[0, 0])
    Kg = (P @ H.T / S).ravel()
    Pf = P - np.outer(Kg, H @ P)
    smooth = np.linalg.solve(P.T, (Pf @ Phi.T).T).T          # Pf Phi^T P^-1
    x = np.zeros(n)
    x[:N] = T[0] / model.stiffness
    x[N:2 * N + 1] = w[0]
    x[-1] = T[0]
    steps = grid.size
    xf = np.empty((steps, n))
    xp = np.empty((steps, n))
    for i in range(steps):
        xp[i] = x
        if measured[i]:
            x = x + Kg * (w[i] - x[N])
        xf[i] = x
        x = Phi @ x + Gamma * T[i]
    xs = np.empty_like(xf)
    xs[-1] = xf[-1]
    for i in range(steps - 2, -1, -1):
        xs[i] = xf[i] + smooth @ (xs[i + 1] - xp[i + 1])
    bit = xs[:, model.speed_index(N)]
    # The smoothed estimate's standard deviation at the bit (the stationary
    # smoother's covariance, Ps = Pf + As (Ps - P) As^T): a stuck bit's
    # estimate scatters by it about zero, so the stuck speed of the
    # statistics is twice it (when that is above their own).
    from scipy.linalg import solve_discrete_lyapunov
    Ps = solve_discrete_lyapunov(smooth, Pf - smooth @ P @ smooth.T)
    sigma = math.sqrt(max(float(Ps[model.speed_index(N), model.speed_index(N)]), 0.0))
    stuck_band = max(band, 0.2 * sigma)          # the statistics' stuck speed is 10 band
    stats = bit_speed_statistics(grid, bit, band=stuck_band, window=window, steady=steady)
    stats["breakaway_time"] = breakaway_time(grid, bit, band=stuck_band)
    stats["speed_sigma"] = sigma
    return dict(t=grid, bit_speed=bit, bit_torque=xs[:, -1],
                string_torque=model.stiffness[0] * xs[:, 0], statistics=stats, dt=dt,
                noise=dict(speed=sw, torque=sT, bit_walk=qb),
                gaps=int(np.count_nonzero(~measured)))
