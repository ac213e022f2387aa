/* The streaming core: hipwear.model.accumulator.WearAccumulator (init, step, probe, outputs). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hw_model.h"

int hw_law_index(const char *name) {
    for (int k = 0; k < HW_N_LAWS; k++)
        if (strcmp(HW_LAW_NAMES[k], name) == 0) return k;
    return -1;
}

static void *zalloc(size_t count, size_t size) { return calloc(count ? count : 1, size); }

int hw_accumulator_init(hw_accumulator *a, const hw_params *p, double cycles_per_period, const char *geometry_law,
                        char *err) {
    memset(a, 0, sizeof *a);
    hw_setup *s = &a->setup;
    char r[64];
    if (!(cycles_per_period > 0 && cycles_per_period <= HW_MAX_CYCLES)) {
        hw_repr(cycles_per_period, r, sizeof r);
        snprintf(err, HW_MSG, "cycles_per_period = %s is invalid: valid is (0, %g] (about 10 000 years of walking)", r,
                 HW_MAX_CYCLES);
        return -1;
    }
    s->params = *p;
    s->cycles_per_period = cycles_per_period;
    int right = strcmp(p->side, "right") == 0;
    if (hw_mesh_build(&s->mesh, p->head_radius + p->radial_clearance, p->mesh_resolution, p->cup_anteversion,
                      p->cup_inclination, right, p->cup_coverage, err))
        return -1;
    if (hw_make_contact_model(&s->contact, p, err)) {
        hw_accumulator_free(a);
        return -1;
    }
    if (p->update_interval > 0 && !s->contact.field) {
        char name[512];
        hw_repr_str(p->contact_model, name, sizeof name);
        snprintf(err, HW_MSG, "contact_model = %s is invalid: valid is 'worn_elastic_foundation' (the contact model "
                 "that sees the worn surface) when update_interval = %g > 0", name, p->update_interval);
        hw_accumulator_free(a);
        return -1;
    }
    s->geometry = hw_law_index(geometry_law);
    if (s->geometry < 0) {
        char names[512] = "";
        for (int k = 0; k < HW_N_LAWS; k++) {
            size_t l = strlen(names);
            snprintf(names + l, sizeof names - l, "%s%s", k ? ", " : "", HW_LAW_NAMES[k]);
        }
        hw_repr_str(geometry_law, r, sizeof r);
        snprintf(err, HW_MSG, "wear_law = %s is invalid: valid is one of %s", r, names);
        hw_accumulator_free(a);
        return -1;
    }
    const double *f = s->mesh.frame;
    s->pole[0] = f[2];
    s->pole[1] = f[5];
    s->pole[2] = f[8];
    s->weighting = strcmp(p->cross_shear_weighting, "pressure") == 0   ? HW_WEIGHT_PRESSURE
                   : strcmp(p->cross_shear_weighting, "friction") == 0 ? HW_WEIGHT_FRICTION
                                                                       : HW_WEIGHT_SIMPLIFIED;
    s->relative = strcmp(p->cross_shear_definition, "relative") == 0;
    s->nominal = strcmp(p->pressure_mean_definition, "nominal") == 0;
    s->rescale = strcmp(p->rim_pressure, "rescale") == 0;
    s->cycle_mode = strcmp(p->cycle_mode, "master") == 0 ? HW_MODE_MASTER
                    : strcmp(p->cycle_mode, "load") == 0 ? HW_MODE_LOAD
                                                         : HW_MODE_PERIOD;
    s->vector_path = hw_vector_path(0);
    size_t n = (size_t)s->mesh.n;
    s->rim_band = zalloc(n, 1);
    a->cycle.integrals = zalloc(6 * n, sizeof(double));
    a->cycle.touched = zalloc(n, 1);
    hw_run_state *run = &a->run;
    run->wear_depth = zalloc((size_t)HW_N_LAWS * n, sizeof(double));
    run->geometry_depth = zalloc(n, sizeof(double));
    run->creep_depth = zalloc(n, sizeof(double));
    run->last_cs = zalloc(n, sizeof(double));
    run->last_p_mean = zalloc(n, sizeof(double));
    run->last_sliding = zalloc(n, sizeof(double));
    run->last_pv = zalloc(n, sizeof(double));
    run->last_touched = zalloc(n, 1);
    a->scratch = zalloc(n, sizeof(double));
    a->scratch2 = zalloc((5 + (size_t)HW_N_LAWS) * n, sizeof(double));
    a->nodes.index = zalloc(n, sizeof(int));
    a->nodes.shape = zalloc(n, sizeof(double));
    a->nodes.p = zalloc(n, sizeof(double));
    if (!s->rim_band || !a->cycle.integrals || !a->cycle.touched || !run->wear_depth || !run->geometry_depth ||
        !run->creep_depth || !run->last_cs || !run->last_p_mean || !run->last_sliding || !run->last_pv ||
        !run->last_touched || !a->scratch || !a->scratch2 || !a->nodes.index || !a->nodes.shape || !a->nodes.p) {
        hw_accumulator_free(a);
        snprintf(err, HW_MSG, "mesh_resolution: not enough memory for a model of %zu nodes", n);
        return -1;
    }
    for (size_t i = 0; i < n; i++) s->rim_band[i] = s->mesh.theta[i] > s->mesh.coverage - 1.5 * p->mesh_resolution;
    hw_accumulator_reset(a, 0);   /* the arrays are zero already */
    return 0;
}

