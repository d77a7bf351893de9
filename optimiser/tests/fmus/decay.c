/* Dahlquist's test equation as an FMI 2.0 Co-Simulation FMU with no inputs:
 * dx/dt = -k x, x(0) = x0; outputs x and der_x = -k x; each step is exact, x <- x exp(-k h).
 * Value references: 0 x, 1 der_x, 2 k (tunable, start 1), 3 x0 (fixed, start 1). */
#include "fmi2Functions.h"
#include <math.h>
#include <stdlib.h>

typedef struct {
    double x, k, x0;
    int initialised;
} Decay;

static void defaults(Decay *d) {
    d->k = 1.0;
    d->x0 = 1.0;
    d->x = 1.0;
    d->initialised = 0;
}

FMI2_Export const char *fmi2GetTypesPlatform(void) { return "default"; }
FMI2_Export const char *fmi2GetVersion(void) { return "2.0"; }

FMI2_Export fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                          fmi2String resources,
                                          const fmi2CallbackFunctions *cb, fmi2Boolean visible,
                                          fmi2Boolean logging) {
    (void)name; (void)guid; (void)resources; (void)cb; (void)visible; (void)logging;
    if (type != fmi2CoSimulation) return NULL;
    Decay *d = calloc(1, sizeof *d);
    if (d) defaults(d);
    return d;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c) { free(c); }

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol,
                                           fmi2Real start, fmi2Boolean stop_defined,
                                           fmi2Real stop) {
    (void)c; (void)tol_defined; (void)tol; (void)start; (void)stop_defined; (void)stop;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Decay *d = c;
    d->x = d->x0;
    d->initialised = 1;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

FMI2_Export fmi2Status fmi2Reset(fmi2Component c) {
    defaults(c);
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference *vr, size_t n,
                                   const fmi2Real *v) {
    Decay *d = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 2: d->k = v[i]; break;
        case 3:
            if (d->initialised) return fmi2Error; /* fixed: only before initialisation */
            d->x0 = v[i];
            break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference *vr, size_t n,
                                   fmi2Real *v) {
    Decay *d = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: v[i] = d->x; break;
        case 1: v[i] = -d->k * d->x; break;
        case 2: v[i] = d->k; break;
        case 3: v[i] = d->x0; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    (void)t; (void)no_prior;
    Decay *d = c;
    d->x *= exp(-d->k * h);
    return fmi2OK;
}
