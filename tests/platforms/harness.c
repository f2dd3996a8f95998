/* A small FMI 2.0 and FMI 3.0 importer that runs a script of FMI calls, for running an FMU's
 * binary on other platforms (Windows under Wine, ARM64 Linux under qemu-user) and
 * comparing what it computes with the linux64 binary. Each library prints
 * `load 0 cs|cs+me <fmi2GetVersion> <fmi2GetTypesPlatform>` once loaded. Built with `zig cc` for each
 * target by tests/python/platform_harness.py; test code only, never shipped.
 *
 * Usage: harness LIBRARY... < script. One command per line, tokens separated by blanks;
 * every command prints one line that starts with its own name, then the fmi2Status
 * (0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal) and its results. Reals are printed
 * with 17 significant digits. Log messages of the FMU print as
 * `log <instance> <status> <category> <message>`.
 *
 *   inst I L NAME cs|me GUID URI|-   fmi2Instantiate of library L (0 = the first)
 *                                    into slot I (URI - = NULL)
 *   inst3 I L NAME cs|me TOKEN PATH|-  fmi3InstantiateCoSimulation (no event mode, no
 *                                    early return) or fmi3InstantiateModelExchange of
 *                                    library L into slot I (PATH - = NULL). Every
 *                                    command below then calls the FMI 3.0 function of
 *                                    the slot's instance, with the same arguments and
 *                                    the same output (setup keeps start and stop for
 *                                    enter, which is fmi3EnterInitializationMode; setr
 *                                    and getr are fmi3Set/GetFloat64; step is fmi3DoStep;
 *                                    event is fmi3UpdateDiscreteStates alone: after
 *                                    fmi3ExitInitializationMode a Model Exchange
 *                                    instance is in Event Mode already),
 *                                    so one script runs through either version.
 *                                    A library exports the FMI 3.0 functions (all of
 *                                    fmi3Functions.h) or none: load checks it.
 *   setup I START STOP|-             fmi2SetupExperiment (no tolerance)
 *   enter I | exit I | term I | reset I | free I
 *   setr I VR VALUE [VR VALUE ...]   fmi2SetReal
 *   getr I VR [VR ...]               fmi2GetReal
 *   step I T H                       fmi2DoStep(noSetFMUStatePriorToCurrentPoint = true)
 *   copy I VR J VR2                  get VR of I, set it as VR2 of J
 *   sget I S | sset I S | sfree I S  fmi2Get/Set/FreeFMUstate with state slot S
 *   ser I S B                        fmi2SerializeFMUstate of S into byte buffer B
 *   flip B K | cut B N               corrupt buffer B: xor byte K with 0x10 / drop N bytes
 *   deser I B S                      fmi2DeSerializeFMUstate of B into state slot S
 *   dd I NU U.. NZ Z.. SEED..        fmi2GetDirectionalDerivative (NZ seeds)
 *   cont I                           fmi2EnterContinuousTimeMode
 *   event I                          fmi2EnterEventMode + fmi2NewDiscreteStates
 *   x I N | dx I N | nom I N         continuous states / derivatives / nominals
 *   setx I N X..                     fmi2SetContinuousStates
 *   time I T                         fmi2SetTime
 *   square I VR_U LO HI HALF H N VR_Y  N steps of H from 0 with VR_U = LO for HALF
 *                                    steps, then HI for HALF, ...; prints VR_Y at the end
 *   rt I VR_U LO HI HALF H N VR_Y VR_N  the square wave as a real-time master runs it: set
 *                                    VR_U (- for no input), step, get VR_Y (Real) and
 *                                    VR_N (Integer, or - for none) every step; prints
 *                                    VR_Y at the end; HALF = 0: a ramp from LO (first
 *                                    step) to HI (last step) instead. On
 *                                    Linux the loop is bracketed by the marker system
 *                                    calls write(-1, "rt-begin", 8) and write(-1,
 *                                    "rt-end", 6) (they fail with EBADF), so that a
 *                                    tracer (strace) can count the calls of the steps
 *   setb I VR 0|1                    fmi2SetBoolean / fmi3SetBoolean of one variable
 *   clock                            a monotonic time and the thread's CPU time [s]
 */
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#include <time.h>
#include <unistd.h>
#endif

