/* ---- Integrators (bondgraph.numeric.integrators) ------------------------- */
/* Static C (bondgraph.numeric.static_c), compiled after loops_header(): the
   model's sizes bg_nx, bg_nu, bg_nd as constants the model's unit defines (so
   that one object of the loops serves every model), bg_rhs,
   bg_history_reset/push/overran (stubs without delays), <math.h>, <string.h>. */
#include <stdlib.h>

typedef struct {
    double *t; double *y; long n; long cap;
    long nfev, njev, nlu, nsteps, nrejected;
    int status; int rhs_code; double t_last;
    int bad_state; double t_bad;
} bg_solution;

typedef struct {
    const double *p;
    const long *u_n; const double *u_t; const double *u_v;
    double *u;                  /* bg_nu values: the caller's buffer */
    double *z;
    long nfev;
    int rc;
} bg_ctx;

static void bg_inputs(bg_ctx *c, double t)
{
    long off = 0;
    for (int i = 0; i < bg_nu; ++i) {
        const long L = c->u_n[i];
        const double *T = c->u_t + off, *V = c->u_v + off;
        if (L == 1 || t <= T[0]) c->u[i] = V[0];
        else if (t >= T[L - 1]) c->u[i] = V[L - 1];
        else {
            long lo = 0, hi = L - 1;          /* T[lo] <= t < T[hi] */
            while (hi - lo > 1) {
                const long mid = (lo + hi) / 2;
                if (T[mid] <= t) lo = mid; else hi = mid;
            }
            c->u[i] = V[lo] + (V[hi] - V[lo]) * (t - T[lo]) / (T[hi] - T[lo]);
        }
        off += L;
    }
}

static int bg_f(bg_ctx *c, double t, const double *y, double *dy)
{
    bg_inputs(c, t);
    c->nfev++;
    const int rc = bg_rhs(t, y, c->u, c->p, c->z, dy);
    if (rc) c->rc = rc;
    return rc;
}

static int bg_push(bg_solution *s, double t, const double *y)
{
    if (s->n == s->cap) {
        const long cap = s->cap ? 2 * s->cap : 256;
        double *nt = (double *)realloc(s->t, sizeof(double) * cap);
        if (!nt) return -3;
        s->t = nt;
        double *ny = (double *)realloc(s->y, sizeof(double) * cap * (bg_nx > 0 ? bg_nx : 1));
        if (!ny) return -3;
        s->y = ny;
        s->cap = cap;
    }
    s->t[s->n] = t;
    for (int i = 0; i < bg_nx; ++i) s->y[s->n * bg_nx + i] = y[i];
    s->n++;
    return 0;
}

void bg_free_solution(bg_solution *s)
{
    free(s->t); free(s->y);
    s->t = NULL; s->y = NULL; s->n = s->cap = 0;
}

/* Record the first state whose trial value or rate is not finite. */
static void bg_note_nonfinite(bg_solution *s, int n, double t, const double *y,
                              const double *dy)
{
    if (s->bad_state >= 0) return;
    for (int i = 0; i < n; ++i)
        if (!isfinite(y[i]) || !isfinite(dy[i])) { s->bad_state = i; s->t_bad = t; return; }
}

static double bg_rms(int n, const double *a, const double *scale)
{
    double s = 0.0;
    for (int i = 0; i < n; ++i) { const double r = a[i] / scale[i]; s += r * r; }
    return sqrt(s / n);
}

/* Dormand-Prince 5(4), scipy.integrate.RK45 step for step. */
static const double BG_C[6] = {0.0, 1.0/5, 3.0/10, 4.0/5, 8.0/9, 1.0};
static const double BG_A[6][5] = {
    {0, 0, 0, 0, 0},
    {1.0/5, 0, 0, 0, 0},
    {3.0/40, 9.0/40, 0, 0, 0},
    {44.0/45, -56.0/15, 32.0/9, 0, 0},
    {19372.0/6561, -25360.0/2187, 64448.0/6561, -212.0/729, 0},
    {9017.0/3168, -355.0/33, 46732.0/5247, 49.0/176, -5103.0/18656}};
