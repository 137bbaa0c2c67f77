/* The floor of the FMI layer benchmark (scripts/bench-fmi.sh): a do-nothing FMI 2.0 FMU in
 * plain C, exporting the functions tests/host/fmi2_host.c calls. Set and Get copy values,
 * DoStep advances a time; no checks at all. What the host measures on it is the cost of
 * the calls themselves (indirect call, arguments, the copy loops). */

#include <stddef.h>
#include <stdlib.h>

typedef struct {
    double inputs[64];
    double time;
} Instance;

void *fmi2Instantiate(const char *name, int type, const char *guid, const char *resources, const void *functions, int visible, int logging) {
    (void)name; (void)type; (void)guid; (void)resources; (void)functions; (void)visible; (void)logging;
    return calloc(1, sizeof(Instance));
}
void fmi2FreeInstance(void *c) { free(c); }
int fmi2SetupExperiment(void *c, int td, double tol, double start, int sd, double stop) {
    (void)c; (void)td; (void)tol; (void)start; (void)sd; (void)stop;
    return 0;
}
int fmi2EnterInitializationMode(void *c) { (void)c; return 0; }
int fmi2ExitInitializationMode(void *c) { (void)c; return 0; }
int fmi2Terminate(void *c) { (void)c; return 0; }
int fmi2SetDebugLogging(void *c, int on, size_t n, const char *const *cats) {
    (void)c; (void)on; (void)n; (void)cats;
    return 0;
}
int fmi2SetReal(void *c, const unsigned *vr, size_t n, const double *v) {
    Instance *i = c;
    for (size_t k = 0; k < n; k++) i->inputs[vr[k] & 63] = v[k];
    return 0;
}
int fmi2GetReal(void *c, const unsigned *vr, size_t n, double *v) {
    Instance *i = c;
    for (size_t k = 0; k < n; k++) v[k] = i->inputs[vr[k] & 63];
    return 0;
}
int fmi2SetInteger(void *c, const unsigned *vr, size_t n, const int *v) { (void)c; (void)vr; (void)n; (void)v; return 0; }
int fmi2SetBoolean(void *c, const unsigned *vr, size_t n, const int *v) { (void)c; (void)vr; (void)n; (void)v; return 0; }
int fmi2DoStep(void *c, double t, double h, int no_prior) {
    (void)no_prior;
    ((Instance *)c)->time = t + h;
    return 0;
}
