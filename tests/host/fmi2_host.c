/* A small FMI 2.0 Co-Simulation host, in plain C so that it cross-compiles for every
 * platform the FMUs ship for (gcc, MinGW-w64, aarch64 cross gcc) and runs the very library
 * an integrator would load: natively, under wine, under qemu-aarch64.
 *
 * Inputs and outputs are raw little-endian doubles, so a run on one platform can be
 * compared with a run on another bit for bit, with no text formatting in between.
 *
 *   fmi2_host LIBRARY GUID IN_VRS OUT_VRS H N INPUT OUTPUT [PARAM ...]
 *
 *   IN_VRS, OUT_VRS  comma-separated Real value references (inputs set before each step,
 *                    outputs read after each step)
 *   H, N             communication step [s] and number of steps; step i starts at t = i * H
 *   INPUT            N * len(IN_VRS) doubles: the inputs of each step, in order
 *   OUTPUT           written: N * len(OUT_VRS) doubles
 *   PARAM            r:VR=BITS (Real, BITS = the 16 hex digits of the IEEE 754 double),
 *                    i:VR=INT (Integer), b:VR=0|1 (Boolean), set before initialization
 *
 * Environment (for measuring what logging costs): FMI2_HOST_LOGGING_ON=1 instantiates with
 * loggingOn; FMI2_HOST_CATEGORY=name also switches that log category on by name. With
 * FMI2_HOST_TIMING=1 the processor time of the stepping loop is printed on stderr.
 * For benchmarks (scripts/bench-fmi.sh): FMI2_HOST_REPEAT=R runs the whole experiment
 * (instantiate to free) R times and prints the fastest loop, which resists a busy machine;
 * FMI2_HOST_PERIOD=P (1..N) makes INPUT hold P rows, step i taking row i % P, and OUTPUT the
 * last P steps' rows in the same places, so that millions of steps need no large files.
 *
 * Exit status 0 on success; 2 on bad arguments; 3 when the library cannot be loaded; 4
 * when an fmi2 call fails (the call is named on stderr, with the FMU's log messages).
 */

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE library_t;
static library_t open_library(const char *p) { return LoadLibraryA(p); }
static void *symbol(library_t l, const char *n) { return (void *)GetProcAddress(l, n); }
#else
#include <dlfcn.h>
typedef void *library_t;
static library_t open_library(const char *p) { return dlopen(p, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(library_t l, const char *n) { return dlsym(l, n); }
#endif

/* The FMI 2.0 types this host needs (fmi2TypesPlatform.h, fmi2FunctionTypes.h). */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char *fmi2String;
typedef int fmi2Status; /* fmi2OK = 0, fmi2Warning = 1, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending */

typedef struct {
    void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef fmi2Component (*Instantiate)(fmi2String, int, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef void (*FreeInstance)(fmi2Component);
typedef fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
typedef fmi2Status (*ComponentOnly)(fmi2Component);
typedef fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference *, size_t, fmi2Real *);
typedef fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Integer *);
typedef fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Boolean *);
typedef fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef fmi2Status (*SetDebugLogging)(fmi2Component, fmi2Boolean, size_t, const fmi2String *);

static int quiet_ok = 0; /* while timing: OK-status messages are counted, not printed */
static long delivered = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category, fmi2String message, ...) {
    (void)env;
    delivered++;
    if (quiet_ok && status == 0) return;
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%s] status %d %s: ", instance ? instance : "?", status, category ? category : "");
    vfprintf(stderr, message, args);
    fputc('\n', stderr);
    va_end(args);
}

static int parse_vrs(const char *text, fmi2ValueReference **out) {
    int n = 1;
    for (const char *c = text; *c; c++) n += (*c == ',');
    *out = calloc((size_t)n, sizeof **out);
    if (!*out) return -1;
    const char *c = text;
    for (int i = 0; i < n; i++) {
        char *end;
        unsigned long v = strtoul(c, &end, 10);
        if (end == c || (*end != ',' && *end != '\0')) return -1;
        (*out)[i] = (fmi2ValueReference)v;
        c = end + (*end == ',');
    }
    return n;
}