typedef void *Component;
typedef void *State;
typedef unsigned int Vr;
typedef int Status;

typedef struct {
    void (*logger)(void *env, const char *name, Status status, const char *category,
                   const char *message, ...);
    void *(*allocate)(size_t n, size_t size);
    void (*release)(void *p);
    void (*step_finished)(void *env, Status status);
    void *env;
} Callbacks;

typedef struct {
    const char *(*GetTypesPlatform)(void);
    const char *(*GetVersion)(void);
    Status (*SetDebugLogging)(Component, int, size_t, const char *const *);
    Component (*Instantiate)(const char *, int, const char *, const char *, const Callbacks *,
                             int, int);
    void (*FreeInstance)(Component);
    Status (*SetupExperiment)(Component, int, double, double, int, double);
    Status (*EnterInitializationMode)(Component);
    Status (*ExitInitializationMode)(Component);
    Status (*Terminate)(Component);
    Status (*Reset)(Component);
    Status (*GetReal)(Component, const Vr *, size_t, double *);
    Status (*SetReal)(Component, const Vr *, size_t, const double *);
    Status (*GetFMUstate)(Component, State *);
    Status (*SetFMUstate)(Component, State);
    Status (*FreeFMUstate)(Component, State *);
    Status (*SerializedFMUstateSize)(Component, State, size_t *);
    Status (*SerializeFMUstate)(Component, State, char *, size_t);
    Status (*DeSerializeFMUstate)(Component, const char *, size_t, State *);
    Status (*GetDirectionalDerivative)(Component, const Vr *, size_t, const Vr *, size_t,
                                       const double *, double *);
    Status (*DoStep)(Component, double, double, int);
    Status (*SetBoolean)(Component, const Vr *, size_t, const int *);
    Status (*GetInteger)(Component, const Vr *, size_t, int *);
    /* Model Exchange (NULL in a Co-Simulation-only FMU) */
    Status (*EnterEventMode)(Component);
    Status (*NewDiscreteStates)(Component, int *);
    Status (*EnterContinuousTimeMode)(Component);
    Status (*SetTime)(Component, double);
    Status (*SetContinuousStates)(Component, const double *, size_t);
    Status (*GetDerivatives)(Component, double *, size_t);
    Status (*GetContinuousStates)(Component, double *, size_t);
    Status (*GetNominalsOfContinuousStates)(Component, double *, size_t);
    /* FMI 3.0 (NULL when the library does not export it) */
    struct {
        Component (*InstantiateCoSimulation)(const char *, const char *, const char *, bool, bool,
                                             bool, bool, const Vr *, size_t, void *,
                                             void (*)(void *, Status, const char *, const char *),
                                             void *);
        Component (*InstantiateModelExchange)(const char *, const char *, const char *, bool,
                                              bool, void *,
                                              void (*)(void *, Status, const char *, const char *));
        void (*FreeInstance)(Component);
        Status (*EnterInitializationMode)(Component, bool, double, double, bool, double);
        Status (*ExitInitializationMode)(Component);
        Status (*Terminate)(Component);
        Status (*Reset)(Component);
        Status (*GetFloat64)(Component, const Vr *, size_t, double *, size_t);
        Status (*SetFloat64)(Component, const Vr *, size_t, const double *, size_t);
        Status (*GetFMUState)(Component, State *);
        Status (*SetFMUState)(Component, State);
        Status (*FreeFMUState)(Component, State *);
        Status (*SerializedFMUStateSize)(Component, State, size_t *);
        Status (*SerializeFMUState)(Component, State, unsigned char *, size_t);
        Status (*DeserializeFMUState)(Component, const unsigned char *, size_t, State *);
        Status (*GetDirectionalDerivative)(Component, const Vr *, size_t, const Vr *, size_t,
                                           const double *, size_t, double *, size_t);
        Status (*DoStep)(Component, double, double, bool, bool *, bool *, bool *, double *);
        Status (*SetBoolean)(Component, const Vr *, size_t, const bool *, size_t);
        Status (*GetInt32)(Component, const Vr *, size_t, int *, size_t);
        Status (*UpdateDiscreteStates)(Component, bool *, bool *, bool *, bool *, bool *,
                                       double *);
        Status (*EnterContinuousTimeMode)(Component);
        Status (*SetTime)(Component, double);
        Status (*SetContinuousStates)(Component, const double *, size_t);
        Status (*GetContinuousStateDerivatives)(Component, double *, size_t);
        Status (*GetContinuousStates)(Component, double *, size_t);
        Status (*GetNominalsOfContinuousStates)(Component, double *, size_t);
    } v3;
} Api;

