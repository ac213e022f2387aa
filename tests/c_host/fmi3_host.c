/*
 * A minimal FMI 3.0 co-simulation host in C for hipwear's tests (a master with no Python): it loads
 * an FMU's binary, plays an input CSV (time, load_x..omega_z; one row per step), steps, and prints
 * the scalars and arrays asked for, "NAME=value" lines, then END.
 *
 *   fmi3_host BINARY TOKEN inputs.csv VR_INPUTS(6, comma-separated) VR_NODES VR_SCALAR,... VR_ARRAY,...
 */
#define _GNU_SOURCE
#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *inst_t;
typedef int status_t;
typedef void (*log_t)(void *, int, const char *, const char *);
static void logger(void *env, int status, const char *cat, const char *msg) { printf("LOG %d %s\n", status, msg); }

static void *lib;
static void *fn(const char *name) {
#ifdef _WIN32
    void *p = (void *)GetProcAddress((HMODULE)lib, name);
#else
    void *p = dlsym(lib, name);
#endif
    if (!p) { printf("MISSING %s\n", name); exit(3); }
    return p;
}

static int parse_list(const char *s, uint32_t *out, int max) {
    int n = 0;
    char *copy = strdup(s), *save = NULL;
    for (char *t = strtok_r(copy, ",", &save); t && n < max; t = strtok_r(NULL, ",", &save)) out[n++] = (uint32_t)atol(t);
    free(copy);
    return n;
}

int main(int argc, char **argv) {
    if (argc < 8) { fprintf(stderr, "usage: see the source\n"); return 2; }
#ifdef _WIN32
    lib = LoadLibraryA(argv[1]);
#else
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
#endif
    if (!lib) { printf("DLOPEN failed\n"); return 3; }
    uint32_t vin[6], vnodes = (uint32_t)atol(argv[5]), vs[64], va[16];
    parse_list(argv[4], vin, 6);
    int ns = parse_list(argv[6], vs, 64), na = parse_list(argv[7], va, 16);
    inst_t (*inst)(const char *, const char *, const char *, bool, bool, bool, bool, const uint32_t *, size_t, void *,
                   log_t, void *) = fn("fmi3InstantiateCoSimulation");
    inst_t c = inst("host", argv[2], "", false, false, false, false, NULL, 0, NULL, logger, NULL);
    if (!c) { printf("NULL\nEND\n"); return 0; }
    status_t (*enter)(inst_t, bool, double, double, bool, double) = fn("fmi3EnterInitializationMode");
    status_t (*exitm)(inst_t) = fn("fmi3ExitInitializationMode");
    status_t (*setf)(inst_t, const uint32_t *, size_t, const double *, size_t) = fn("fmi3SetFloat64");
    status_t (*getf)(inst_t, const uint32_t *, size_t, double *, size_t) = fn("fmi3GetFloat64");
    status_t (*getu)(inst_t, const uint32_t *, size_t, uint64_t *, size_t) = fn("fmi3GetUInt64");
    status_t (*step)(inst_t, double, double, bool, bool *, bool *, bool *, double *) = fn("fmi3DoStep");
    status_t (*term)(inst_t) = fn("fmi3Terminate");
    void (*freei)(inst_t) = fn("fmi3FreeInstance");
    if (enter(c, false, 0.0, 0.0, false, 0.0) || exitm(c)) { printf("INIT failed\nEND\n"); return 0; }
    FILE *fh = fopen(argv[3], "r");
    if (!fh) { printf("NO INPUT\n"); return 3; }
    char line[1024];
    double prev_t = -1, row[7], next[7];
    int have = 0;
    fgets(line, sizeof line, fh);   /* header */
    while (fgets(line, sizeof line, fh)) {
        if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &next[0], &next[1], &next[2], &next[3], &next[4], &next[5],
                   &next[6]) != 7) continue;
        if (have) {
            bool e, t, r;
            double last;
            setf(c, vin, 6, row + 1, 6);
            status_t st = step(c, row[0], next[0] - row[0], true, &e, &t, &r, &last);
            if (st) printf("STEP %g status %d\n", row[0], st);
        }
        memcpy(row, next, sizeof row);
        have = 1;
        prev_t = next[0];
    }
    fclose(fh);
    (void)prev_t;
    double v;
    for (int k = 0; k < ns; k++) {
        getf(c, &vs[k], 1, &v, 1);
        printf("S%u=%.17g\n", vs[k], v);
    }
    uint64_t nodes = 0;
    getu(c, &vnodes, 1, &nodes, 1);
    double *buf = malloc(sizeof(double) * (nodes ? nodes : 1));
    for (int k = 0; k < na; k++) {
        getf(c, &va[k], 1, buf, nodes);
        printf("A%u=", va[k]);
        for (uint64_t i = 0; i < nodes; i++) printf("%s%.17g", i ? "," : "", buf[i]);
        printf("\n");
    }
    free(buf);
    term(c);
    freei(c);
    printf("END\n");
    return 0;
}