static void *need(library_t lib, const char *name) {
    void *f = symbol(lib, name);
    if (!f) {
        fprintf(stderr, "fmi2_host: the library does not export %s\n", name);
        exit(3);
    }
    return f;
}

#define CHECK(call, what)                                                        \
    do {                                                                         \
        fmi2Status s_ = (call);                                                  \
        if (s_ > 1) {                                                            \
            fprintf(stderr, "fmi2_host: %s returned status %d\n", (what), s_); \
            return 4;                                                            \
        }                                                                        \
    } while (0)

int main(int argc, char **argv) {
    if (argc < 9) {
        fprintf(stderr, "usage: fmi2_host LIBRARY GUID IN_VRS OUT_VRS H N INPUT OUTPUT [r:VR=BITS|i:VR=INT|b:VR=0|1 ...]\n");
        return 2;
    }
    fmi2ValueReference *in_vrs, *out_vrs;
    int n_in = parse_vrs(argv[3], &in_vrs), n_out = parse_vrs(argv[4], &out_vrs);
    double h = strtod(argv[5], NULL);
    long n = strtol(argv[6], NULL, 10);
    if (n_in < 1 || n_out < 1 || !(h > 0) || n < 1) {
        fprintf(stderr, "fmi2_host: bad IN_VRS, OUT_VRS, H or N\n");
        return 2;
    }
    const char *period_env = getenv("FMI2_HOST_PERIOD");
    const char *repeat_env = getenv("FMI2_HOST_REPEAT");
    long period = period_env ? strtol(period_env, NULL, 10) : n;
    long repeat = repeat_env ? strtol(repeat_env, NULL, 10) : 1;
    if (period < 1 || period > n || repeat < 1) {
        fprintf(stderr, "fmi2_host: bad FMI2_HOST_PERIOD (1..N) or FMI2_HOST_REPEAT (>= 1)\n");
        return 2;
    }
    FILE *fin = fopen(argv[7], "rb");
    if (!fin) {
        fprintf(stderr, "fmi2_host: cannot open %s\n", argv[7]);
        return 2;
    }
    double *inputs = malloc(sizeof(double) * (size_t)period * (size_t)n_in);
    double *outputs = malloc(sizeof(double) * (size_t)period * (size_t)n_out);
    if (!inputs || !outputs || fread(inputs, sizeof(double), (size_t)period * (size_t)n_in, fin) != (size_t)period * (size_t)n_in) {
        fprintf(stderr, "fmi2_host: %s does not hold %ld x %d doubles\n", argv[7], period, n_in);
        return 2;
    }
    fclose(fin);

    library_t lib = open_library(argv[1]);
    if (!lib) {
        fprintf(stderr, "fmi2_host: cannot load %s\n", argv[1]);
        return 3;
    }
    Instantiate instantiate = (Instantiate)need(lib, "fmi2Instantiate");
    FreeInstance free_instance = (FreeInstance)need(lib, "fmi2FreeInstance");
    SetupExperiment setup = (SetupExperiment)need(lib, "fmi2SetupExperiment");
    ComponentOnly enter_init = (ComponentOnly)need(lib, "fmi2EnterInitializationMode");
    ComponentOnly exit_init = (ComponentOnly)need(lib, "fmi2ExitInitializationMode");
    ComponentOnly terminate = (ComponentOnly)need(lib, "fmi2Terminate");
    SetReal set_real = (SetReal)need(lib, "fmi2SetReal");
    GetReal get_real = (GetReal)need(lib, "fmi2GetReal");
    SetInteger set_integer = (SetInteger)need(lib, "fmi2SetInteger");
    SetBoolean set_boolean = (SetBoolean)need(lib, "fmi2SetBoolean");
    DoStep do_step = (DoStep)need(lib, "fmi2DoStep");
    SetDebugLogging set_debug_logging = (SetDebugLogging)need(lib, "fmi2SetDebugLogging");
    const char *logging_env = getenv("FMI2_HOST_LOGGING_ON");
    const char *category = getenv("FMI2_HOST_CATEGORY");
    const char *timing_env = getenv("FMI2_HOST_TIMING");
    int logging_on = logging_env && atoi(logging_env) != 0;
    int timing = timing_env && atoi(timing_env) != 0;
    quiet_ok = timing;

    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    double best = -1.0;
    long best_delivered = 0;
    for (long rep = 0; rep < repeat; rep++) {
        delivered = 0;
        fmi2Component c = instantiate("host", 1 /* fmi2CoSimulation */, argv[2], NULL, &cb, 0, logging_on);
        if (!c) {
            fprintf(stderr, "fmi2_host: fmi2Instantiate returned NULL\n");
            return 4;
        }
        if (category) CHECK(set_debug_logging(c, 1, 1, &category), "fmi2SetDebugLogging");
        for (int a = 9; a < argc; a++) {
            char kind;
            unsigned int vr;
            char value[64];
            if (sscanf(argv[a], "%c:%u=%63s", &kind, &vr, value) != 3) {
                fprintf(stderr, "fmi2_host: bad parameter %s\n", argv[a]);
                return 2;
            }
            fmi2ValueReference ref = vr;
            if (kind == 'r') {
                uint64_t bits = strtoull(value, NULL, 16);
                double x;
                memcpy(&x, &bits, sizeof x);
                CHECK(set_real(c, &ref, 1, &x), argv[a]);
            } else if (kind == 'i') {
                fmi2Integer x = (fmi2Integer)strtol(value, NULL, 10);
                CHECK(set_integer(c, &ref, 1, &x), argv[a]);
            } else if (kind == 'b') {
                fmi2Boolean x = atoi(value) != 0;
                CHECK(set_boolean(c, &ref, 1, &x), argv[a]);
            } else {
                fprintf(stderr, "fmi2_host: bad parameter kind in %s\n", argv[a]);
                return 2;
            }
        }
        CHECK(setup(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
        CHECK(enter_init(c), "fmi2EnterInitializationMode");
        CHECK(exit_init(c), "fmi2ExitInitializationMode");
        clock_t t0 = clock(); /* processor time: the stepping is CPU-bound, and clock() exists everywhere */
        for (long i = 0, row = 0; i < n; i++, row = (row + 1 == period) ? 0 : row + 1) {
            CHECK(set_real(c, in_vrs, (size_t)n_in, inputs + row * n_in), "fmi2SetReal (inputs)");
            CHECK(do_step(c, (double)i * h, h, 1), "fmi2DoStep");
            CHECK(get_real(c, out_vrs, (size_t)n_out, outputs + row * n_out), "fmi2GetReal (outputs)");
        }
        clock_t t1 = clock();
        double s = (double)(t1 - t0) / CLOCKS_PER_SEC;
        if (best < 0 || s < best) {
            best = s;
            best_delivered = delivered;
        }
        CHECK(terminate(c), "fmi2Terminate");
        free_instance(c);
    }
    if (timing) {
        fprintf(stderr, "fmi2_host: %ld steps in %.6f s (%.1f ns per SetReal+DoStep+GetReal), %ld log messages", n, best, 1e9 * best / (double)n, best_delivered);
        if (repeat > 1) fprintf(stderr, " (fastest of %ld runs)", repeat);
        fputc('\n', stderr);
    }

    FILE *fout = fopen(argv[8], "wb");
    if (!fout || fwrite(outputs, sizeof(double), (size_t)period * (size_t)n_out, fout) != (size_t)period * (size_t)n_out) {
        fprintf(stderr, "fmi2_host: cannot write %s\n", argv[8]);
        return 2;
    }
    fclose(fout);
    return 0;
}
