/* Runs a co-simulation of HeliPlant (and HeliController) through the FMI 2.0 functions of their
 * shared libraries, for the binaries of platforms the tests can only emulate: win64 under Wine
 * (built with mingw-w64's gcc) and aarch64-linux under qemu-user (built with zig's cc), by
 * tests/test_platforms.py.
 *
 *   loader task3 PLANT.so PLANT_GUID VR_U_R VR_U_S VR_PHI_H VR_PHI_V
 *     Task 3: U_R = 7.033092849141929 V, U_S = 10 V, 8 V from 4 s; prints "t phi_H phi_V"
 *     every 10 ms over 10 s at 1 ms.
 *   loader task9_2 PLANT.so PLANT_GUID CTRL.so CTRL_GUID \
 *       P_U_R P_U_S P_Y_H P_Y_V P_PHI_H P_PHI_V P_PHISTART_H C_Y_H C_Y_V C_U_R C_U_S PHISTART
 *     Task 9.2: the closed loop from phi_H(0) = PHISTART, exchanged as the harness does (the
 *     plant's sensor voltages to the controller, its voltages back, then both step); prints
 *     "t phi_H phi_V U_R U_S" every 10 ms over 10 s at 1 ms. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *Component;
typedef void (*Logger)(void *, const char *, int, const char *, const char *, ...);
typedef struct {
    Logger logger;
    void *allocate, *free_memory, *step_finished, *environment;
} Callbacks;

typedef struct {
    Component (*instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
    int (*setup)(Component, int, double, double, int, double);
    int (*enter)(Component);
    int (*leave)(Component);
    int (*set_real)(Component, const unsigned *, size_t, const double *);
    int (*get_real)(Component, const unsigned *, size_t, double *);
    int (*do_step)(Component, double, double, int);
    void (*free_instance)(Component);
} Fmu;

static void logger(void *env, const char *name, int status, const char *category, const char *message, ...) {
    (void)env; (void)status;
    fprintf(stderr, "[%s] %s: %s\n", name, category, message);
}

#ifdef _WIN32
#include <windows.h>
typedef HMODULE Library;
static Library open_library(const char *path) { return LoadLibraryA(path); }
static void *symbol(Library lib, const char *name) { return (void *)GetProcAddress(lib, name); }
static const char *why(void) { static char text[32]; snprintf(text, sizeof text, "error %lu", GetLastError()); return text; }
#else
#include <dlfcn.h>
typedef void *Library;
static Library open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(Library lib, const char *name) { return dlsym(lib, name); }
static const char *why(void) { return dlerror(); }
#endif

static void *need(Library lib, const char *name) {
    void *f = symbol(lib, name);
    if (!f) { fprintf(stderr, "missing %s\n", name); exit(2); }
    return f;
}

static Fmu load(const char *path) {
    Library lib = open_library(path);
    if (!lib) { fprintf(stderr, "cannot load %s: %s\n", path, why()); exit(2); }
    Fmu f = {need(lib, "fmi2Instantiate"), need(lib, "fmi2SetupExperiment"),
             need(lib, "fmi2EnterInitializationMode"), need(lib, "fmi2ExitInitializationMode"),
             need(lib, "fmi2SetReal"), need(lib, "fmi2GetReal"), need(lib, "fmi2DoStep"),
             need(lib, "fmi2FreeInstance")};
    return f;
}

static Callbacks cb = {logger, NULL, NULL, NULL, NULL};

static int task3(char **a) {
    Fmu p = load(a[0]);
    Component c = p.instantiate("plant", 1 /* fmi2CoSimulation */, a[1], "", &cb, 0, 0);
    if (!c) { fprintf(stderr, "fmi2Instantiate returned NULL\n"); return 1; }
    const unsigned inputs[2] = {atoi(a[2]), atoi(a[3])}, angles[2] = {atoi(a[4]), atoi(a[5])};
    double u[2] = {7.033092849141929, 10.0}, y[2];
    if (p.setup(c, 0, 0.0, 0.0, 1, 10.0) || p.enter(c) || p.set_real(c, inputs, 2, u) || p.leave(c)) return 1;
    for (int k = 0; k <= 10000; k++) {
        double t = k * 1e-3;
        u[1] = t >= 4.0 ? 8.0 : 10.0;
        if (p.set_real(c, inputs, 2, u) || p.get_real(c, angles, 2, y)) return 1;
        if (k % 10 == 0) printf("%.17g %.17g %.17g\n", t, y[0], y[1]);
        if (k < 10000 && p.do_step(c, t, 1e-3, 1)) return 1;
    }
    p.free_instance(c);
    return 0;
}

static int task9_2(char **a) {
    Fmu p = load(a[0]), q = load(a[2]);
    Component plant = p.instantiate("plant", 1, a[1], "", &cb, 0, 0);
    Component ctrl = q.instantiate("controller", 1, a[3], "", &cb, 0, 0);
    if (!plant || !ctrl) { fprintf(stderr, "fmi2Instantiate returned NULL\n"); return 1; }
    unsigned v[11];
    for (int i = 0; i < 11; i++) v[i] = atoi(a[4 + i]);
    const unsigned p_u[2] = {v[0], v[1]}, p_y[2] = {v[2], v[3]}, p_phi[2] = {v[4], v[5]},
                   p_start = v[6], c_y[2] = {v[7], v[8]}, c_u[2] = {v[9], v[10]};
    double start = atof(a[15]), y[2], u[2], phi[2];
    if (p.setup(plant, 0, 0.0, 0.0, 1, 10.0) || q.setup(ctrl, 0, 0.0, 0.0, 1, 10.0)) return 1;
    if (p.set_real(plant, &p_start, 1, &start)) return 1;
    /* As the harness: the exchange once in initialization mode, then at every point. */
#define EXCHANGE() (p.get_real(plant, p_y, 2, y) || q.set_real(ctrl, c_y, 2, y) || \
                    q.get_real(ctrl, c_u, 2, u) || p.set_real(plant, p_u, 2, u))
    if (p.enter(plant) || q.enter(ctrl) || EXCHANGE() || p.leave(plant) || q.leave(ctrl)) return 1;
    for (int k = 0; k <= 10000; k++) {
        double t = k * 1e-3;
        if (EXCHANGE() || p.get_real(plant, p_phi, 2, phi)) return 1;
        if (k % 10 == 0) printf("%.17g %.17g %.17g %.17g %.17g\n", t, phi[0], phi[1], u[0], u[1]);
        if (k < 10000 && (p.do_step(plant, t, 1e-3, 1) || q.do_step(ctrl, t, 1e-3, 1))) return 1;
    }
    p.free_instance(plant);
    q.free_instance(ctrl);
    return 0;
}

int main(int argc, char **argv) {
    if (argc == 8 && !strcmp(argv[1], "task3")) return task3(argv + 2);
    if (argc == 18 && !strcmp(argv[1], "task9_2")) return task9_2(argv + 2);
    fprintf(stderr, "usage: see loader.c\n");
    return 2;
}
