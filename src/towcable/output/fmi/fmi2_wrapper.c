/* towcable's FMI 2.0 wrapper (Model Exchange and Co-Simulation) around the model
 * functions CasADi generates from towcable's equations (towcable_model.c).
 *
 * The layout (number of states, inputs, outputs and parameters, value references, start
 * values) comes from towcable_layout.h, written by towcable at export.  Value
 * references: states 0 .. NX-1, their derivatives NX .. 2 NX-1, then the inputs, the
 * computed outputs, the parameters and last the Co-Simulation step limit max_step.
 *
 * Co-Simulation integrates with the classical fourth-order Runge-Kutta method, the
 * inputs held over the communication step, in equal sub-steps of at most max_step.
 */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "towcable_layout.h"
#include "towcable_model.h"

#define VR_DER (NX)
#define VR_U (2 * NX)
#define VR_Y (VR_U + NU)
#define VR_P (VR_Y + NY)
#define VR_MAX_STEP (VR_P + NP)
#define N_VR (VR_MAX_STEP + 1)
#define NJ_ROWS (NX + NY)
#define NJ_COLS (NX + NU)

typedef struct {
    double time;
    double x[NX];
    double u[NU];
    double p[NP];
    double max_step;
} ModelState;

typedef struct {
    ModelState s;
    const fmi2CallbackFunctions *functions;
    char *name;
    fmi2Type type;
    fmi2Boolean logging;
    casadi_int *iw;
    double *w;
    const double *arg[8];
    double *res[8];
} Instance;

static void say(Instance *c, fmi2Status status, const char *category, const char *message) {
    if (c->functions != NULL && c->functions->logger != NULL &&
        (c->logging || status >= fmi2Warning)) {
        c->functions->logger(c->functions->componentEnvironment, c->name, status, category,
                             "%s", message);
    }
}

/* Evaluate one generated function f(x, u, p) -> out. */
typedef int (*CasadiFunction)(const casadi_real **, casadi_real **, casadi_int *,
                              casadi_real *, int);

static int evaluate(Instance *c, CasadiFunction f, const double *x, const double *u,
                    double *out) {
    c->arg[0] = x;
    c->arg[1] = u;
    c->arg[2] = c->s.p;
    c->res[0] = out;
    return f(c->arg, c->res, c->iw, c->w, 0);
}

static int derivatives(Instance *c, const double *x, double *dx) {
    return evaluate(c, towcable_ode, x, c->s.u, dx);
}

static int all_finite(const double *v, int n) {
    for (int k = 0; k < n; k++) {
        if (!isfinite(v[k])) return 0;
    }
    return 1;
}

