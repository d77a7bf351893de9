/* Five integrators as an FMI 2.0 Co-Simulation FMU: dy_i/dt = gain u_i, y_i(0) = 0.
 * With input derivatives du_i (fmi2SetRealInputDerivatives, order 1) the inputs are
 * u_i + du_i (t - t_k) over a step, integrated exactly: y_i += gain (u_i h + du_i h^2 / 2);
 * setting an input puts its derivative back to 0.
 * Value references: 0..4 inputs u1..u5 (start 0, 0, 0, 0, 0.25), 5..9 outputs y1..y5,
 * 10 gain (tunable, start 1). */
#include "fmi2Functions.h"
#include <stdlib.h>

#define N 5

typedef struct {
    double u[N], du[N], y[N], gain;
} Integrator;

static void defaults(Integrator *m) {
    for (int i = 0; i < N; i++) {
        m->u[i] = 0.0;
        m->du[i] = 0.0;
        m->y[i] = 0.0;
    }
    m->u[4] = 0.25;
    m->gain = 1.0;
}

FMI2_Export const char *fmi2GetTypesPlatform(void) { return "default"; }
FMI2_Export const char *fmi2GetVersion(void) { return "2.0"; }

FMI2_Export fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                          fmi2String resources,
                                          const fmi2CallbackFunctions *cb, fmi2Boolean visible,
                                          fmi2Boolean logging) {
    (void)name; (void)guid; (void)resources; (void)cb; (void)visible; (void)logging;
    if (type != fmi2CoSimulation) return NULL;
    Integrator *m = calloc(1, sizeof *m);
    if (m) defaults(m);
    return m;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c) { free(c); }

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol,
                                           fmi2Real start, fmi2Boolean stop_defined,
                                           fmi2Real stop) {
    (void)c; (void)tol_defined; (void)tol; (void)start; (void)stop_defined; (void)stop;
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

FMI2_Export fmi2Status fmi2Reset(fmi2Component c) {
    defaults(c);
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference *vr, size_t n,
                                   const fmi2Real *v) {
    Integrator *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] < N) {
            m->u[vr[i]] = v[i];
            m->du[vr[i]] = 0.0;
        } else if (vr[i] == 10) {
            m->gain = v[i];
        } else {
            return fmi2Error;
        }
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference *vr, size_t n,
                                   fmi2Real *v) {
    Integrator *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] < N) v[i] = m->u[vr[i]];
        else if (vr[i] < 2 * N) v[i] = m->y[vr[i] - N];
        else if (vr[i] == 10) v[i] = m->gain;
        else return fmi2Error;
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference *vr,
                                                   size_t n, const fmi2Integer *order,
                                                   const fmi2Real *v) {
    Integrator *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N || order[i] != 1) return fmi2Error;
        m->du[vr[i]] = v[i];
    }
    return fmi2OK;
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    (void)t; (void)no_prior;
    Integrator *m = c;
    for (int i = 0; i < N; i++) {
        m->y[i] += m->gain * (m->u[i] * h + m->du[i] * h * h / 2.0);
        m->u[i] += m->du[i] * h;
    }
    return fmi2OK;
}
