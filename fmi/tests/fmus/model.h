/* A generic FMI 2.0 model-exchange FMU over a model of reals, for the
 * importer's tests. The including file defines N_REALS, N_STATES,
 * N_INDICATORS, STATE_VR, DERIV_VR and the model_* functions, then
 * includes this. Every variable is a Real addressed by its index. */
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void *stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;
typedef struct {
    fmi2Boolean newDiscreteStatesNeeded, terminateSimulation, nominalsOfContinuousStatesChanged,
        valuesOfContinuousStatesChanged, nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;

#define EXPORT __attribute__((visibility("default")))

/* Optional hooks: ON_CALL(m) runs first in every call on an instance;
 * MODEL_FATAL(m) true after the derivatives makes fmi2GetDerivatives say fmi2Fatal;
 * MODEL_INIT(r) runs in fmi2ExitInitializationMode (initial equations). */
#ifndef ON_CALL
#define ON_CALL(m)
#endif
#ifndef MODEL_INIT
#define MODEL_INIT(r)
#endif

typedef struct {
    double r[N_REALS];
    double t;
    const fmi2CallbackFunctions *cb;
    char name[64];
} Model;

static void model_start(double *r);
static void model_derivatives(double t, double *r);
static void model_indicators(double t, const double *r, double *z);
/* Discrete changes at an event; returns the next time event or a negative number. */
static double model_event(double t, double *r);
/* After each integrator step: whether the model wants an event now. */
static int model_step_event(double t, const double *r);

static fmi2Status fail(Model *m, const char *message) {
    if (m->cb && m->cb->logger)
        m->cb->logger(m->cb->componentEnvironment, m->name, fmi2Error, "error", "%s", message);
    return fmi2Error;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)guid; (void)resources; (void)visible; (void)logging;
    if (type != fmi2ModelExchange) return NULL;
    Model *m = calloc(1, sizeof(Model));
    m->cb = cb;
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    model_start(m->r);
    return m;
}
EXPORT void fmi2FreeInstance(fmi2Component c) { ON_CALL((Model *)c); free(c); }
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                                      fmi2Boolean stop_defined, fmi2Real stop) {
    (void)tol_defined; (void)tol; (void)stop_defined; (void)stop;
    ((Model *)c)->t = start;
    return fmi2OK;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { MODEL_INIT(((Model *)c)->r); return fmi2OK; }
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) { model_start(((Model *)c)->r); return fmi2OK; }
EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats; return fmi2OK;
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Model *m = c;
    ON_CALL(m);
    model_derivatives(m->t, m->r);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_REALS) return fail(m, "no such value reference");
        v[i] = m->r[vr[i]];
    }
    return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Model *m = c;
    ON_CALL(m);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_REALS) return fail(m, "no such value reference");
        m->r[vr[i]] = v[i];
    }
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    (void)vr; (void)v; return n ? fail(c, "no integers") : fmi2OK;
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    (void)vr; (void)v; return n ? fail(c, "no integers") : fmi2OK;
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    (void)vr; (void)v; return n ? fail(c, "no booleans") : fmi2OK;
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    (void)vr; (void)v; return n ? fail(c, "no booleans") : fmi2OK;
}

EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    Model *m = c;
    ON_CALL(m);
    double next = model_event(m->t, m->r);
    info->newDiscreteStatesNeeded = 0;
    info->terminateSimulation = 0;
    info->nominalsOfContinuousStatesChanged = 0;
    info->valuesOfContinuousStatesChanged = 0;
    info->nextEventTimeDefined = next >= 0;
    info->nextEventTime = next;
    return fmi2OK;
}
EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_set, fmi2Boolean *enter,
                                              fmi2Boolean *terminate) {
    Model *m = c;
    ON_CALL(m);
    (void)no_set;
    *enter = model_step_event(m->t, m->r);
    *terminate = 0;
    return fmi2OK;
}
EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { ((Model *)c)->t = t; return fmi2OK; }
EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    Model *m = c;
    ON_CALL(m);
    if (n != N_STATES) return fail(m, "wrong number of states");
    for (size_t i = 0; i < n; i++) m->r[STATE_VR[i]] = x[i];
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    Model *m = c;
    ON_CALL(m);
    if (n != N_STATES) return fail(m, "wrong number of states");
    for (size_t i = 0; i < n; i++) x[i] = m->r[STATE_VR[i]];
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    (void)c;
    for (size_t i = 0; i < n; i++) x[i] = 1.0;
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    Model *m = c;
    ON_CALL(m);
    if (n != N_STATES) return fail(m, "wrong number of derivatives");
    model_derivatives(m->t, m->r);
#ifdef MODEL_FATAL
    if (MODEL_FATAL(m)) {
        m->cb->logger(m->cb->componentEnvironment, m->name, fmi2Fatal, "fatal", "the model's state is corrupt at t = %g s", m->t);
        return fmi2Fatal;
    }
#endif
    for (size_t i = 0; i < n; i++) dx[i] = m->r[DERIV_VR[i]];
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
    Model *m = c;
    ON_CALL(m);
    if (n != N_INDICATORS) return fail(m, "wrong number of event indicators");
    model_indicators(m->t, m->r, z);
    return fmi2OK;
}

/* The rest of the fmi2 functions, which an importer such as FMPy loads:
 * not supported here. */
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    (void)vr; (void)v; return n ? fail(c, "no strings") : fmi2OK;
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    (void)vr; (void)v; return n ? fail(c, "no strings") : fmi2OK;
}
EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, void **s) { (void)s; return fail(c, "no FMU state"); }
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, void *s) { (void)s; return fail(c, "no FMU state"); }
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, void **s) { (void)s; return fail(c, "no FMU state"); }
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, void *s, size_t *n) {
    (void)s; (void)n; return fail(c, "no FMU state");
}
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, void *s, char b[], size_t n) {
    (void)s; (void)b; (void)n; return fail(c, "no FMU state");
}
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const char b[], size_t n, void **s) {
    (void)s; (void)b; (void)n; return fail(c, "no FMU state");
}
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                               const fmi2ValueReference z[], size_t nz, const fmi2Real du[],
                                               fmi2Real dz[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)du; (void)dz; return fail(c, "no directional derivatives");
}
