/* ---- Batched integration (bondgraph.numeric.batch) ------------------------ */
/* Static C (bondgraph.numeric.static_c), compiled after rk45.c
   (bg_integrate_rk45) and loops_header() (bg_nx, bg_nz). */
long bg_batch_rk45(long m, double t0, double t1, const double *y0, const double *p,
                   long p_len, const long *u_n, const double *u_t, const double *u_v,
                   long u_len, double rtol, const double *atol, double max_step,
                   double first_step, long n_eval, const double *t_eval, double *y_out,
                   int *status, int *rhs_code, long *n_out, long *nfev, long *nsteps,
                   long *nrejected, double *t_last)
{
    const int NZ = bg_nz > 0 ? bg_nz : 1;
    bg_solution sol;
    memset(&sol, 0, sizeof sol);
    long failed = 0;
    for (long k = 0; k < m; ++k) {
        double z[NZ];
        memset(z, 0, sizeof(double) * NZ);       /* fresh Newton warm start, as one call */
        sol.n = 0;                    /* keep the buffers, drop the contents */
        const int st = bg_integrate_rk45(t0, t1, y0 + k * bg_nx, p + k * p_len, u_n, u_t,
                                         u_v + k * u_len, z, rtol, atol, max_step,
                                         first_step, n_eval, t_eval, &sol);
        double *out = y_out + k * n_eval * bg_nx;
        const long have = sol.n < n_eval ? sol.n : n_eval;
        if (have > 0) memcpy(out, sol.y, sizeof(double) * have * bg_nx);
        for (long i = have * bg_nx; i < n_eval * bg_nx; ++i) out[i] = NAN;
        status[k] = st; rhs_code[k] = sol.rhs_code; n_out[k] = have;
        nfev[k] = sol.nfev; nsteps[k] = sol.nsteps; nrejected[k] = sol.nrejected;
        t_last[k] = sol.t_last;
        if (st < 0) ++failed;
    }
    bg_free_solution(&sol);
    return failed;
}
