/* ---- BDF (bondgraph.numeric.implicit) ------------------------------------ */
/* Static C (bondgraph.numeric.static_c), compiled after rk45.c (its context,
   input tables, solution storage and RMS norm) and loops_header() (bg_jacobian). */
#define BG_BDF_MAX_ORDER 5
#define BG_BDF_NEWTON_MAXITER 4

static const double BG_BDF_KAPPA[6] = {0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0};

/* LU with partial pivoting of the column-major n x n matrix A (A[j*n + i] is
   row i, column j), in place: L's multipliers below the diagonal, U on and
   above it. Column-major, every inner loop runs over contiguous memory: the
   rank-1 updates vectorise (elementwise, no reassociation: each entry sees the
   same operations as in a row-major elimination, -O2 alone does not vectorise
   them, 2-3x slower at n = 40), and so do both triangular solves, which
   row-major storage makes a strided loop and a serial dot product. */
#if defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("tree-vectorize")))
#endif
static int bg_lu(int n, double *A, int *piv)
{
    for (int k = 0; k < n; ++k) {
        double *ck = A + (size_t)k*n;
        int best = k;
        double big = fabs(ck[k]);
        for (int i = k + 1; i < n; ++i)
            if (fabs(ck[i]) > big) { big = fabs(ck[i]); best = i; }
        piv[k] = best;
        if (big == 0.0) return 1;
        if (best != k)
            for (int j = 0; j < n; ++j) {
                double *cj = A + (size_t)j*n;
                const double tmp = cj[k]; cj[k] = cj[best]; cj[best] = tmp;
            }
        const double inv = 1.0 / ck[k];
        for (int i = k + 1; i < n; ++i) ck[i] *= inv;
        for (int j = k + 1; j < n; ++j) {
            double *cj = A + (size_t)j*n;
            const double f = cj[k];
            if (f != 0.0)
                for (int i = k + 1; i < n; ++i) cj[i] -= ck[i] * f;
        }
    }
    return 0;
}

#if defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("tree-vectorize")))
#endif
static void bg_lu_solve(int n, const double *LU, const int *piv, double *b)
{
    /* The factor's rows were swapped whole: permute b first, as LAPACK's getrs. */
    for (int k = 0; k < n; ++k)
        if (piv[k] != k) { const double tmp = b[k]; b[k] = b[piv[k]]; b[piv[k]] = tmp; }
    for (int k = 0; k < n; ++k) {
        const double bk = b[k], *ck = LU + (size_t)k*n;
        if (bk != 0.0)
            for (int i = k + 1; i < n; ++i) b[i] -= ck[i] * bk;
    }
    /* Column by column from the last, as the reference BLAS dtrsv. */
    for (int j = n - 1; j >= 0; --j) {
        const double *cj = LU + (size_t)j*n;
        b[j] /= cj[j];
        const double bj = b[j];
        if (bj != 0.0)
            for (int i = 0; i < j; ++i) b[i] -= cj[i] * bj;
    }
}

/* R(order, factor) of scipy.integrate._ivp.bdf.compute_R, (order+1)^2. */
static void bg_bdf_R(int order, double factor, double *R)
{
    const int m = order + 1;
    for (int j = 0; j < m; ++j) R[j] = 1.0;
    for (int i = 1; i < m; ++i) {
        R[i*m] = 0.0;
        for (int j = 1; j < m; ++j)
            R[i*m + j] = R[(i - 1)*m + j] * ((i - 1) - factor * j) / i;
    }
}

/* D[0..order] <- (R U)^T D[0..order] for a step-size change by `factor`. */
static void bg_bdf_change_D(int n, double *D, int order, double factor, double *work)
{
    const int m = order + 1;
    double R[36], U[36], RU[36];
    bg_bdf_R(order, factor, R);
    bg_bdf_R(order, 1.0, U);
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
            double s = 0.0;
            for (int k = 0; k < m; ++k) s += R[i*m + k] * U[k*m + j];
            RU[i*m + j] = s;
        }
    memcpy(work, D, sizeof(double) * m * n);
    for (int j = 0; j < m; ++j)
        for (int l = 0; l < n; ++l) {
            double s = 0.0;
            for (int i = 0; i < m; ++i) s += RU[i*m + j] * work[i*n + l];
            D[j*n + l] = s;
        }
}

