/* A small FMI master in C for scripts/valgrind_check.sh: loads the FMU's shared library with
 * dlopen (scripts/fmi2_host.h), as fmpy does, and runs short lives of instances on the 1x1x1
 * mesh through every kind of call (values, steps, states, refusals, a discarded step, reset),
 * then unloads it.
 * Usage: valgrind_driver path/to/TankSlosh.so GUID
 * Exit status 0 when every call returned what it should. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_host.h"

static int failures = 0;
#define EXPECT(call, want) do { fmi2Status s_ = (call); if (s_ != (want)) { \
    fprintf(stderr, "line %d: %s returned %d, expected %d\n", __LINE__, #call, s_, (want)); failures++; } } while (0)

int main(int argc, char **argv) {
    if (argc < 3) { fprintf(stderr, "usage: %s library.so GUID\n", argv[0]); return 2; }
    host_load(argv[1]);
    const char *guid = argv[2];
    fmi2Component (*instantiate)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int, int) = host_sym("fmi2Instantiate");
    void (*free_instance)(fmi2Component) = host_sym("fmi2FreeInstance");
    fmi2Status (*setup)(fmi2Component, int, double, double, int, double) = host_sym("fmi2SetupExperiment");
    fmi2Status (*enter)(fmi2Component) = host_sym("fmi2EnterInitializationMode");
    fmi2Status (*exit_init)(fmi2Component) = host_sym("fmi2ExitInitializationMode");
    fmi2Status (*terminate)(fmi2Component) = host_sym("fmi2Terminate");
    fmi2Status (*reset)(fmi2Component) = host_sym("fmi2Reset");
    fmi2Status (*set_real)(fmi2Component, const fmi2ValueReference *, size_t, const double *) = host_sym("fmi2SetReal");
    fmi2Status (*get_real)(fmi2Component, const fmi2ValueReference *, size_t, double *) = host_sym("fmi2GetReal");
    fmi2Status (*set_integer)(fmi2Component, const fmi2ValueReference *, size_t, const int *) = host_sym("fmi2SetInteger");
    fmi2Status (*get_string)(fmi2Component, const fmi2ValueReference *, size_t, const char **) = host_sym("fmi2GetString");
    fmi2Status (*set_string)(fmi2Component, const fmi2ValueReference *, size_t, const char **) = host_sym("fmi2SetString");
    fmi2Status (*do_step)(fmi2Component, double, double, int) = host_sym("fmi2DoStep");
    fmi2Status (*get_state)(fmi2Component, fmi2FMUstate *) = host_sym("fmi2GetFMUstate");
    fmi2Status (*set_state)(fmi2Component, fmi2FMUstate) = host_sym("fmi2SetFMUstate");
    fmi2Status (*free_state)(fmi2Component, fmi2FMUstate *) = host_sym("fmi2FreeFMUstate");
    fmi2Status (*state_size)(fmi2Component, fmi2FMUstate, size_t *) = host_sym("fmi2SerializedFMUstateSize");
    fmi2Status (*serialize)(fmi2Component, fmi2FMUstate, char *, size_t) = host_sym("fmi2SerializeFMUstate");
    fmi2Status (*deserialize)(fmi2Component, const char *, size_t, fmi2FMUstate *) = host_sym("fmi2DeSerializeFMUstate");
    fmi2Status (*debug_logging)(fmi2Component, int, size_t, const char **) = host_sym("fmi2SetDebugLogging");
    fmi2Status (*real_status)(fmi2Component, int, double *) = host_sym("fmi2GetRealStatus");

    fmi2CallbackFunctions callbacks = {host_logger, NULL, NULL, NULL, NULL};
    const fmi2ValueReference y = 2, fy = 1002, mesh[3] = {202, 203, 204}, dir = 401;
    const int ones[3] = {1, 1, 1};
    const char *categories[] = {"logEvents", "logCalls"};

    /* refused instantiations allocate nothing that stays */
    if (instantiate("bad", 1, "{00000000-0000-0000-0000-000000000000}", NULL, &callbacks, 0, 0)) failures++;
    if (instantiate("", 1, guid, NULL, &callbacks, 0, 0)) failures++;

    for (int cycle = 0; cycle < 3; cycle++) {
        fmi2Component c = instantiate("valgrind", 1, guid, NULL, &callbacks, 0, cycle == 1);
        if (!c) { fprintf(stderr, "instantiate failed\n"); return 1; }
        EXPECT(debug_logging(c, 1, 2, categories), 0);
        EXPECT(set_integer(c, mesh, 3, ones), 0);
        double nan = NAN, zero = 0.0, x = 0.0, t = -1.0;
        EXPECT(set_real(c, &y, 1, &nan), 3);
        EXPECT(set_real(c, &y, 1, &zero), 0);
        const char *empty = "";
        EXPECT(set_string(c, &dir, 1, &empty), 0);
        EXPECT(setup(c, 0, 0.0, 0.0, 1, 1.0), 0);
        EXPECT(enter(c), 0);
        EXPECT(exit_init(c), 0);
        const char *text = NULL;
        EXPECT(get_string(c, &dir, 1, &text), 0);
        for (int k = 0; k < 2; k++) {
            double v = 0.01 * (k + 1);
            EXPECT(set_real(c, &y, 1, &v), 0);
            EXPECT(do_step(c, 0.01 * k, 0.01, 1), 0);
        }
        EXPECT(get_real(c, &fy, 1, &x), 0);
        fmi2FMUstate state = NULL, copy = NULL, bad = NULL;
        size_t size = 0;
        EXPECT(get_state(c, &state), 0);
        EXPECT(state_size(c, state, &size), 0);
        char *bytes = malloc(size);
        EXPECT(serialize(c, state, bytes, size), 0);
        EXPECT(deserialize(c, bytes, size, &copy), 0);
        bytes[size / 2] ^= 0x10;
        EXPECT(deserialize(c, bytes, size, &bad), 3);
        EXPECT(deserialize(c, bytes, size / 3, &bad), 3);
        /* a discarded step, the state restored, one more step */
        double jump = 1.0e8;
        EXPECT(set_real(c, &y, 1, &jump), 0);
        EXPECT(do_step(c, 0.02, 0.01, 1), 2);
        EXPECT(real_status(c, 2, &t), 0);
        EXPECT(set_state(c, copy), 0);
        EXPECT(set_real(c, &y, 1, &zero), 0);
        EXPECT(do_step(c, 0.02, 0.01, 1), 0);
        EXPECT(do_step(c, 0.5, 0.01, 1), 3);     /* wrong communication point */
        EXPECT(free_state(c, &copy), 0);
        EXPECT(free_state(c, &state), 0);
        free(bytes);
        if (cycle == 2) {
            EXPECT(reset(c), 0);                  /* freed in the instantiated state */
        } else {
            EXPECT(terminate(c), 0);
        }
        free_instance(c);
    }
    /* an instance freed with a state still allocated is the master's leak, not the FMU's:
       not tried here. dlclose as fmpy does after fmi2FreeInstance. */
    host_unload();
    printf("valgrind_driver: %d failures, %d log messages\n", failures, host_log_count);
    return failures ? 1 : 0;
}
