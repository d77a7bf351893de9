/* A minimal FMI 2.0 Co-Simulation FMU for the fault-isolation tests: one parameter p
   (valueReference 0), inputs x_b (1) and v_b (2), one output y (3) with
   y = (p - 0.7)^2 + 1 + 0.01 x_b, so the optimum is p = 0.7.

   Compiled with -DFAULT=<mode> -DLO=<lo> -DHI=<hi>: while LO <= p < HI, fmi2DoStep
     0  behaves (no fault)          1  dereferences NULL (SIGSEGV)
     2  calls abort() (SIGABRT)     3  sleeps for ever (a hang)
     4  returns fmi2Error           5  sleeps SLEEP_NS (0.2 s unless given) once per
                                       simulation (slow, not hung)
     6  calls exit(3)               7  sets y = +inf (the well-behaved twin of any fault:
                                       the optimiser scores a non-finite output +inf). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#ifndef FAULT
#define FAULT 0
#endif
#ifndef LO
#define LO 0.0
#endif
#ifndef HI
#define HI 0.0
#endif
#ifndef SLEEP_NS
#define SLEEP_NS 200000000L
#endif

#include "fmi2Functions.h"

typedef struct {
  double v[4]; /* p, x_b, v_b, y */
  int slept;
  fmi2CallbackFunctions cb;
} Model;

static void output(Model *m) { m->v[3] = (m->v[0] - 0.7) * (m->v[0] - 0.7) + 1.0 + 0.01 * m->v[1]; }

FMI2_Export const char *fmi2GetTypesPlatform(void) { return "default"; }
FMI2_Export const char *fmi2GetVersion(void) { return "2.0"; }

FMI2_Export fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                     fmi2String resources, const fmi2CallbackFunctions *cb,
                                     fmi2Boolean visible, fmi2Boolean logging) {
  (void)name; (void)resources; (void)visible; (void)logging;
  if (type != fmi2CoSimulation || guid == NULL || strcmp(guid, "{faulty-fmu}") != 0) return NULL;
  Model *m = calloc(1, sizeof *m);
  if (m == NULL) return NULL;
  m->v[0] = 0.5;
  m->cb = *cb;
  output(m);
  return m;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c) { free(c); }
FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
  (void)c; (void)on; (void)n; (void)cats; return fmi2OK;
}
FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol,
                                      fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop) {
  (void)c; (void)tol_defined; (void)tol; (void)start; (void)stop_defined; (void)stop; return fmi2OK;
}
FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c) { output(c); return fmi2OK; }
FMI2_Export fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
FMI2_Export fmi2Status fmi2Reset(fmi2Component c) {
  Model *m = c;
  m->v[0] = 0.5; m->v[1] = 0; m->v[2] = 0; m->slept = 0;
  output(m);
  return fmi2OK;
}

FMI2_Export fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
  Model *m = c;
  for (size_t i = 0; i < n; i++) {
    if (vr[i] > 2) return fmi2Error;
    m->v[vr[i]] = v[i];
  }
  return fmi2OK;
}

FMI2_Export fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
  Model *m = c;
  for (size_t i = 0; i < n; i++) {
    if (vr[i] > 3) return fmi2Error;
    v[i] = m->v[vr[i]];
  }
  return fmi2OK;
}

FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean reset) {
  Model *m = c;
  (void)t; (void)h; (void)reset;
  output(m);
  if (m->v[0] >= LO && m->v[0] < HI) {
    switch (FAULT) {
    case 1: { volatile int *null = NULL; *null = 1; break; }
    case 2: abort();
    case 3: for (;;) sleep(1000);
    case 4:
      m->cb.logger(m->cb.componentEnvironment, "faulty", fmi2Error, "logStatusError",
                   "p = %g is in the faulty range", m->v[0]);
      return fmi2Error;
    case 5:
      if (!m->slept) {
        struct timespec ts = {SLEEP_NS / 1000000000L, SLEEP_NS % 1000000000L};
        nanosleep(&ts, NULL);
        m->slept = 1;
      }
      break;
    case 6: exit(3);
    case 7: m->v[3] = INFINITY; break;
    }
  }
  return fmi2OK;
}
