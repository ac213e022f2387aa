/* The accumulator's state as bytes: the running cycle and the run state of hipwear.model.state, in a
 * fixed layout whose size follows from the node count alone. A saved state is checked whole (its
 * size, then every value: finite where it must be, flags 0 or 1, counts >= 0) before anything is
 * copied from it; it holds no file name and no code. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "hw_model.h"

void hw_buf_put(hw_buf *b, const void *src, size_t n) {
    if (b->failed) return;
    if (b->size + n > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->size + n) cap *= 2;
        unsigned char *d = realloc(b->data, cap);
        if (!d) { b->failed = 1; return; }
        b->data = d;
        b->cap = cap;
    }
    memcpy(b->data + b->size, src, n);
    b->size += n;
}

void hw_buf_put_i64(hw_buf *b, long long v) { hw_buf_put(b, &v, sizeof v); }
void hw_buf_put_f64(hw_buf *b, double v) { hw_buf_put(b, &v, sizeof v); }

int hw_buf_get(hw_buf *b, void *dst, size_t n) {
    if (b->pos + n > b->size || b->pos + n < b->pos) return -1;
    memcpy(dst, b->data + b->pos, n);
    b->pos += n;
    return 0;
}
int hw_buf_get_i64(hw_buf *b, long long *v) { return hw_buf_get(b, v, sizeof *v); }
int hw_buf_get_f64(hw_buf *b, double *v) { return hw_buf_get(b, v, sizeof *v); }

/* doubles per node: 6 integrals, the wear of every law, geometry, creep, 4 last-cycle maps */
#define PER_NODE_DOUBLES (6 + HW_N_LAWS + 2 + 4)
#define SCALARS 33

size_t hw_accumulator_state_size(int nodes) {
    return (size_t)nodes * (PER_NODE_DOUBLES * 8 + 2) + SCALARS * 8;
}

void hw_accumulator_save(const hw_accumulator *a, hw_buf *b) {
    int n = a->setup.mesh.n;
    const hw_cycle_integrals *c = &a->cycle;
    const hw_run_state *r = &a->run;
    hw_buf_put(b, c->integrals, sizeof(double) * 6 * n);
    hw_buf_put(b, r->wear_depth, sizeof(double) * HW_N_LAWS * n);
    hw_buf_put(b, r->geometry_depth, sizeof(double) * n);
    hw_buf_put(b, r->creep_depth, sizeof(double) * n);
    hw_buf_put(b, r->last_cs, sizeof(double) * n);
    hw_buf_put(b, r->last_p_mean, sizeof(double) * n);
    hw_buf_put(b, r->last_sliding, sizeof(double) * n);
    hw_buf_put(b, r->last_pv, sizeof(double) * n);
    hw_buf_put(b, c->touched, n);
    hw_buf_put(b, r->last_touched, n);
    double s[SCALARS] = {c->t_cycle, c->edge_time, c->extrap_time, c->nominal_pressure_time, c->loaded_time,
                         r->time, (double)r->has_centre, r->centre_prev[0], r->centre_prev[1], r->centre_prev[2],
                         (double)r->cycles_completed, (double)r->has_last, r->current.time, r->current.load,
                         r->current.p_max, r->current.psi_max, r->current.contact_area, r->current.rim_load,
                         (double)r->current.edge_loading, r->current.contact_centre[0], r->current.contact_centre[1],
                         r->current.contact_centre[2],
                         (double)(r->warned_extrapolation + 2 * r->warned_outward), r->since_update,
                         (double)c->steps, (double)r->cycle_started, r->partial_time, r->last_cycle_duration,
                         r->load_min, r->load_max, (double)r->strike_armed, r->last_strike, (double)r->warned_period};
    hw_buf_put(b, s, sizeof s);
}

static int finite_block(hw_buf *b, size_t count, int nan_ok, int nonneg, const char *what, char *err) {
    for (size_t i = 0; i < count; i++) {
        double v;
        if (hw_buf_get_f64(b, &v)) { snprintf(err, HW_MSG, "the state ends inside %s", what); return -1; }
        if (isinf(v) || (isnan(v) && !nan_ok) || (nonneg && v < 0)) {
            snprintf(err, HW_MSG, "the state's %s holds %g at %zu: valid is a finite number%s", what, v, i,
                     nonneg ? " >= 0" : "");
            return -1;
        }
    }
    return 0;
}

static int flag_block(hw_buf *b, size_t count, const char *what, char *err) {
    for (size_t i = 0; i < count; i++) {
        unsigned char v;
        if (hw_buf_get(b, &v, 1) || v > 1) {
            snprintf(err, HW_MSG, "the state's %s is not a list of 0 and 1", what);
            return -1;
        }
    }
    return 0;
}

