/* A first-order lag as an FMI 3.0 Co-Simulation FMU, compiled against the standard's headers:
 * dx/dt = -k x + u, x(0) = x0, outputs x and der_x = -k x + u. FMI 3.0 Co-Simulation has no
 * input derivatives, so u is held over a
 * step, which is then exact: x <- x e^(-k h) + u (1 - e^(-k h)) / k.
 * Value references: 0 time, 1 x, 2 der_x, 3 k (tunable, start 1), 4 x0 (fixed, start 1),
 * 5 u (input, start 0), 6 stop_at and 7 fail_at (fixed, start 1e300): a step ending after
 * stop_at asks to terminate the simulation (terminateSimulation), one starting at or after
 * fail_at fails with fmi3Error and a logged message. */
#include "fmi3Functions.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    double time, x, k, x0, u, stop_at, fail_at;
    int initialised;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Lag;

static void defaults(Lag *m) {
    m->time = 0.0;
    m->k = 1.0;
    m->x0 = 1.0;
    m->x = 1.0;
    m->u = 0.0;
    m->stop_at = 1e300;
    m->fail_at = 1e300;
    m->initialised = 0;
}

const char *fmi3GetVersion(void) { return "3.0"; }

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
    fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
    const fmi3ValueReference *required, size_t n_required, fmi3InstanceEnvironment env,
    fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update) {
    (void)name; (void)visible; (void)logging; (void)required; (void)n_required; (void)update;
    (void)early_return;
    /* The resources folder is a native path ending in a separator (FMI 3.0). */
    size_t n = resources ? strlen(resources) : 0;
    if (n == 0 || resources[n - 1] != '/' || strstr(resources, "file:") == resources) {
        if (log) log(env, fmi3Error, "logStatusError", "resourcePath is not a folder path ending in /");
        return NULL;
    }
    if (token == NULL || strcmp(token, "{9a8c2f64-3b1d-4e7a-8c55-0d6b2e4f7a19}") != 0) {
        if (log) log(env, fmi3Error, "logStatusError", "wrong instantiationToken");
        return NULL;
    }
    if (event_mode) return NULL; /* it has no event mode */
    Lag *m = calloc(1, sizeof *m);
    if (m) {
        defaults(m);
        m->env = env;
        m->log = log;
    }
    return m;
}

void fmi3FreeInstance(fmi3Instance c) { free(c); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined,
                                                   fmi3Float64 tol, fmi3Float64 start,
                                                   fmi3Boolean stop_defined, fmi3Float64 stop) {
    (void)tol_defined; (void)tol; (void)stop_defined; (void)stop;
    ((Lag *)c)->time = start;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    Lag *m = c;
    m->x = m->x0;
    m->initialised = 1;
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance c) { (void)c; return fmi3OK; }

fmi3Status fmi3Reset(fmi3Instance c) {
    Lag *m = c;
    fmi3InstanceEnvironment env = m->env;
    fmi3LogMessageCallback log = m->log;
    defaults(m);
    m->env = env;
    m->log = log;
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference *vr, size_t n,
                                      const fmi3Float64 *v, size_t nv) {
    Lag *m = c;
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 3: m->k = v[i]; break;
        case 5: m->u = v[i]; break;
        case 4: case 6: case 7:
            if (m->initialised) return fmi3Error; /* fixed: only before initialisation */
            if (vr[i] == 4) m->x0 = v[i];
            if (vr[i] == 6) m->stop_at = v[i];
            if (vr[i] == 7) m->fail_at = v[i];
            break;
        default: return fmi3Error;
        }
    }
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference *vr, size_t n,
                                      fmi3Float64 *v, size_t nv) {
    Lag *m = c;
    if (nv != n) return fmi3Error;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case 0: v[i] = m->time; break;
        case 1: v[i] = m->x; break;
        case 2: v[i] = -m->k * m->x + m->u; break;
        case 3: v[i] = m->k; break;
        case 4: v[i] = m->x0; break;
        case 5: v[i] = m->u; break;
        case 6: v[i] = m->stop_at; break;
        case 7: v[i] = m->fail_at; break;
        default: return fmi3Error;
        }
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h,
                                  fmi3Boolean no_prior, fmi3Boolean *event,
                                  fmi3Boolean *terminate, fmi3Boolean *early,
                                  fmi3Float64 *last) {
    (void)no_prior;
    Lag *m = c;
    *event = false;
    *early = false;
    *terminate = false;
    if (t >= m->fail_at) {
        char msg[128];
        snprintf(msg, sizeof msg, "fail_at = %g: refusing the step from t = %g", m->fail_at, t);
        if (m->log) m->log(m->env, fmi3Error, "logStatusError", msg);
        return fmi3Error;
    }
    double e = exp(-m->k * h);
    m->x = m->x * e + m->u * (1.0 - e) / m->k;
    m->time = t + h;
    *last = m->time;
    if (m->time > m->stop_at) *terminate = true;
    return fmi3OK;
}
