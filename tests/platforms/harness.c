/* A small FMI 2.0 importer that runs a script of FMI calls, for running an FMU's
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
 *   clock                            a monotonic time and the thread's CPU time [s]
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#include <time.h>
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
    /* Model Exchange (NULL in a Co-Simulation-only FMU) */
    Status (*EnterEventMode)(Component);
    Status (*NewDiscreteStates)(Component, int *);
    Status (*EnterContinuousTimeMode)(Component);
    Status (*SetTime)(Component, double);
    Status (*SetContinuousStates)(Component, const double *, size_t);
    Status (*GetDerivatives)(Component, double *, size_t);
    Status (*GetContinuousStates)(Component, double *, size_t);
    Status (*GetNominalsOfContinuousStates)(Component, double *, size_t);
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

#define SLOTS 16
#define MAX_N 64
static Component instances[SLOTS];
static int library_of[SLOTS];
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
    GET(DoStep); GET(EnterEventMode); GET(NewDiscreteStates); GET(EnterContinuousTimeMode);
    GET(SetTime); GET(SetContinuousStates); GET(GetDerivatives); GET(GetContinuousStates);
    GET(GetNominalsOfContinuousStates);
#undef GET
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

static void run(void) {
    const char *c = tokens[0];
    Component inst = instances[slot(1)];
    Api api = apis[library_of[slot(1)]];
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
        printf("inst %d %s\n", instances[slot(1)] ? 0 : 3, instances[slot(1)] ? "ok" : "null");
    } else if (!strcmp(c, "setup")) {
        int stop = ntok > 3 && strcmp(tokens[3], "-");
        printf("setup %d\n", api.SetupExperiment(inst, 0, 0.0, real(2), stop, real(3)));
    } else if (!strcmp(c, "enter")) {
        printf("enter %d\n", api.EnterInitializationMode(inst));
    } else if (!strcmp(c, "exit")) {
        printf("exit %d\n", api.ExitInitializationMode(inst));
    } else if (!strcmp(c, "term")) {
        printf("term %d\n", api.Terminate(inst));
    } else if (!strcmp(c, "reset")) {
        printf("reset %d\n", api.Reset(inst));
    } else if (!strcmp(c, "free")) {
        api.FreeInstance(inst);
        instances[slot(1)] = NULL;
        printf("free 0\n");
    } else if (!strcmp(c, "setr")) {
        for (n = 0; 2 + 2 * (int)n + 1 < ntok && n < MAX_N; n++) {
            r[n] = vr(2 + 2 * (int)n);
            v[n] = real(3 + 2 * (int)n);
        }
        printf("setr %d\n", api.SetReal(inst, r, n, v));
    } else if (!strcmp(c, "getr")) {
        for (n = 0; 2 + (int)n < ntok && n < MAX_N; n++) r[n] = vr(2 + (int)n);
        memset(v, 0, sizeof v);
        st = api.GetReal(inst, r, n, v);
        print_reals("getr", st, v, n);
    } else if (!strcmp(c, "step")) {
        printf("step %d\n", api.DoStep(inst, real(2), real(3), 1));
    } else if (!strcmp(c, "copy")) {
        r[0] = vr(2);
        q[0] = vr(4);
        st = api.GetReal(inst, r, 1, v);
        if (st <= 1) st = apis[library_of[slot(3)]].SetReal(instances[slot(3)], q, 1, v);
        printf("copy %d\n", st);
    } else if (!strcmp(c, "sget")) {
        printf("sget %d\n", api.GetFMUstate(inst, &states[slot(2)]));
    } else if (!strcmp(c, "sset")) {
        printf("sset %d\n", api.SetFMUstate(inst, states[slot(2)]));
    } else if (!strcmp(c, "sfree")) {
        printf("sfree %d\n", api.FreeFMUstate(inst, &states[slot(2)]));
    } else if (!strcmp(c, "ser")) {
        int b = slot(3);
        size_t size = 0;
        st = api.SerializedFMUstateSize(inst, states[slot(2)], &size);
        if (st <= 1) {
            free(buffers[b]);
            buffers[b] = malloc(size ? size : 1);
            buffer_sizes[b] = size;
            st = api.SerializeFMUstate(inst, states[slot(2)], buffers[b], size);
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
               api.DeSerializeFMUstate(inst, buffers[b], buffer_sizes[b], &states[slot(3)]));
    } else if (!strcmp(c, "dd")) {
        size_t nu = count(2), nz, k = 3;
        for (i = 0; i < nu; i++) r[i] = vr((int)k++);
        nz = count((int)k++);
        for (i = 0; i < nz; i++) q[i] = vr((int)k++);
        for (i = 0; i < nz; i++) w[i] = real((int)k++);
        memset(v, 0, sizeof v);
        st = api.GetDirectionalDerivative(inst, r, nu, q, nz, w, v);
        print_reals("dd", st, v, nu);
    } else if (!strcmp(c, "cont")) {
        printf("cont %d\n", api.EnterContinuousTimeMode ? api.EnterContinuousTimeMode(inst) : 3);
    } else if (!strcmp(c, "event")) {
        int info[6] = {0};
        st = api.EnterEventMode ? api.EnterEventMode(inst) : 3;
        if (st <= 1) st = api.NewDiscreteStates(inst, info);
        printf("event %d %d %d\n", st, info[0], info[1]);
    } else if (!strcmp(c, "x") || !strcmp(c, "dx") || !strcmp(c, "nom")) {
        Status (*f)(Component, double *, size_t) =
            !strcmp(c, "x") ? api.GetContinuousStates
            : !strcmp(c, "dx") ? api.GetDerivatives : api.GetNominalsOfContinuousStates;
        n = count(2);
        memset(v, 0, sizeof v);
        st = f ? f(inst, v, n) : 3;
        print_reals(c, st, v, n);
    } else if (!strcmp(c, "setx")) {
        n = count(2);
        for (i = 0; i < n; i++) v[i] = real(3 + (int)i);
        printf("setx %d\n", api.SetContinuousStates ? api.SetContinuousStates(inst, v, n) : 3);
    } else if (!strcmp(c, "time")) {
        printf("time %d\n", api.SetTime ? api.SetTime(inst, real(2)) : 3);
    } else if (!strcmp(c, "square")) {
        Vr u = vr(2), y = vr(8);
        double lo = real(3), hi = real(4), h = real(6);
        long half = (long)count_or_zero(5), steps = (long)count_or_zero(7), k;
        if (half < 1) half = 1;
        st = 0;
        for (k = 0; k < steps && st <= 1; k++) {
            double value = (k / half) % 2 ? hi : lo;
            st = api.SetReal(inst, &u, 1, &value);
            if (st <= 1) st = api.DoStep(inst, (double)k * h, h, 1);
        }
        v[0] = 0.0;
        if (st <= 1) st = api.GetReal(inst, &y, 1, v);
        print_reals("square", st, v, 1);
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
