/* A minimal FMI 2.0 Co-Simulation master, the same source for Linux and Windows, so that one
 * FMU's linux64 and win64 binaries can be driven identically and their results compared.
 *
 *   master LIBRARY GUID FLOOR [-m cs2|me2|cs3] [-r URI] [-p VR=VALUE]... [-i VR]... [-o VR]...
 *
 * -m chooses the interface: cs2 (the default) FMI 2.0 Co-Simulation; me2 FMI 2.0 Model
 * Exchange, the master integrating with classical RK4 (10 substeps a communication interval,
 * inputs held); cs3 FMI 3.0 Co-Simulation (fmi3DoStep, inputs held).
 *
 * It loads LIBRARY (dlopen / LoadLibrary), instantiates it for Co-Simulation with GUID, sets
 * each parameter -p before initialisation, and steps through FLOOR: a text file with one
 * communication point per line, "t u1 u2 ...", the inputs -i in the order given. At each
 * point t_k it sets u_k, steps to t_(k+1) with u_k held, and gets the outputs -o. It prints one
 * line per point: t, the inputs in force, the outputs, each as %.17g (round-trips exactly).
 * The first line is at t_0 after initialisation; before it, a comment line "# parameter VR =
 * VALUE" gives each parameter as the FMU reads it back. Any status other than fmi2OK stops it with
 * a message on stderr and exit code 1; bad arguments give exit code 2. */
#define __USE_MINGW_ANSI_STDIO 1 /* mingw: C99 printf/scanf, correctly rounded, on Windows too */
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

#include "fmi2FunctionTypes.h" /* the standard's, from tests/include */

/* The few FMI 3.0 signatures (fmi3FunctionTypes.h) the cs3 mode calls; fmi3Status has
 * fmi2Status's values, fmi3Boolean is C99's bool. */
typedef _Bool fmi3Boolean;
typedef void fmi3LogTYPE(void *, int, const char *, const char *);
typedef void *fmi3InstantiateCoSimulationTYPE(const char *, const char *, const char *,
                                              fmi3Boolean, fmi3Boolean, fmi3Boolean, fmi3Boolean,
                                              const unsigned *, size_t, void *, fmi3LogTYPE *,
                                              void *);
typedef fmi2Status fmi3EnterInitializationModeTYPE(void *, fmi3Boolean, double, double,
                                                   fmi3Boolean, double);
typedef fmi2Status fmi3ModeTYPE(void *);
typedef fmi2Status fmi3SetFloat64TYPE(void *, const unsigned[], size_t, const double[], size_t);
typedef fmi2Status fmi3GetFloat64TYPE(void *, const unsigned[], size_t, double[], size_t);
typedef fmi2Status fmi3DoStepTYPE(void *, double, double, fmi3Boolean, fmi3Boolean *,
                                  fmi3Boolean *, fmi3Boolean *, double *);
typedef void fmi3FreeInstanceTYPE(void *);

#define MAX_VARS 256
#define MAX_LINE 8192

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list args;
    (void)env;
    fprintf(stderr, "[%s] %s (status %d): ", instance ? instance : "?",
            category ? category : "?", (int)status);
    va_start(args, message);
    vfprintf(stderr, message, args);
    va_end(args);
    fputc('\n', stderr);
}

static void logger3(void *env, int status, const char *category, const char *message) {
    (void)env;
    fprintf(stderr, "[%s] (status %d): %s\n", category ? category : "?", status, message);
}

static void usage(const char *why) {
    fprintf(stderr, "master: %s\nusage: master LIBRARY GUID FLOOR [-r URI] [-p VR=VALUE]... "
                    "[-i VR]... [-o VR]...\n", why);
    exit(2);
}

static void *library;

static void *symbol(const char *name) {
#ifdef _WIN32
    void *f = (void *)GetProcAddress((HMODULE)library, name);
#else
    void *f = dlsym(library, name);
#endif
    if (!f) {
        fprintf(stderr, "master: the library does not export %s\n", name);
        exit(1);
    }
    return f;
}

