"""C source of the FMI 2.0 interface (Model Exchange and Co-Simulation) around
the generated right-hand side.

The declarations below are written for this library from the FMI 2.0
standard's interface definition (function names, argument types and enum
values are the standard's; nothing is copied from its header files). The
FMU's functions are exported without a prefix, as FMI 2.0 requires of a
binary FMU; the model's own functions keep the ``bg_`` prefix of
:mod:`bondgraph.numeric.ccode`.

Value references, in one contiguous range::

    [0, nx)                 states x
    [nx, 2nx)               their derivatives dx/dt
    [2nx, 2nx+nu)           inputs u
    [.., +np)               parameters p (tunable)
    [.., +ny)               outputs y

Co-Simulation steps with ``bg_integrate_rk45`` (the library's compiled
Dormand–Prince loop, :mod:`bondgraph.numeric.integrators`) from one
communication point to the next, inputs held constant over the step; the
relative tolerance is the one given to ``fmi2SetupExperiment`` (default
1e-6), the absolute tolerance ``atol_factor`` times it.
"""

__all__ = ["FMI2_DECLARATIONS", "fmi2_source"]

#: Our declarations of the FMI 2.0 C API (types, enums, callback structure).
FMI2_DECLARATIONS = r"""
/* ---- FMI 2.0 types (bondgraph's own declarations of the standard's API) ---- */
#include <stddef.h>
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
#define fmi2True 1
#define fmi2False 0

typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime,
               fmi2Terminated } fmi2StatusKind;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status,
                                   fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);

typedef struct {
    const fmi2CallbackLogger logger;
    const fmi2CallbackAllocateMemory allocateMemory;
    const fmi2CallbackFreeMemory freeMemory;
    const fmi2StepFinished stepFinished;
    const fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;

#if defined(_WIN32)
#define BG_EXPORT __declspec(dllexport)
#else
#define BG_EXPORT __attribute__((visibility("default")))
#endif
"""

