"""Mode shapes of the fixed-free drill string and their modal integrals.

The string is described in the normalised coordinate ``s = z / L`` in
``[0, 1]``, ``s = 0`` at the top drive (clamped) and ``s = 1`` at the bit
(free). Three families of assumed modes are used (paper eqs. 4-9):

* lateral bending, fixed-free Euler-Bernoulli beam (eq. 4, physics note 2)::

      N_n(s) = cos(b s) - cosh(b s) - sigma_n (sin(b s) - sinh(b s)),
      sigma_n = (cos b + cosh b) / (sin b + sinh b),   b = beta_n,

  with ``cos(beta_n) cosh(beta_n) = -1``. This normalisation gives
  ``int_0^1 N_m N_n ds = delta_mn`` and ``N_n(1) = 2 (-1)^n``;

* axial (bar) and torsional (shaft) fixed-free modes (eq. 5 with the index
  corrected, physics note 1)::

      Z_n(s) = Y_n(s) = sin(gamma_n s),   gamma_n = (2n - 1) pi / 2,

  with amplitude 1, as printed, so that ``int_0^1 Z_n^2 ds = 1/2`` and
  ``|Z_n(1)| = 1``: the modal coordinate is the (signed) tip amplitude.

All functions here are plain numpy; nothing here is symbolic.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = [
    "gauss_legendre",
    "lateral_betas",
    "lateral_sigmas",
    "lateral_shapes",
    "sine_wavenumbers",
    "sine_shapes",
    "MODE_INDICES",
    "ModalIntegrals",
    "modal_integrals",
    "quadrature_integral",
]

#: Node count of the dense rule used for modal integrals. The integrands
#: are entire functions whose bandwidth is at most ~2 beta_16 ~ 100 rad on
#: [0, 1]; 256 Gauss nodes integrate them to machine precision.
DENSE_NODES = 256


@lru_cache(maxsize=64)
def _gauss_legendre_cached(n: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    s = 0.5 * (x + 1.0)
    w = 0.5 * w
    s.setflags(write=False)
    w.setflags(write=False)
    return s, w


def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on ``[0, 1]``.

    Parameters
    ----------
    n : int
        Number of nodes, ``n >= 1``. The rule is exact for polynomials of
        degree ``2 n - 1``.

    Returns
    -------
    s, w : ndarray, shape (n,)
        Nodes in increasing order and positive weights summing to 1
        (read-only arrays, shared between calls).

    Examples
    --------
    >>> s, w = gauss_legendre(3)
    >>> float(round(w @ s**5, 15))
    0.166666666666667
    """
    n = int(n)
    if n < 1:
        raise ValueError(f"quadrature node count n={n!r}; expected an integer >= 1")
    return _gauss_legendre_cached(n)


