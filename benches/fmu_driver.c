/* The FMU's cost without Python: loads binaries/linux64/TankSlosh.so with dlopen (the master
 * loading and types shared with the other C masters are in scripts/fmi2_host.h), runs a scene
 * and prints one JSON line: the time from fmi2Instantiate to the end of
 * fmi2ExitInitializationMode and the mean fmi2DoStep time (with the fmi2SetReal of the step's
 * inputs), each the minimum over the repeated runs, the last lateral force as a check, the
 * FMU's counters solver.steps and solver.newtonIterations at the end, and the process's peak
 * resident memory.
 *
 * The scene is either the paper's lateral scene (default tank and liquid: 12 m cylinder, half
 * full; tank.y = A sin(2 pi f t), A = 0.1 m, f = 0.5 Hz, pose inputs only, the initial velocity
 * tank.vy = 2 pi f A given in initialization mode as scripts/scenes.py does; 4 s at 10 ms
 * communication steps), or an input table (--table FILE, written by tankslosh.perf.write_table):
 *
 *   # comment lines
 *   param NAME VR TYPE VALUE       start values, TYPE r (Real), i (Integer) or b (Boolean)
 *   inputs NAME=VR NAME=VR ...     the input columns
 *   t v_1 v_2 ...                  one row per communication point, from the start time to
 *                                  the stop time
 *
 * run as fmpy.simulate_fmu runs a table sampled at its communication points: the start values
 * set after fmi2Instantiate, the first row's inputs in initialization mode, and before the step
 * from row k's time to row k + 1's the inputs of row k (stopTime = the last row's time).
 *
 * Usage: fmu_driver TankSlosh.so GUID [runs [stop_time [step [nx ny nz]]]]
 *        fmu_driver TankSlosh.so GUID --table FILE [runs]
 * With FMU_DRIVER_TRACE set, the first run also prints "t force.y" after every step (to compare
 * runs, e.g. the kernel paths of TANKSLOSH_KERNEL; the trace's own cost is in its step times).
 * The JSON line's init_s is the first run's instantiate → exitInitializationMode (the static
 * solve of the rest state included), init_kept_s the fastest of the later runs, which take the
 * rest state the library kept for the configuration (src/rest_state.rs); do_step_s the fastest
 * run's mean fmi2DoStep.
 * Built by scripts/build_driver.sh. Exit status 0 when every call returned fmi2OK or
 * fmi2Warning (the warnings are counted in the JSON line). */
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
typedef fmi2Status (*fmi2GetIntegerTYPE)(fmi2Component, const fmi2ValueReference *, size_t, int *);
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

