/* One step, as hipwear.model.step: validate_step, plan_step, rim_rule, integrate, record_step. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hw_model.h"

#define HW_PI 3.141592653589793

static void rounded_repr(double x, char *out, size_t size) {   /* repr(float(f"{x:.6g}")) */
    char t[40];
    snprintf(t, sizeof t, "%.6g", x);
    hw_repr(strtod(t, NULL), out, size);
}

/* step.validate_step: ParameterError's message for the first bad input */
int hw_validate_step(double dt, const double load[3], const double omega[3], char *err) {
    char r[48];
    if (!(isfinite(dt) && dt > 0)) {
        hw_repr(dt, r, sizeof r);
        snprintf(err, HW_MSG, "step_size = %s s is invalid: valid is a finite number > 0 (not a Boolean)", r);
        return -1;
    }
    const char *names[2] = {"load", "omega"}, *units[2] = {"N", "rad/s"};
    const double *vec[2] = {load, omega};
    for (int v = 0; v < 2; v++)
        for (int k = 0; k < 3; k++)
            if (!isfinite(vec[v][k])) {
                hw_repr(vec[v][k], r, sizeof r);
                snprintf(err, HW_MSG, "%s_%c = %s %s is invalid: valid is a finite number", names[v], "xyz"[k], r,
                         units[v]);
                return -1;
            }
    const double bound[2] = {HW_MAX_LOAD, HW_MAX_OMEGA};
    const char *why[2] = {"above any hip contact force measured in vivo", "above any hip motion"};
    for (int v = 0; v < 2; v++) {
        double size = hypot(hypot(vec[v][0], vec[v][1]), vec[v][2]);
        if (!(size <= bound[v])) {
            rounded_repr(size, r, sizeof r);
            snprintf(err, HW_MSG, "|%s| = %s %s is invalid: valid is at most %g %s (%s)", names[v], r, units[v],
                     bound[v], units[v], why[v]);
            return -1;
        }
    }
    return 0;
}

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* step.plan_step: load direction, head-centre velocity, step matrix, patch (rim rule applied) */
int hw_plan_step(hw_accumulator *a, double dt, const double lv[3], const double wv[3], double f, hw_patch patch,
                 hw_step_plan *plan, char *err) {
    hw_setup *s = &a->setup;
    hw_run_state *run = &a->run;
    double u[3] = {0, 0, 0}, vc[3] = {0, 0, 0}, centre[3] = {0, 0, 0};
    plan->field_p = NULL;
    if (f > 0.0 && s->contact.field) {
        for (int k = 0; k < 3; k++) u[k] = lv[k] / f;
        if (hw_worn_solve_field(&s->contact, lv, &s->mesh, run->geometry_depth, run->has_centre ? run->centre_prev : NULL,
                                a->scratch, centre, err))
            return -1;
        plan->field_p = a->scratch;
    } else if (f > 0.0) {
        for (int k = 0; k < 3; k++) {
            u[k] = lv[k] / f;
            centre[k] = patch.eccentricity * u[k];
        }
    } else if (run->has_centre) {
        memcpy(centre, run->centre_prev, sizeof centre);
    }
    if (f > 0.0) {
        if (run->has_centre)
            for (int k = 0; k < 3; k++) vc[k] = (centre[k] - run->centre_prev[k]) / dt;
        memcpy(run->centre_prev, centre, sizeof centre);
        run->has_centre = 1;
    }
    double g[3] = {vc[0] - (wv[1] * centre[2] - wv[2] * centre[1]), vc[1] - (wv[2] * centre[0] - wv[0] * centre[2]),
                   vc[2] - (wv[0] * centre[1] - wv[1] * centre[0])};
    hw_step_matrix(u, wv, g, s->mesh.radius, plan->y);
    plan->f = f;
    memcpy(plan->load, lv, sizeof plan->load);
    memcpy(plan->u, u, sizeof plan->u);
    plan->from_pole = 0.0;
    plan->has_rim_cut = 0;
    plan->rim_cut = 0.0;
    hw_contact_nodes *nodes = &a->nodes;
    nodes->n = 0;
    if (f > 0.0 && plan->field_p) {
        hw_field_nodes(plan->field_p, s->mesh.n, nodes);
    } else if (f > 0.0) {
        double c = dot3(u, s->pole), cos_max = cos(patch.psi_max), s2 = pow(sin(patch.psi_max), 2.0);
        hw_patch_nodes(&s->mesh, u, s->contact.shape, cos_max, s2 > 0.0 ? s2 : 1.0, patch.exponent,
                       s->vector_path, &a->parallel, nodes);
        plan->from_pole = acos(c < -1.0 ? -1.0 : (c > 1.0 ? 1.0 : c));
        hw_rim_rule(s, nodes, &patch, u, f, plan->from_pole, &plan->rim_cut, &plan->has_rim_cut);
        hw_nodes_pressure(nodes, s->contact.shape, patch.p_max, cos_max);
    }
    plan->patch = patch;
    plan->nodes = &a->nodes;
    return 0;
}

/* step.rim_rule: a patch cut at the rim scaled to carry |L| along u (rim_pressure = "rescale"); nodes: the
 * patch's loaded nodes and the shape of their pressure (hw_patch_nodes) */