_TEMPLATE = r"""
/* ---- FMI 2.0 implementation (bondgraph.export.fmu) ------------------------ */
#include <stdio.h>
#include <stdarg.h>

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

static const char *FMU_GUID = "@GUID@";
static const double FMU_P_DEFAULT[ONE(FMU_NP)] = {@P_DEFAULTS@};
static const double FMU_X_START[ONE(FMU_NX)] = {@X_START@};

@OUTPUTS@

typedef enum { M_INSTANTIATED, M_INIT, M_EVENT, M_CONTINUOUS, M_STEP, M_TERMINATED,
               M_ERROR } bg_mode;

typedef struct {
    fmi2CallbackFunctions cb;
    char name[256];
    fmi2Type type;
    int logging;
    bg_mode mode;
    double t;
    double x[ONE(FMU_NX)], dx[ONE(FMU_NX)], u[ONE(FMU_NU)], p[ONE(FMU_NP)];
    double y[ONE(FMU_NY)], z[ONE(FMU_NZ)];
    int dx_valid, y_valid;
    double rtol;
} bg_fmu;

static void fmu_log(bg_fmu *c, fmi2Status s, const char *category, const char *fmt, ...)
{
    char msg[1024];
    va_list ap;
    if (!c || !c->cb.logger) return;
    if (s == fmi2OK && !c->logging) return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    c->cb.logger(c->cb.componentEnvironment, c->name, s, category, "%s", msg);
}

static const char *fmu_rc_text(int rc)
{
    if (rc == BG_NOT_SPD) return "the mass matrix is not positive definite at this state";
    if (rc == BG_NEWTON_FAILED) return "Newton on the algebraic loop did not converge";
    return "the right-hand side failed";
}

static fmi2Status fmu_derivatives(bg_fmu *c)
{
    if (c->dx_valid) return fmi2OK;
    const int rc = bg_rhs(c->t, c->x, c->u, c->p, c->z, c->dx);
    if (rc) {
        fmu_log(c, fmi2Error, "logStatusError", "t = %g: %s", c->t, fmu_rc_text(rc));
        return fmi2Error;
    }
    c->dx_valid = 1;
    return fmi2OK;
}

static fmi2Status fmu_outputs(bg_fmu *c)
{
    if (c->y_valid) return fmi2OK;
    if (FMU_NY == 0) { c->y_valid = 1; return fmi2OK; }
    fmi2Status s = fmu_derivatives(c);     /* solves the algebraic unknowns into z */
    if (s != fmi2OK) return s;
    const int rc = bg_fmu_outputs(c->t, c->x, c->u, c->p, c->z, c->y);
    if (rc) {
        fmu_log(c, fmi2Error, "logStatusError", "t = %g: %s", c->t, fmu_rc_text(rc));
        return fmi2Error;
    }
    c->y_valid = 1;
    return fmi2OK;
}

static void fmu_touch(bg_fmu *c) { c->dx_valid = 0; c->y_valid = 0; }

#define CHECK_C(fn) if (!c) return fmi2Error; \
    if (c->mode == M_ERROR) { fmu_log(c, fmi2Error, "logStatusError", \
        fn ": the instance is in the error state"); return fmi2Error; }

/* ---- common functions ---- */
BG_EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
BG_EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

BG_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean on, size_t n,
                                        const fmi2String categories[])
{
    bg_fmu *c = (bg_fmu *)comp;
    (void)n; (void)categories;
    if (!c) return fmi2Error;
    c->logging = on;
    return fmi2OK;
}

BG_EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                        fmi2String resources,
                                        const fmi2CallbackFunctions *functions,
                                        fmi2Boolean visible, fmi2Boolean logging)
{
    (void)resources; (void)visible;
    if (!functions || !functions->allocateMemory || !functions->freeMemory) return NULL;
    if (@TYPE_REFUSED@) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, name ? name : "?", fmi2Error,
                              "logStatusError", "this FMU does not support %s",
                              type == fmi2ModelExchange ? "Model Exchange" : "Co-Simulation");
        return NULL;
    }
    if (!guid || strcmp(guid, FMU_GUID) != 0) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, name ? name : "?", fmi2Error,
                              "logStatusError", "GUID %s does not match this FMU's %s",
                              guid ? guid : "(null)", FMU_GUID);
        return NULL;
    }
    bg_fmu *c = (bg_fmu *)functions->allocateMemory(1, sizeof(bg_fmu));
    if (!c) return NULL;
    memcpy((void *)&c->cb, functions, sizeof(fmi2CallbackFunctions));
    snprintf(c->name, sizeof c->name, "%s", name ? name : "bondgraph");
    c->type = type;
    c->logging = logging;
    c->mode = M_INSTANTIATED;
    c->t = 0.0;
    for (int i = 0; i < FMU_NX; ++i) c->x[i] = FMU_X_START[i];
    for (int i = 0; i < FMU_NU; ++i) c->u[i] = 0.0;
    for (int i = 0; i < FMU_NP; ++i) c->p[i] = FMU_P_DEFAULT[i];
    for (int i = 0; i < FMU_NZ; ++i) c->z[i] = 0.0;
    c->rtol = 1e-6;
    fmu_touch(c);
    return c;
}

BG_EXPORT void fmi2FreeInstance(fmi2Component comp)
{
    bg_fmu *c = (bg_fmu *)comp;
    if (c) c->cb.freeMemory(c);
}

BG_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean tolDefined,
                                         fmi2Real tol, fmi2Real start, fmi2Boolean stopDefined,
                                         fmi2Real stop)
{
    bg_fmu *c = (bg_fmu *)comp;
    (void)stopDefined; (void)stop;
    CHECK_C("fmi2SetupExperiment")
    if (tolDefined && tol > 0) c->rtol = tol;
    c->t = start;
    fmu_touch(c);
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component comp)
{
    bg_fmu *c = (bg_fmu *)comp;
    CHECK_C("fmi2EnterInitializationMode")
    c->mode = M_INIT;
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component comp)
{
    bg_fmu *c = (bg_fmu *)comp;
    CHECK_C("fmi2ExitInitializationMode")
    c->mode = c->type == fmi2ModelExchange ? M_EVENT : M_STEP;
    fmu_touch(c);
    return fmu_derivatives(c);
}

BG_EXPORT fmi2Status fmi2Terminate(fmi2Component comp)
{
    bg_fmu *c = (bg_fmu *)comp;
    if (!c) return fmi2Error;
    c->mode = M_TERMINATED;
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2Reset(fmi2Component comp)
{
    bg_fmu *c = (bg_fmu *)comp;
    if (!c) return fmi2Error;
    c->mode = M_INSTANTIATED;
    c->t = 0.0;
    for (int i = 0; i < FMU_NX; ++i) c->x[i] = FMU_X_START[i];
    for (int i = 0; i < FMU_NU; ++i) c->u[i] = 0.0;
    for (int i = 0; i < FMU_NP; ++i) c->p[i] = FMU_P_DEFAULT[i];
    for (int i = 0; i < FMU_NZ; ++i) c->z[i] = 0.0;
    fmu_touch(c);
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t n,
                                 fmi2Real value[])
{
    bg_fmu *c = (bg_fmu *)comp;
    CHECK_C("fmi2GetReal")
    for (size_t k = 0; k < n; ++k) {
        const fmi2ValueReference r = vr[k];
        if (r < VR_DX) value[k] = c->x[r - VR_X];
        else if (r < VR_U) {
            if (fmu_derivatives(c) != fmi2OK) return fmi2Error;
            value[k] = c->dx[r - VR_DX];
        }
        else if (r < VR_P) value[k] = c->u[r - VR_U];
        else if (r < VR_Y) value[k] = c->p[r - VR_P];
        else if (r < VR_END) {
            if (fmu_outputs(c) != fmi2OK) return fmi2Error;
            value[k] = c->y[r - VR_Y];
        }
        else {
            fmu_log(c, fmi2Error, "logStatusError", "fmi2GetReal: no value reference %u "
                    "(valid: 0..%d)", r, VR_END - 1);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Real value[])
{
    bg_fmu *c = (bg_fmu *)comp;
    CHECK_C("fmi2SetReal")
    for (size_t k = 0; k < n; ++k) {
        const fmi2ValueReference r = vr[k];
        if (r < VR_DX) c->x[r - VR_X] = value[k];
        else if (r >= VR_U && r < VR_P) c->u[r - VR_U] = value[k];
        else if (r >= VR_P && r < VR_Y) c->p[r - VR_P] = value[k];
        else {
            fmu_log(c, fmi2Error, "logStatusError", "fmi2SetReal: value reference %u is "
                    "not a state, an input or a parameter", r);
            return fmi2Error;
        }
    }
    fmu_touch(c);
    return fmi2OK;
}

static fmi2Status fmu_no_vars(fmi2Component comp, size_t n, const char *fn)
{
    bg_fmu *c = (bg_fmu *)comp;
    if (!c) return fmi2Error;
    if (n == 0) return fmi2OK;
    fmu_log(c, fmi2Error, "logStatusError", "%s: the model has no such variables", fn);
    return fmi2Error;
}

BG_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                    fmi2Integer v[])
{ (void)vr; (void)v; return fmu_no_vars(c, n, "fmi2GetInteger"); }
BG_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                    fmi2Boolean v[])
{ (void)vr; (void)v; return fmu_no_vars(c, n, "fmi2GetBoolean"); }
BG_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   fmi2String v[])
{ (void)vr; (void)v; return fmu_no_vars(c, n, "fmi2GetString"); }
BG_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                    const fmi2Integer v[])
{ (void)vr; (void)v; return fmu_no_vars(c, n, "fmi2SetInteger"); }
BG_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                    const fmi2Boolean v[])
{ (void)vr; (void)v; return fmu_no_vars(c, n, "fmi2SetBoolean"); }
BG_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   const fmi2String v[])
{ (void)vr; (void)v; return fmu_no_vars(c, n, "fmi2SetString"); }

static fmi2Status fmu_unsupported(fmi2Component comp, const char *fn)
{
    bg_fmu *c = (bg_fmu *)comp;
    fmu_log(c, fmi2Error, "logStatusError", "%s is not supported by this FMU", fn);
    return fmi2Error;
}

BG_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s)
{ (void)s; return fmu_unsupported(c, "fmi2GetFMUstate"); }
BG_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s)
{ (void)s; return fmu_unsupported(c, "fmi2SetFMUstate"); }
BG_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s)
{ (void)s; return fmu_unsupported(c, "fmi2FreeFMUstate"); }
BG_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n)
{ (void)s; (void)n; return fmu_unsupported(c, "fmi2SerializedFMUstateSize"); }
BG_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[],
                                           size_t n)
{ (void)s; (void)b; (void)n; return fmu_unsupported(c, "fmi2SerializeFMUstate"); }
BG_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n,
                                             fmi2FMUstate *s)
{ (void)s; (void)b; (void)n; return fmu_unsupported(c, "fmi2DeSerializeFMUstate"); }
BG_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
        const fmi2ValueReference u[], size_t nu, const fmi2ValueReference k[], size_t nk,
        const fmi2Real dk[], fmi2Real du[])
{
    (void)u; (void)nu; (void)k; (void)nk; (void)dk; (void)du;
    return fmu_unsupported(c, "fmi2GetDirectionalDerivative");
}

/* ---- Model Exchange ---- */
BG_EXPORT fmi2Status fmi2EnterEventMode(fmi2Component comp)
{
    bg_fmu *c = (bg_fmu *)comp;
    CHECK_C("fmi2EnterEventMode")
    c->mode = M_EVENT;
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component comp, fmi2EventInfo *info)
{
    bg_fmu *c = (bg_fmu *)comp;
    CHECK_C("fmi2NewDiscreteStates")
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component comp)
{
    bg_fmu *c = (bg_fmu *)comp;
    CHECK_C("fmi2EnterContinuousTimeMode")
    c->mode = M_CONTINUOUS;
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component comp, fmi2Boolean noSet,
                                                 fmi2Boolean *enterEvent, fmi2Boolean *stop)
{
    bg_fmu *c = (bg_fmu *)comp;
    (void)noSet;
    CHECK_C("fmi2CompletedIntegratorStep")
    *enterEvent = fmi2False;
    *stop = fmi2False;
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2SetTime(fmi2Component comp, fmi2Real t)
{
    bg_fmu *c = (bg_fmu *)comp;
    CHECK_C("fmi2SetTime")
    c->t = t;
    fmu_touch(c);
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component comp, const fmi2Real x[], size_t n)
{
    bg_fmu *c = (bg_fmu *)comp;
    CHECK_C("fmi2SetContinuousStates")
    if (n != (size_t)FMU_NX) {
        fmu_log(c, fmi2Error, "logStatusError", "fmi2SetContinuousStates: %zu states given; "
                "the model has %d", n, FMU_NX);
        return fmi2Error;
    }
    for (int i = 0; i < FMU_NX; ++i) c->x[i] = x[i];
    fmu_touch(c);
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component comp, fmi2Real x[], size_t n)
{
    bg_fmu *c = (bg_fmu *)comp;
    CHECK_C("fmi2GetContinuousStates")
    if (n != (size_t)FMU_NX) return fmi2Error;
    for (int i = 0; i < FMU_NX; ++i) x[i] = c->x[i];
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2GetDerivatives(fmi2Component comp, fmi2Real dx[], size_t n)
{
    bg_fmu *c = (bg_fmu *)comp;
    CHECK_C("fmi2GetDerivatives")
    if (n != (size_t)FMU_NX) return fmi2Error;
    if (fmu_derivatives(c) != fmi2OK) return fmi2Error;
    for (int i = 0; i < FMU_NX; ++i) dx[i] = c->dx[i];
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component comp, fmi2Real ind[], size_t n)
{
    (void)ind;
    return fmu_no_vars(comp, n, "fmi2GetEventIndicators");
}

BG_EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component comp, fmi2Real x[],
                                                       size_t n)
{
    bg_fmu *c = (bg_fmu *)comp;
    if (!c) return fmi2Error;
    for (size_t i = 0; i < n; ++i) x[i] = 1.0;
    return fmi2OK;
}

/* ---- Co-Simulation ---- */
BG_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
        size_t n, const fmi2Integer order[], const fmi2Real v[])
{
    (void)vr; (void)order; (void)v;
    if (n == 0) return fmi2OK;
    return fmu_unsupported(c, "fmi2SetRealInputDerivatives");
}

BG_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
        size_t n, const fmi2Integer order[], fmi2Real v[])
{
    (void)vr; (void)order; (void)v;
    if (n == 0) return fmi2OK;
    return fmu_unsupported(c, "fmi2GetRealOutputDerivatives");
}

BG_EXPORT fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real t, fmi2Real h, fmi2Boolean noSet)
{
    bg_fmu *c = (bg_fmu *)comp;
    (void)noSet;
    CHECK_C("fmi2DoStep")
    if (!(h > 0)) {
        fmu_log(c, fmi2Error, "logStatusError", "fmi2DoStep: step size %g; expected > 0", h);
        return fmi2Error;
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
            fmu_log(c, fmi2Error, "logStatusError", "fmi2DoStep from t = %g: %s", t,
                    status == -2 ? fmu_rc_text(sol.rhs_code)
                                 : status == -1 ? "the step size fell below the spacing of "
                                                  "the numbers" : "out of memory");
            bg_free_solution(&sol);
            c->mode = M_ERROR;
            return fmi2Error;
        }
        for (int i = 0; i < FMU_NX; ++i) c->x[i] = sol.y[i];
        bg_free_solution(&sol);
    }
    c->t = t + h;
    fmu_touch(c);
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return fmu_unsupported(c, "fmi2CancelStep"); }

BG_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v)
{ (void)s; (void)v; return fmu_unsupported(c, "fmi2GetStatus"); }
BG_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Real *v)
{
    bg_fmu *c = (bg_fmu *)comp;
    if (!c) return fmi2Error;
    if (s == fmi2LastSuccessfulTime) { *v = c->t; return fmi2OK; }
    return fmu_unsupported(comp, "fmi2GetRealStatus");
}
BG_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                          fmi2Integer *v)
{ (void)s; (void)v; return fmu_unsupported(c, "fmi2GetIntegerStatus"); }
BG_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                          fmi2Boolean *v)
{ (void)s; (void)v; return fmu_unsupported(c, "fmi2GetBooleanStatus"); }
BG_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v)
{ (void)s; (void)v; return fmu_unsupported(c, "fmi2GetStringStatus"); }
"""


def _doubles(values):
    return ", ".join(repr(float(v)) for v in values) or "0.0"


def fmi2_source(guid, kinds, p_defaults, x_start, outputs_c, n_outputs, atol_factor=1e-3):
    """The FMI 2.0 part of the FMU's C source.

    Parameters
    ----------
    guid : str
    kinds : {"me", "cs", "both"}
    p_defaults, x_start : sequence of float
    outputs_c : str
        C source defining ``static int bg_fmu_outputs(t, x, u, p, z, y)``.
    n_outputs : int
    atol_factor : float
        Co-Simulation: absolute tolerance = ``atol_factor`` × relative tolerance.
    """
    refused = {"me": "type != fmi2ModelExchange", "cs": "type != fmi2CoSimulation",
               "both": "0"}[kinds]
    text = (_TEMPLATE.replace("@NY@", str(int(n_outputs)))
            .replace("@GUID@", guid)
            .replace("@P_DEFAULTS@", _doubles(p_defaults))
            .replace("@X_START@", _doubles(x_start))
            .replace("@OUTPUTS@", outputs_c)
            .replace("@TYPE_REFUSED@", refused)
            .replace("@ATOL_FACTOR@", repr(float(atol_factor))))
    return FMI2_DECLARATIONS + text