static const double BG_B[6] = {35.0/384, 0, 500.0/1113, 125.0/192, -2187.0/6784, 11.0/84};
static const double BG_E[7] = {-71.0/57600, 0, 71.0/16695, -71.0/1920, 17253.0/339200,
                               -22.0/525, 1.0/40};
static const double BG_P[7][4] = {
    {1, -8048581381.0/2820520608, 8663915743.0/2820520608, -12715105075.0/11282082432},
    {0, 0, 0, 0},
    {0, 131558114200.0/32700410799, -68118460800.0/10900136933, 87487479700.0/32700410799},
    {0, -1754552775.0/470086768, 14199869525.0/1410260304, -10690763975.0/1880347072},
    {0, 127303824393.0/49829197408, -318862633887.0/49829197408, 701980252875.0/199316789632},
    {0, -282668133.0/205662961, 2019193451.0/616988883, -1453857185.0/822651844},
    {0, 40617522.0/29380423, -110615467.0/29380423, 69997945.0/29380423}};

int bg_integrate_rk45(double t0, double t1, const double *y0, const double *p,
                      const long *u_n, const double *u_t, const double *u_v, double *z,
                      double rtol, const double *atol, double max_step, double first_step,
                      long n_eval, const double *t_eval, bg_solution *sol)
{
    const int n = bg_nx, N = bg_nx > 0 ? bg_nx : 1;
    double u_now[bg_nu > 0 ? bg_nu : 1];
    bg_ctx c = {p, u_n, u_t, u_v, u_now, z, 0, 0};
    double y[N], y_new[N], f[N], K[7][N], ytmp[N], scale[N], err[N];
    long ie = 0;
    sol->status = 0; sol->rhs_code = 0; sol->nsteps = sol->nrejected = 0;
    sol->njev = sol->nlu = 0;
    sol->bad_state = -1; sol->t_bad = t0;
    for (int i = 0; i < n; ++i) y[i] = y0[i];
    double t = t0;
    sol->t_last = t0;
#define BG_FAIL_RHS { sol->status = -2; sol->rhs_code = c.rc; sol->nfev = c.nfev; \
                      sol->t_last = t; return sol->status; }
    if (bg_nd > 0) {
        /* Delayed values: the history starts at (t0, y0) (bondgraph.numeric.history). */
        bg_inputs(&c, t);
        const int hrc = bg_history_reset(t, y, c.u, p);
        if (hrc) { sol->status = hrc == -3 ? -3 : -2; sol->rhs_code = hrc; sol->t_last = t;
                   return sol->status; }
    }
    if (bg_f(&c, t, y, f)) BG_FAIL_RHS
    bg_note_nonfinite(sol, n, t, y, f);
    double h_abs;
    if (first_step > 0.0) h_abs = first_step;
    else {
        /* scipy.integrate._ivp.common.select_initial_step, order 4. */
        const double L = fabs(t1 - t0);
        for (int i = 0; i < n; ++i) scale[i] = atol[i] + fabs(y[i]) * rtol;
        const double d0 = bg_rms(n, y, scale), d1 = bg_rms(n, f, scale);
        double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
        if (h0 > L) h0 = L;
        for (int i = 0; i < n; ++i) ytmp[i] = y[i] + h0 * f[i];
        if (bg_f(&c, t + h0, ytmp, K[1])) BG_FAIL_RHS
        for (int i = 0; i < n; ++i) err[i] = K[1][i] - f[i];
        const double d2 = bg_rms(n, err, scale) / h0;
        const double h1 = (d1 <= 1e-15 && d2 <= 1e-15) ? fmax(1e-6, h0 * 1e-3)
                          : pow(0.01 / fmax(d1, d2), 1.0 / 5.0);
        h_abs = fmin(fmin(100 * h0, h1), fmin(L, max_step));
    }
    if (n_eval == 0) { if (bg_push(sol, t, y)) { sol->status = -3; return -3; } }
    while (t < t1) {
        const double min_step = 10 * fabs(nextafter(t, INFINITY) - t);
        if (h_abs > max_step) h_abs = max_step;
        else if (h_abs < min_step) h_abs = min_step;
        int rejected = 0;
        double h, t_new, err_norm;
        for (;;) {
            if (!(h_abs >= min_step)) {         /* also a NaN step */
                sol->status = -1; sol->nfev = c.nfev; sol->t_last = t; return -1;
            }
            h = h_abs;
            t_new = t + h;
            if (t_new - t1 > 0) t_new = t1;
            h = t_new - t;
            h_abs = fabs(h);
            for (int i = 0; i < n; ++i) K[0][i] = f[i];
            for (int s = 1; s < 6; ++s) {
                for (int i = 0; i < n; ++i) {
                    double d = 0.0;
                    for (int j = 0; j < s; ++j) d += K[j][i] * BG_A[s][j];
                    ytmp[i] = y[i] + d * h;
                }
                if (bg_f(&c, t + BG_C[s] * h, ytmp, K[s])) BG_FAIL_RHS
            }
            for (int i = 0; i < n; ++i) {
                double d = 0.0;
                for (int j = 0; j < 6; ++j) d += K[j][i] * BG_B[j];
                y_new[i] = y[i] + h * d;
            }
            if (bg_f(&c, t + h, y_new, K[6])) BG_FAIL_RHS
            for (int i = 0; i < n; ++i) {
                double d = 0.0;
                for (int j = 0; j < 7; ++j) d += K[j][i] * BG_E[j];
                err[i] = d * h;
                scale[i] = atol[i] + fmax(fabs(y[i]), fabs(y_new[i])) * rtol;
            }
            err_norm = bg_rms(n, err, scale);
            if (!isfinite(err_norm)) bg_note_nonfinite(sol, n, t + h, y_new, K[6]);
            if (err_norm < 1) {
                double factor = err_norm == 0 ? 10.0 : fmin(10.0, 0.9 * pow(err_norm, -0.2));
                if (rejected) factor = fmin(1.0, factor);
                h_abs *= factor;
                break;
            }
            h_abs *= fmax(0.2, 0.9 * pow(err_norm, -0.2));
            rejected = 1;
            sol->nrejected++;
        }
        sol->nsteps++;
        if (bg_nd > 0) {
            bg_inputs(&c, t_new);
            if (bg_history_overran(t_new, y_new, c.u, p)) {
                sol->status = -4; sol->nfev = c.nfev; sol->t_last = t; return -4;
            }
            if (bg_history_push(t_new, y_new, c.u, p, K[6])) { sol->status = -3; return -3; }
        }
        if (n_eval == 0) {
            if (bg_push(sol, t_new, y_new)) { sol->status = -3; return -3; }
        } else {
            while (ie < n_eval && t_eval[ie] <= t_new) {
                /* Dense output: y_old + h Q [x, x^2, x^3, x^4], Q = K^T P. */
                const double x = (t_eval[ie] - t) / h;
                const double xs[4] = {x, x * x, x * x * x, x * x * x * x};
                for (int i = 0; i < n; ++i) {
                    double d = 0.0;
                    for (int k = 0; k < 4; ++k) {
                        double q = 0.0;
                        for (int j = 0; j < 7; ++j) q += K[j][i] * BG_P[j][k];
                        d += q * xs[k];
                    }
                    ytmp[i] = y[i] + h * d;
                }
                if (bg_push(sol, t_eval[ie], ytmp)) { sol->status = -3; return -3; }
                ++ie;
            }
        }
        t = t_new;
        for (int i = 0; i < n; ++i) { y[i] = y_new[i]; f[i] = K[6][i]; }
    }
#undef BG_FAIL_RHS
    sol->nfev = c.nfev;
    sol->t_last = t;
    return 0;
}