static void check(fmi2Status status, const char *call, double t) {
    if (status != fmi2OK) {
        fprintf(stderr, "master: %s returned status %d at t = %.17g\n", call, (int)status, t);
        exit(1);
    }
}

static unsigned parse_vr(const char *s) {
    char *end;
    unsigned long vr = strtoul(s, &end, 10);
    if (end == s || (*end != '\0' && *end != '=')) usage("a value reference must be a number");
    return (unsigned)vr;
}

/* Reads the next line's n + 1 numbers (t and the inputs); 0 at the end of the file. */
static int read_point(FILE *f, double *t, double *u, size_t n) {
    char line[MAX_LINE];
    char *p, *end;
    size_t i;
    do {
        if (!fgets(line, sizeof line, f)) return 0;
    } while (line[0] == '#' || line[0] == '\n');
    p = line;
    for (i = 0; i <= n; i++) {
        double v = strtod(p, &end);
        if (end == p) {
            fprintf(stderr, "master: a floor line has fewer than %u numbers: %s", (unsigned)n + 1,
                    line);
            exit(2);
        }
        if (i == 0) *t = v; else u[i - 1] = v;
        p = end;
    }
    return 1;
}

static void print_point(double t, const double *u, size_t nu, const double *y, size_t ny) {
    size_t i;
    printf("%.17g", t);
    for (i = 0; i < nu; i++) printf(" %.17g", u[i]);
    for (i = 0; i < ny; i++) printf(" %.17g", y[i]);
    putchar('\n');
}

#define NX_MAX 64

/* FMI 2.0 Model Exchange from initialisation on: the event iteration, continuous-time mode,
 * then over each interval classical RK4 in 10 substeps with the inputs held, the outputs
 * after each interval, as for Co-Simulation. */
