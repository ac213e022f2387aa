/* The FMI 2.0 co-simulation glue of the native HipWear.fmu: what hipwear.fmi.boundary and the
 * pythonfmu slave (fmu_src/hipwear_slave.py) do for the Python runtime, over the C core.
 *
 * Every call is checked before it reaches the model: an unknown instance or state pointer, a value
 * reference that is not a variable, a call of the wrong type, causality or life-cycle state, a bad
 * step. Every refusal is fmi2Error with one log line naming the function, the variable and what is
 * valid; fmi2Fatal is never returned, nothing exits or aborts the host, and a failed call changes
 * nothing. States are bytes checked whole before use (state.c) and never choose a file. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _WIN32
#include <windows.h>
static SRWLOCK registry_lock = SRWLOCK_INIT;
#define LOCK() AcquireSRWLockExclusive(&registry_lock)
#define UNLOCK() ReleaseSRWLockExclusive(&registry_lock)
#else
#include <pthread.h>
static pthread_mutex_t registry_lock = PTHREAD_MUTEX_INITIALIZER;
#define LOCK() pthread_mutex_lock(&registry_lock)
#define UNLOCK() pthread_mutex_unlock(&registry_lock)
#endif

#include "fmi2_instance.h"

const char *const LIFE[4] = {"instantiated", "initialization mode", "step mode", "terminated"};
static hw_instance *instances = NULL;

/* ---------------------------------------------------------------- plumbing */
void logf_(hw_instance *in, fmi2Status st, const char *fmt, ...) {
    if (!in || (!in->cb.logger && !in->log3)) return;
    if (st < fmi2Warning && !in->logging_on) return;
    char buf[4 * HW_MSG];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    const char *cat = st >= fmi2Error ? "logStatusError" : st == fmi2Warning ? "logStatusWarning" : "logAll";
    if (in->log3) {   /* an FMI 3.0 instance: its functions are named fmi3..., its states FMUState */
        for (char *q = strstr(buf, "fmi2"); q; q = strstr(q + 4, "fmi2")) q[3] = '3';
        for (char *q = strstr(buf, "FMUstate"); q; q = strstr(q + 8, "FMUstate")) q[3] = 'S';
        in->log3(in->env3, (int)st, cat, buf);
        return;
    }
    in->cb.logger(in->cb.componentEnvironment, in->name, st, cat, "%s", buf);
}

hw_instance *checked(fmi2Component c) {
    hw_instance *found = NULL;
    LOCK();
    for (hw_instance *p = instances; p; p = p->next)
        if ((void *)p == c) found = p;
    UNLOCK();
    return (found && found->magic == INSTANCE_MAGIC) ? found : NULL;
}

