/* A small FMI 2.0 co-simulation master in C that runs the paper's lateral scene (Shi, Wang & Wu
 * 2018, §5.1; scripts/scenes.py "lateral") and prints the outputs, for scripts/win64_check.sh:
 * built for Linux it loads TankSlosh.so, built with mingw-w64 it loads TankSlosh.dll (under
 * wine64), and the two printouts are compared.
 *
 * The scene: the FMU's default tank and liquid (12 m, R 1.4 m, half full), tank.y = A sin(2π f t)
 * with A = 0.1 m, f = 0.5 Hz, and its velocity tank.vy = 2π f A cos(2π f t) with
 * motion.velocityInputs = true, 4 s in communication steps of 10 ms. As scripts/scenes.py
 * (SceneStepper) does: the initial inputs are set in initialization mode, then at each
 * communication point t_n = n·h the inputs of t_n are set and the step to t_{n+1} is done.
 *
 * Usage: scene_master LIBRARY GUID VR_Y VR_VY VR_VELOCITY_INPUTS VR_OUT... [--perturb=up|down]
 *   VR_*: value references of tank.y, tank.vy and motion.velocityInputs, then of the outputs
 *   to print. --perturb moves every input value one ulp up or down (nextafter): the
 *   sensitivity of the run to last-bit differences, which scripts/win64_check.sh uses for its
 *   tolerance.
 * Prints one line per communication point: t, tank.y, tank.vy, then the outputs, as %.17g
 * (every double exactly). Exit status 0 when every call returned fmi2OK. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_host.h"

#define MAX_OUTPUTS 256

static const double AMPLITUDE = 0.1, FREQUENCY = 0.5, STOP_TIME = 4.0, STEP = 0.01;
static const double PI = 3.14159265358979323846;

/* 0, or the direction (+1, -1) in which every input is moved by one ulp */
static int perturb = 0;
static double input_value(double v) {
    return perturb ? nextafter(v, perturb > 0 ? INFINITY : -INFINITY) : v;
}

static unsigned int parse_vr(const char *text) {
    char *end = NULL;
    unsigned long v = strtoul(text, &end, 10);
    if (!*text || *end) {
        fprintf(stderr, "scene_master: not a value reference: %s\n", text);
        exit(2);
    }
    return (unsigned int)v;
}

static void print_row(double t, const double *inputs, const double *outputs, size_t n) {
    printf("%.17g,%.17g,%.17g", t, inputs[0], inputs[1]);
    for (size_t i = 0; i < n; i++) printf(",%.17g", outputs[i]);
    printf("\n");
}

#define CHECK(call)                                                                   \
    do {                                                                              \
        fmi2Status s_ = (call);                                                       \
        if (s_ != fmi2OK) {                                                           \
            fprintf(stderr, "scene_master: %s returned %d at t = %g\n", #call, s_, t); \
            exit(1);                                                                  \
        }                                                                             \
    } while (0)

int main(int argc, char **argv) {
    fmi2ValueReference outputs[MAX_OUTPUTS];
    size_t n_out = 0;
    const char *positional[5];
    int n_pos = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--perturb=up") == 0) {
            perturb = 1;
        } else if (strcmp(argv[i], "--perturb=down") == 0) {
            perturb = -1;
        } else if (n_pos < 5) {
            positional[n_pos++] = argv[i];
        } else if (n_out < MAX_OUTPUTS) {
            outputs[n_out++] = parse_vr(argv[i]);
        } else {
            fprintf(stderr, "scene_master: more than %d outputs\n", MAX_OUTPUTS);
            return 2;
        }
    }
    if (n_pos < 5) {
        fprintf(stderr,
                "usage: %s LIBRARY GUID VR_Y VR_VY VR_VELOCITY_INPUTS VR_OUT... "
                "[--perturb=up|down]\n",
                argv[0]);
        return 2;
    }
    const fmi2ValueReference inputs[2] = {parse_vr(positional[2]), parse_vr(positional[3])};
    const fmi2ValueReference velocity_inputs = parse_vr(positional[4]);
    host_log_echo = 1;
    host_load(positional[0]);

    fmi2Component (*instantiate)(const char *, int, const char *, const char *,
                                 const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean) =
        host_sym("fmi2Instantiate");
    void (*free_instance)(fmi2Component) = host_sym("fmi2FreeInstance");
    fmi2Status (*setup)(fmi2Component, fmi2Boolean, double, double, fmi2Boolean, double) =
        host_sym("fmi2SetupExperiment");
    fmi2Status (*enter)(fmi2Component) = host_sym("fmi2EnterInitializationMode");
    fmi2Status (*exit_init)(fmi2Component) = host_sym("fmi2ExitInitializationMode");
    fmi2Status (*terminate)(fmi2Component) = host_sym("fmi2Terminate");
    fmi2Status (*set_real)(fmi2Component, const fmi2ValueReference *, size_t, const double *) =
        host_sym("fmi2SetReal");
    fmi2Status (*get_real)(fmi2Component, const fmi2ValueReference *, size_t, double *) =
        host_sym("fmi2GetReal");
    fmi2Status (*set_boolean)(fmi2Component, const fmi2ValueReference *, size_t,
                              const fmi2Boolean *) = host_sym("fmi2SetBoolean");
    fmi2Status (*do_step)(fmi2Component, double, double, fmi2Boolean) = host_sym("fmi2DoStep");

    fmi2CallbackFunctions callbacks = {host_logger, NULL, NULL, NULL, NULL};
    /* fmi2CoSimulation = 1; no resource location (the FMU has no resources) */
    fmi2Component c = instantiate("scene_master", 1, positional[1], NULL, &callbacks, 0, 0);
    if (!c) {
        fprintf(stderr, "scene_master: fmi2Instantiate failed\n");
        return 1;
    }
    const double omega = 2.0 * PI * FREQUENCY;
    const int n_steps = (int)(STOP_TIME / STEP + 0.5);
    double t = 0.0, u[2], y[MAX_OUTPUTS];
    const fmi2Boolean on = 1;
    CHECK(setup(c, 0, 0.0, 0.0, 1, STOP_TIME));
    CHECK(set_boolean(c, &velocity_inputs, 1, &on));
    CHECK(enter(c));
    u[0] = input_value(AMPLITUDE * sin(omega * t));
    u[1] = input_value(AMPLITUDE * omega * cos(omega * t));
    CHECK(set_real(c, inputs, 2, u));
    CHECK(exit_init(c));
    CHECK(get_real(c, outputs, n_out, y));
    print_row(t, u, y, n_out);
    for (int n = 0; n < n_steps; n++) {
        const double t_next = n + 1 == n_steps ? STOP_TIME : (n + 1) * STEP;
        u[0] = input_value(AMPLITUDE * sin(omega * t));
        u[1] = input_value(AMPLITUDE * omega * cos(omega * t));
        CHECK(set_real(c, inputs, 2, u));
        CHECK(do_step(c, t, t_next - t, 1));
        t = t_next;
        CHECK(get_real(c, outputs, n_out, y));
        print_row(t, u, y, n_out);
    }
    CHECK(terminate(c));
    free_instance(c);
    host_unload();
    return 0;
}
