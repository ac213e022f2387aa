/* hipwear.model.simulation's step loop in C: the way the library runs the core HipWear.fmu carries.
 *
 * hipwear.fmi.native_core compiles this file with the core (no FMI glue) into a shared library of the
 * host and calls it through ctypes: one accumulator per run (hw_lib_open), one call per simulated
 * cycle that steps it through the cycle's held samples and records each step's contact (hw_lib_cycle),
 * then the maps, the accumulated wear and the notices read back (hw_lib_maps, hw_lib_note). The
 * arithmetic is the FMU's: hw_accumulator_step, step for step. Units SI. */
#include <stdlib.h>
#include <string.h>

#include "hw_model.h"

#if defined(_WIN32)
#define HW_LIB_API __declspec(dllexport)
#else
#define HW_LIB_API __attribute__((visibility("default")))
#endif

#define HW_LIB_NOTES 16
#define HW_LIB_TRACE 10   /* per step: time, load, p_max, psi_max, area, edge, rim load, centre x y z */
#define HW_LIB_REPORT 5   /* per cycle: period, edge time, extrapolated time, nominal pressure, closed */

typedef struct {
    hw_accumulator acc;
    char notes[HW_LIB_NOTES][HW_MSG];
    int n_notes;
} hw_lib;

static void lib_notice(void *env, const char *text) {
    hw_lib *l = env;
    if (l->n_notes < HW_LIB_NOTES) {
        strncpy(l->notes[l->n_notes], text, HW_MSG - 1);
        l->notes[l->n_notes][HW_MSG - 1] = '\0';
        l->n_notes++;
    }
}

/* the interface's own version: the Python side refuses a library of another layout */
HW_LIB_API int hw_lib_abi(void) { return 2; }
HW_LIB_API int hw_lib_laws(void) { return HW_N_LAWS; }
HW_LIB_API int hw_lib_variables(void) { return HW_N_VARIABLES; }

/* an accumulator for the parameters given as FMU variable values (r, b, s indexed by value
 * reference, hw_params_from_values); NULL with err set where it cannot be made */
HW_LIB_API hw_lib *hw_lib_open(const double *r, const int *b, char *const *s, double cycles_per_period,
                               const char *geometry_law, char *err) {
    hw_lib *l = calloc(1, sizeof *l);
    if (!l) {
        strcpy(err, "not enough memory for the native core");
        return NULL;
    }
    hw_params p;
    hw_params_from_values(&p, r, b, s);
    if (hw_accumulator_init(&l->acc, &p, cycles_per_period, geometry_law, err)) {
        free(l);
        return NULL;
    }
    l->acc.notice = lib_notice;
    l->acc.notice_env = l;
    return l;
}

HW_LIB_API void hw_lib_close(hw_lib *l) {
    if (!l) return;
    hw_accumulator_free(&l->acc);
    free(l);
}

HW_LIB_API int hw_lib_nodes(const hw_lib *l) { return l->acc.setup.mesh.n; }
HW_LIB_API long long hw_lib_cycles(const hw_lib *l) { return l->acc.run.cycles_completed; }

/* step through `steps` held samples (dt [s], load [N] and omega [rad/s] as steps x 3); trace gets
 * HW_LIB_TRACE numbers per step (the step's contact, as run.current after it), report the last cycle
 * end's HW_LIB_REPORT numbers. Returns the cycles closed, or -1 with err (the step that failed
 * changed nothing; the steps before it stand). */
HW_LIB_API int hw_lib_cycle(hw_lib *l, int steps, const double *dt, const double *load, const double *omega,
                            double *trace, double *report, char *err) {
    hw_accumulator *a = &l->acc;
    int closed_total = 0;
    for (int k = 0; k < steps; k++) {
        int closed = 0;
        if (hw_accumulator_step(a, dt[k], load + 3 * k, omega + 3 * k, 0, &closed, err)) return -1;
        closed_total += closed;
        const hw_step_state *c = &a->run.current;
        double row[HW_LIB_TRACE] = {c->time, c->load, c->p_max, c->psi_max, c->contact_area, (double)c->edge_loading,
                                    c->rim_load, c->contact_centre[0], c->contact_centre[1], c->contact_centre[2]};
        memcpy(trace + (size_t)HW_LIB_TRACE * k, row, sizeof row);
    }
    double rep[HW_LIB_REPORT] = {a->closed.period, a->closed.edge_time, a->closed.extrap_time, a->closed.nominal,
                                 (double)closed_total};
    memcpy(report, rep, sizeof rep);
    return closed_total;
}

/* the accumulated wear (laws x n), the last cycle's per-law depth (laws x n) and maps, the worn surface
 * and creep [m] */
HW_LIB_API void hw_lib_maps(const hw_lib *l, double *wear, double *cycle_depth, double *cs, double *p_mean,
                            double *sliding, double *pv, unsigned char *touched, double *geometry, double *creep) {
    const hw_accumulator *a = &l->acc;
    size_t n = (size_t)a->setup.mesh.n;
    memcpy(wear, a->run.wear_depth, sizeof(double) * HW_N_LAWS * n);
    if (a->closed.depth) memcpy(cycle_depth, a->closed.depth, sizeof(double) * HW_N_LAWS * n);
    memcpy(cs, a->run.last_cs, sizeof(double) * n);
    memcpy(p_mean, a->run.last_p_mean, sizeof(double) * n);
    memcpy(sliding, a->run.last_sliding, sizeof(double) * n);
    memcpy(pv, a->run.last_pv, sizeof(double) * n);
    memcpy(touched, a->run.last_touched, n);
    memcpy(geometry, a->run.geometry_depth, sizeof(double) * n);
    memcpy(creep, a->run.creep_depth, sizeof(double) * n);
}

/* the k-th notice said so far (NULL past the last) */
HW_LIB_API const char *hw_lib_note(const hw_lib *l, int k) { return k >= 0 && k < l->n_notes ? l->notes[k] : NULL; }

/* base^e for n bases as the core's pressure computes it (hw_pow_shape_path) by the copy `path` asks for (0 the
 * processor's best, 1 the baseline's, 2 AVX2); returns the copy that ran, 0 where the one asked for is not
 * here (nothing computed). For the tests, which hold it to numpy's power and the copies to each other. */
HW_LIB_API int hw_lib_pow(int n, const double *base, double e, double *out, int path) {
    int ran = hw_vector_path(path);
    if (ran) hw_pow_shape_path(base, n, e, out, ran);
    return ran;
}