char *dup_string(const char *s) {
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

int vr_of(const char *name) {
    for (int k = 0; k < HW_N_VARIABLES; k++)
        if (strcmp(HW_VARIABLES[k].name, name) == 0) return k;
    return -1;
}

void set_starts(hw_instance *in) {
    for (int k = 0; k < HW_N_VARIABLES; k++) {
        const hw_variable *v = &HW_VARIABLES[k];
        in->r[k] = v->type == HW_REAL ? v->start : 0.0;
        in->b[k] = (v->type == HW_BOOLEAN || v->type == HW_INTEGER) ? (int)v->start : 0;
        free(in->s[k]);
        in->s[k] = v->type == HW_STRING ? dup_string(v->start_string ? v->start_string : "") : NULL;
    }
}

void free_model(hw_instance *in) {
    if (in->acc_ok) hw_accumulator_free(&in->acc);
    in->acc_ok = 0;
}

/* ---------------------------------------------------------------- outputs (HipWear._refresh) */
void refresh(hw_instance *in, const hw_step_state *st) {
    hw_accumulator *a = &in->acc;
    if (in->out_cycles != a->run.cycles_completed) {   /* wear changes only at cycle ends */
        for (int law = 0; law < HW_N_LAWS; law++) {
            in->r[in->vr_depth[law]] = hw_wear_depth_max(a, law);
            in->r[in->vr_volume[law]] = hw_wear_volume(a, law);
        }
        in->r[VR_wear_depth_max] = in->r[in->vr_depth[in->wear_law]];
        in->r[VR_wear_volume] = in->r[in->vr_volume[in->wear_law]];
        in->r[VR_cross_shear_mean] = hw_cross_shear_mean(a);
        int n = a->setup.mesh.n;
        hw_penetration(a->run.wear_depth + (size_t)a->setup.geometry * n, a->run.creep_depth, n,
                       &in->r[VR_penetration_total], &in->r[VR_penetration_creep]);
        in->b[VR_worn_through] = hw_worn_through(a, in->wear_law);
        in->out_cycles = a->run.cycles_completed;
    }
    in->r[VR_last_cycle_duration] = a->run.last_cycle_duration;
    in->r[VR_time_in_cycle] = a->cycle.t_cycle;
    in->r[VR_contact_pressure_max] = st->p_max;
    in->r[VR_contact_semi_angle] = st->psi_max;
    in->r[VR_contact_area] = st->contact_area;
    in->b[VR_cycles_completed] = (int)(a->run.cycles_completed > 2147483647 ? 2147483647 : a->run.cycles_completed);
    in->b[VR_edge_loading] = st->edge_loading;
}

void log_notice(void *env, const char *text) { logf_((hw_instance *)env, fmi2Warning, "%s", text); }

/* HipWear.exit_initialization_mode: the parameters checked and the model built */
int initialize(hw_instance *in, char *err) {
    hw_params p;
    hw_params_from_values(&p, in->r, in->b, in->s);
    if (check_parameters(&p, err)) return -1;
    char r[64];
    double start = in->r[VR_cycle_start_time];
    if (!isfinite(start)) {
        hw_repr(start, r, sizeof r);
        snprintf(err, HW_MSG, "cycle_start_time = %s s is invalid: valid is a finite number", r);
        return -1;
    }
    const char *rf = in->s[VR_result_file];
    if (rf[0] && hw_check_output_path(rf, err)) return -1;
    long nodes = hw_mesh_size(p.mesh_resolution, p.cup_coverage);
    if (in->nodes_param >= 0 && in->nodes_param != nodes) {   /* FMI 3.0: the arrays' structural parameter */
        char res[48];
        hw_repr(p.mesh_resolution, res, sizeof res);
        snprintf(err, HW_MSG, "nodes = %lld is invalid: valid is %ld, the node count of mesh_resolution = %s rad (the "
                 "length of every map output: set nodes to it)", in->nodes_param, nodes, res);
        return -1;
    }
    if (hw_accumulator_init(&in->acc, &p, in->r[VR_cycles_per_period], in->s[VR_wear_law], err)) return -1;
    in->acc.notice = log_notice;
    in->acc.notice_env = in;
    in->wear_law = hw_law_index(in->s[VR_wear_law]);
    in->acc_ok = 1;
    in->out_cycles = -1;
    return 0;
}

/* a new instance, registered (fmi2Instantiate and fmi3InstantiateCoSimulation) */
hw_instance *new_instance(const char *name, int logging, const fmi2CallbackFunctions *cb) {
    hw_instance *in = calloc(1, sizeof *in);
    if (!in) return NULL;
    in->magic = INSTANCE_MAGIC;
    if (cb) in->cb = *cb;
    in->name = dup_string(name ? name : "HipWear");
    in->logging_on = logging != 0;
    set_starts(in);
    for (int law = 0; law < HW_N_LAWS; law++) {
        char n[128];
        snprintf(n, sizeof n, "wear_depth_max_%s", HW_LAW_NAMES[law]);
        in->vr_depth[law] = vr_of(n);
        snprintf(n, sizeof n, "wear_volume_%s", HW_LAW_NAMES[law]);
        in->vr_volume[law] = vr_of(n);
    }
    in->life = INSTANTIATED;
    in->nodes_param = -1;
    LOCK();
    in->next = instances;
    instances = in;
    UNLOCK();
    return in;
}

/* ---------------------------------------------------------------- the FMI functions */
HW_EXPORT2 const char *fmi2GetTypesPlatform(void) { return "default"; }
HW_EXPORT2 const char *fmi2GetVersion(void) { return "2.0"; }

HW_EXPORT2 fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                        const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    hw_instance tmp;
    memset(&tmp, 0, sizeof tmp);
    if (cb) tmp.cb = *cb;
    tmp.name = (char *)(name ? name : "HipWear");
    if (type != fmi2CoSimulation) {
        logf_(&tmp, fmi2Error, "HipWear: fmi2Instantiate: fmuType %s is invalid: HipWear supports only CoSimulation",
              type == fmi2ModelExchange ? "ModelExchange" : "unknown");
        return NULL;
    }
    if (!guid || strcmp(guid, HW_GUID) != 0) {
        logf_(&tmp, fmi2Error, "HipWear: fmi2Instantiate: fmuGUID %s does not match this FMU's %s (a modelDescription of "
              "another build?)", guid ? guid : "NULL", HW_GUID);
        return NULL;
    }
    hw_instance *in = new_instance(name, logging, cb);
    if (!in) {
        logf_(&tmp, fmi2Error, "HipWear: fmi2Instantiate: out of memory");
        return NULL;
    }
    (void)resources;
    (void)visible;
    return in;
}