/* ---- common functions ------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component component, fmi2Boolean loggingOn,
                               size_t nCategories, const fmi2String categories[]) {
    (void)nCategories;
    (void)categories;
    ((Instance *)component)->logging = loggingOn;
    return fmi2OK;
}

static void set_start(Instance *c) {
    static const double x0[NX] = STATE_START;
    static const double u0[NU] = INPUT_START;
    static const double p0[NP] = PARAMETER_START;
    memcpy(c->s.x, x0, sizeof x0);
    memcpy(c->s.u, u0, sizeof u0);
    memcpy(c->s.p, p0, sizeof p0);
    c->s.max_step = MAX_STEP_START;
    c->s.time = 0.0;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    (void)fmuResourceLocation;
    (void)visible;
    if (fmuGUID == NULL || strcmp(fmuGUID, MODEL_GUID) != 0) {
        if (functions != NULL && functions->logger != NULL) {
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                              "error", "GUID %s does not match this FMU's %s",
                              fmuGUID ? fmuGUID : "(null)", MODEL_GUID);
        }
        return NULL;
    }
    Instance *c = (Instance *)calloc(1, sizeof(Instance));
    if (c == NULL) return NULL;
    c->functions = functions;
    c->type = fmuType;
    c->logging = loggingOn;
    const char *name = instanceName ? instanceName : "towcable";
    c->name = (char *)malloc(strlen(name) + 1);
    if (c->name != NULL) strcpy(c->name, name);
    c->iw = (casadi_int *)calloc(WORK_IW + 1, sizeof(casadi_int));
    c->w = (double *)calloc(WORK_W + 1, sizeof(double));
    if (c->name == NULL || c->iw == NULL || c->w == NULL) {
        free(c->name);
        free(c->iw);
        free(c->w);
        free(c);
        return NULL;
    }
    set_start(c);
    return c;
}

void fmi2FreeInstance(fmi2Component component) {
    Instance *c = (Instance *)component;
    if (c == NULL) return;
    free(c->name);
    free(c->iw);
    free(c->w);
    free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component component, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    ((Instance *)component)->s.time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component component) {
    (void)component;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component component) {
    Instance *c = (Instance *)component;
    if (!(c->s.max_step > 0.0)) {
        say(c, fmi2Error, "error", "max_step must be > 0");
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component component) {
    (void)component;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component component) {
    set_start((Instance *)component);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    Instance *c = (Instance *)component;
    double dx[NX], y[NY];
    int have_dx = 0, have_y = 0;
    for (size_t k = 0; k < nvr; k++) {
        fmi2ValueReference r = vr[k];
        if (r < VR_DER) {
            value[k] = c->s.x[r];
        } else if (r < VR_U) {
            if (!have_dx) {
                if (derivatives(c, c->s.x, dx) != 0) return fmi2Error;
                have_dx = 1;
            }
            value[k] = dx[r - VR_DER];
        } else if (r < VR_Y) {
            value[k] = c->s.u[r - VR_U];
        } else if (r < VR_P) {
            if (!have_y) {
                if (evaluate(c, towcable_out, c->s.x, c->s.u, y) != 0) return fmi2Error;
                have_y = 1;
            }
            value[k] = y[r - VR_Y];
        } else if (r < VR_MAX_STEP) {
            value[k] = c->s.p[r - VR_P];
        } else if (r == VR_MAX_STEP) {
            value[k] = c->s.max_step;
        } else {
            say(c, fmi2Error, "error", "fmi2GetReal: unknown value reference");
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    Instance *c = (Instance *)component;
    for (size_t k = 0; k < nvr; k++) {
        fmi2ValueReference r = vr[k];
        if (r < VR_DER) {
            c->s.x[r] = value[k];
        } else if (r >= VR_U && r < VR_Y) {
            c->s.u[r - VR_U] = value[k];
        } else if (r >= VR_P && r < VR_MAX_STEP) {
            c->s.p[r - VR_P] = value[k];
        } else if (r == VR_MAX_STEP) {
            c->s.max_step = value[k];
        } else {
            say(c, fmi2Error, "error", "fmi2SetReal: the variable cannot be set");
            return fmi2Error;
        }
    }
    return fmi2OK;
}

/* This FMU has only Real variables: the other types' getters and setters accept an
 * empty request and refuse any other. */
#define NO_VARIABLES(function, kind, value_type)                                        \
    fmi2Status function(fmi2Component component, const fmi2ValueReference vr[],          \
                        size_t nvr, value_type value[]) {                                \
        (void)vr;                                                                        \
        (void)value;                                                                     \
        if (nvr == 0) return fmi2OK;                                                     \
        say((Instance *)component, fmi2Error, "error",                                   \
            "this FMU has no " kind " variables");                                       \
        return fmi2Error;                                                                \
    }

NO_VARIABLES(fmi2GetInteger, "Integer", fmi2Integer)
NO_VARIABLES(fmi2GetBoolean, "Boolean", fmi2Boolean)
NO_VARIABLES(fmi2GetString, "String", fmi2String)
NO_VARIABLES(fmi2SetInteger, "Integer", const fmi2Integer)
NO_VARIABLES(fmi2SetBoolean, "Boolean", const fmi2Boolean)
NO_VARIABLES(fmi2SetString, "String", const fmi2String)

/* ---- FMU state: a plain copy of ModelState, serialized as its bytes ----------------- */

