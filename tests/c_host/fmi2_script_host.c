/*
 * A minimal FMI 2.0 co-simulation host in C for hipwear's tests: it loads an FMU's binary with
 * dlopen (LoadLibrary on Windows: cross-compiled with mingw-w64, it runs the win64 DLL under Wine) and runs a script of FMI calls read from standard input, one per line, printing each
 * call's status ("= <status>") and every log message ("LOG <status> <message>"), so that a test
 * can check what a C tool chain sees, in a process with no Python of its own.
 *
 *   fmi2_script_host BINARY.so < script
 *
 * Script lines (value references as integers, reals in C syntax, strings as hex bytes):
 *   instantiate GUID RESOURCE_URI [me]   setup START     enter    exit    term    reset
 *   setr VR X   getr VR   seti VR N   geti VR   setb VR B   getb VR   sets VR HEX   gets VR
 *   step T H    loop N T0 H VRS... (N steps, same inputs)    free    free_stale
 *   getstate    setstate K    setstate_null    freestate K    serialize K FILE    deserialize FILE
 *   instantiate_null_callbacks GUID URI   call_stale   # comments
 */
#define _GNU_SOURCE
#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status;
typedef void (*fmi2CallbackLogger)(void *, const char *, fmi2Status, const char *, const char *, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static void logger(void *env, const char *name, fmi2Status status, const char *category, const char *message, ...) {
    (void)env; (void)name; (void)category;
    char buf[8192];
    va_list ap;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    for (char *p = buf; *p; p++) if (*p == '\n') *p = ' ';
    printf("LOG %d %s\n", status, buf);
}

#ifdef _WIN32
static HMODULE lib;
static void *fn(const char *name) {
    void *p = (void *)GetProcAddress(lib, name);
#else
static void *lib;
static void *fn(const char *name) {
    void *p = dlsym(lib, name);
#endif
    if (!p) { printf("MISSING %s\n", name); exit(3); }
    return p;
}

int main(int argc, char **argv) {
    if (argc < 2) { fprintf(stderr, "usage: %s BINARY.so < script\n", argv[0]); return 2; }
#ifdef _WIN32
    lib = LoadLibraryA(argv[1]);
    if (!lib) { printf("DLOPEN error %lu\n", (unsigned long)GetLastError()); return 3; }
#else
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { printf("DLOPEN %s\n", dlerror()); return 3; }
#endif
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = NULL, stale = NULL;
    fmi2FMUstate states[64] = {0};
    int nstates = 0;
    char line[16384];
    while (fgets(line, sizeof line, stdin)) {
        char cmd[64] = "";
        if (sscanf(line, "%63s", cmd) != 1 || cmd[0] == '#') continue;
        char *rest = line + strlen(cmd);
        fmi2Status st = -1;
        if (!strcmp(cmd, "instantiate") || !strcmp(cmd, "instantiate_null_callbacks")) {
            char guid[256], uri[8192], kind[8] = "cs";
            sscanf(rest, "%255s %8191s %7s", guid, uri, kind);
            fmi2Component (*f)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int, int) =
                fn("fmi2Instantiate");
            c = f("inst", strcmp(kind, "me") ? 1 : 0, guid, uri, strcmp(cmd, "instantiate") ? NULL : &cb, 0, 0);
            printf("= %s\n", c ? "instance" : "NULL");
            fflush(stdout);
            continue;
        } else if (!strcmp(cmd, "setup")) {
            double t0 = 0; sscanf(rest, "%lf", &t0);
            st = ((fmi2Status(*)(fmi2Component, int, double, double, int, double))fn("fmi2SetupExperiment"))(c, 0, 0, t0, 0, 0);
        } else if (!strcmp(cmd, "enter")) st = ((fmi2Status(*)(fmi2Component))fn("fmi2EnterInitializationMode"))(c);
        else if (!strcmp(cmd, "exit")) st = ((fmi2Status(*)(fmi2Component))fn("fmi2ExitInitializationMode"))(c);
        else if (!strcmp(cmd, "term")) st = ((fmi2Status(*)(fmi2Component))fn("fmi2Terminate"))(c);
        else if (!strcmp(cmd, "reset")) st = ((fmi2Status(*)(fmi2Component))fn("fmi2Reset"))(c);
        else if (!strcmp(cmd, "setr")) {
            unsigned vr; double x; sscanf(rest, "%u %lf", &vr, &x);
            st = ((fmi2Status(*)(fmi2Component, const unsigned *, size_t, const double *))fn("fmi2SetReal"))(c, &vr, 1, &x);
        } else if (!strcmp(cmd, "getr")) {
            unsigned vr; double x = 0; sscanf(rest, "%u", &vr);
            st = ((fmi2Status(*)(fmi2Component, const unsigned *, size_t, double *))fn("fmi2GetReal"))(c, &vr, 1, &x);
            printf("VALUE %.17g\n", x);
        } else if (!strcmp(cmd, "seti") || !strcmp(cmd, "setb")) {
            unsigned vr; int x; sscanf(rest, "%u %d", &vr, &x);
            st = ((fmi2Status(*)(fmi2Component, const unsigned *, size_t, const int *))fn(
                strcmp(cmd, "seti") ? "fmi2SetBoolean" : "fmi2SetInteger"))(c, &vr, 1, &x);
        } else if (!strcmp(cmd, "geti") || !strcmp(cmd, "getb")) {
            unsigned vr; int x = 0; sscanf(rest, "%u", &vr);
            st = ((fmi2Status(*)(fmi2Component, const unsigned *, size_t, int *))fn(
                strcmp(cmd, "geti") ? "fmi2GetBoolean" : "fmi2GetInteger"))(c, &vr, 1, &x);
            printf("VALUE %d\n", x);
        } else if (!strcmp(cmd, "sets")) {
            unsigned vr; char hex[8192] = ""; sscanf(rest, "%u %8191s", &vr, hex);
            char s[4097]; size_t n = strlen(hex) / 2;
            for (size_t k = 0; k < n && k < 4096; k++) { unsigned b; sscanf(hex + 2 * k, "%2x", &b); s[k] = (char)b; }
            s[n < 4096 ? n : 4096] = '\0';
            const char *v = s;
            st = ((fmi2Status(*)(fmi2Component, const unsigned *, size_t, const char *const *))fn("fmi2SetString"))(c, &vr, 1, &v);
        } else if (!strcmp(cmd, "gets")) {
            unsigned vr; const char *v = NULL; sscanf(rest, "%u", &vr);
            st = ((fmi2Status(*)(fmi2Component, const unsigned *, size_t, const char **))fn("fmi2GetString"))(c, &vr, 1, &v);
            printf("VALUE %s\n", v ? v : "(null)");
        } else if (!strcmp(cmd, "step")) {
            double t, h; sscanf(rest, "%lf %lf", &t, &h);
            st = ((fmi2Status(*)(fmi2Component, double, double, int))fn("fmi2DoStep"))(c, t, h, 1);
        } else if (!strcmp(cmd, "free")) {
            ((void (*)(fmi2Component))fn("fmi2FreeInstance"))(c);
            stale = c; c = NULL; st = 0;
        } else if (!strcmp(cmd, "free_stale")) {
            ((void (*)(fmi2Component))fn("fmi2FreeInstance"))(stale);
            st = 0;
        } else if (!strcmp(cmd, "call_stale")) {
            st = ((fmi2Status(*)(fmi2Component, double, double, int))fn("fmi2DoStep"))(stale, 0.0, 0.01, 1);
        } else if (!strcmp(cmd, "getstate")) {
            fmi2FMUstate s = NULL;
            st = ((fmi2Status(*)(fmi2Component, fmi2FMUstate *))fn("fmi2GetFMUstate"))(c, &s);
            if (nstates < 64) states[nstates++] = s;
            printf("STATE %d\n", nstates - 1);
        } else if (!strcmp(cmd, "setstate")) {
            int k; sscanf(rest, "%d", &k);
            st = ((fmi2Status(*)(fmi2Component, fmi2FMUstate))fn("fmi2SetFMUstate"))(c, states[k]);
        } else if (!strcmp(cmd, "setstate_null")) {
            st = ((fmi2Status(*)(fmi2Component, fmi2FMUstate))fn("fmi2SetFMUstate"))(c, NULL);
        } else if (!strcmp(cmd, "freestate")) {
            int k; sscanf(rest, "%d", &k);
            st = ((fmi2Status(*)(fmi2Component, fmi2FMUstate *))fn("fmi2FreeFMUstate"))(c, &states[k]);
        } else if (!strcmp(cmd, "serialize")) {
            int k; char file[4096]; sscanf(rest, "%d %4095s", &k, file);
            size_t n = 0;
            st = ((fmi2Status(*)(fmi2Component, fmi2FMUstate, size_t *))fn("fmi2SerializedFMUstateSize"))(c, states[k], &n);
            if (st <= 1) {
                char *buf = malloc(n ? n : 1);
                st = ((fmi2Status(*)(fmi2Component, fmi2FMUstate, char *, size_t))fn("fmi2SerializeFMUstate"))(c, states[k], buf, n);
                FILE *fh = fopen(file, "wb");
                if (fh) { fwrite(buf, 1, n, fh); fclose(fh); }
                free(buf);
            }
        } else if (!strcmp(cmd, "deserialize")) {
            char file[4096]; sscanf(rest, "%4095s", file);
            FILE *fh = fopen(file, "rb");
            char *buf = malloc(1 << 26); size_t n = fh ? fread(buf, 1, 1 << 26, fh) : 0;
            if (fh) fclose(fh);
            fmi2FMUstate s = NULL;
            st = ((fmi2Status(*)(fmi2Component, const char *, size_t, fmi2FMUstate *))fn("fmi2DeSerializeFMUstate"))(c, buf, n, &s);
            free(buf);
            if (nstates < 64) states[nstates++] = s;
            printf("STATE %d\n", nstates - 1);
        } else {
            printf("UNKNOWN %s\n", cmd);
            continue;
        }
        printf("= %d\n", st);
        fflush(stdout);
    }
    printf("END\n");
    fflush(stdout);
    return 0;
}