static void free_states(hw_instance *in) {
    hw_fmu_state *s = in->states;
    while (s) {
        hw_fmu_state *n = s->next;
        s->magic = 0;
        free(s->blob.data);
        free(s);
        s = n;
    }
    in->states = NULL;
}

HW_EXPORT2 void fmi2FreeInstance(fmi2Component c) {
    LOCK();
    hw_instance **pp = &instances, *in = NULL;
    for (; *pp; pp = &(*pp)->next)
        if ((void *)*pp == c) {
            in = *pp;
            *pp = in->next;
            break;
        }
    UNLOCK();
    if (!in) return;   /* a second free, or no instance of this FMU: nothing to do */
    free_model(in);
    free_states(in);
    for (int k = 0; k < HW_N_VARIABLES; k++) free(in->s[k]);
    free(in->name);
    in->magic = 0;
    free(in);
}


HW_EXPORT2 fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    INSTANCE("fmi2SetDebugLogging");
    in->logging_on = on != 0;
    return fmi2OK;
}

HW_EXPORT2 fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                                         fmi2Boolean stop_defined, fmi2Real stop) {
    INSTANCE("fmi2SetupExperiment");
    char r[48], q[48];
    if (in->life != INSTANTIATED) {
        logf_(in, fmi2Error, "HipWear: fmi2SetupExperiment is allowed only after fmi2Instantiate (it is %s)", LIFE[in->life]);
        return fmi2Error;
    }
    if (!isfinite(start)) {
        hw_repr(start, r, sizeof r);
        logf_(in, fmi2Error, "HipWear: fmi2SetupExperiment: startTime = %s s is invalid: valid is a finite number", r);
        return fmi2Error;
    }
    if (stop_defined && !(isfinite(stop) && stop >= start)) {
        hw_repr(stop, r, sizeof r);
        hw_repr(start, q, sizeof q);
        logf_(in, fmi2Error, "HipWear: fmi2SetupExperiment: stopTime = %s s is invalid: valid is a finite number >= "
              "startTime = %s s", r, q);
        return fmi2Error;
    }
    in->start_time = start;
    return fmi2OK;
}

HW_EXPORT2 fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    INSTANCE("fmi2EnterInitializationMode");
    if (in->life != INSTANTIATED) {
        logf_(in, fmi2Error, "HipWear: fmi2EnterInitializationMode is allowed only after fmi2Instantiate (it is %s)",
              LIFE[in->life]);
        return fmi2Error;
    }
    in->life = INITIALIZATION;
    return fmi2OK;
}

HW_EXPORT2 fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    INSTANCE("fmi2ExitInitializationMode");
    if (in->life != INITIALIZATION) {
        logf_(in, fmi2Error, "HipWear: fmi2ExitInitializationMode is allowed only in initialization mode (it is %s)",
              LIFE[in->life]);
        return fmi2Error;
    }
    in->life = STEPPING;
    in->has_time = 1;
    in->time = in->start_time;
    free_model(in);
    char err[HW_MSG];
    if (initialize(in, err)) {
        snprintf(in->init_error, sizeof in->init_error, "HipWear initialization failed: %s", err);
        logf_(in, fmi2Error, "%s", in->init_error);
        return fmi2Error;
    }
    in->init_error[0] = 0;
    hw_step_state st;
    double load[3] = {in->r[VR_load_x], in->r[VR_load_y], in->r[VR_load_z]};
    if (hw_accumulator_probe(&in->acc, load, &st, err)) {
        free_model(in);
        snprintf(in->init_error, sizeof in->init_error, "HipWear initialization failed: %s", err);
        logf_(in, fmi2Error, "%s", in->init_error);
        return fmi2Error;
    }
    refresh(in, &st);
    return fmi2OK;
}

