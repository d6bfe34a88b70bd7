"""C source of the FMI 2.0 interface (Model Exchange and Co-Simulation) around
the generated right-hand side.

The declarations below are written for this library from the FMI 2.0
standard's interface definition (function names, argument types and enum
values are the standard's; nothing is copied from its header files). The
FMU's functions are exported without a prefix, as FMI 2.0 requires of a
binary FMU; the model's own functions keep the ``bg_`` prefix of
:mod:`bondgraph.numeric.ccode`.

The instance, its value references, the derivatives, get/set of the reals
and the Co-Simulation step are shared with FMI 3.0
(:mod:`bondgraph.export.fmu.core_c`); this module holds what is FMI 2.0's.
"""

from .core_c import core_source, fill_template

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

/* What the shared core (core_c.py) needs of this interface. */
#define FMU_CALLBACKS fmi2CallbackFunctions cb;
#define FMU_TIME_VR 0
#define FMU_CALLOC(c, n) ((c)->cb.allocateMemory(1, (n)))
#define FMU_FREE(c, ptr) ((c)->cb.freeMemory(ptr))
"""

_TEMPLATE = r"""
/* ---- FMI 2.0 implementation (bondgraph.export.fmu) ------------------------ */
static void fmu_emit(bg_fmu *c, int status, const char *category, const char *msg)
{
    if (c->cb.logger)
        c->cb.logger(c->cb.componentEnvironment, c->name, (fmi2Status)status, category, "%s",
                     msg);
}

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
    if (!guid || strcmp(guid, FMU_TOKEN) != 0) {
        if (functions->logger)
            functions->logger(functions->componentEnvironment, name ? name : "?", fmi2Error,
                              "logStatusError", "GUID %s does not match this FMU's %s",
                              guid ? guid : "(null)", FMU_TOKEN);
        return NULL;
    }
    bg_fmu *c = (bg_fmu *)functions->allocateMemory(1, sizeof(bg_fmu));
    if (!c) return NULL;
    memcpy((void *)&c->cb, functions, sizeof(fmi2CallbackFunctions));
    snprintf(c->name, sizeof c->name, "%s", name ? name : "bondgraph");
    c->is_me = type == fmi2ModelExchange;
    c->logging = logging;
    c->mode = M_INSTANTIATED;
    fmu_start_values(c);
    c->rtol = 1e-6;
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
    c->mode = c->is_me ? M_EVENT : M_STEP;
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
    fmu_start_values(c);
    return fmi2OK;
}

BG_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Real value[])
{ return (fmi2Status)fmu_get_real((bg_fmu *)c, vr, n, value, "fmi2GetReal"); }

BG_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Real value[])
{ return (fmi2Status)fmu_set_real((bg_fmu *)c, vr, n, value, "fmi2SetReal"); }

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

BG_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s)
{ return (fmi2Status)fmu_get_state((bg_fmu *)c, s, "fmi2GetFMUstate"); }
BG_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s)
{ return (fmi2Status)fmu_set_state((bg_fmu *)c, s, "fmi2SetFMUstate"); }
BG_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s)
{ return (fmi2Status)fmu_free_state((bg_fmu *)c, s); }
BG_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n)
{ return (fmi2Status)fmu_state_size((bg_fmu *)c, s, n, "fmi2SerializedFMUstateSize"); }
BG_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[],
                                           size_t n)
{
    return (fmi2Status)fmu_serialize((bg_fmu *)c, s, (unsigned char *)b, n,
                                     "fmi2SerializeFMUstate");
}
BG_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n,
                                             fmi2FMUstate *s)
{
    return (fmi2Status)fmu_deserialize((bg_fmu *)c, (const unsigned char *)b, n, s,
                                       "fmi2DeSerializeFMUstate");
}
BG_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
        const fmi2ValueReference u[], size_t nu, const fmi2ValueReference k[], size_t nk,
        const fmi2Real dk[], fmi2Real du[])
{
    return (fmi2Status)fmu_directional((bg_fmu *)c, u, nu, k, nk, dk, du,
                                       "fmi2GetDirectionalDerivative");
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

BG_EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n)
{ return (fmi2Status)fmu_set_states((bg_fmu *)c, x, n, "fmi2SetContinuousStates"); }

BG_EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n)
{ return (fmi2Status)fmu_get_states((bg_fmu *)c, x, n, "fmi2GetContinuousStates"); }

BG_EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n)
{ return (fmi2Status)fmu_get_derivatives((bg_fmu *)c, dx, n, "fmi2GetDerivatives"); }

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

BG_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSet)
{
    (void)noSet;
    return (fmi2Status)fmu_step((bg_fmu *)c, t, h, "fmi2DoStep");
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


def fmi2_source(guid, kinds, p_defaults, x_start, outputs_c, n_outputs, atol_factor=1e-3,
                jac_analytic=False, partials_c=None):
    """The FMI 2.0 part of the FMU's C source (declarations, the shared core,
    the interface).

    Parameters
    ----------
    guid : str
    kinds : {"me", "cs", "both"}
    p_defaults, x_start, outputs_c, n_outputs, atol_factor, jac_analytic, partials_c
        See :func:`bondgraph.export.fmu.core_c.core_source`.
    """
    refused = {"me": "type != fmi2ModelExchange", "cs": "type != fmi2CoSimulation",
               "both": "0"}[kinds]
    return (FMI2_DECLARATIONS
            + core_source(guid, p_defaults, x_start, outputs_c, n_outputs, atol_factor,
                          jac_analytic, partials_c)
            + fill_template(_TEMPLATE, TYPE_REFUSED=refused))