/* the run as it begins: nothing integrated, booked or said; the set-up (mesh, contact model, arrays)
 * kept. zero_arrays: clear what earlier steps wrote (0 right after init: calloc's zeros) */
void hw_accumulator_reset(hw_accumulator *a, int zero_arrays) {
    size_t n = (size_t)a->setup.mesh.n;
    hw_run_state *run = &a->run;
    if (zero_arrays) {
        memset(a->cycle.integrals, 0, sizeof(double) * 6 * n);
        memset(a->cycle.touched, 0, n);
        memset(run->wear_depth, 0, sizeof(double) * HW_N_LAWS * n);
        double *maps[] = {run->geometry_depth, run->creep_depth, run->last_cs, run->last_p_mean, run->last_sliding,
                          run->last_pv};
        for (size_t k = 0; k < sizeof maps / sizeof maps[0]; k++) memset(maps[k], 0, sizeof(double) * n);
        memset(run->last_touched, 0, n);
    }
    hw_cycle_integrals cy = a->cycle;
    memset(&a->cycle, 0, sizeof a->cycle);
    a->cycle.integrals = cy.integrals;
    a->cycle.touched = cy.touched;
    hw_run_state kept = *run;
    memset(run, 0, sizeof *run);
    run->wear_depth = kept.wear_depth;
    run->geometry_depth = kept.geometry_depth;
    run->creep_depth = kept.creep_depth;
    run->last_cs = kept.last_cs;
    run->last_p_mean = kept.last_p_mean;
    run->last_sliding = kept.last_sliding;
    run->last_pv = kept.last_pv;
    run->last_touched = kept.last_touched;
    memset(&a->closed, 0, sizeof a->closed);
    for (int k = 0; k < 3; k++) run->current.contact_centre[k] = NAN;
    run->cycle_started = a->setup.cycle_mode == HW_MODE_PERIOD;
    run->load_min = INFINITY;
    run->load_max = -INFINITY;
    run->last_strike = NAN;
}

void hw_accumulator_free(hw_accumulator *a) {
    hw_mesh_free(&a->setup.mesh);
    hw_contact_free(&a->setup.contact);
    free(a->setup.rim_band);
    free(a->cycle.integrals);
    free(a->cycle.touched);
    hw_run_state *run = &a->run;
    free(run->wear_depth);
    free(run->geometry_depth);
    free(run->creep_depth);
    free(run->last_cs);
    free(run->last_p_mean);
    free(run->last_sliding);
    free(run->last_pv);
    free(run->last_touched);
    free(a->scratch);
    free(a->scratch2);
    free(a->nodes.index);
    free(a->nodes.shape);
    free(a->nodes.p);
    memset(a, 0, sizeof *a);
}

/* the node-steps a step of dt costs: nodes x the sub-steps it is cut into (plus a field solve) */
long long hw_step_work(const hw_accumulator *a, double dt) {
    double period = a->setup.params.cycle_period;
    double sub = floor(dt / period) + 2.0;
    double passes = sub + (a->setup.contact.field ? HW_FIELD_SOLVE_ITERATIONS + 1 : 0);
    double w = passes * a->setup.mesh.n;
    return w > 9e18 ? (long long)9e18 : (long long)w;
}

/* WearAccumulator.step: advance by dt with the inputs held; new_cycle marks a cycle start (cycle_mode
 * 'master'); cycles closed in *closed. A refused step changes nothing. */
