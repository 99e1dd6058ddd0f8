/* What a small FMI 2.0 co-simulation master in C needs, portable between Linux (dlopen) and
 * Windows (LoadLibrary): the FMI types it uses, a logger that formats and counts the FMU's
 * messages, and loading the FMU's binary and its functions by name. Header-only (static
 * functions), shared by scripts/valgrind_driver.c and scripts/scene_master.c. */
#ifndef TANKSLOSH_FMI2_HOST_H
#define TANKSLOSH_FMI2_HOST_H

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status;
typedef int fmi2Boolean;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

/* fmi2Status values (FMI 2.0, fmi2FunctionTypes.h) */
enum { fmi2OK = 0, fmi2Warning = 1, fmi2Discard = 2, fmi2Error = 3, fmi2Fatal = 4 };

/* Messages the FMU logged; with host_log_echo set they are also printed to stderr. */
static int host_log_count = 0;
static int host_log_echo = 0;
static void host_logger(void *env, const char *name, fmi2Status status, const char *category,
                        const char *format, ...) {
    char text[2048];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    (void)env;
    host_log_count++;
    if (host_log_echo) fprintf(stderr, "[%s %d %s] %s\n", name, status, category, text);
}

#ifdef _WIN32
static HMODULE host_library;
#else
static void *host_library;
#endif

/* Loads the FMU's binary (exits with status 2 when that fails). */
static void host_load(const char *path) {
#ifdef _WIN32
    host_library = LoadLibraryA(path);
    if (!host_library) {
        fprintf(stderr, "LoadLibrary(%s) failed: error %lu\n", path, (unsigned long)GetLastError());
        exit(2);
    }
#else
    host_library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!host_library) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        exit(2);
    }
#endif
}

/* The address of an exported function (exits with status 2 when it is missing). */
static void *host_sym(const char *name) {
#ifdef _WIN32
    void *p = (void *)GetProcAddress(host_library, name);
#else
    void *p = dlsym(host_library, name);
#endif
    if (!p) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    return p;
}

/* Unloads the binary, as importers do after fmi2FreeInstance. */
static void host_unload(void) {
#ifdef _WIN32
    FreeLibrary(host_library);
#else
    dlclose(host_library);
#endif
    host_library = NULL;
}

#endif