/* Every function of the FMI 2.0 Co-Simulation and Model Exchange interfaces. */
static const char *const CO_SIMULATION[] = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal",
    "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger",
    "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate", "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus",
    "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus",
    "fmi2GetStringStatus"};
static const char *const MODEL_EXCHANGE[] = {
    "fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates",
    "fmi2GetDerivatives", "fmi2GetEventIndicators", "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates"};
/* Every function of fmi3Functions.h. */
static const char *const FMI3[] = {
    "fmi3GetVersion", "fmi3SetDebugLogging", "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation", "fmi3InstantiateScheduledExecution", "fmi3FreeInstance",
    "fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3EnterEventMode",
    "fmi3Terminate", "fmi3Reset", "fmi3GetFloat32", "fmi3GetFloat64", "fmi3GetInt8",
    "fmi3GetUInt8", "fmi3GetInt16", "fmi3GetUInt16", "fmi3GetInt32", "fmi3GetUInt32",
    "fmi3GetInt64", "fmi3GetUInt64", "fmi3GetBoolean", "fmi3GetString", "fmi3GetBinary",
    "fmi3GetClock", "fmi3SetFloat32", "fmi3SetFloat64", "fmi3SetInt8", "fmi3SetUInt8",
    "fmi3SetInt16", "fmi3SetUInt16", "fmi3SetInt32", "fmi3SetUInt32", "fmi3SetInt64",
    "fmi3SetUInt64", "fmi3SetBoolean", "fmi3SetString", "fmi3SetBinary", "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies", "fmi3GetVariableDependencies", "fmi3GetFMUState",
    "fmi3SetFMUState", "fmi3FreeFMUState", "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState", "fmi3DeserializeFMUState", "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative", "fmi3EnterConfigurationMode", "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal", "fmi3GetIntervalFraction", "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction", "fmi3SetIntervalDecimal", "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal", "fmi3SetShiftFraction", "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates", "fmi3EnterContinuousTimeMode", "fmi3CompletedIntegratorStep",
    "fmi3SetTime", "fmi3SetContinuousStates", "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators", "fmi3GetContinuousStates", "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates", "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives", "fmi3DoStep", "fmi3ActivateModelPartition"};
#define COUNT(a) (sizeof(a) / sizeof((a)[0]))