int hw_accumulator_check_saved(hw_buf *b, int nodes, char *err) {
    size_t start = b->pos, n = (size_t)nodes;
    if (b->size - b->pos != hw_accumulator_state_size(nodes)) {
        snprintf(err, HW_MSG, "the state holds %zu bytes of model data, this model's (%d nodes) is %zu: it is of "
                 "another mesh, or cut", b->size - b->pos, nodes, hw_accumulator_state_size(nodes));
        return -1;
    }
    if (finite_block(b, 6 * n, 0, 0, "running cycle's integrals", err) ||
        finite_block(b, HW_N_LAWS * n, 0, 1, "wear depth", err) ||
        finite_block(b, 2 * n, 0, 1, "worn geometry and creep", err) ||
        finite_block(b, n, 1, 0, "last cycle's cross-shear", err) ||
        finite_block(b, 3 * n, 0, 0, "last cycle's maps", err) || flag_block(b, 2 * n, "contact flags", err)) {
        b->pos = start;
        return -1;
    }
    double s[SCALARS];
    hw_buf_get(b, s, sizeof s);
    b->pos = start;
    int nan_ok[SCALARS] = {0};
    nan_ok[19] = nan_ok[20] = nan_ok[21] = 1;   /* the contact centre of an unloaded step */
    nan_ok[14] = nan_ok[15] = 1;                /* a field model's patch */
    nan_ok[31] = 1;                             /* no heel strike seen yet */
    for (int k = 0; k < SCALARS; k++)
        if ((isinf(s[k]) && !(k == 28 && s[k] > 0) && !(k == 29 && s[k] < 0)) || (isnan(s[k]) && !nan_ok[k])) {
            snprintf(err, HW_MSG, "the state's run scalar %d is %g: valid is a finite number", k, s[k]);
            return -1;
        }
    if ((s[6] != 0 && s[6] != 1) || (s[11] != 0 && s[11] != 1) || (s[18] != 0 && s[18] != 1) || s[22] < 0 ||
        s[22] > 3 || s[22] != floor(s[22]) || s[10] < 0 || s[10] != floor(s[10]) || s[10] > 9e15 || s[24] < 0 ||
        s[24] > HW_MAX_CYCLE_STEPS || s[24] != floor(s[24]) || (s[25] != 0 && s[25] != 1) || (s[30] != 0 && s[30] != 1) ||
        (s[32] != 0 && s[32] != 1) || s[26] < 0 || s[27] < 0 || s[0] < 0) {
        snprintf(err, HW_MSG, "the state's flags or cycle count are not of this model");
        return -1;
    }
    return 0;
}

void hw_accumulator_load(hw_accumulator *a, hw_buf *b) {
    int n = a->setup.mesh.n;
    hw_cycle_integrals *c = &a->cycle;
    hw_run_state *r = &a->run;
    hw_buf_get(b, c->integrals, sizeof(double) * 6 * n);
    hw_buf_get(b, r->wear_depth, sizeof(double) * HW_N_LAWS * n);
    hw_buf_get(b, r->geometry_depth, sizeof(double) * n);
    hw_buf_get(b, r->creep_depth, sizeof(double) * n);
    hw_buf_get(b, r->last_cs, sizeof(double) * n);
    hw_buf_get(b, r->last_p_mean, sizeof(double) * n);
    hw_buf_get(b, r->last_sliding, sizeof(double) * n);
    hw_buf_get(b, r->last_pv, sizeof(double) * n);
    hw_buf_get(b, c->touched, n);
    hw_buf_get(b, r->last_touched, n);
    double s[SCALARS];
    hw_buf_get(b, s, sizeof s);
    c->t_cycle = s[0]; c->edge_time = s[1]; c->extrap_time = s[2]; c->nominal_pressure_time = s[3];
    c->loaded_time = s[4]; r->time = s[5]; r->has_centre = s[6] != 0;
    r->centre_prev[0] = s[7]; r->centre_prev[1] = s[8]; r->centre_prev[2] = s[9];
    r->cycles_completed = (long long)s[10]; r->has_last = s[11] != 0;
    r->current.time = s[12]; r->current.load = s[13]; r->current.p_max = s[14]; r->current.psi_max = s[15];
    r->current.contact_area = s[16]; r->current.rim_load = s[17]; r->current.edge_loading = s[18] != 0;
    r->current.contact_centre[0] = s[19]; r->current.contact_centre[1] = s[20]; r->current.contact_centre[2] = s[21];
    int w = (int)s[22];
    r->warned_extrapolation = w & 1;
    r->warned_outward = (w >> 1) & 1;
    r->since_update = s[23];
    c->steps = (long long)s[24];
    r->cycle_started = s[25] != 0;
    r->partial_time = s[26];
    r->last_cycle_duration = s[27];
    r->load_min = s[28];
    r->load_max = s[29];
    r->strike_armed = s[30] != 0;
    r->last_strike = s[31];
    r->warned_period = s[32] != 0;
}
