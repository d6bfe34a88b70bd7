"""C shared by the FMI 2.0 and FMI 3.0 interfaces: the instance, its value
references, the derivatives and outputs, get/set of the real variables and
one Co-Simulation step.

Both standards number their status codes alike (OK 0, Warning 1, Discard 2,
Error 3, Fatal 4), so the shared functions return ``int`` with these values
and each interface casts them to its own status type. Each interface's C
(:mod:`~bondgraph.export.fmu.fmi2_c`, :mod:`~bondgraph.export.fmu.fmi3_c`)
defines, before this part:

* ``FMU_CALLBACKS``: the members of the instance that hold its callbacks;
* ``FMU_TIME_VR``: 1 if the independent variable time has the value
  reference ``VR_END`` (FMI 3.0), else 0;

and after it ``fmu_emit(c, status, category, message)``, which passes one
formatted message to the importer's logger.

Value references, in one contiguous range::

    [0, nx)                 states x
    [nx, 2nx)               their derivatives dx/dt
    [2nx, 2nx+nu)           inputs u
    [.., +np)               parameters p (tunable)
    [.., +ny)               outputs y
    VR_END                  time (FMI 3.0 only)

Co-Simulation steps with ``bg_integrate_rk45`` (the library's compiled
Dormand–Prince loop, :mod:`bondgraph.numeric.integrators`) from one
communication point to the next, inputs held constant over the step; the
relative tolerance is the one the importer gives at initialisation (default
1e-6), the absolute tolerance ``atol_factor`` times it.
"""

__all__ = ["core_source", "fill_template"]