fmi2Status fmi2GetFMUstate(fmi2Component component, fmi2FMUstate *state) {
    Instance *c = (Instance *)component;
    if (*state == NULL) {
        *state = malloc(sizeof(ModelState));
        if (*state == NULL) return fmi2Error;
    }
    memcpy(*state, &c->s, sizeof(ModelState));
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component component, fmi2FMUstate state) {
    if (state == NULL) return fmi2Error;
    memcpy(&((Instance *)component)->s, state, sizeof(ModelState));
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component component, fmi2FMUstate *state) {
    (void)component;
    free(*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component component, fmi2FMUstate state,
                                      size_t *size) {
    (void)component;
    (void)state;
    *size = sizeof(ModelState);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component component, fmi2FMUstate state,
                                 fmi2Byte serializedState[], size_t size) {
    if (size < sizeof(ModelState) || state == NULL) {
        say((Instance *)component, fmi2Error, "error", "serialized state buffer too small");
        return fmi2Error;
    }
    memcpy(serializedState, state, sizeof(ModelState));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component component, const fmi2Byte serializedState[],
                                   size_t size, fmi2FMUstate *state) {
    if (size != sizeof(ModelState)) {
        say((Instance *)component, fmi2Error, "error", "serialized state of another size");
        return fmi2Error;
    }
    if (*state == NULL) {
        *state = malloc(sizeof(ModelState));
        if (*state == NULL) return fmi2Error;
    }
    memcpy(*state, serializedState, sizeof(ModelState));
    return fmi2OK;
}

/* ---- directional derivatives from CasADi's Jacobian ------------------------------- */

/* Row of an unknown in J = d(dx/dt, y)/d(x, u), or -1 - state index for a state. */
static int unknown_row(fmi2ValueReference r) {
    if (r < VR_DER) return -1 - (int)r;
    if (r < VR_U) return (int)(r - VR_DER);
    if (r >= VR_Y && r < VR_P) return NX + (int)(r - VR_Y);
    return -1 - N_VR;
}

static int known_column(fmi2ValueReference r) {
    if (r < VR_DER) return (int)r;
    if (r >= VR_U && r < VR_Y) return NX + (int)(r - VR_U);
    return -1;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component component,
                                        const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    Instance *c = (Instance *)component;
    double jac[NJ_ROWS * NJ_COLS]; /* column-major, as CasADi writes a dense matrix */
    if (evaluate(c, towcable_jac, c->s.x, c->s.u, jac) != 0) return fmi2Error;
    for (size_t i = 0; i < nUnknown; i++) {
        int row = unknown_row(vUnknown_ref[i]);
        if (row < -NX) {
            say(c, fmi2Error, "error", "directional derivative of an unknown that is not a "
                                       "derivative, a state or an output");
            return fmi2Error;
        }
        double sum = 0.0;
        for (size_t j = 0; j < nKnown; j++) {
            int col = known_column(vKnown_ref[j]);
            if (col < 0) {
                say(c, fmi2Error, "error", "directional derivative with respect to a "
                                           "variable that is not a state or an input");
                return fmi2Error;
            }
            if (row < 0) {
                sum += (col == -1 - row) ? dvKnown[j] : 0.0;
            } else {
                sum += jac[row + NJ_ROWS * col] * dvKnown[j];
            }
        }
        dvUnknown[i] = sum;
    }
    return fmi2OK;
}

/* ---- Model Exchange --------------------------------------------------------------- */

fmi2Status fmi2EnterEventMode(fmi2Component component) {
    (void)component;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component component, fmi2EventInfo *info) {
    (void)component;
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component component) {
    (void)component;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component component,
                                       fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode,
                                       fmi2Boolean *terminateSimulation) {
    (void)component;
    (void)noSetFMUStatePriorToCurrentPoint;
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component component, fmi2Real time) {
    ((Instance *)component)->s.time = time;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component component, const fmi2Real x[], size_t nx) {
    if (nx != NX) return fmi2Error;
    memcpy(((Instance *)component)->s.x, x, NX * sizeof(double));
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component component, fmi2Real derivatives_[], size_t nx) {
    Instance *c = (Instance *)component;
    if (nx != NX) return fmi2Error;
    if (derivatives(c, c->s.x, derivatives_) != 0 || !all_finite(derivatives_, NX)) {
        say(c, fmi2Error, "error", "the derivatives are not finite");
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component component, fmi2Real eventIndicators[],
                                  size_t ni) {
    (void)component;
    (void)eventIndicators;
    return ni == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2GetContinuousStates(fmi2Component component, fmi2Real x[], size_t nx) {
    if (nx != NX) return fmi2Error;
    memcpy(x, ((Instance *)component)->s.x, NX * sizeof(double));
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component component, fmi2Real x_nominal[],
                                             size_t nx) {
    (void)component;
    static const double nominal[NX] = STATE_NOMINAL;
    if (nx != NX) return fmi2Error;
    memcpy(x_nominal, nominal, sizeof nominal);
    return fmi2OK;
}

/* ---- Co-Simulation ---------------------------------------------------------------- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component component,
                                       const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr;
    (void)order;
    (void)value;
    if (nvr == 0) return fmi2OK;
    say((Instance *)component, fmi2Error, "error", "inputs are held over a step "
                                                   "(canInterpolateInputs is false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component component,
                                        const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr;
    (void)order;
    (void)value;
    if (nvr == 0) return fmi2OK;
    say((Instance *)component, fmi2Error, "error", "no output derivatives "
                                                   "(maxOutputDerivativeOrder is 0)");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component component, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *c = (Instance *)component;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (communicationStepSize < 0.0) {
        say(c, fmi2Error, "error", "negative communication step");
        return fmi2Error;
    }
    int n = (int)ceil(communicationStepSize / c->s.max_step - 1e-9);
    if (n < 1) n = 1;
    double h = communicationStepSize / n;
    double k1[NX], k2[NX], k3[NX], k4[NX], y[NX];
    for (int step = 0; step < n; step++) {
        if (derivatives(c, c->s.x, k1) != 0) return fmi2Error;
        for (int i = 0; i < NX; i++) y[i] = c->s.x[i] + 0.5 * h * k1[i];
        if (derivatives(c, y, k2) != 0) return fmi2Error;
        for (int i = 0; i < NX; i++) y[i] = c->s.x[i] + 0.5 * h * k2[i];
        if (derivatives(c, y, k3) != 0) return fmi2Error;
        for (int i = 0; i < NX; i++) y[i] = c->s.x[i] + h * k3[i];
        if (derivatives(c, y, k4) != 0) return fmi2Error;
        for (int i = 0; i < NX; i++) {
            c->s.x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if (!all_finite(c->s.x, NX)) {
            say(c, fmi2Error, "error", "the state turned non-finite");
            return fmi2Error;
        }
    }
    c->s.time = currentCommunicationPoint + communicationStepSize;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component component) {
    (void)component;
    return fmi2Error; /* fmi2DoStep never returns fmi2Pending */
}

fmi2Status fmi2GetStatus(fmi2Component component, const fmi2StatusKind s,
                         fmi2Status *value) {
    (void)component;
    (void)s;
    *value = fmi2OK;
    return fmi2OK;
}

fmi2Status fmi2GetRealStatus(fmi2Component component, const fmi2StatusKind s,
                             fmi2Real *value) {
    if (s == fmi2LastSuccessfulTime) {
        *value = ((Instance *)component)->s.time;
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component component, const fmi2StatusKind s,
                                fmi2Integer *value) {
    (void)component;
    (void)s;
    (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component component, const fmi2StatusKind s,
                                fmi2Boolean *value) {
    (void)component;
    if (s == fmi2Terminated) {
        *value = fmi2False;
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component component, const fmi2StatusKind s,
                               fmi2String *value) {
    (void)component;
    (void)s;
    (void)value;
    return fmi2Discard;
}