HW_EXPORT2 fmi2Status fmi2Terminate(fmi2Component c) {
    INSTANCE("fmi2Terminate");
    if (in->life != STEPPING) {
        logf_(in, fmi2Error, "HipWear: fmi2Terminate is allowed only after fmi2ExitInitializationMode (it is %s)",
              LIFE[in->life]);
        return fmi2Error;
    }
    in->life = TERMINATED;
    const char *rf = in->s[VR_result_file];
    if (rf[0] && in->acc_ok) {
        char err[HW_MSG];
        if (!in->acc.run.has_last) {
            logf_(in, fmi2Warning, "result_file: no cycle completed, nothing written to %s", rf);
        } else if (hw_check_output_path(rf, err) || hw_write_maps(&in->acc, rf, err)) {
            logf_(in, fmi2Error, "%s", err);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

HW_EXPORT2 fmi2Status fmi2Reset(fmi2Component c) {
    INSTANCE("fmi2Reset");
    free_model(in);
    set_starts(in);
    in->life = INSTANTIATED;
    in->has_time = 0;
    in->time = in->start_time = 0.0;
    in->said_worn_through = 0;
    in->prev_cycle_index = in->said_index_ignored = 0;
    in->init_error[0] = 0;
    in->nodes_param = -1;
    in->configuring = 0;
    return fmi2OK;
}

/* ---------------------------------------------------------------- stepping */
fmi2Status do_step(hw_instance *in, double t, double h) {
    char r[48], err[HW_MSG];
    if (!in->acc_ok) {
        logf_(in, fmi2Error, "%s", in->init_error[0] ? in->init_error : "HipWear is not initialized");
        return fmi2Error;
    }
    hw_accumulator *a = &in->acc;
    double period = a->setup.params.cycle_period;
    long long work = hw_step_work(a, h);
    if (work > (long long)HW_MAX_STEP_NODE_STEPS) {
        int n = a->setup.mesh.n;
        double passes = floor(HW_MAX_STEP_NODE_STEPS / n) - (a->setup.contact.field ? HW_FIELD_SOLVE_ITERATIONS + 1 : 0);
        double longest = (passes - 1.0) * period;
        hw_repr(h, r, sizeof r);
        if (longest > 0)
            logf_(in, fmi2Error, "HipWear step at t = %g s refused: communicationStepSize = %s s is invalid: valid is "
                  "(0, %.10g) s (a step may cost at most %g node-steps: %d nodes times the cycles it spans; book more real "
                  "cycles per simulated cycle with cycles_per_period)", t, r, longest, HW_MAX_STEP_NODE_STEPS, n);
        else
            logf_(in, fmi2Error, "HipWear step at t = %g s refused: communicationStepSize = %s s is invalid: a step on "
                  "this mesh (%d nodes) costs more than %g node-steps; choose a coarser mesh_resolution", t, r, n,
                  HW_MAX_STEP_NODE_STEPS);
        return fmi2Error;
    }
    double load[3] = {in->r[VR_load_x], in->r[VR_load_y], in->r[VR_load_z]};
    double omega[3] = {in->r[VR_omega_x], in->r[VR_omega_y], in->r[VR_omega_z]};
    double t0 = t, t1 = t + h, start = in->r[VR_cycle_start_time], tol = 1e-9 * period;
    if (t1 <= start + tol) {   /* pre-roll: checked, not booked */
        if (hw_validate_step(h, load, omega, err)) {
            hw_repr(t, r, sizeof r);
            logf_(in, fmi2Error, "HipWear step at t = %s s refused: %s", r, err);
            return fmi2Error;
        }
        return fmi2OK;
    }
    double step = t0 < start - tol ? t1 - (t0 > start ? t0 : start) : h;
    int index = in->b[VR_cycle_index], prev = in->prev_cycle_index, new_cycle = 0;
    if (a->setup.cycle_mode == HW_MODE_MASTER) {   /* 0 before the first cycle, + 1 where a new one begins */
        if (index != prev && (prev == 2147483647 || index != prev + 1)) {
            hw_repr(t, r, sizeof r);
            logf_(in, fmi2Error, "HipWear step at t = %s s refused: cycle_index = %d is invalid: valid is %d (the "
                  "cycle goes on) or %d (a new cycle begins at this step; one at most per step)", r, index, prev,
                  prev + 1);
            return fmi2Error;
        }
        new_cycle = index == prev + 1;
    }
    int closed;
    if (hw_accumulator_step(a, step, load, omega, new_cycle, &closed, err)) {
        hw_repr(t, r, sizeof r);
        logf_(in, fmi2Error, "HipWear step at t = %s s refused: %s", r, err);
        return fmi2Error;
    }
    if (index != prev && a->setup.cycle_mode != HW_MODE_MASTER && !in->said_index_ignored) {
        in->said_index_ignored = 1;
        logf_(in, fmi2Warning, "cycle_index changed to %d at t = %g s, but cycle_mode = '%s' cuts the cycles %s: "
              "the master's cycle starts are ignored; set cycle_mode = 'master' to cut cycles at them", index, t,
              a->setup.params.cycle_mode, a->setup.cycle_mode == HW_MODE_LOAD ? "at the heel strikes of the load"
                                                                              : "every cycle_period");
    }
    in->prev_cycle_index = index;
    refresh(in, &a->run.current);
    if (in->b[VR_worn_through] && !in->said_worn_through) {
        in->said_worn_through = 1;
        logf_(in, fmi2Warning, "worn through: the wear depth of %s (%.6g m) has reached the cup thickness (%g m) after "
              "%lld cycles x cycles_per_period %g; wear beyond it has no physical meaning", in->s[VR_wear_law],
              in->r[VR_wear_depth_max], a->setup.params.cup_thickness, a->run.cycles_completed, a->setup.cycles_per_period);
    }
    return fmi2OK;
}

HW_EXPORT2 fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    INSTANCE("fmi2DoStep");
    char r[48], q[48];
    if (in->life != STEPPING) {
        logf_(in, fmi2Error, "HipWear: fmi2DoStep is allowed only between fmi2ExitInitializationMode and fmi2Terminate "
              "(it is %s)", LIFE[in->life]);
        return fmi2Error;
    }
    if (!isfinite(t)) {
        hw_repr(t, r, sizeof r);
        logf_(in, fmi2Error, "HipWear: fmi2DoStep: currentCommunicationPoint = %s s is invalid: valid is a finite number", r);
        return fmi2Error;
    }
    if (!(isfinite(h) && h > 0.0)) {
        hw_repr(h, r, sizeof r);
        logf_(in, fmi2Error, "HipWear: fmi2DoStep: communicationStepSize = %s s is invalid: valid is a finite number > 0", r);
        return fmi2Error;
    }
    double expected = in->has_time ? in->time : t;
    if (fabs(t - expected) > 1e-9 * fmax(1.0, fabs(expected)) + 1e-6 * h) {
        hw_repr(t, r, sizeof r);
        hw_repr(expected, q, sizeof q);
        logf_(in, fmi2Error, "HipWear: fmi2DoStep: currentCommunicationPoint = %s s is invalid: valid is %s s, where the "
              "previous step ended (restore a saved FMU state to go back)", r, q);
        return fmi2Error;
    }
    fmi2Status st = do_step(in, t, h);
    if (st == fmi2OK) {
        in->time = t + h;
        in->has_time = 1;
    }
    return st;
}

HW_EXPORT2 fmi2Status fmi2CancelStep(fmi2Component c) {
    INSTANCE("fmi2CancelStep");
    logf_(in, fmi2Error, "HipWear: fmi2CancelStep: steps are synchronous, there is nothing to cancel");
    return fmi2Error;
}