#ifdef _WIN32
static HMODULE library;
static void *symbol(const char *name) { return (void *)GetProcAddress(library, name); }
static int open_library(const char *path) {
    library = LoadLibraryA(path);
    if (!library) printf("load error LoadLibrary failed (%lu)\n", GetLastError());
    return library != NULL;
}
static double now(void) {
    LARGE_INTEGER f, t;
    QueryPerformanceFrequency(&f);
    QueryPerformanceCounter(&t);
    return (double)t.QuadPart / (double)f.QuadPart;
}
static double cpu(void) {
    FILETIME created, exited, kernel, user;
    GetThreadTimes(GetCurrentThread(), &created, &exited, &kernel, &user);
    return 1e-7 * ((double)(((unsigned long long)kernel.dwHighDateTime << 32) | kernel.dwLowDateTime)
                   + (double)(((unsigned long long)user.dwHighDateTime << 32) | user.dwLowDateTime));
}
#else
static void *library;
static void *symbol(const char *name) { return dlsym(library, name); }
static int open_library(const char *path) {
    library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!library) printf("load error %s\n", dlerror());
    return library != NULL;
}
static double seconds(clockid_t clock) {
    struct timespec t;
    clock_gettime(clock, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
static double now(void) { return seconds(CLOCK_MONOTONIC); }
static double cpu(void) { return seconds(CLOCK_THREAD_CPUTIME_ID); }
#endif

static void logger(void *env, const char *name, Status status, const char *category,
                   const char *message, ...) {
    char text[4096];
    va_list args;
    (void)env;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    for (char *c = text; *c; c++)
        if (*c == '\n' || *c == '\r') *c = ' ';
    printf("log %s %d %s %s\n", name ? name : "?", status, category ? category : "?", text);
}

#define LIBRARIES 4
static Api apis[LIBRARIES];
static Api api; /* the library being loaded */
static const Callbacks callbacks = {logger, calloc, free, NULL, NULL};

/* The FMI 3.0 log callback: no varargs; the instance environment is the slot's name. */
static void log_message(void *env, Status status, const char *category, const char *message) {
    char text[4096];
    snprintf(text, sizeof text, "%s", message ? message : "");
    for (char *c = text; *c; c++)
        if (*c == '\n' || *c == '\r') *c = ' ';
    printf("log %s %d %s %s\n", env ? (const char *)env : "?", status,
           category ? category : "?", text);
}

#define SLOTS 16
#define MAX_N 64
static Component instances[SLOTS];
static int library_of[SLOTS];
static int fmi3_slot[SLOTS];         /* the slot's instance is an FMI 3.0 one */
static double start_of[SLOTS], stop_of[SLOTS];
static int stop_defined[SLOTS];
static char names[SLOTS][64];        /* the FMI 3.0 instance environment */
static State states[SLOTS];
static char *buffers[SLOTS];
static size_t buffer_sizes[SLOTS];

static void *need(const char *name) {
    void *f = symbol(name);
    if (!f) printf("load error %s is not exported\n", name);
    return f;
}

/* Resolves every function; prints "load 0 cs" or "load 0 cs+me". */
static int load(const char *path) {
    size_t i, me = 0;
    if (!open_library(path)) return 0;
    for (i = 0; i < COUNT(CO_SIMULATION); i++)
        if (!need(CO_SIMULATION[i])) return 0;
    for (i = 0; i < COUNT(MODEL_EXCHANGE); i++) me += symbol(MODEL_EXCHANGE[i]) != NULL;
    if (me != 0 && me != COUNT(MODEL_EXCHANGE)) {
        printf("load error %zu of %zu Model Exchange functions exported\n", me,
               COUNT(MODEL_EXCHANGE));
        return 0;
    }
#define GET(f) *(void **)&api.f = symbol("fmi2" #f)
    GET(GetTypesPlatform); GET(GetVersion); GET(SetDebugLogging); GET(Instantiate);
    GET(FreeInstance); GET(SetupExperiment); GET(EnterInitializationMode);
    GET(ExitInitializationMode); GET(Terminate); GET(Reset); GET(GetReal); GET(SetReal);
    GET(GetFMUstate); GET(SetFMUstate); GET(FreeFMUstate); GET(SerializedFMUstateSize);
    GET(SerializeFMUstate); GET(DeSerializeFMUstate); GET(GetDirectionalDerivative);
    GET(DoStep); GET(SetBoolean); GET(GetInteger); GET(EnterEventMode); GET(NewDiscreteStates); GET(EnterContinuousTimeMode);
    GET(SetTime); GET(SetContinuousStates); GET(GetDerivatives); GET(GetContinuousStates);
    GET(GetNominalsOfContinuousStates);
#undef GET
    {
        size_t v3 = 0;
        for (i = 0; i < COUNT(FMI3); i++) v3 += symbol(FMI3[i]) != NULL;
        if (v3 != 0 && v3 != COUNT(FMI3)) {
            for (i = 0; i < COUNT(FMI3); i++) need(FMI3[i]);
            return 0;
        }
    }
#define GET3(f) *(void **)&api.v3.f = symbol("fmi3" #f)
    GET3(InstantiateCoSimulation); GET3(InstantiateModelExchange); GET3(FreeInstance);
    GET3(EnterInitializationMode); GET3(ExitInitializationMode); GET3(Terminate); GET3(Reset);
    GET3(GetFloat64); GET3(SetFloat64); GET3(GetFMUState); GET3(SetFMUState);
    GET3(FreeFMUState); GET3(SerializedFMUStateSize); GET3(SerializeFMUState);
    GET3(DeserializeFMUState); GET3(GetDirectionalDerivative); GET3(DoStep);
    GET3(SetBoolean); GET3(GetInt32);
    GET3(UpdateDiscreteStates); GET3(EnterContinuousTimeMode);
    GET3(SetTime); GET3(SetContinuousStates); GET3(GetContinuousStateDerivatives);
    GET3(GetContinuousStates); GET3(GetNominalsOfContinuousStates);
#undef GET3
    printf("load 0 %s %s %s\n", me ? "cs+me" : "cs", api.GetVersion(), api.GetTypesPlatform());
    return 1;
}

/* The script's tokens of the current line. */
static char *tokens[3 * MAX_N + 8];
static int ntok;

static int slot(int k) {
    int s = k < ntok ? atoi(tokens[k]) : -1;
    return s >= 0 && s < SLOTS ? s : 0;
}
static double real(int k) { return k < ntok ? strtod(tokens[k], NULL) : 0.0; }
static Vr vr(int k) { return k < ntok ? (Vr)strtoul(tokens[k], NULL, 10) : 0; }
static size_t count(int k) {
    long n = k < ntok ? atol(tokens[k]) : 0;
    return n < 0 ? 0 : n > MAX_N ? MAX_N : (size_t)n;
}
static size_t count_or_zero(int k) {
    long n = k < ntok ? atol(tokens[k]) : 0;
    return n < 0 ? 0 : (size_t)n;
}
static void print_reals(const char *cmd, Status st, const double *v, size_t n) {
    printf("%s %d", cmd, st);
    for (size_t i = 0; i < n; i++) printf(" %.17g", v[i]);
    printf("\n");
}

/* The calls whose FMI 2.0 and 3.0 forms differ only in their arguments, on slot k. */
static Status set_reals(int k, const Vr *r, size_t n, const double *v) {
    const Api *a = &apis[library_of[k]];
    return fmi3_slot[k] ? a->v3.SetFloat64(instances[k], r, n, v, n)
                        : a->SetReal(instances[k], r, n, v);
}
static Status get_reals(int k, const Vr *r, size_t n, double *v) {
    const Api *a = &apis[library_of[k]];
    return fmi3_slot[k] ? a->v3.GetFloat64(instances[k], r, n, v, n)
                        : a->GetReal(instances[k], r, n, v);
}
static Status do_step(int k, double t, double h) {
    const Api *a = &apis[library_of[k]];
    bool event = false, terminate = false, early = false;
    double last = 0.0;
    if (!fmi3_slot[k]) return a->DoStep(instances[k], t, h, 1);
    return a->v3.DoStep(instances[k], t, h, true, &event, &terminate, &early, &last);
}

/* fmi2GetInteger / fmi3GetInt32 of one variable on slot k. */
static Status get_integer(int k, Vr r, int *v) {
    const Api *a = &apis[library_of[k]];
    return fmi3_slot[k] ? a->v3.GetInt32(instances[k], &r, 1, v, 1)
                        : a->GetInteger(instances[k], &r, 1, v);
}

/* A marker system call for a tracer: write to no file (fails with EBADF). */
static void marker(const char *text) {
#ifndef _WIN32
    ssize_t ignored = write(-1, text, strlen(text));
    (void)ignored;
#else
    (void)text;
#endif
}

/* The square wave of `square` and `rt` on slot k: N steps of H with VR_U = LO, HI, ...
 * alternating every HALF steps; `every` also gets VR_Y (and VR_N unless none) after each
 * step, between the markers. The status of the first failing call, or of the last. */
static Status square_wave(int k, bool with_u, Vr u, double lo, double hi, long half, double h,
                          long steps, Vr y, bool every, bool with_n, Vr n_vr, double *y_out) {
    Status st = 0;
    int n = 0;
    long i;
    bool ramp = every && half < 1;
    if (half < 1) half = 1;
    if (every) marker("rt-begin");
    for (i = 0; i < steps && st <= 1; i++) {
        double value = ramp ? lo + (hi - lo) * (double)i / (double)(steps > 1 ? steps - 1 : 1)
                            : (i / half) % 2 ? hi : lo;
        if (with_u) st = set_reals(k, &u, 1, &value);
        if (st <= 1) st = do_step(k, (double)i * h, h);
        if (every && st <= 1) st = get_reals(k, &y, 1, y_out);
        if (every && with_n && st <= 1) st = get_integer(k, n_vr, &n);
    }
    if (every) marker("rt-end");
    if (st <= 1) st = get_reals(k, &y, 1, y_out);
    return st;
}

static void run(void) {
    const char *c = tokens[0];
    Component inst = instances[slot(1)];
    Api api = apis[library_of[slot(1)]];
    int v3 = fmi3_slot[slot(1)];
    double v[MAX_N], w[MAX_N];
    Vr r[MAX_N], q[MAX_N];
    size_t i, n;
    Status st;

    if (!strcmp(c, "inst")) {
        int lib = ntok > 2 ? atoi(tokens[2]) : 0;
        int me = ntok > 4 && !strcmp(tokens[4], "me");
        const char *uri = ntok > 6 && strcmp(tokens[6], "-") ? tokens[6] : NULL;
        library_of[slot(1)] = lib >= 0 && lib < LIBRARIES ? lib : 0;
        api = apis[library_of[slot(1)]];
        instances[slot(1)] = api.Instantiate(ntok > 3 ? tokens[3] : "", me ? 0 : 1,
                                             ntok > 5 ? tokens[5] : "", uri, &callbacks, 0, 0);
        fmi3_slot[slot(1)] = 0;
        printf("inst %d %s\n", instances[slot(1)] ? 0 : 3, instances[slot(1)] ? "ok" : "null");
    } else if (!strcmp(c, "inst3")) {
        int k = slot(1), lib = ntok > 2 ? atoi(tokens[2]) : 0;
        int me = ntok > 4 && !strcmp(tokens[4], "me");
        const char *token = ntok > 5 ? tokens[5] : "";
        const char *path = ntok > 6 && strcmp(tokens[6], "-") ? tokens[6] : NULL;
        library_of[k] = lib >= 0 && lib < LIBRARIES ? lib : 0;
        api = apis[library_of[k]];
        snprintf(names[k], sizeof names[k], "%s", ntok > 3 ? tokens[3] : "");
        instances[k] = NULL;
        if (api.v3.InstantiateCoSimulation)
            instances[k] = me ? api.v3.InstantiateModelExchange(names[k], token, path, false,
                                                                false, names[k], log_message)
                              : api.v3.InstantiateCoSimulation(names[k], token, path, false, false,
                                                               false, false, NULL, 0, names[k],
                                                               log_message, NULL);
        fmi3_slot[k] = 1;
        printf("inst3 %d %s\n", instances[k] ? 0 : 3,
               instances[k] ? "ok" : api.v3.InstantiateCoSimulation ? "null" : "absent");
    } else if (!strcmp(c, "setup")) {
        int stop = ntok > 3 && strcmp(tokens[3], "-");
        if (v3) {
            start_of[slot(1)] = real(2);
            stop_of[slot(1)] = real(3);
            stop_defined[slot(1)] = stop;
            printf("setup 0\n");
        } else {
            printf("setup %d\n", api.SetupExperiment(inst, 0, 0.0, real(2), stop, real(3)));
        }
    } else if (!strcmp(c, "enter")) {
        int k = slot(1);
        printf("enter %d\n", v3 ? api.v3.EnterInitializationMode(inst, false, 0.0, start_of[k],
                                                                   stop_defined[k], stop_of[k])
                                : api.EnterInitializationMode(inst));
    } else if (!strcmp(c, "exit")) {
        printf("exit %d\n", v3 ? api.v3.ExitInitializationMode(inst) : api.ExitInitializationMode(inst));
    } else if (!strcmp(c, "term")) {
        printf("term %d\n", v3 ? api.v3.Terminate(inst) : api.Terminate(inst));
    } else if (!strcmp(c, "reset")) {
        printf("reset %d\n", v3 ? api.v3.Reset(inst) : api.Reset(inst));
    } else if (!strcmp(c, "free")) {
        if (v3) api.v3.FreeInstance(inst); else api.FreeInstance(inst);
        instances[slot(1)] = NULL;
        printf("free 0\n");
    } else if (!strcmp(c, "setr")) {
        for (n = 0; 2 + 2 * (int)n + 1 < ntok && n < MAX_N; n++) {
            r[n] = vr(2 + 2 * (int)n);
            v[n] = real(3 + 2 * (int)n);
        }
        printf("setr %d\n", set_reals(slot(1), r, n, v));
    } else if (!strcmp(c, "getr")) {
        for (n = 0; 2 + (int)n < ntok && n < MAX_N; n++) r[n] = vr(2 + (int)n);
        memset(v, 0, sizeof v);
        st = get_reals(slot(1), r, n, v);
        print_reals("getr", st, v, n);
    } else if (!strcmp(c, "step")) {
        printf("step %d\n", do_step(slot(1), real(2), real(3)));
    } else if (!strcmp(c, "copy")) {
        r[0] = vr(2);
        q[0] = vr(4);
        st = get_reals(slot(1), r, 1, v);
        if (st <= 1) st = set_reals(slot(3), q, 1, v);
        printf("copy %d\n", st);
    } else if (!strcmp(c, "sget")) {
        printf("sget %d\n", v3 ? api.v3.GetFMUState(inst, &states[slot(2)])
                                : api.GetFMUstate(inst, &states[slot(2)]));
    } else if (!strcmp(c, "sset")) {
        printf("sset %d\n", v3 ? api.v3.SetFMUState(inst, states[slot(2)])
                                : api.SetFMUstate(inst, states[slot(2)]));
    } else if (!strcmp(c, "sfree")) {
        printf("sfree %d\n", v3 ? api.v3.FreeFMUState(inst, &states[slot(2)])
                                 : api.FreeFMUstate(inst, &states[slot(2)]));
    } else if (!strcmp(c, "ser")) {
        int b = slot(3);
        size_t size = 0;
        st = v3 ? api.v3.SerializedFMUStateSize(inst, states[slot(2)], &size)
                : api.SerializedFMUstateSize(inst, states[slot(2)], &size);
        if (st <= 1) {
            free(buffers[b]);
            buffers[b] = malloc(size ? size : 1);
            buffer_sizes[b] = size;
            st = v3 ? api.v3.SerializeFMUState(inst, states[slot(2)],
                                               (unsigned char *)buffers[b], size)
                    : api.SerializeFMUstate(inst, states[slot(2)], buffers[b], size);
        }
        printf("ser %d %zu\n", st, size);
    } else if (!strcmp(c, "flip")) {
        int b = slot(1);
        size_t k = count_or_zero(2);
        if (k < buffer_sizes[b]) buffers[b][k] ^= 0x10;
        printf("flip 0\n");
    } else if (!strcmp(c, "cut")) {
        int b = slot(1);
        size_t k = count_or_zero(2);
        buffer_sizes[b] = k < buffer_sizes[b] ? buffer_sizes[b] - k : 0;
        printf("cut 0\n");
    } else if (!strcmp(c, "deser")) {
        int b = slot(2);
        printf("deser %d\n",
               v3 ? api.v3.DeserializeFMUState(inst, (const unsigned char *)buffers[b],
                                               buffer_sizes[b], &states[slot(3)])
                  : api.DeSerializeFMUstate(inst, buffers[b], buffer_sizes[b], &states[slot(3)]));
    } else if (!strcmp(c, "dd")) {
        size_t nu = count(2), nz, k = 3;
        for (i = 0; i < nu; i++) r[i] = vr((int)k++);
        nz = count((int)k++);
        for (i = 0; i < nz; i++) q[i] = vr((int)k++);
        for (i = 0; i < nz; i++) w[i] = real((int)k++);
        memset(v, 0, sizeof v);
        st = v3 ? api.v3.GetDirectionalDerivative(inst, r, nu, q, nz, w, nz, v, nu)
                : api.GetDirectionalDerivative(inst, r, nu, q, nz, w, v);
        print_reals("dd", st, v, nu);
    } else if (!strcmp(c, "cont")) {
        Status (*f)(Component) = v3 ? api.v3.EnterContinuousTimeMode : api.EnterContinuousTimeMode;
        printf("cont %d\n", f ? f(inst) : 3);
    } else if (!strcmp(c, "event")) {
        int info[6] = {0}; /* newDiscreteStatesNeeded, terminateSimulation, ... */
        if (v3) {
            bool update = false, terminate = false, nominals = false, values = false, next = false;
            double t_next = 0.0;
            st = api.v3.UpdateDiscreteStates(inst, &update, &terminate, &nominals, &values,
                                             &next, &t_next);
            info[0] = update;
            info[1] = terminate;
        } else {
            st = api.EnterEventMode ? api.EnterEventMode(inst) : 3;
            if (st <= 1) st = api.NewDiscreteStates(inst, info);
        }
        printf("event %d %d %d\n", st, info[0], info[1]);
    } else if (!strcmp(c, "x") || !strcmp(c, "dx") || !strcmp(c, "nom")) {
        Status (*f)(Component, double *, size_t) =
            !strcmp(c, "x") ? (v3 ? api.v3.GetContinuousStates : api.GetContinuousStates)
            : !strcmp(c, "dx") ? (v3 ? api.v3.GetContinuousStateDerivatives : api.GetDerivatives)
            : (v3 ? api.v3.GetNominalsOfContinuousStates : api.GetNominalsOfContinuousStates);
        n = count(2);
        memset(v, 0, sizeof v);
        st = f ? f(inst, v, n) : 3;
        print_reals(c, st, v, n);
    } else if (!strcmp(c, "setx")) {
        n = count(2);
        for (i = 0; i < n; i++) v[i] = real(3 + (int)i);
        Status (*f)(Component, const double *, size_t) =
            v3 ? api.v3.SetContinuousStates : api.SetContinuousStates;
        printf("setx %d\n", f ? f(inst, v, n) : 3);
    } else if (!strcmp(c, "time")) {
        Status (*f)(Component, double) = v3 ? api.v3.SetTime : api.SetTime;
        printf("time %d\n", f ? f(inst, real(2)) : 3);
    } else if (!strcmp(c, "square") || !strcmp(c, "rt")) {
        bool every = !strcmp(c, "rt");
        bool with_n = every && ntok > 9 && strcmp(tokens[9], "-");
        bool with_u = ntok > 2 && strcmp(tokens[2], "-");
        v[0] = 0.0;
        st = square_wave(slot(1), with_u, vr(2), real(3), real(4), (long)count_or_zero(5), real(6),
                         (long)count_or_zero(7), vr(8), every, with_n, vr(9), v);
        print_reals(c, st, v, 1);
    } else if (!strcmp(c, "setb")) {
        int on = ntok > 3 ? atoi(tokens[3]) != 0 : 0;
        r[0] = vr(2);
        if (v3) {
            bool b = on;
            st = api.v3.SetBoolean(inst, r, 1, &b, 1);
        } else {
            st = api.SetBoolean(inst, r, 1, &on);
        }
        printf("setb %d\n", st);
    } else if (!strcmp(c, "clock")) {
        printf("clock 0 %.9f %.9f\n", now(), cpu());
    } else {
        printf("%s 3 unknown command\n", c);
    }
}

int main(int argc, char **argv) {
    char line[16384];
    if (argc < 2 || argc > LIBRARIES + 1) {
        fprintf(stderr, "usage: %s LIBRARY... < script\n", argv[0]);
        return 2;
    }
    for (int i = 1; i < argc; i++) {
        if (!load(argv[i])) return 1;
        apis[i - 1] = api;
    }
    while (fgets(line, sizeof line, stdin)) {
        char *t = strtok(line, " \t\r\n");
        ntok = 0;
        while (t && ntok < (int)COUNT(tokens)) {
            tokens[ntok++] = t;
            t = strtok(NULL, " \t\r\n");
        }
        if (ntok > 0 && tokens[0][0] != '#') run();
        fflush(stdout);
    }
    return 0;
}