typedef struct {
    int n;
    double *D, *J, *LU, *work, *y_pred, *psi, *y, *d, *f, *dy, *scale;
    int *piv;
} bg_bdf_ws;

static void bg_bdf_free(bg_bdf_ws *w)
{
    free(w->D); free(w->J); free(w->LU); free(w->work); free(w->y_pred); free(w->psi);
    free(w->y); free(w->d); free(w->f); free(w->dy); free(w->scale); free(w->piv);
}

static int bg_bdf_alloc(bg_bdf_ws *w, int n)
{
    const size_t v = sizeof(double) * (size_t)(n > 0 ? n : 1);
    memset(w, 0, sizeof(*w));
    w->n = n;
    w->D = (double *)malloc(v * (BG_BDF_MAX_ORDER + 3));
    w->J = (double *)malloc(v * (size_t)(n > 0 ? n : 1));
    w->LU = (double *)malloc(v * (size_t)(n > 0 ? n : 1));
    w->work = (double *)malloc(v * (BG_BDF_MAX_ORDER + 3));
    w->y_pred = (double *)malloc(v); w->psi = (double *)malloc(v);
    w->y = (double *)malloc(v); w->d = (double *)malloc(v);
    w->f = (double *)malloc(v); w->dy = (double *)malloc(v);
    w->scale = (double *)malloc(v);
    w->piv = (int *)malloc(sizeof(int) * (size_t)(n > 0 ? n : 1));
    if (!w->D || !w->J || !w->LU || !w->work || !w->y_pred || !w->psi || !w->y || !w->d ||
        !w->f || !w->dy || !w->scale || !w->piv) { bg_bdf_free(w); return -5; }
    return 0;
}

/* Simplified Newton on the BDF system (scipy's solve_bdf_system); `gain` scales
   each correction (1, or CVODE's 2/(1 + c/c_LU) for an LU built with c_LU).
   Returns 1 if converged, 0 if not, -2 if the right-hand side failed. */
static int bg_bdf_newton(bg_ctx *c, bg_bdf_ws *w, double t_new, double cc, double gain,
                         double tol, int *n_iter)
{
    const int n = w->n;
    double dy_norm_old = -1.0;
    int k, converged = 0;
    for (int i = 0; i < n; ++i) { w->d[i] = 0.0; w->y[i] = w->y_pred[i]; }
    for (k = 0; k < BG_BDF_NEWTON_MAXITER; ++k) {
        if (bg_f(c, t_new, w->y, w->f)) return -2;
        int finite = 1;
        for (int i = 0; i < n; ++i) if (!isfinite(w->f[i])) { finite = 0; break; }
        if (!finite) break;
        for (int i = 0; i < n; ++i) w->dy[i] = cc * w->f[i] - w->psi[i] - w->d[i];
        bg_lu_solve(n, w->LU, w->piv, w->dy);
        if (gain != 1.0) for (int i = 0; i < n; ++i) w->dy[i] *= gain;
        const double dy_norm = bg_rms(n, w->dy, w->scale);
        const double rate = dy_norm_old < 0.0 ? -1.0 : dy_norm / dy_norm_old;
        if (rate >= 0.0 && (rate >= 1.0 ||
                pow(rate, BG_BDF_NEWTON_MAXITER - k) / (1.0 - rate) * dy_norm > tol)) break;
        for (int i = 0; i < n; ++i) { w->y[i] += w->dy[i]; w->d[i] += w->dy[i]; }
        if (dy_norm == 0.0 || (rate >= 0.0 && rate / (1.0 - rate) * dy_norm < tol)) {
            converged = 1;
            break;
        }
        dy_norm_old = dy_norm;
    }
    *n_iter = k < BG_BDF_NEWTON_MAXITER ? k + 1 : BG_BDF_NEWTON_MAXITER;
    return converged;
}