static int warnings = 0;
#define CHECK(call) do { fmi2Status s_ = (call); if (s_ == fmi2Warning) warnings++; \
    else if (s_ != fmi2OK) { fprintf(stderr, "%s returned %d\n", #call, s_); exit(1); } } while (0)

#define MAX_COLUMNS 64
#define MAX_PARAMS 64

/* A scene: start values, input columns and one row of inputs per communication point. */
typedef struct {
    int n_params;
    fmi2ValueReference param_vr[MAX_PARAMS];
    char param_type[MAX_PARAMS];
    double param_value[MAX_PARAMS];
    int n_inputs;
    fmi2ValueReference input_vr[MAX_COLUMNS];
    int n_rows;
    double *time;   /* n_rows */
    double *values; /* n_rows x n_inputs */
} Scene;

static void *grow(void *p, size_t bytes) {
    void *q = realloc(p, bytes);
    if (!q) { fprintf(stderr, "out of memory\n"); exit(2); }
    return q;
}

/* Reads a table file (format above); exits with status 2 on a malformed file. */
static void read_table(const char *path, Scene *s) {
    FILE *f = fopen(path, "r");
    if (!f) { fprintf(stderr, "cannot open %s\n", path); exit(2); }
    char line[8192];
    int capacity = 0, lineno = 0;
    memset(s, 0, sizeof *s);
    while (fgets(line, sizeof line, f)) {
        lineno++;
        char *p = line;
        while (*p == ' ' || *p == '\t') p++;
        if (*p == '#' || *p == '\n' || *p == '\0') continue;
        if (strncmp(p, "param ", 6) == 0) {
            char name[256], type;
            unsigned vr;
            double value;
            if (s->n_params == MAX_PARAMS || sscanf(p + 6, "%255s %u %c %lf", name, &vr, &type, &value) != 4
                || strchr("rib", type) == NULL) {
                fprintf(stderr, "%s:%d: bad param line\n", path, lineno);
                exit(2);
            }
            s->param_vr[s->n_params] = vr;
            s->param_type[s->n_params] = type;
            s->param_value[s->n_params++] = value;
        } else if (strncmp(p, "inputs ", 7) == 0) {
            for (char *tok = strtok(p + 7, " \t\n"); tok; tok = strtok(NULL, " \t\n")) {
                char *eq = strchr(tok, '=');
                if (!eq || s->n_inputs == MAX_COLUMNS) {
                    fprintf(stderr, "%s:%d: bad inputs line\n", path, lineno);
                    exit(2);
                }
                s->input_vr[s->n_inputs++] = (fmi2ValueReference)strtoul(eq + 1, NULL, 10);
            }
        } else {
            if (s->n_rows == capacity) {
                capacity = capacity ? 2 * capacity : 1024;
                s->time = grow(s->time, capacity * sizeof(double));
                s->values = grow(s->values, (size_t)capacity * MAX_COLUMNS * sizeof(double));
            }
            char *end;
            s->time[s->n_rows] = strtod(p, &end);
            for (int j = 0; j < s->n_inputs; j++) {
                char *q = end;
                s->values[(size_t)s->n_rows * s->n_inputs + j] = strtod(q, &end);
                if (end == q) { fprintf(stderr, "%s:%d: short row\n", path, lineno); exit(2); }
            }
            s->n_rows++;
        }
    }
    fclose(f);
    if (s->n_rows < 2 || s->n_inputs == 0) {
        fprintf(stderr, "%s: needs an inputs line and at least two rows\n", path);
        exit(2);
    }
}

/* The paper's lateral scene as a table: pose input tank.y (vr 2) at every communication point,
 * and its velocity tank.vy (vr 8) in initialization mode only (as scripts/scenes.py gives it). */
static void lateral_scene(Scene *s, double stop, double h, const int *mesh) {
    const double amplitude = 0.1, frequency = 0.5, pi = 3.14159265358979323846;
    const double w = 2.0 * pi * frequency;
    int steps = (int)floor(stop / h + 0.5);
    memset(s, 0, sizeof *s);
    for (int k = 0; mesh && k < 3; k++) {
        s->param_vr[k] = 202 + k; /* mesh.nx, mesh.ny, mesh.nz */
        s->param_type[k] = 'i';
        s->param_value[k] = mesh[k];
        s->n_params++;
    }
    s->n_inputs = 1;
    s->input_vr[0] = 2;
    s->n_rows = steps + 1;
    s->time = grow(NULL, s->n_rows * sizeof(double));
    s->values = grow(NULL, s->n_rows * sizeof(double));
    for (int k = 0; k <= steps; k++) {
        s->time[k] = k * h;
        s->values[k] = amplitude * sin(w * k * h);
    }
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s TankSlosh.so GUID [runs [stop_time [step [nx ny nz]]]]\n"
                        "       %s TankSlosh.so GUID --table FILE [runs]\n", argv[0], argv[0]);
        return 2;
    }
    const char *guid = argv[2];
    Scene scene;
    const char *scene_name = "lateral";
    int runs, table = argc > 4 && strcmp(argv[3], "--table") == 0;
    if (table) {
        read_table(argv[4], &scene);
        scene_name = argv[4];
        runs = argc > 5 ? atoi(argv[5]) : 3;
    } else {
        runs = argc > 3 ? atoi(argv[3]) : 3;
        double stop = argc > 4 ? atof(argv[4]) : 4.0;
        double h = argc > 5 ? atof(argv[5]) : 0.01;
        int mesh[3] = {0, 0, 0};
        for (int k = 0; argc > 8 && k < 3; k++) mesh[k] = atoi(argv[6 + k]);
        lateral_scene(&scene, stop, h, argc > 8 ? mesh : NULL);
    }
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
    fmi2SetIntegerTYPE set_boolean = (fmi2SetIntegerTYPE)host_sym("fmi2SetBoolean");
    fmi2GetIntegerTYPE get_integer = (fmi2GetIntegerTYPE)host_sym("fmi2GetInteger");
    fmi2DoStepTYPE do_step = (fmi2DoStepTYPE)host_sym("fmi2DoStep");

    fmi2CallbackFunctions callbacks = {host_logger, NULL, NULL, NULL, NULL};
    const fmi2ValueReference vy = 8, fy = 1002, counters[2] = {2001, 2002};
    const double pi = 3.14159265358979323846, vy0 = 2.0 * pi * 0.5 * 0.1;
    int steps = scene.n_rows - 1, n = scene.n_inputs, counts[2] = {0, 0};
    double start = scene.time[0], stop = scene.time[steps];
    int trace = getenv("FMU_DRIVER_TRACE") != NULL;
    /* the first run's initialization solves for the rest state; later runs of the same
     * configuration take the state the library kept (src/rest_state.rs) */
    double first_init = NAN, best_kept_init = INFINITY, best_step = INFINITY, force = NAN;
    for (int run = 0; run < runs; run++) {
        double t0 = now();
        fmi2Component c = instantiate("fmu_driver", 1, guid, NULL, &callbacks, 0, 0);
        if (!c) { fprintf(stderr, "fmi2Instantiate failed\n"); return 1; }
        for (int k = 0; k < scene.n_params; k++) {
            const fmi2ValueReference *vr = &scene.param_vr[k];
            int i = (int)scene.param_value[k];
            if (scene.param_type[k] == 'r') CHECK(set_real(c, vr, 1, &scene.param_value[k]));
            else if (scene.param_type[k] == 'i') CHECK(set_integer(c, vr, 1, &i));
            else CHECK(set_boolean(c, vr, 1, &i));
        }
        CHECK(setup(c, 0, 0.0, start, 1, stop));
        CHECK(enter(c));
        CHECK(set_real(c, scene.input_vr, n, scene.values));
        if (!table) CHECK(set_real(c, &vy, 1, &vy0));
        CHECK(exit_init(c));
        double t1 = now();
        for (int k = 0; k < steps; k++) {
            CHECK(set_real(c, scene.input_vr, n, scene.values + (size_t)k * n));
            CHECK(do_step(c, scene.time[k], scene.time[k + 1] - scene.time[k], 1));
            if (trace && run == 0) {
                CHECK(get_real(c, &fy, 1, &force));
                printf("%.17g %.17g\n", scene.time[k + 1], force);
            }
        }
        double t2 = now();
        CHECK(get_real(c, &fy, 1, &force));
        CHECK(get_integer(c, counters, 2, counts));
        CHECK(terminate(c));
        free_instance(c);
        if (run == 0) first_init = t1 - t0;
        else if (t1 - t0 < best_kept_init) best_kept_init = t1 - t0;
        if ((t2 - t1) / steps < best_step) best_step = (t2 - t1) / steps;
    }
    host_unload();
    double h = (stop - start) / steps;
    char kept[32] = "null"; /* JSON: no later run */
    if (runs > 1) snprintf(kept, sizeof kept, "%.6e", best_kept_init);
    printf("{\"scene\": \"%s\", \"stop_time\": %g, \"step\": %g, \"steps\": %d, \"runs\": %d, "
           "\"init_s\": %.6e, \"init_kept_s\": %s, \"do_step_s\": %.6e, \"rtf\": %.4f, \"force_y\": %.17g, "
           "\"internal_steps\": %d, \"newton_iterations\": %d, \"log_messages\": %d, "
           "\"warnings\": %d, \"peak_rss_kb\": %ld}\n",
           scene_name, stop, h, steps, runs, first_init, kept, best_step,
           best_step / h, force, counts[0],
           counts[1], host_log_count, warnings, peak_rss_kb());
    free(scene.time);
    free(scene.values);
    return 0;
}