_CORE = r"""
/* ---- shared FMU implementation (bondgraph.export.fmu.core_c) -------------- */
#include <stdio.h>
#include <stdarg.h>
#include <stdlib.h>

#define FMU_OK 0
#define FMU_ERROR 3
#define FMU_NX BG_NX
#define FMU_NU BG_NU
#define FMU_NP BG_NP
#define FMU_NY @NY@
#define FMU_NZ BG_NZ
#define VR_X 0
#define VR_DX (VR_X + FMU_NX)
#define VR_U (VR_DX + FMU_NX)
#define VR_P (VR_U + FMU_NU)
#define VR_Y (VR_P + FMU_NP)
#define VR_END (VR_Y + FMU_NY)
#define ONE(n) ((n) > 0 ? (n) : 1)

static const char *FMU_TOKEN = "@GUID@";
static const double FMU_P_DEFAULT[ONE(FMU_NP)] = {@P_DEFAULTS@};
static const double FMU_X_START[ONE(FMU_NX)] = {@X_START@};

@OUTPUTS@

typedef enum { M_INSTANTIATED, M_INIT, M_EVENT, M_CONTINUOUS, M_STEP, M_TERMINATED,
               M_ERROR } bg_mode;

typedef struct {
    FMU_CALLBACKS
    char name[256];
    int is_me;
    int logging;
    bg_mode mode;
    double t;
    double x[ONE(FMU_NX)], dx[ONE(FMU_NX)], u[ONE(FMU_NU)], p[ONE(FMU_NP)];
    double y[ONE(FMU_NY)], z[ONE(FMU_NZ)];
    int dx_valid, y_valid;
    double rtol;
} bg_fmu;

static void fmu_emit(bg_fmu *c, int status, const char *category, const char *msg);

static void fmu_log(bg_fmu *c, int s, const char *category, const char *fmt, ...)
{
    char msg[1024];
    va_list ap;
    if (!c) return;
    if (s == FMU_OK && !c->logging) return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    fmu_emit(c, s, category, msg);
}

static const char *fmu_rc_text(int rc)
{
    if (rc == BG_NOT_SPD) return "the mass matrix is not positive definite at this state";
    if (rc == BG_NEWTON_FAILED) return "Newton on the algebraic loop did not converge";
    return "the right-hand side failed";
}

static void fmu_touch(bg_fmu *c) { c->dx_valid = 0; c->y_valid = 0; }

/* Start values: time 0, the states' starts, inputs 0, the parameters' defaults. */
static void fmu_start_values(bg_fmu *c)
{
    c->t = 0.0;
    for (int i = 0; i < FMU_NX; ++i) c->x[i] = FMU_X_START[i];
    for (int i = 0; i < FMU_NU; ++i) c->u[i] = 0.0;
    for (int i = 0; i < FMU_NP; ++i) c->p[i] = FMU_P_DEFAULT[i];
    for (int i = 0; i < FMU_NZ; ++i) c->z[i] = 0.0;
    fmu_touch(c);
}

static int fmu_derivatives(bg_fmu *c)
{
    if (c->dx_valid) return FMU_OK;
    const int rc = bg_rhs(c->t, c->x, c->u, c->p, c->z, c->dx);
    if (rc) {
        fmu_log(c, FMU_ERROR, "logStatusError", "t = %g: %s", c->t, fmu_rc_text(rc));
        return FMU_ERROR;
    }
    c->dx_valid = 1;
    return FMU_OK;
}

static int fmu_outputs(bg_fmu *c)
{
    if (c->y_valid) return FMU_OK;
    if (FMU_NY == 0) { c->y_valid = 1; return FMU_OK; }
    int s = fmu_derivatives(c);     /* solves the algebraic unknowns into z */
    if (s != FMU_OK) return s;
    const int rc = bg_fmu_outputs(c->t, c->x, c->u, c->p, c->z, c->y);
    if (rc) {
        fmu_log(c, FMU_ERROR, "logStatusError", "t = %g: %s", c->t, fmu_rc_text(rc));
        return FMU_ERROR;
    }
    c->y_valid = 1;
    return FMU_OK;
}

#define CHECK_C(fn) if (!c) return FMU_ERROR; \
    if (c->mode == M_ERROR) { fmu_log(c, FMU_ERROR, "logStatusError", \
        "%s: the instance is in the error state", fn); return FMU_ERROR; }

static int fmu_get_real(bg_fmu *c, const unsigned int vr[], size_t n, double value[],
                        const char *fn)
{
    CHECK_C(fn)
    for (size_t k = 0; k < n; ++k) {
        const unsigned int r = vr[k];
        if (r < VR_DX) value[k] = c->x[r - VR_X];
        else if (r < VR_U) {
            if (fmu_derivatives(c) != FMU_OK) return FMU_ERROR;
            value[k] = c->dx[r - VR_DX];
        }
        else if (r < VR_P) value[k] = c->u[r - VR_U];
        else if (r < VR_Y) value[k] = c->p[r - VR_P];
        else if (r < VR_END) {
            if (fmu_outputs(c) != FMU_OK) return FMU_ERROR;
            value[k] = c->y[r - VR_Y];
        }
        else if (FMU_TIME_VR && r == VR_END) value[k] = c->t;
        else {
            fmu_log(c, FMU_ERROR, "logStatusError", "%s: no value reference %u "
                    "(valid: 0..%d)", fn, r, VR_END - 1 + FMU_TIME_VR);
            return FMU_ERROR;
        }
    }
    return FMU_OK;
}

static int fmu_set_real(bg_fmu *c, const unsigned int vr[], size_t n, const double value[],
                        const char *fn)
{
    CHECK_C(fn)
    for (size_t k = 0; k < n; ++k) {
        const unsigned int r = vr[k];
        if (r < VR_DX) c->x[r - VR_X] = value[k];
        else if (r >= VR_U && r < VR_P) c->u[r - VR_U] = value[k];
        else if (r >= VR_P && r < VR_Y) c->p[r - VR_P] = value[k];
        else {
            fmu_log(c, FMU_ERROR, "logStatusError", "%s: value reference %u is "
                    "not a state, an input or a parameter", fn, r);
            return FMU_ERROR;
        }
    }
    fmu_touch(c);
    return FMU_OK;
}

static int fmu_check_nx(bg_fmu *c, size_t n, const char *fn)
{
    CHECK_C(fn)
    if (n != (size_t)FMU_NX) {
        fmu_log(c, FMU_ERROR, "logStatusError", "%s: %zu states given; the model has %d",
                fn, n, FMU_NX);
        return FMU_ERROR;
    }
    return FMU_OK;
}

static int fmu_set_states(bg_fmu *c, const double x[], size_t n, const char *fn)
{
    if (fmu_check_nx(c, n, fn) != FMU_OK) return FMU_ERROR;
    for (int i = 0; i < FMU_NX; ++i) c->x[i] = x[i];
    fmu_touch(c);
    return FMU_OK;
}

static int fmu_get_states(bg_fmu *c, double x[], size_t n, const char *fn)
{
    if (fmu_check_nx(c, n, fn) != FMU_OK) return FMU_ERROR;
    for (int i = 0; i < FMU_NX; ++i) x[i] = c->x[i];
    return FMU_OK;
}

static int fmu_get_derivatives(bg_fmu *c, double dx[], size_t n, const char *fn)
{
    if (fmu_check_nx(c, n, fn) != FMU_OK) return FMU_ERROR;
    if (fmu_derivatives(c) != FMU_OK) return FMU_ERROR;
    for (int i = 0; i < FMU_NX; ++i) dx[i] = c->dx[i];
    return FMU_OK;
}

static int fmu_no_vars(void *comp, size_t n, const char *fn)
{
    bg_fmu *c = (bg_fmu *)comp;
    if (!c) return FMU_ERROR;
    if (n == 0) return FMU_OK;
    fmu_log(c, FMU_ERROR, "logStatusError", "%s: the model has no such variables", fn);
    return FMU_ERROR;
}

static int fmu_unsupported(void *comp, const char *fn)
{
    bg_fmu *c = (bg_fmu *)comp;
    fmu_log(c, FMU_ERROR, "logStatusError", "%s is not supported by this FMU", fn);
    return FMU_ERROR;
}

/* One communication step [t, t + h] with the compiled RK45, inputs held. */
static int fmu_step(bg_fmu *c, double t, double h, const char *fn)
{
    CHECK_C(fn)
    if (!(h > 0)) {
        fmu_log(c, FMU_ERROR, "logStatusError", "%s: step size %g; expected > 0", fn, h);
        return FMU_ERROR;
    }
    if (FMU_NX > 0) {
        long u_n[ONE(FMU_NU)];
        double u_t[ONE(FMU_NU)], atol[ONE(FMU_NX)];
        for (int i = 0; i < FMU_NU; ++i) { u_n[i] = 1; u_t[i] = t; }
        for (int i = 0; i < FMU_NX; ++i) atol[i] = @ATOL_FACTOR@ * c->rtol;
        double t_end = t + h;
        bg_solution sol;
        memset(&sol, 0, sizeof sol);
        const int status = bg_integrate_rk45(t, t_end, c->x, c->p, u_n, u_t, c->u, c->z,
                                             c->rtol, atol, INFINITY, 0.0, 1, &t_end, &sol);
        if (status < 0 || sol.n != 1) {
            fmu_log(c, FMU_ERROR, "logStatusError", "%s from t = %g: %s", fn, t,
                    status == -2 ? fmu_rc_text(sol.rhs_code)
                                 : status == -1 ? "the step size fell below the spacing of "
                                                  "the numbers" : "out of memory");
            bg_free_solution(&sol);
            c->mode = M_ERROR;
            return FMU_ERROR;
        }
        for (int i = 0; i < FMU_NX; ++i) c->x[i] = sol.y[i];
        bg_free_solution(&sol);
    }
    c->t = t + h;
    fmu_touch(c);
    return FMU_OK;
}
"""


def _doubles(values):
    return ", ".join(repr(float(v)) for v in values) or "0.0"


def fill_template(template, **values):
    """``template`` with each ``@KEY@`` replaced by ``values[KEY]``."""
    for key, value in values.items():
        template = template.replace(f"@{key}@", str(value))
    return template


def core_source(guid, p_defaults, x_start, outputs_c, n_outputs, atol_factor=1e-3):
    """The shared part of the FMU's C source.

    Parameters
    ----------
    guid : str
        FMI 2.0 ``guid`` or FMI 3.0 ``instantiationToken``.
    p_defaults, x_start : sequence of float
    outputs_c : str
        C source defining ``static int bg_fmu_outputs(t, x, u, p, z, y)``.
    n_outputs : int
    atol_factor : float
        Co-Simulation: absolute tolerance = ``atol_factor`` × relative tolerance.
    """
    return fill_template(_CORE, NY=int(n_outputs), GUID=guid, P_DEFAULTS=_doubles(p_defaults),
                         X_START=_doubles(x_start), OUTPUTS=outputs_c,
                         ATOL_FACTOR=repr(float(atol_factor)))
