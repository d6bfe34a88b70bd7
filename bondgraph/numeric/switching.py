"""The stick-slip efforts of a right-hand side evaluation (numeric; the method is
in :mod:`bondgraph.elements.friction` and :mod:`bondgraph.numeric.stages`).

:func:`solve_switching` is the Python implementation; :data:`SWITCHING_C`
the same algorithm in C, compiled with the generated model.
"""

import numpy as np

from ..exceptions import SimulationError

__all__ = ["solve_switching", "SWITCHING_C"]


def solve_switching(phi, phi_t, slip, static, band, R, Fx, Fv, W, xdot0, msolve, names=()):
    """The switching efforts ``tau`` (one per stick-slip element).

    Parameters
    ----------
    phi, phi_t, slip, static, band : ndarray (m,)
        Each element's flow, its explicit time derivative, the sliding
        effort, the static limit and the speed band.
    R : ndarray (n, m)
        ``d(dx/dt)/d tau``.
    Fx : ndarray (m, n); Fv : ndarray (m, n_v) or None; W : ndarray (n_v, n) or None
    xdot0 : ndarray (n,)
        The rates at ``tau = 0``.
    msolve : callable or None
        ``msolve(B)`` returns ``M^{-1} B`` with the factor of this evaluation.

    Returns
    -------
    ndarray (m,)
    """
    stick = np.abs(phi) <= band
    if not stick.any():
        return np.asarray(slip, dtype=float).copy()
    cols = np.column_stack([xdot0, R])
    G = Fx @ cols
    if Fv is not None and W is not None and W.size:
        G = G + Fv @ msolve(W @ cols)
    a0, A = G[:, 0] + phi_t, G[:, 1:]
    m = phi.size
    stick = np.abs(phi) <= band
    tau = np.where(stick, 0.0, slip)
    free = stick.copy()
    for _ in range(m + 1):
        S = np.flatnonzero(free)
        if S.size == 0:
            break
        rest = ~free
        rhs = -(a0[S] + A[np.ix_(S, rest)] @ tau[rest])
        try:
            tS = np.linalg.solve(A[np.ix_(S, S)], rhs)
        except np.linalg.LinAlgError:
            who = [names[i] for i in S] if names else list(S)
            raise SimulationError(
                f"stick-slip element(s) {who}: the efforts that would hold their flows still "
                f"are not determined (their flows do not respond to them independently)") \
                from None
        tau[S] = tS
        over = np.abs(tS) > static[S]
        if not over.any():
            break
        k = S[over]
        tau[k] = static[k] * np.sign(tS[over])
        free[k] = False
    return tau


#: C implementation (prefix ``PREFIX``; NS, NX, NV from the generated model).
#: ``G`` holds ``[x0_dot, R]`` (n x (m+1), column-major by column), and the
#: caller supplies the products; this routine does the selection.
SWITCHING_C = r"""
/* Stick-slip efforts (bondgraph.numeric.switching): given a0 (m) and A (m x m,
   row-major) with dphi/dt = a0 + A tau, choose tau: sliding elements take
   their slip law, sticking ones hold their flow still up to the static limit. */
static int PREFIX_select_tau(int m, const double *phi, const double *slip,
                             const double *stat, const double *band, const double *a0,
                             const double *A, double *tau)
{
    int freev[PREFIX_NS > 0 ? PREFIX_NS : 1];
    for (int k = 0; k < m; ++k) {
        freev[k] = fabs(phi[k]) <= band[k];
        tau[k] = freev[k] ? 0.0 : slip[k];
    }
    for (int it = 0; it <= m; ++it) {
        int S[PREFIX_NS > 0 ? PREFIX_NS : 1], ns = 0;
        for (int k = 0; k < m; ++k) if (freev[k]) S[ns++] = k;
        if (!ns) break;
        double B[(PREFIX_NS > 0 ? PREFIX_NS : 1) * (PREFIX_NS > 0 ? PREFIX_NS : 1)];
        double r[PREFIX_NS > 0 ? PREFIX_NS : 1];
        for (int i = 0; i < ns; ++i) {
            double s = a0[S[i]];
            for (int k = 0; k < m; ++k) if (!freev[k]) s += A[S[i]*m + k] * tau[k];
            r[i] = -s;
            for (int j = 0; j < ns; ++j) B[i*ns + j] = A[S[i]*m + S[j]];
        }
        /* Gaussian elimination with partial pivoting (ns is small). */
        for (int c = 0; c < ns; ++c) {
            int best = c;
            for (int q = c + 1; q < ns; ++q)
                if (fabs(B[q*ns + c]) > fabs(B[best*ns + c])) best = q;
            if (B[best*ns + c] == 0.0) return BG_SWITCH_SINGULAR;
            if (best != c) {
                for (int k = 0; k < ns; ++k) {
                    double tmp = B[c*ns + k]; B[c*ns + k] = B[best*ns + k]; B[best*ns + k] = tmp;
                }
                double tmp = r[c]; r[c] = r[best]; r[best] = tmp;
            }
            for (int q = c + 1; q < ns; ++q) {
                const double f = B[q*ns + c] / B[c*ns + c];
                for (int k = c; k < ns; ++k) B[q*ns + k] -= f * B[c*ns + k];
                r[q] -= f * r[c];
            }
        }
        for (int i = ns - 1; i >= 0; --i) {
            double s = r[i];
            for (int k = i + 1; k < ns; ++k) s -= B[i*ns + k] * r[k];
            r[i] = s / B[i*ns + i];
        }
        int over = 0;
        for (int i = 0; i < ns; ++i) tau[S[i]] = r[i];
        for (int i = 0; i < ns; ++i) {
            const int k = S[i];
            if (fabs(r[i]) > stat[k]) {
                tau[k] = r[i] > 0 ? stat[k] : -stat[k];
                freev[k] = 0;
                over = 1;
            }
        }
        if (!over) break;
    }
    return BG_OK;
}
"""