void hw_rim_rule(const hw_setup *s, const hw_contact_nodes *nodes, hw_patch *patch, const double u[3], double f,
                 double from_pole, double *rim_cut, int *has_rim_cut) {
    const hw_mesh *m = &s->mesh;
    *has_rim_cut = 0;
    if (!s->rescale) return;
    if (from_pole + patch->psi_max <= m->coverage || from_pole > m->coverage) return;
    double cx = 0.0, cy = 0.0, cz = 0.0, cos_max = cos(patch->psi_max);
    for (int j = 0; j < nodes->n; j++) {
        int i = nodes->index[j];
        const double *nn = m->normal + 3 * i;
        double pa = hw_shape_pressure(s->contact.shape, patch->p_max, nodes->shape[j], cos_max) * m->area[i];
        cx += pa * nn[0];
        cy += pa * nn[1];
        cz += pa * nn[2];
    }
    double carried = cx * u[0] + cy * u[1] + cz * u[2];
    if (carried <= 0.0) return;
    patch->p_max = patch->p_max * f / carried;
    *rim_cut = f - carried;
    *has_rim_cut = 1;
}

/* step.integrate: h times the step's rates into the running cycle; returns the contact area */
double hw_integrate(hw_accumulator *a, double h, const hw_step_plan *plan, double carried[3]) {
    hw_setup *s = &a->setup;
    return hw_integrate_kernel(&s->mesh, plan->y, plan->nodes, s->weighting, s->relative,
                               s->params.friction_coefficient, h, s->vector_path, &a->parallel,
                               a->cycle.integrals, a->cycle.touched, carried);
}

static void notice(hw_accumulator *a, const char *text) {
    if (a->notice) a->notice(a->notice_env, text);
}

/* step.record_step: the step's instantaneous state; edge loading and extrapolation flags */
void hw_record_step(hw_accumulator *a, const hw_step_plan *plan, double area, const double carried[3],
                    double t, int *edge_out, int *extrapolated) {
    hw_setup *s = &a->setup;
    hw_run_state *run = &a->run;
    const hw_mesh *m = &s->mesh;
    double f = plan->f;
    hw_patch patch = plan->patch;
    int edge = 0;
    double rim = 0.0;
    if (f > 0.0 && plan->field_p) {      /* step._field_contact */
        const double *p = plan->field_p, *e = run->centre_prev;
        double ne = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        double axis[3] = {e[0] / ne, e[1] / ne, e[2] / ne}, psi = 0.0, pmax = -INFINITY, bx = 0, by = 0, bz = 0;
        int any = 0;
        for (int i = 0; i < m->n; i++) {
            if (p[i] > pmax) pmax = p[i];
            if (!(p[i] > 0.0)) continue;
            const double *nn = m->normal + 3 * i;
            double c = dot3(nn, axis);
            c = c < -1.0 ? -1.0 : (c > 1.0 ? 1.0 : c);
            double ang = acos(c);
            if (!any || ang > psi) psi = ang;
            any = 1;
            if (s->rim_band[i]) {
                edge = 1;
                double pa = p[i] * m->area[i];
                bx += pa * nn[0];
                by += pa * nn[1];
                bz += pa * nn[2];
            }
        }
        patch.load = f;
        patch.p_max = pmax;
        patch.psi_max = any ? psi : 0.0;
        patch.exponent = NAN;
        patch.eccentricity = ne;
        patch.extrapolated = 0;
        if (edge) rim = sqrt(bx * bx + by * by + bz * bz);
    } else if (f > 0.0) {
        edge = plan->from_pole + patch.psi_max > m->coverage;
        if (edge && plan->has_rim_cut) {
            rim = plan->rim_cut;
        } else if (edge) {
            double d[3] = {plan->load[0] - carried[0], plan->load[1] - carried[1], plan->load[2] - carried[2]};
            rim = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        }
        char msg[HW_MSG];
        if (edge && plan->from_pole > m->coverage && !run->warned_outward) {
            run->warned_outward = 1;
            double share = 1 - rim / f;
            snprintf(msg, sizeof msg, "load at t = %g s points %.1f deg from the cup pole, beyond the rim (%.1f deg): "
                     "the cup carries only %.0f %% of it; in a patient the head would leave the cup (dislocation), "
                     "which this model does not represent", t, plan->from_pole * 180.0 / HW_PI,
                     m->coverage * 180.0 / HW_PI, 100 * (share > 0.0 ? share : 0.0));
            notice(a, msg);
        }
        if (patch.extrapolated && !run->warned_extrapolation) {
            run->warned_extrapolation = 1;
            char valid[256];
            hw_contact_validity(&s->contact, valid, sizeof valid);
            snprintf(msg, sizeof msg, "load = %.6g N at t = %g s is above the contact table's range (%s): "
                     "extrapolating", f, t, valid);
            notice(a, msg);
        }
    }
    hw_step_state *cur = &run->current;
    cur->time = t;
    cur->load = f;
    cur->p_max = patch.p_max;
    cur->psi_max = patch.psi_max;
    cur->contact_area = area;
    cur->edge_loading = edge;
    cur->rim_load = rim;
    for (int k = 0; k < 3; k++) cur->contact_centre[k] = f > 0.0 ? m->radius * plan->u[k] : NAN;
    *edge_out = edge;
    *extrapolated = patch.extrapolated && f > 0.0;
}