def _beta_residual(beta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    # cos b cosh b = -1 divided by cosh b: cos b + sech b = 0. Unlike the
    # product form this stays O(1) for large b, so Newton neither overflows
    # nor loses the root in rounding of cosh.
    e = np.exp(-beta)
    sech = 2.0 * e / (1.0 + e * e)
    tanh = (1.0 - e * e) / (1.0 + e * e)
    f = np.cos(beta) + sech
    df = -np.sin(beta) - tanh * sech
    return f, df


def lateral_betas(n: int) -> np.ndarray:
    """First ``n`` roots of ``cos(beta) cosh(beta) = -1`` (fixed-free beam).

    Parameters
    ----------
    n : int
        Number of roots, ``n >= 0``.

    Returns
    -------
    ndarray, shape (n,)
        ``beta_1 < beta_2 < ...``: 1.875104068711961, 4.694091132974175,
        7.854757438237613, 10.99554073487547, ..., tending to
        ``(2k - 1) pi / 2``. Accurate to about 1e-15 relative.

    Notes
    -----
    Newton's method on the overflow-free form ``cos b + 1/cosh b = 0``,
    started at the asymptote ``(2k - 1) pi / 2``; the roots are at distance
    at most 0.31 from it, well inside the basin of attraction.

    Examples
    --------
    >>> [round(float(b), 12) for b in lateral_betas(2)]
    [1.875104068712, 4.694091132974]
    """
    n = int(n)
    if n < 0:
        raise ValueError(f"number of lateral modes n={n!r}; expected an integer >= 0")
    beta = (2.0 * np.arange(1, n + 1) - 1.0) * np.pi / 2.0
    for _ in range(60):
        f, df = _beta_residual(beta)
        step = f / df
        beta = beta - step
        if np.all(np.abs(step) <= 1e-16 * beta):
            break
    # One more step costs nothing and removes the last rounding of the test.
    f, df = _beta_residual(beta)
    return beta - f / df


def lateral_sigmas(betas: np.ndarray) -> np.ndarray:
    """The coefficient ``sigma_n = (cos b + cosh b) / (sin b + sinh b)``.

    Evaluated with ``e = exp(-b)`` so that nothing overflows; ``sigma``
    tends to 1 as ``b`` grows.
    """
    b = np.asarray(betas, dtype=float)
    e = np.exp(-b)
    return (1.0 + e * e + 2.0 * e * np.cos(b)) / (1.0 - e * e + 2.0 * e * np.sin(b))


def _lateral_coefficients(betas: np.ndarray):
    b = np.asarray(betas, dtype=float)
    e = np.exp(-b)
    sigma = lateral_sigmas(b)
    # (1 - sigma) e^b / 2 written without the cancellation 1 - sigma ~ 2e:
    # 1 - sigma = 2 e (sin b - cos b - e) / (1 - e^2 + 2 e sin b).
    c_grow = (np.sin(b) - np.cos(b) - e) / (1.0 - e * e + 2.0 * e * np.sin(b))
    d_decay = 0.5 * (1.0 + sigma)
    return sigma, c_grow, d_decay


def lateral_shapes(n: int, s, derivative: int = 0) -> np.ndarray:
    """Fixed-free Euler-Bernoulli mode shapes ``N_k`` and their derivatives.

    Paper eq. (4), physics note 2. The hyperbolic terms are rewritten as::

        N_k(s) = cos(b s) - sigma sin(b s)
                 - (1 + sigma)/2 * exp(-b s)
                 - [(1 - sigma) e^b / 2] * exp(b (s - 1)),

    where every factor is O(1) for ``s`` in ``[0, 1]``; the bracket is
    evaluated without cancellation. The result is accurate to ~1e-14
    (relative to ``beta^derivative``) for ``k <= 16`` and beyond.

    Parameters
    ----------
    n : int
        Number of modes.
    s : array_like
        Normalised positions ``z / L``, normally in ``[0, 1]``.
    derivative : int, optional
        Order ``0..4`` of the derivative with respect to ``s`` (not ``z``:
        divide by ``L**derivative`` for ``z``-derivatives).

    Returns
    -------
    ndarray, shape (n,) + shape(s)
        ``out[k - 1]`` is ``d^j N_k / ds^j`` at ``s``. Dimensionless.

    Examples
    --------
    >>> [round(float(v), 12) for v in lateral_shapes(3, 1.0)]   # tip: (-1)^k 2
    [-2.0, 2.0, -2.0]
    """
    derivative = int(derivative)
    if not 0 <= derivative <= 4:
        raise ValueError(f"derivative={derivative!r}; expected an integer in 0..4")
    s = np.asarray(s, dtype=float)
    b = lateral_betas(n).reshape((-1,) + (1,) * s.ndim)
    sigma, c_grow, d_decay = (a.reshape(b.shape) for a in _lateral_coefficients(b))
    phase = b * s + derivative * np.pi / 2.0
    out = (
        np.cos(phase)
        - sigma * np.sin(phase)
        - d_decay * (-1.0) ** derivative * np.exp(-b * s)
        - c_grow * np.exp(b * (s - 1.0))
    )
    return out * b**derivative


#: Index conventions of the sine family (physics note 1): ``"corrected"``
#: ``(2k - 1) pi / 2`` (default; the fixed-free bar and shaft), ``"paper"`` the
#: printed ``(2k + 1) pi / 2``, which skips the fundamental.
MODE_INDICES = ("corrected", "paper")


def sine_wavenumbers(n: int, index: str = "corrected") -> np.ndarray:
    """``gamma_k = (2k - 1) pi / 2`` for ``k = 1..n`` (physics note 1).

    ``index="paper"`` gives the printed eq. (5), ``(2k + 1) pi / 2``: the same
    family shifted by one, without the fundamental. Both are orthogonal on
    ``[0, 1]`` and satisfy the fixed-free boundary conditions.
    """
    n = int(n)
    if n < 0:
        raise ValueError(f"number of modes n={n!r}; expected an integer >= 0")
    if index not in MODE_INDICES:
        raise ValueError(f"mode index {index!r}; expected one of {MODE_INDICES}")
    shift = -1.0 if index == "corrected" else 1.0
    return (2.0 * np.arange(1, n + 1) + shift) * np.pi / 2.0


def sine_shapes(n: int, s, derivative: int = 0, index: str = "corrected") -> np.ndarray:
    """Axial and torsional fixed-free shapes ``sin(gamma_k s)`` and derivatives.

    Paper eq. (5) with the index corrected to ``(2k - 1)`` (physics note 1;
    ``index="paper"`` for the printed ``(2k + 1)``).
    Amplitude 1 as in the paper: ``int_0^1 Z_k^2 ds = 1/2`` and
    ``|Z_k(1)| = 1``, so a modal coordinate is the (signed) tip amplitude.

    Parameters
    ----------
    n : int
        Number of modes.
    s : array_like
        Normalised positions.
    derivative : int, optional
        Order ``>= 0`` of the ``s``-derivative.
    index : {"corrected", "paper"}, optional
        Wavenumber convention, see :func:`sine_wavenumbers`.

    Returns
    -------
    ndarray, shape (n,) + shape(s)
    """
    derivative = int(derivative)
    if derivative < 0:
        raise ValueError(f"derivative={derivative!r}; expected an integer >= 0")
    s = np.asarray(s, dtype=float)
    g = sine_wavenumbers(n, index).reshape((-1,) + (1,) * s.ndim)
    return g**derivative * np.sin(g * s + derivative * np.pi / 2.0)


def quadrature_integral(func, nodes: int = DENSE_NODES) -> np.ndarray:
    """Integrate ``func(s)`` over ``[0, 1]`` with a Gauss-Legendre rule.

    Parameters
    ----------
    func : callable
        Maps an array of nodes, shape (K,), to values of shape (..., K).
    nodes : int, optional
        Number of Gauss nodes.

    Returns
    -------
    ndarray
        ``sum_k w_k func(s_k)`` over the last axis.
    """
    s, w = gauss_legendre(nodes)
    return np.asarray(func(s)) @ w


@dataclass(frozen=True)
class ModalIntegrals:
    """Constant modal integrals over ``s`` in ``[0, 1]`` (dimensionless).

    Attributes
    ----------
    lateral_mean : ndarray (n_lat,)
        ``int N_i ds``.
    lateral_gram : ndarray (n_lat, n_lat)
        ``int N_i N_j ds`` (identity by the normalisation).
    lateral_curvature : ndarray (n_lat, n_lat)
        ``int N_i'' N_j'' ds`` (``diag(beta_i^4)``), stiffness of eq. 18.
    sine_mean : ndarray (n_sin,)
        ``int Z_i ds`` (also for ``Y``).
    sine_gram : ndarray (n_sin, n_sin)
        ``int Z_i Z_j ds``.
    sine_slope : ndarray (n_sin, n_sin)
        ``int Z_i' Z_j' ds``, stiffness of eq. 18.
    method : str
        ``"quadrature"`` or ``"closed"``.
    """

    lateral_mean: np.ndarray
    lateral_gram: np.ndarray
    lateral_curvature: np.ndarray
    sine_mean: np.ndarray
    sine_gram: np.ndarray
    sine_slope: np.ndarray
    method: str


def modal_integrals(n_lateral: int, n_sine: int, method: str = "closed",
                    nodes: int = DENSE_NODES, index: str = "corrected") -> ModalIntegrals:
    """Modal integrals of the lateral and sine families.

    Parameters
    ----------
    n_lateral, n_sine : int
        Numbers of lateral and of sine (axial/torsional) modes.
    method : {"closed", "quadrature"}, optional
        ``"closed"`` uses the exact values: orthogonality
        (``int N_i N_j = delta_ij``, ``int N_i'' N_j'' = beta_i^4 delta_ij``,
        ``int Z_i Z_j = delta_ij / 2``, ``int Z_i' Z_j' = gamma_i^2 delta_ij / 2``),
        ``int Z_i = 1 / gamma_i`` and, from ``N'''' = beta^4 N`` with
        ``N'''(1) = 0``, ``int N_i = -N_i'''(0) / beta_i^4 = -2 sigma_i / beta_i``.
        Exact zeros keep symbolic expressions short. ``"quadrature"``
        evaluates every integral with a ``nodes``-point Gauss rule; the tests
        check that both agree to ~1e-13.
    nodes : int, optional
        Node count for ``"quadrature"``.
    index : {"corrected", "paper"}, optional
        Wavenumbers of the sine family (:func:`sine_wavenumbers`); the closed
        forms hold for both, since ``cos(gamma_k) = 0`` either way.

    Returns
    -------
    ModalIntegrals
    """
    if method == "closed":
        b = lateral_betas(n_lateral)
        g = sine_wavenumbers(n_sine, index)
        return ModalIntegrals(
            lateral_mean=-2.0 * lateral_sigmas(b) / b,
            lateral_gram=np.eye(n_lateral),
            lateral_curvature=np.diag(b**4),
            sine_mean=1.0 / g,
            sine_gram=0.5 * np.eye(n_sine),
            sine_slope=np.diag(0.5 * g**2),
            method="closed",
        )
    if method == "quadrature":
        s, w = gauss_legendre(nodes)
        n0 = lateral_shapes(n_lateral, s)
        n2 = lateral_shapes(n_lateral, s, 2)
        z0 = sine_shapes(n_sine, s, index=index)
        z1 = sine_shapes(n_sine, s, 1, index=index)
        return ModalIntegrals(
            lateral_mean=n0 @ w,
            lateral_gram=(n0 * w) @ n0.T,
            lateral_curvature=(n2 * w) @ n2.T,
            sine_mean=z0 @ w,
            sine_gram=(z0 * w) @ z0.T,
            sine_slope=(z1 * w) @ z1.T,
            method="quadrature",
        )
    raise ValueError(f"method={method!r}; expected 'closed' or 'quadrature'")