int hw_accumulator_step(hw_accumulator *a, double dt, const double lv[3], const double wv[3], int new_cycle,
                        int *closed, char *err) {
    *closed = 0;
    if (hw_validate_step(dt, lv, wv, err)) return -1;
    hw_setup *s = &a->setup;
    hw_run_state *run = &a->run;
    double f = sqrt(lv[0] * lv[0] + lv[1] * lv[1] + lv[2] * lv[2]);
    int strike, armed;
    double low, high;
    hw_heel_strike(run, f, &strike, &low, &high, &armed);
    int mark = s->cycle_mode == HW_MODE_MASTER ? new_cycle != 0 : s->cycle_mode == HW_MODE_LOAD ? strike : 0;
    if (hw_check_marks(a, dt, mark, err)) return -1;
    hw_patch patch;
    if (s->contact.field) {
        memset(&patch, 0, sizeof patch);
        patch.exponent = 1.0;
    } else if (hw_contact_patch(&s->contact, f, &patch, err)) {
        return -1;
    }
    hw_step_plan plan;
    if (hw_plan_step(a, dt, lv, wv, f, patch, &plan, err)) return -1;
    if (s->cycle_mode == HW_MODE_PERIOD) {
        char msg[HW_MSG];
        if (strike && hw_period_notice(run, s->params.cycle_period, dt, msg, sizeof msg) && a->notice)
            a->notice(a->notice_env, msg);
        if (hw_integrate_clocked(a, dt, &plan, closed, err)) return -1;
    } else if (hw_integrate_marked(a, dt, &plan, mark, closed, err)) {
        return -1;
    }
    if (strike) run->last_strike = run->time;
    run->load_min = low;
    run->load_max = high;
    run->strike_armed = armed;
    run->time += dt;
    return 0;
}

/* WearAccumulator.probe: the contact for a load, nothing changed */
int hw_accumulator_probe(const hw_accumulator *a, const double lv[3], hw_step_state *out, char *err) {
    const hw_setup *s = &a->setup;
    memset(out, 0, sizeof *out);
    out->time = a->run.time;
    for (int k = 0; k < 3; k++) out->contact_centre[k] = NAN;
    double f = sqrt(lv[0] * lv[0] + lv[1] * lv[1] + lv[2] * lv[2]);
    if (!isfinite(f) || f <= 0.0) return 0;
    hw_patch patch;
    if (hw_contact_patch(&s->contact, f, &patch, err)) return -1;
    double u[3] = {lv[0] / f, lv[1] / f, lv[2] / f}, area = 0.0;
    hw_pressure_shape q;
    hw_pressure_prepare(&s->contact, &patch, &q);
    for (int i = 0; i < s->mesh.n; i++) {
        const double *nn = s->mesh.normal + 3 * i;
        if (hw_pressure_of(&q, nn[0] * u[0] + nn[1] * u[1] + nn[2] * u[2]) > 0) area += s->mesh.area[i];
    }
    double c = u[0] * s->pole[0] + u[1] * s->pole[1] + u[2] * s->pole[2];
    double angle = acos(c < -1.0 ? -1.0 : (c > 1.0 ? 1.0 : c));
    out->load = f;
    out->p_max = patch.p_max;
    out->psi_max = patch.psi_max;
    out->contact_area = area;
    out->edge_loading = angle + patch.psi_max > s->mesh.coverage;
    for (int k = 0; k < 3; k++) out->contact_centre[k] = s->mesh.radius * u[k];
    return 0;
}

double hw_wear_depth_max(const hw_accumulator *a, int law) {
    int n = a->setup.mesh.n;
    const double *w = a->run.wear_depth + (size_t)law * n;
    double m = w[0];
    for (int i = 1; i < n; i++)
        if (w[i] > m || isnan(w[i])) m = w[i];
    return m;
}

double hw_wear_volume(const hw_accumulator *a, int law) {
    int n = a->setup.mesh.n;
    const double *w = a->run.wear_depth + (size_t)law * n;
    double v = 0.0;
    for (int i = 0; i < n; i++) v += w[i] * a->setup.mesh.area[i];
    return v;
}

int hw_worn_through(const hw_accumulator *a, int law) {
    return hw_wear_depth_max(a, law) >= a->setup.params.cup_thickness;
}

static int add_key(const char **keys, int n, int max, const char *k) {
    for (int i = 0; i < n; i++)
        if (strcmp(keys[i], k) == 0) return n;
    if (n < max) keys[n++] = k;
    return n;
}

/* WearAccumulator.references: the model, every law, the contact model and its table, the CS definition, creep */
int hw_references(const hw_accumulator *a, const char **keys, int max) {
    int n = 0;
    n = add_key(keys, n, max, "mattei2012");
    n = add_key(keys, n, max, "murray1993");
    for (int law = 0; law < HW_N_LAWS; law++)
        for (const char *const *r = HW_LAW_REFERENCES[law]; *r; r++) n = add_key(keys, n, max, *r);
    const hw_contact *c = &a->setup.contact;
    for (const char *const *r = HW_CONTACT_REFERENCES[c->kind]; *r; r++) n = add_key(keys, n, max, *r);
    if (c->kind == HW_FITTED && c->table)
        for (const char *const *r = c->table->references; *r; r++) n = add_key(keys, n, max, *r);
    if (a->setup.relative) {
        n = add_key(keys, n, max, "kang2008");
        n = add_key(keys, n, max, "liu2011");
    } else {
        n = add_key(keys, n, max, "mattei2012");
    }
    if (a->setup.params.creep) n = add_key(keys, n, max, "findley1976");
    return n;
}
