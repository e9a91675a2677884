/* Runs Task 3 (open loop, 10 s at 1 ms: U_R = 7.033092849141929 V, U_S = 10 V, 8 V from 4 s) on
 * HeliPlant's win64 DLL through its FMI 2.0 functions, and prints "t phi_H phi_V" every 10 ms.
 * Built with mingw-w64 and run under Wine by tests/test_platforms.py:
 *   loader.exe HeliPlant.dll GUID > angles.txt */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <windows.h>

typedef void *Component;
typedef void (*Logger)(void *, const char *, int, const char *, const char *, ...);
typedef struct {
    Logger logger;
    void *allocate, *free_memory, *step_finished, *environment;
} Callbacks;

static void logger(void *env, const char *name, int status, const char *category, const char *message, ...) {
    (void)env; (void)status;
    fprintf(stderr, "[%s] %s: %s\n", name, category, message);
}

static FARPROC need(HMODULE dll, const char *name) {
    FARPROC f = GetProcAddress(dll, name);
    if (!f) { fprintf(stderr, "missing %s\n", name); exit(2); }
    return f;
}

int main(int argc, char **argv) {
    if (argc < 3) { fprintf(stderr, "usage: loader DLL GUID\n"); return 2; }
    HMODULE dll = LoadLibraryA(argv[1]);
    if (!dll) { fprintf(stderr, "LoadLibrary %s failed: %lu\n", argv[1], GetLastError()); return 2; }
    Component (*instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int) =
        (void *)need(dll, "fmi2Instantiate");
    int (*setup)(Component, int, double, double, int, double) = (void *)need(dll, "fmi2SetupExperiment");
    int (*enter)(Component) = (void *)need(dll, "fmi2EnterInitializationMode");
    int (*leave)(Component) = (void *)need(dll, "fmi2ExitInitializationMode");
    int (*set_real)(Component, const unsigned *, size_t, const double *) = (void *)need(dll, "fmi2SetReal");
    int (*get_real)(Component, const unsigned *, size_t, double *) = (void *)need(dll, "fmi2GetReal");
    int (*do_step)(Component, double, double, int) = (void *)need(dll, "fmi2DoStep");
    void (*free_instance)(Component) = (void *)need(dll, "fmi2FreeInstance");
    Callbacks cb = {logger, NULL, NULL, NULL, NULL};
    Component c = instantiate("plant", 1 /* fmi2CoSimulation */, argv[2], "", &cb, 0, 0);
    if (!c) { fprintf(stderr, "fmi2Instantiate returned NULL\n"); return 1; }
    const unsigned inputs[2] = {50, 51}, angles[2] = {60, 61};
    double u[2] = {7.033092849141929, 10.0}, y[2];
    if (setup(c, 0, 0.0, 0.0, 1, 10.0) || enter(c) || set_real(c, inputs, 2, u) || leave(c)) return 1;
    for (int k = 0; k <= 10000; k++) {
        double t = k * 1e-3;
        u[1] = t >= 4.0 ? 8.0 : 10.0;
        if (set_real(c, inputs, 2, u) || get_real(c, angles, 2, y)) return 1;
        if (k % 10 == 0) printf("%.17g %.17g %.17g\n", t, y[0], y[1]);
        if (k < 10000 && do_step(c, t, 1e-3, 1)) return 1;
    }
    free_instance(c);
    return 0;
}
