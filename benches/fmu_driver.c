/* The FMU's cost without Python: loads binaries/linux64/TankSlosh.so with dlopen (the master
 * loading and types shared with the other C masters are in scripts/fmi2_host.h), runs the paper's
 * lateral scene (default tank and liquid: 12 m cylinder, half full; tank.y = A sin(2 pi f t),
 * A = 0.1 m, f = 0.5 Hz, pose inputs only, the initial velocity tank.vy = 2 pi f A given in
 * initialization mode as scripts/scenes.py does; 4 s at 10 ms communication steps) and prints
 * one JSON line: the time from fmi2Instantiate to the end of fmi2ExitInitializationMode and
 * the mean fmi2DoStep time, each the minimum over the repeated runs, the last lateral
 * force as a check, and the process's peak resident memory.
 * Usage: fmu_driver TankSlosh.so GUID [runs [stop_time [step [nx ny nz]]]]
 * With FMU_DRIVER_TRACE set, the first run also prints "t force.y" after every step (to compare
 * runs, e.g. the kernel paths of TANKSLOSH_KERNEL; the trace's own cost is in its step times).
 * Built by scripts/build_driver.sh. Exit status 0 when every call succeeded. */
#include <math.h>
#include <string.h>
#include <time.h>

#include "fmi2_host.h" /* scripts/: shared with valgrind_driver.c and scene_master.c */

/* The functions this master calls, by their FMI names. */
typedef fmi2Component (*fmi2InstantiateTYPE)(const char *, int, const char *, const char *,
                                             const fmi2CallbackFunctions *, int, int);
typedef void (*fmi2FreeInstanceTYPE)(fmi2Component);
typedef fmi2Status (*fmi2SetupExperimentTYPE)(fmi2Component, int, double, double, int, double);
typedef fmi2Status (*fmi2ComponentTYPE)(fmi2Component);
typedef fmi2Status (*fmi2SetRealTYPE)(fmi2Component, const fmi2ValueReference *, size_t, const double *);
typedef fmi2Status (*fmi2GetRealTYPE)(fmi2Component, const fmi2ValueReference *, size_t, double *);
typedef fmi2Status (*fmi2SetIntegerTYPE)(fmi2Component, const fmi2ValueReference *, size_t, const int *);
typedef fmi2Status (*fmi2DoStepTYPE)(fmi2Component, double, double, int);

/* This process's peak resident memory [kB] (VmHWM of /proc/self/status: it starts afresh at
 * exec, unlike getrusage's ru_maxrss, which keeps the forking parent's); -1 where unknown. */
static long peak_rss_kb(void) {
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long kb = -1;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "VmHWM: %ld kB", &kb) == 1) break;
    if (f) fclose(f);
    return kb;
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

#define CHECK(call) do { fmi2Status s_ = (call); if (s_ != 0) { \
    fprintf(stderr, "%s returned %d\n", #call, s_); exit(1); } } while (0)

int main(int argc, char **argv) {
    if (argc < 3) { fprintf(stderr, "usage: %s TankSlosh.so GUID [runs [stop_time [step [nx ny nz]]]]\n", argv[0]); return 2; }
    const char *guid = argv[2];
    int runs = argc > 3 ? atoi(argv[3]) : 3;
    double stop = argc > 4 ? atof(argv[4]) : 4.0;
    double h = argc > 5 ? atof(argv[5]) : 0.01;
    int mesh_set = argc > 8;
    int mesh[3] = {0, 0, 0};
    for (int k = 0; mesh_set && k < 3; k++) mesh[k] = atoi(argv[6 + k]);
    host_load(argv[1]);
    fmi2InstantiateTYPE instantiate = (fmi2InstantiateTYPE)host_sym("fmi2Instantiate");
    fmi2FreeInstanceTYPE free_instance = (fmi2FreeInstanceTYPE)host_sym("fmi2FreeInstance");
    fmi2SetupExperimentTYPE setup = (fmi2SetupExperimentTYPE)host_sym("fmi2SetupExperiment");
    fmi2ComponentTYPE enter = (fmi2ComponentTYPE)host_sym("fmi2EnterInitializationMode");
    fmi2ComponentTYPE exit_init = (fmi2ComponentTYPE)host_sym("fmi2ExitInitializationMode");
    fmi2ComponentTYPE terminate = (fmi2ComponentTYPE)host_sym("fmi2Terminate");
    fmi2SetRealTYPE set_real = (fmi2SetRealTYPE)host_sym("fmi2SetReal");
    fmi2GetRealTYPE get_real = (fmi2GetRealTYPE)host_sym("fmi2GetReal");
    fmi2SetIntegerTYPE set_integer = (fmi2SetIntegerTYPE)host_sym("fmi2SetInteger");
    fmi2DoStepTYPE do_step = (fmi2DoStepTYPE)host_sym("fmi2DoStep");

    fmi2CallbackFunctions callbacks = {host_logger, NULL, NULL, NULL, NULL};
    const fmi2ValueReference y = 2, vy = 8, fy = 1002, mesh_refs[3] = {202, 203, 204};
    const double amplitude = 0.1, frequency = 0.5, pi = 3.14159265358979323846;
    const double w = 2.0 * pi * frequency;
    int steps = (int)floor(stop / h + 0.5);
    int trace = getenv("FMU_DRIVER_TRACE") != NULL;
    double best_init = INFINITY, best_step = INFINITY, force = NAN;
    for (int run = 0; run < runs; run++) {
        double t0 = now();
        fmi2Component c = instantiate("fmu_driver", 1, guid, NULL, &callbacks, 0, 0);
        if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 1; }
        if (mesh_set) CHECK(set_integer(c, mesh_refs, 3, mesh));
        CHECK(setup(c, 0, 0.0, 0.0, 1, stop));
        CHECK(enter(c));
        double y0 = 0.0, vy0 = w * amplitude;
        CHECK(set_real(c, &y, 1, &y0));
        CHECK(set_real(c, &vy, 1, &vy0));
        CHECK(exit_init(c));
        double t1 = now();
        for (int k = 0; k < steps; k++) {
            double t = k * h, pose = amplitude * sin(w * t);
            CHECK(set_real(c, &y, 1, &pose));
            CHECK(do_step(c, t, h, 1));
            if (trace && run == 0) {
                CHECK(get_real(c, &fy, 1, &force));
                printf("%.17g %.17g\n", t + h, force);
            }
        }
        double t2 = now();
        CHECK(get_real(c, &fy, 1, &force));
        CHECK(terminate(c));
        free_instance(c);
        if (t1 - t0 < best_init) best_init = t1 - t0;
        if ((t2 - t1) / steps < best_step) best_step = (t2 - t1) / steps;
    }
    host_unload();
    printf("{\"scene\": \"lateral\", \"stop_time\": %g, \"step\": %g, \"runs\": %d, "
           "\"init_s\": %.6e, \"do_step_s\": %.6e, \"rtf\": %.4f, \"force_y\": %.9g, \"log_messages\": %d, "
           "\"peak_rss_kb\": %ld}\n",
           stop, h, runs, best_init, best_step, best_step / h, force, host_log_count, peak_rss_kb());
    return 0;
}