static int run_me2(fmi2Component c, FILE *points, double t, double *u, size_t ni,
                   const fmi2ValueReference *iv, const fmi2ValueReference *ov, size_t no) {
    fmi2NewDiscreteStatesTYPE *NewDiscreteStates = (fmi2NewDiscreteStatesTYPE *)symbol("fmi2NewDiscreteStates");
    fmi2EnterContinuousTimeModeTYPE *EnterContinuousTimeMode =
        (fmi2EnterContinuousTimeModeTYPE *)symbol("fmi2EnterContinuousTimeMode");
    fmi2SetTimeTYPE *SetTime = (fmi2SetTimeTYPE *)symbol("fmi2SetTime");
    fmi2SetContinuousStatesTYPE *SetStates =
        (fmi2SetContinuousStatesTYPE *)symbol("fmi2SetContinuousStates");
    fmi2GetContinuousStatesTYPE *GetStates =
        (fmi2GetContinuousStatesTYPE *)symbol("fmi2GetContinuousStates");
    fmi2GetDerivativesTYPE *GetDerivatives = (fmi2GetDerivativesTYPE *)symbol("fmi2GetDerivatives");
    fmi2CompletedIntegratorStepTYPE *Completed =
        (fmi2CompletedIntegratorStepTYPE *)symbol("fmi2CompletedIntegratorStep");
    fmi2SetRealTYPE *SetReal = (fmi2SetRealTYPE *)symbol("fmi2SetReal");
    fmi2GetRealTYPE *GetReal = (fmi2GetRealTYPE *)symbol("fmi2GetReal");
    fmi2TerminateTYPE *Terminate = (fmi2TerminateTYPE *)symbol("fmi2Terminate");
    fmi2EventInfo info;
    double x[NX_MAX], k[4][NX_MAX], w[NX_MAX], y[MAX_VARS], next_u[MAX_VARS], next_t;
    const size_t nx = 18; /* seat.fmu's continuous states: 16 of the body, the floor's x and v */
    size_t i, s, j;
    fmi2Boolean enter, stop;
    check(NewDiscreteStates(c, &info), "fmi2NewDiscreteStates", t);
    check(EnterContinuousTimeMode(c), "fmi2EnterContinuousTimeMode", t);
    check(GetStates(c, x, nx), "fmi2GetContinuousStates", t);
    while (read_point(points, &next_t, next_u, ni)) {
        double h = (next_t - t) / 10;
        for (s = 0; s < 10; s++) {
            double t0 = t + s * h;
            static const double at[4] = {0.0, 0.5, 0.5, 1.0};
            for (j = 0; j < 4; j++) {
                for (i = 0; i < nx; i++) w[i] = j == 0 ? x[i] : x[i] + at[j] * h * k[j - 1][i];
                check(SetTime(c, t0 + at[j] * h), "fmi2SetTime", t0);
                check(SetStates(c, w, nx), "fmi2SetContinuousStates", t0);
                check(GetDerivatives(c, k[j], nx), "fmi2GetDerivatives", t0);
            }
            for (i = 0; i < nx; i++)
                x[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
        }
        check(SetTime(c, next_t), "fmi2SetTime", next_t);
        check(SetStates(c, x, nx), "fmi2SetContinuousStates", next_t);
        check(Completed(c, 1, &enter, &stop), "fmi2CompletedIntegratorStep", next_t);
        check(GetReal(c, ov, no, y), "fmi2GetReal", next_t);
        print_point(next_t, u, ni, y, no);
        t = next_t;
        memcpy(u, next_u, ni * sizeof u[0]);
        check(SetReal(c, iv, ni, u), "fmi2SetReal (inputs)", t);
    }
    check(Terminate(c), "fmi2Terminate", t);
    fclose(points);
    return fflush(stdout) == 0 ? 0 : 1;
}

/* FMI 3.0 Co-Simulation: the same protocol as cs2 through the fmi3 functions. */
static int run_cs3(const char *token, FILE *points, double t, double *u, size_t ni,
                   const fmi2ValueReference *pv, double *pval, size_t np,
                   const fmi2ValueReference *iv, const fmi2ValueReference *ov, size_t no) {
    fmi3InstantiateCoSimulationTYPE *Instantiate =
        (fmi3InstantiateCoSimulationTYPE *)symbol("fmi3InstantiateCoSimulation");
    fmi3EnterInitializationModeTYPE *EnterInit =
        (fmi3EnterInitializationModeTYPE *)symbol("fmi3EnterInitializationMode");
    fmi3ModeTYPE *ExitInit = (fmi3ModeTYPE *)symbol("fmi3ExitInitializationMode");
    fmi3SetFloat64TYPE *Set = (fmi3SetFloat64TYPE *)symbol("fmi3SetFloat64");
    fmi3GetFloat64TYPE *Get = (fmi3GetFloat64TYPE *)symbol("fmi3GetFloat64");
    fmi3DoStepTYPE *DoStep = (fmi3DoStepTYPE *)symbol("fmi3DoStep");
    fmi3ModeTYPE *Terminate = (fmi3ModeTYPE *)symbol("fmi3Terminate");
    fmi3FreeInstanceTYPE *FreeInstance = (fmi3FreeInstanceTYPE *)symbol("fmi3FreeInstance");
    double y[MAX_VARS], next_u[MAX_VARS], next_t, last;
    fmi3Boolean event, stop, early;
    size_t a;
    void *c = Instantiate("platform", token, NULL, 0, 0, 0, 0, NULL, 0, NULL, logger3, NULL);
    if (!c) {
        fprintf(stderr, "master: fmi3InstantiateCoSimulation returned NULL\n");
        return 1;
    }
    check(Set(c, pv, np, pval, np), "fmi3SetFloat64 (parameters)", t);
    check(EnterInit(c, 0, 0.0, t, 0, 0.0), "fmi3EnterInitializationMode", t);
    check(Get(c, pv, np, pval, np), "fmi3GetFloat64 (parameters)", t);
    for (a = 0; a < np; a++) printf("# parameter %u = %.17g\n", pv[a], pval[a]);
    check(Set(c, iv, ni, u, ni), "fmi3SetFloat64 (inputs)", t);
    check(ExitInit(c), "fmi3ExitInitializationMode", t);
    check(Get(c, ov, no, y, no), "fmi3GetFloat64", t);
    print_point(t, u, ni, y, no);
    while (read_point(points, &next_t, next_u, ni)) {
        check(DoStep(c, t, next_t - t, 1, &event, &stop, &early, &last), "fmi3DoStep", t);
        if (event || stop || early || last != t + (next_t - t)) {
            fprintf(stderr, "master: fmi3DoStep flags %d %d %d, lastSuccessfulTime %.17g\n",
                    event, stop, early, last);
            return 1;
        }
        check(Get(c, ov, no, y, no), "fmi3GetFloat64", next_t);
        print_point(next_t, u, ni, y, no);
        t = next_t;
        memcpy(u, next_u, ni * sizeof u[0]);
        check(Set(c, iv, ni, u, ni), "fmi3SetFloat64 (inputs)", t);
    }
    check(Terminate(c), "fmi3Terminate", t);
    FreeInstance(c);
    fclose(points);
    return fflush(stdout) == 0 ? 0 : 1;
}

int main(int argc, char **argv) {
    fmi2ValueReference pv[MAX_VARS], iv[MAX_VARS], ov[MAX_VARS];
    double pval[MAX_VARS], u[MAX_VARS], next_u[MAX_VARS], y[MAX_VARS];
    size_t np = 0, ni = 0, no = 0;
    const char *uri = NULL, *mode = "cs2";
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c;
    FILE *points;
    double t, next_t;
    int a, me;
    struct {
        fmi2GetVersionTYPE *GetVersion;
        fmi2InstantiateTYPE *Instantiate;
        fmi2FreeInstanceTYPE *FreeInstance;
        fmi2SetupExperimentTYPE *SetupExperiment;
        fmi2EnterInitializationModeTYPE *EnterInitializationMode;
        fmi2ExitInitializationModeTYPE *ExitInitializationMode;
        fmi2TerminateTYPE *Terminate;
        fmi2SetRealTYPE *SetReal;
        fmi2GetRealTYPE *GetReal;
        fmi2DoStepTYPE *DoStep;
    } fmi;

    if (argc < 4) usage("expected LIBRARY GUID FLOOR");
    for (a = 4; a < argc; a++) {
        const char *opt = argv[a];
        if (a + 1 >= argc) usage("an option lacks its value");
        if (np == MAX_VARS || ni == MAX_VARS || no == MAX_VARS) usage("too many variables");
        if (!strcmp(opt, "-m")) {
            mode = argv[++a];
            if (strcmp(mode, "cs2") && strcmp(mode, "me2") && strcmp(mode, "cs3"))
                usage("-m takes cs2, me2 or cs3");
        } else if (!strcmp(opt, "-r")) {
            uri = argv[++a];
        } else if (!strcmp(opt, "-p")) {
            const char *eq = strchr(argv[++a], '=');
            char *end;
            if (!eq) usage("-p takes VR=VALUE");
            pv[np] = parse_vr(argv[a]);
            pval[np] = strtod(eq + 1, &end);
            if (end == eq + 1 || *end) usage("-p VR=VALUE: the value is not a number");
            np++;
        } else if (!strcmp(opt, "-i")) {
            iv[ni++] = parse_vr(argv[++a]);
        } else if (!strcmp(opt, "-o")) {
            ov[no++] = parse_vr(argv[++a]);
        } else {
            usage("unknown option");
        }
    }

#ifdef _WIN32
    library = (void *)LoadLibraryA(argv[1]);
    if (!library) {
        fprintf(stderr, "master: LoadLibrary(%s) failed, error %lu\n", argv[1], GetLastError());
        return 1;
    }
#else
    library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!library) {
        fprintf(stderr, "master: %s\n", dlerror());
        return 1;
    }
#endif
    points = fopen(argv[3], "r");
    if (!points) {
        fprintf(stderr, "master: cannot open the floor file %s\n", argv[3]);
        return 2;
    }
    if (!read_point(points, &t, u, ni)) usage("the floor file has no communication point");

    if (!strcmp(mode, "cs3")) return run_cs3(argv[2], points, t, u, ni, pv, pval, np, iv, ov, no);

    fmi.GetVersion = (fmi2GetVersionTYPE *)symbol("fmi2GetVersion");
    fmi.Instantiate = (fmi2InstantiateTYPE *)symbol("fmi2Instantiate");
    fmi.FreeInstance = (fmi2FreeInstanceTYPE *)symbol("fmi2FreeInstance");
    fmi.SetupExperiment = (fmi2SetupExperimentTYPE *)symbol("fmi2SetupExperiment");
    fmi.EnterInitializationMode = (fmi2EnterInitializationModeTYPE *)symbol("fmi2EnterInitializationMode");
    fmi.ExitInitializationMode = (fmi2ExitInitializationModeTYPE *)symbol("fmi2ExitInitializationMode");
    fmi.Terminate = (fmi2TerminateTYPE *)symbol("fmi2Terminate");
    fmi.SetReal = (fmi2SetRealTYPE *)symbol("fmi2SetReal");
    fmi.GetReal = (fmi2GetRealTYPE *)symbol("fmi2GetReal");
    fmi.DoStep = (fmi2DoStepTYPE *)symbol("fmi2DoStep");

    if (strcmp(fmi.GetVersion(), "2.0") != 0) {
        fprintf(stderr, "master: fmi2GetVersion gives %s, expected 2.0\n", fmi.GetVersion());
        return 1;
    }
    me = !strcmp(mode, "me2");
    c = fmi.Instantiate("platform", me ? fmi2ModelExchange : fmi2CoSimulation, argv[2], uri,
                        &callbacks, 0, 0);
    if (!c) {
        fprintf(stderr, "master: fmi2Instantiate returned NULL\n");
        return 1;
    }
    check(fmi.SetReal(c, pv, np, pval), "fmi2SetReal (parameters)", t);
    check(fmi.SetupExperiment(c, 0, 0.0, t, 0, 0.0), "fmi2SetupExperiment", t);
    check(fmi.EnterInitializationMode(c), "fmi2EnterInitializationMode", t);
    check(fmi.GetReal(c, pv, np, pval), "fmi2GetReal (parameters)", t);
    for (a = 0; a < (int)np; a++) printf("# parameter %u = %.17g\n", pv[a], pval[a]);
    check(fmi.SetReal(c, iv, ni, u), "fmi2SetReal (inputs)", t);
    check(fmi.ExitInitializationMode(c), "fmi2ExitInitializationMode", t);
    check(fmi.GetReal(c, ov, no, y), "fmi2GetReal", t);
    print_point(t, u, ni, y, no);
    if (me) {
        int status = run_me2(c, points, t, u, ni, iv, ov, no);
        fmi.FreeInstance(c);
        return status;
    }

    while (read_point(points, &next_t, next_u, ni)) {
        check(fmi.DoStep(c, t, next_t - t, 1), "fmi2DoStep", t);
        check(fmi.GetReal(c, ov, no, y), "fmi2GetReal", next_t);
        print_point(next_t, u, ni, y, no); /* the outputs after the step, u_k still held */
        t = next_t;
        memcpy(u, next_u, ni * sizeof u[0]);
        check(fmi.SetReal(c, iv, ni, u), "fmi2SetReal (inputs)", t);
    }

    check(fmi.Terminate(c), "fmi2Terminate", t);
    fmi.FreeInstance(c);
    fclose(points);
    return fflush(stdout) == 0 ? 0 : 1;
}