static int bg_bdf_jac(bg_ctx *c, double t, const double *y, double *J, long *njev)
{
    bg_inputs(c, t);
    ++*njev;
    const int rc = bg_jacobian(t, y, c->u, c->p, c->z, J);
    if (rc) c->rc = rc;
    return rc;
}

/* Dense output of the last step at t (scipy's BdfDenseOutput). */
static void bg_bdf_dense(int n, const double *D, int order, double t_now, double h, double t,
                         double *out)
{
    double prod = 1.0;
    for (int i = 0; i < n; ++i) out[i] = D[i];
    for (int k = 0; k < order; ++k) {
        prod *= (t - (t_now - h * k)) / (h * (1 + k));
        for (int i = 0; i < n; ++i) out[i] += D[(k + 1)*n + i] * prod;
    }
}

/* opts (may be NULL): [0] jac_max_age (steps; 0: on Newton failure only),
   [1] lu_tolerance (0: refactor at every change of h/alpha), as scipy. */
int bg_integrate_bdf(double t0, double t1, const double *y0, const double *p,
                     const long *u_n, const double *u_t, const double *u_v, double *z,
                     double rtol, const double *atol, double max_step, double first_step,
                     long n_eval, const double *t_eval, const double *opts, bg_solution *sol)
{
    const int n = bg_nx;
    const long jac_max_age = opts ? (long)opts[0] : 0;
    const double lu_tol = opts ? opts[1] : 0.0;
    double u_now[bg_nu > 0 ? bg_nu : 1];
    bg_ctx c = {p, u_n, u_t, u_v, u_now, z, 0, 0};
    bg_bdf_ws w;
    double gamma[BG_BDF_MAX_ORDER + 1], alpha[BG_BDF_MAX_ORDER + 1];
    double err_const[BG_BDF_MAX_ORDER + 2];
    long ie = 0, jac_age = 0;
    sol->status = 0; sol->rhs_code = 0; sol->nsteps = sol->nrejected = 0;
    sol->njev = sol->nlu = 0;
    sol->t_last = t0;
    sol->bad_state = -1; sol->t_bad = t0;
    if (bg_bdf_alloc(&w, n)) { sol->status = -5; return -5; }
    gamma[0] = 0.0;
    for (int k = 1; k <= BG_BDF_MAX_ORDER; ++k) gamma[k] = gamma[k - 1] + 1.0 / k;
    for (int k = 0; k <= BG_BDF_MAX_ORDER; ++k) {
        alpha[k] = (1.0 - BG_BDF_KAPPA[k]) * gamma[k];
        err_const[k] = BG_BDF_KAPPA[k] * gamma[k] + 1.0 / (k + 1);
    }
    err_const[BG_BDF_MAX_ORDER + 1] = 0.0;   /* unused */
    double *D = w.D;
    double t = t0;
    const double newton_tol = fmax(10.0 * 2.220446049250313e-16 / rtol,
                                   fmin(0.03, sqrt(rtol)));
#define BG_BDF_FAIL(code) { sol->status = (code); sol->rhs_code = c.rc; sol->nfev = c.nfev; \
                            sol->t_last = t; bg_bdf_free(&w); return sol->status; }
    for (int i = 0; i < n; ++i) D[i] = y0[i];
    if (bg_f(&c, t, D, w.f)) BG_BDF_FAIL(-2)
    double h_abs;
    if (first_step > 0.0) h_abs = first_step;
    else {
        /* scipy.integrate._ivp.common.select_initial_step, order 1. */
        const double L = fabs(t1 - t0);
        for (int i = 0; i < n; ++i) w.scale[i] = atol[i] + fabs(D[i]) * rtol;
        const double d0 = bg_rms(n, D, w.scale), d1 = bg_rms(n, w.f, w.scale);
        double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
        if (h0 > L) h0 = L;
        for (int i = 0; i < n; ++i) w.y[i] = D[i] + h0 * w.f[i];
        if (bg_f(&c, t + h0, w.y, w.dy)) BG_BDF_FAIL(-2)
        for (int i = 0; i < n; ++i) w.dy[i] -= w.f[i];
        const double d2 = bg_rms(n, w.dy, w.scale) / h0;
        const double h1 = (d1 <= 1e-15 && d2 <= 1e-15) ? fmax(1e-6, h0 * 1e-3)
                          : pow(0.01 / fmax(d1, d2), 1.0 / 2.0);
        h_abs = fmin(fmin(100 * h0, h1), fmin(L, max_step));
    }
    for (int i = 0; i < n; ++i) D[n + i] = w.f[i] * h_abs;
    if (bg_bdf_jac(&c, t, D, w.J, &sol->njev)) BG_BDF_FAIL(-2)
    int order = 1, n_equal_steps = 0, lu_ok = 0;
    double c_lu = 0.0;
    if (n_eval == 0) { if (bg_push(sol, t, D)) BG_BDF_FAIL(-3) }
    while (t < t1) {
        const double min_step = 10 * fabs(nextafter(t, INFINITY) - t);
        if (h_abs > max_step) {
            bg_bdf_change_D(n, D, order, max_step / h_abs, w.work);
            h_abs = max_step;
            n_equal_steps = 0;
        } else if (h_abs < min_step) {
            bg_bdf_change_D(n, D, order, min_step / h_abs, w.work);
            h_abs = min_step;
            n_equal_steps = 0;
        }
        int current_jac = 0;
        if (jac_max_age > 0 && jac_age >= jac_max_age) {
            if (bg_bdf_jac(&c, t, D, w.J, &sol->njev)) BG_BDF_FAIL(-2)
            jac_age = 0;
            lu_ok = 0;
            current_jac = 1;
        }
        int accepted = 0, n_iter = 0;
        double t_new = t, error_norm = 0.0, safety = 0.9;
        while (!accepted) {
            if (h_abs < min_step) BG_BDF_FAIL(-1)
            double h = h_abs;
            t_new = t + h;
            if (t_new - t1 > 0) {
                t_new = t1;
                bg_bdf_change_D(n, D, order, fabs(t_new - t) / h_abs, w.work);
                n_equal_steps = 0;
                if (lu_tol <= 0.0) lu_ok = 0;
            }
            h = t_new - t;
            h_abs = fabs(h);
            for (int i = 0; i < n; ++i) {
                double s = 0.0, q = 0.0;
                for (int k = 0; k <= order; ++k) s += D[k*n + i];
                for (int k = 1; k <= order; ++k) q += D[k*n + i] * gamma[k];
                w.y_pred[i] = s;
                w.psi[i] = q / alpha[order];
                w.scale[i] = atol[i] + rtol * fabs(s);
            }
            const double cc = h / alpha[order];
            int converged = 0;
            for (;;) {
                if (lu_ok && lu_tol > 0.0 && fabs(cc / c_lu - 1.0) > lu_tol) lu_ok = 0;
                if (!lu_ok) {
                    /* I - cc J, column-major (J is row-major). */
                    for (int i = 0; i < n; ++i)
                        for (int j = 0; j < n; ++j) w.LU[j*n + i] = -cc * w.J[i*n + j];
                    for (int i = 0; i < n; ++i) w.LU[i*n + i] += 1.0;
                    sol->nlu++;
                    if (bg_lu(n, w.LU, w.piv)) { converged = 0; lu_ok = 0; break; }
                    lu_ok = 1;
                    c_lu = cc;
                }
                const double gain = (lu_tol > 0.0 && cc != c_lu) ? 2.0 / (1.0 + cc / c_lu) : 1.0;
                converged = bg_bdf_newton(&c, &w, t_new, cc, gain, newton_tol, &n_iter);
                if (converged < 0) BG_BDF_FAIL(-2)
                if (converged) break;
                if (lu_tol > 0.0 && cc != c_lu) { lu_ok = 0; continue; }   /* stale c */
                if (current_jac) break;
                if (bg_bdf_jac(&c, t_new, w.y_pred, w.J, &sol->njev)) BG_BDF_FAIL(-2)
                jac_age = 0;
                lu_ok = 0;
                current_jac = 1;
            }
            if (!converged) {
                h_abs *= 0.5;
                bg_bdf_change_D(n, D, order, 0.5, w.work);
                n_equal_steps = 0;
                lu_ok = 0;
                sol->nrejected++;
                continue;
            }
            safety = 0.9 * (2 * BG_BDF_NEWTON_MAXITER + 1) / (2 * BG_BDF_NEWTON_MAXITER + n_iter);
            for (int i = 0; i < n; ++i) {
                w.scale[i] = atol[i] + rtol * fabs(w.y[i]);
                w.dy[i] = err_const[order] * w.d[i];
            }
            error_norm = bg_rms(n, w.dy, w.scale);
            if (error_norm > 1) {
                const double factor = fmax(0.2, safety * pow(error_norm, -1.0 / (order + 1)));
                h_abs *= factor;
                bg_bdf_change_D(n, D, order, factor, w.work);
                n_equal_steps = 0;
                sol->nrejected++;
                /* No convergence trouble: the LU is kept (scipy does too). */
            } else {
                accepted = 1;
            }
        }
        n_equal_steps++;
        sol->nsteps++;
        jac_age++;
        const double t_old = t;
        t = t_new;
        /* Differences of the new interpolating polynomial. */
        for (int i = 0; i < n; ++i) {
            D[(order + 2)*n + i] = w.d[i] - D[(order + 1)*n + i];
            D[(order + 1)*n + i] = w.d[i];
        }
        for (int k = order; k >= 0; --k)
            for (int i = 0; i < n; ++i) D[k*n + i] += D[(k + 1)*n + i];
        if (n_equal_steps >= order + 1) {
            double norms[3], best = -1.0;
            int best_k = 1;
            norms[1] = error_norm;
            if (order > 1) {
                for (int i = 0; i < n; ++i) w.dy[i] = err_const[order - 1] * D[order*n + i];
                norms[0] = bg_rms(n, w.dy, w.scale);
            } else norms[0] = INFINITY;
            if (order < BG_BDF_MAX_ORDER) {
                for (int i = 0; i < n; ++i) w.dy[i] = err_const[order + 1] * D[(order + 2)*n + i];
                norms[2] = bg_rms(n, w.dy, w.scale);
            } else norms[2] = INFINITY;
            for (int k = 0; k < 3; ++k) {
                const double f = norms[k] == 0.0 ? INFINITY : pow(norms[k], -1.0 / (order + k));
                if (f > best) { best = f; best_k = k; }
            }
            order += best_k - 1;
            const double factor = fmin(10.0, safety * best);
            h_abs *= factor;
            bg_bdf_change_D(n, D, order, factor, w.work);
            n_equal_steps = 0;
            if (lu_tol <= 0.0) lu_ok = 0;
        }
        if (n_eval == 0) {
            if (bg_push(sol, t, D)) BG_BDF_FAIL(-3)
        } else {
            while (ie < n_eval && t_eval[ie] <= t) {
                bg_bdf_dense(n, D, order, t, h_abs, t_eval[ie], w.y);
                if (bg_push(sol, t_eval[ie], w.y)) BG_BDF_FAIL(-3)
                ++ie;
            }
        }
        (void)t_old;
    }
#undef BG_BDF_FAIL
    sol->nfev = c.nfev;
    sol->t_last = t;
    bg_bdf_free(&w);
    return 0;
}
